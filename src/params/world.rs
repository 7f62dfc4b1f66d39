//! The world the scenarios are drawn from: the random obstacle generator's parameters and
//! their checks (docs/MODEL.md, World).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The random obstacle generator's parameters (our choice, docs/MODEL.md, World: the paper gives no
/// obstacle sizes or speeds). Options `--obstacle-radius`, `--obstacle-speed`,
/// `--obstacle-gap` and `--endpoint-clearance` of `record`, `train`, `experiment` and
/// `scenario`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldParams {
    /// Obstacle radius range [min, max] in m, drawn uniformly (default: [0.25, 0.75]).
    pub obstacle_radius_m: [f64; 2],
    /// Obstacle speed range [min, max] in m/s, drawn uniformly (default: [0.05, 0.2]).
    pub obstacle_speed_mps: [f64; 2],
    /// Smallest gap between two obstacles at t = 0 in m (default: 0.1).
    pub obstacle_gap_m: f64,
    /// Smallest clearance between an obstacle and the start or goal at t = 0 in m (default:
    /// 1.5).
    pub endpoint_clearance_m: f64,
}

/// [`WorldParams`] as read, before its check: read from JSON (a recording's or a knowledge
/// base's model), a world is checked ([`WorldParams::check_values`]), so that a range with
/// MIN above MAX, a negative or non-finite number is refused, naming the option.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Unchecked {
    obstacle_radius_m: [f64; 2],
    obstacle_speed_mps: [f64; 2],
    obstacle_gap_m: f64,
    endpoint_clearance_m: f64,
}

impl<'de> Deserialize<'de> for WorldParams {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let u = Unchecked::deserialize(d)?;
        let w = Self {
            obstacle_radius_m: u.obstacle_radius_m,
            obstacle_speed_mps: u.obstacle_speed_mps,
            obstacle_gap_m: u.obstacle_gap_m,
            endpoint_clearance_m: u.endpoint_clearance_m,
        };
        w.check_values().map_err(serde::de::Error::custom)?;
        Ok(w)
    }
}

impl Default for WorldParams {
    fn default() -> Self {
        Self {
            obstacle_radius_m: [0.25, 0.75],
            obstacle_speed_mps: [0.05, 0.20],
            obstacle_gap_m: 0.1,
            endpoint_clearance_m: 1.5,
        }
    }
}

/// Densest share of the field that obstacles placed at random without overlap can cover:
/// random sequential addition of discs jams at about 54.7 % (Feder 1980), so a world whose
/// smallest obstacles (with half the gap around each) would need more cannot be generated.
pub const JAMMING_COVERAGE: f64 = 0.547;

/// Why a world cannot be generated; each names the option to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    #[error("--{option} {value}: {reason}")]
    Invalid {
        option: &'static str,
        value: String,
        reason: String,
    },
}

impl WorldParams {
    /// The option names, as on the command line (and in a sweep file).
    pub const OPTIONS: [&'static str; 4] = [
        "obstacle-radius",
        "obstacle-speed",
        "obstacle-gap",
        "endpoint-clearance",
    ];

    /// `MIN,MAX` as the command line writes a range.
    pub fn range_text(r: [f64; 2]) -> String {
        format!("{},{}", r[0], r[1])
    }

    /// Share of a `field_m` field that `n` obstacles of the mean radius cover (the expected
    /// coverage of the world at N, for reports).
    pub fn coverage(&self, n: usize, field_m: f64) -> f64 {
        let [lo, hi] = self.obstacle_radius_m;
        // E[pi r^2] for r uniform on [lo, hi].
        let mean_sq = (lo * lo + lo * hi + hi * hi) / 3.0;
        n as f64 * std::f64::consts::PI * mean_sq / (field_m * field_m)
    }

    /// Checks what does not depend on N or the field: the ranges finite with MIN <= MAX,
    /// radii positive, speeds, gap and clearance finite and not negative.
    pub fn check_values(&self) -> Result<(), WorldError> {
        self.check_ranges()?;
        self.check_lengths()
    }

