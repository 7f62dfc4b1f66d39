//! The world the scenarios are drawn from: the random obstacle generator's parameters and
//! their checks (docs/MODEL.md, World).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The random obstacle generator's parameters (our choice, SPEC 2: the paper gives no
/// obstacle sizes or speeds). Options `--obstacle-radius`, `--obstacle-speed`,
/// `--obstacle-gap` and `--endpoint-clearance` of `record`, `train`, `experiment` and
/// `scenario`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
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

    /// Checks the ranges (finite, MIN <= MAX, radii positive, speeds, gap and clearance not
    /// negative, a radius that fits in the field) and that `n` obstacles of the smallest
    /// radius can be placed at random in a `field_m` field.
    pub fn check(&self, n: usize, field_m: f64) -> Result<(), WorldError> {
        let bad = |option: &'static str, value: String, reason: String| {
            Err(WorldError::Invalid {
                option,
                value,
                reason,
            })
        };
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
        let [rmin, rmax] = self.obstacle_radius_m;
        if rmin <= 0.0 {
            return bad(
                "obstacle-radius",
                Self::range_text(self.obstacle_radius_m),
                "the radius must be above 0 m".into(),
            );
        }
        if 2.0 * rmax >= field_m {
            return bad(
                "obstacle-radius",
                Self::range_text(self.obstacle_radius_m),
                format!("an obstacle of radius {rmax} m does not fit in the {field_m} m field"),
            );
        }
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
}