    /// Checks the ranges (finite, MIN <= MAX, radii positive, speeds, gap and clearance not
    /// negative, a radius that fits in the field) and that `n` obstacles of the smallest
    /// radius can be placed at random in a `field_m` field.
    pub fn check(&self, n: usize, field_m: f64) -> Result<(), WorldError> {
        self.check_ranges()?;
        let [rmin, rmax] = self.obstacle_radius_m;
        if 2.0 * rmax >= field_m {
            return bad(
                "obstacle-radius",
                Self::range_text(self.obstacle_radius_m),
                format!("an obstacle of radius {rmax} m does not fit in the {field_m} m field"),
            );
        }
        self.check_lengths()?;
        let r = rmin + self.obstacle_gap_m / 2.0;
        let need = n as f64 * std::f64::consts::PI * r * r / (field_m * field_m);
        if need > JAMMING_COVERAGE {
            return bad(
                "obstacle-radius",
                Self::range_text(self.obstacle_radius_m),
                format!(
                    "{n} obstacles of radius at least {rmin} m (with half the {} m gap around each) would cover {:.0} % of the {field_m} m field; obstacles placed at random jam at about {:.0} %",
                    self.obstacle_gap_m,
                    100.0 * need,
                    100.0 * JAMMING_COVERAGE
                ),
            );
        }
        Ok(())
    }

    /// The radius and speed ranges: finite, MIN <= MAX, MIN not negative, radii above 0.
    fn check_ranges(&self) -> Result<(), WorldError> {
        let ranges = [
            ("obstacle-radius", self.obstacle_radius_m, "m"),
            ("obstacle-speed", self.obstacle_speed_mps, "m/s"),
        ];
        for (option, r, unit) in ranges {
            let text = Self::range_text(r);
            if !(r[0].is_finite() && r[1].is_finite()) {
                return bad(option, text, "MIN and MAX must be finite numbers".into());
            }
            if r[0] > r[1] {
                return bad(
                    option,
                    text,
                    format!("MIN {} {unit} is above MAX {} {unit}", r[0], r[1]),
                );
            }
            if r[0] < 0.0 {
                return bad(option, text, "MIN must not be negative".into());
            }
        }
        if self.obstacle_radius_m[0] <= 0.0 {
            return bad(
                "obstacle-radius",
                Self::range_text(self.obstacle_radius_m),
                "the radius must be above 0 m".into(),
            );
        }
        Ok(())
    }

    /// The gap and the clearance: finite and not negative.
    fn check_lengths(&self) -> Result<(), WorldError> {
        for (option, v) in [
            ("obstacle-gap", self.obstacle_gap_m),
            ("endpoint-clearance", self.endpoint_clearance_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    option,
                    v.to_string(),
                    "must be a finite number >= 0 m".into(),
                );
            }
        }
        Ok(())
    }
}

fn bad(option: &'static str, value: String, reason: String) -> Result<(), WorldError> {
    Err(WorldError::Invalid {
        option,
        value,
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ModelParams;
    use crate::world::{Scenario, ScenarioError};

    fn with(f: impl Fn(&mut WorldParams)) -> WorldParams {
        let mut w = WorldParams::default();
        f(&mut w);
        w
    }

    /// The option and the reason of a refusal.
    fn refusal(e: WorldError) -> (&'static str, String) {
        match e {
            WorldError::Invalid { option, reason, .. } => (option, reason),
        }
    }

    #[test]
    fn every_check_of_the_world_refuses_its_bad_value_in_the_library_and_from_json() {
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        let mut cases: Vec<(WorldParams, &str, String)> = Vec::new();
        type Range = fn(&mut WorldParams) -> &mut [f64; 2];
        let ranges: [(&str, &str, Range); 2] = [
            ("obstacle-radius", "m", |w| &mut w.obstacle_radius_m),
            ("obstacle-speed", "m/s", |w| &mut w.obstacle_speed_mps),
        ];
        for (option, unit, range) in ranges {
            let mut bad = |r: [f64; 2], reason: String| {
                cases.push((with(|w| *range(w) = r), option, reason));
            };
            bad([nan, 0.5], "MIN and MAX must be finite numbers".into());
            bad([0.25, inf], "MIN and MAX must be finite numbers".into());
            bad(
                [0.5, 0.25],
                format!("MIN 0.5 {unit} is above MAX 0.25 {unit}"),
            );
            bad([-0.25, 0.25], "MIN must not be negative".into());
        }
        let radius_zero = with(|w| w.obstacle_radius_m = [0.0, 0.25]);
        cases.push((radius_zero, "obstacle-radius", "above 0 m".into()));
        type Length = fn(&mut WorldParams) -> &mut f64;
        let lengths: [(&str, Length); 2] = [
            ("obstacle-gap", |w| &mut w.obstacle_gap_m),
            ("endpoint-clearance", |w| &mut w.endpoint_clearance_m),
        ];
        for (option, length) in lengths {
            for v in [-0.1, nan, inf] {
                let w = with(|w| *length(w) = v);
                cases.push((w, option, "must be a finite number >= 0 m".into()));
            }
        }
        assert_eq!(cases.len(), 15);
        // The refusal shows the value as the command line writes it.
        let e = with(|w| w.obstacle_speed_mps = [0.5, 0.25])
            .check_values()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "--obstacle-speed 0.5,0.25: MIN 0.5 m/s is above MAX 0.25 m/s"
        );
        assert_eq!(WorldParams::range_text([0.25, 0.75]), "0.25,0.75");
        for (w, option, reason) in cases {
            let what = format!("{w:?}");
            for e in [w.check(4, 20.0), w.check_values()] {
                let (o, r) = refusal(e.expect_err(&what));
                assert_eq!(o, option, "{what}");
                assert!(r.contains(&reason), "{what}: {r}");
            }
            // A scenario of this world, through the library.
            let model = ModelParams {
                world: w,
                ..ModelParams::default()
            };
            match Scenario::generate(4, 1, &model) {
                Err(ScenarioError::World(e)) => assert_eq!(refusal(e).0, option, "{what}"),
                other => panic!("{what}: {other:?}"),
            }
            // The world read from JSON (JSON has no NaN or infinity: those are refused by
            // the reader).
            let mut json = serde_json::to_value(ModelParams::default()).unwrap();
            json["world"] = serde_json::json!({
                "obstacle_radius_m": w.obstacle_radius_m,
                "obstacle_speed_mps": w.obstacle_speed_mps,
                "obstacle_gap_m": w.obstacle_gap_m,
                "endpoint_clearance_m": w.endpoint_clearance_m,
            });
            let e = serde_json::from_value::<ModelParams>(json).unwrap_err();
            if [w.obstacle_radius_m, w.obstacle_speed_mps]
                .concat()
                .iter()
                .chain([&w.obstacle_gap_m, &w.endpoint_clearance_m])
                .all(|v| v.is_finite())
            {
                let e = e.to_string();
                assert!(
                    e.contains(&format!("--{option}")) && e.contains(&reason),
                    "{what}: {e}"
                );
            }
        }
    }

    #[test]
    fn the_checks_of_the_field_and_of_n_and_what_they_accept() {
        // An obstacle wider than the field, and more obstacles than fit at random: valid
        // values, refused for this field and N only.
        let wide = with(|w| w.obstacle_radius_m = [0.25, 10.0]);
        wide.check_values().unwrap();
        let (o, r) = refusal(wide.check(4, 20.0).unwrap_err());
        assert_eq!(o, "obstacle-radius");
        assert!(r.contains("does not fit in the 20 m field"), "{r}");
        let big = with(|w| w.obstacle_radius_m = [3.0, 3.5]);
        big.check_values().unwrap();
        big.check(4, 20.0).unwrap();
        let (o, r) = refusal(big.check(16, 20.0).unwrap_err());
        assert_eq!(o, "obstacle-radius");
        assert!(r.contains("jam at about 55 %"), "{r}");
        // Fixed values (MIN = MAX), still obstacles, no gap or clearance are accepted.
        let edge = WorldParams {
            obstacle_radius_m: [0.5, 0.5],
            obstacle_speed_mps: [0.0, 0.0],
            obstacle_gap_m: 0.0,
            endpoint_clearance_m: 0.0,
        };
        edge.check(16, 20.0).unwrap();
        let json = serde_json::to_string(&edge).unwrap();
        assert_eq!(serde_json::from_str::<WorldParams>(&json).unwrap(), edge);
        // The defaults pass, and read back as they are written.
        let d = WorldParams::default();
        d.check(16, 20.0).unwrap();
        let json = serde_json::to_string(&d).unwrap();
        assert_eq!(serde_json::from_str::<WorldParams>(&json).unwrap(), d);
        assert!(serde_json::from_str::<WorldParams>(
            &json.replace("\"obstacle_gap_m\"", "\"gap\"")
        )
        .is_err());
    }

    #[test]
    fn the_jamming_check_counts_the_smallest_radius_with_half_the_gap_and_says_how_much() {
        // 16 obstacles of radius 3 m with half of a 0.1 m gap: 16 pi 3.05^2 / 400 = 116.9 %.
        let big = with(|w| w.obstacle_radius_m = [3.0, 3.5]);
        let (_, r) = refusal(big.check(16, 20.0).unwrap_err());
        assert!(
            r.starts_with("16 obstacles of radius at least 3 m (with half the 0.1 m gap around each) would cover 117 % of the 20 m field"),
            "{r}"
        );
        // The same in a 40 m field: 29.2 %, accepted; 30 of them: 54.8 %, refused.
        big.check(16, 40.0).unwrap();
        let (_, r) = refusal(big.check(30, 40.0).unwrap_err());
        assert!(r.contains("would cover 55 % of the 40 m field"), "{r}");
        big.check(29, 40.0).unwrap();
        // Exactly at the jamming coverage is accepted: 6 pi (r + 0.05)^2 / 400 is 0.547 to
        // the last bit at this radius, and one step of the float above it is refused.
        let r = 3.357_007_560_333_393_3;
        let at = with(|w| w.obstacle_radius_m = [r, 3.5]);
        let need = |w: &WorldParams| {
            let r = w.obstacle_radius_m[0] + w.obstacle_gap_m / 2.0;
            6.0 * std::f64::consts::PI * r * r / 400.0
        };
        assert_eq!(need(&at), JAMMING_COVERAGE);
        at.check(6, 20.0).unwrap();
        let above = with(|w| w.obstacle_radius_m = [f64::from_bits(r.to_bits() + 1), 3.5]);
        assert!(need(&above) > JAMMING_COVERAGE);
        above.check(6, 20.0).unwrap_err();
    }

    #[test]
    fn coverage_is_the_mean_disc_area_of_a_uniform_radius_times_n_over_the_field() {
        // E[r^2] for r uniform on [0.5, 3] is (0.25 + 1.5 + 9) / 3.
        let w = with(|w| w.obstacle_radius_m = [0.5, 3.0]);
        let want = 3.0 * std::f64::consts::PI * (10.75 / 3.0) / 100.0;
        assert!(
            (w.coverage(3, 10.0) - want).abs() < 1e-12,
            "{}",
            w.coverage(3, 10.0)
        );
        // Fixed radius 1: n pi / field^2.
        let w = with(|w| w.obstacle_radius_m = [1.0, 1.0]);
        let want = 4.0 * std::f64::consts::PI / 400.0;
        assert!((w.coverage(4, 20.0) - want).abs() < 1e-12);
        assert_eq!(w.coverage(0, 20.0), 0.0);
    }
}
