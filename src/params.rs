//! Robot and model parameters (SPEC sections 2-6), with the paper's values as defaults.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Physical robot parameters and limits (paper section 4, SPEC 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotParams {
    /// Mass in kg (default: 0.5).
    pub mass_kg: f64,
    /// Power of each motor in W (default: 4.55).
    pub motor_power_w: f64,
    /// Maximum motor speed in rpm (default: 7200).
    pub motor_max_rpm: f64,
    /// Wheel radius in m (default: 0.0215, a 43 mm wheel).
    pub wheel_radius_m: f64,
    /// Gear ratio (default: 7.5).
    pub gear_ratio: f64,
    /// Time step dT in s (default: 16).
    pub dt_secs: f64,
    /// Minimum radius of curvature in m (default: 0.063).
    pub rho_min_m: f64,
    /// Acceleration range in m/s^2 (default: 0.005..0.05).
    pub accel_min_mps2: f64,
    /// Maximum planned acceleration in m/s^2 (default: 0.05).
    pub accel_max_mps2: f64,
    /// Speed range in m/s (default: 0.007..1).
    pub speed_min_mps: f64,
    /// Maximum speed in m/s (default: 1).
    pub speed_max_mps: f64,
    /// Steering-rate limit in deg/s (default: 30).
    pub steer_rate_max_dps: f64,
    /// Gravity in m/s^2 (default: 9.81).
    pub gravity_mps2: f64,
    /// Sliding friction coefficient (default: 0.5, our choice).
    pub friction: f64,
    /// Bounding-circle radius in m (default: 0.0501, half the 63 x 78 mm diagonal).
    pub radius_m: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            mass_kg: 0.5,
            motor_power_w: 4.55,
            motor_max_rpm: 7200.0,
            wheel_radius_m: 0.0215,
            gear_ratio: 7.5,
            dt_secs: 16.0,
            rho_min_m: 0.063,
            accel_min_mps2: 0.005,
            accel_max_mps2: 0.05,
            speed_min_mps: 0.007,
            speed_max_mps: 1.0,
            steer_rate_max_dps: 30.0,
            gravity_mps2: 9.81,
            friction: 0.5,
            radius_m: (0.063f64.hypot(0.078)) / 2.0,
        }
    }
}

impl RobotParams {
    /// Motor acceleration bound of Eq. 6, 60 P / (2 pi r GR M N_max) (0.0748 m/s^2).
    pub fn motor_accel_limit(&self) -> f64 {
        60.0 * self.motor_power_w
            / (std::f64::consts::TAU
                * self.wheel_radius_m
                * self.gear_ratio
                * self.mass_kg
                * self.motor_max_rpm)
    }

    /// Sliding bound mu_f g of Eq. 3.
    pub fn sliding_limit(&self) -> f64 {
        self.friction * self.gravity_mps2
    }

    /// Cruise speed of a step planned with acceleration `a`: v = a dT / 4.
    pub fn cruise_speed(&self, accel_mps2: f64) -> f64 {
        accel_mps2 * self.dt_secs / 4.0
    }
}

/// The collision-avoidance scheme (SPEC 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AvoidanceMode {
    /// The paper's scheme (default, revision 2): one correction against the critical
    /// obstacle, then the result checked against every sensed obstacle; a remaining
    /// conflict (or an infeasible plan) stops the robot for the step.
    #[default]
    Single,
    /// The correction against the critical obstacle only, no check of the others.
    Critical,
    /// The smallest correction that clears every obstacle (revision 1's default).
    All,
    /// The paper's one correction computed, not searched (revision 3, SPEC 16): the smallest
    /// rotation that makes the robot's path tangent to the critical obstacle's predicted
    /// circle (enlarged by the robot's radius and the margin) on the side behind the
    /// obstacle's motion, checked against every sensed obstacle; a conflict stops the robot.
    Tangent,
}

impl AvoidanceMode {
    /// Every value, in the order of the CLI's choices.
    pub const ALL: [AvoidanceMode; 4] = [
        AvoidanceMode::Single,
        AvoidanceMode::Critical,
        AvoidanceMode::All,
        AvoidanceMode::Tangent,
    ];

    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            AvoidanceMode::Single => "single",
            AvoidanceMode::Critical => "critical",
            AvoidanceMode::All => "all",
            AvoidanceMode::Tangent => "tangent",
        }
    }
}

impl std::fmt::Display for AvoidanceMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the avoidance predicts an obstacle's motion over the step (SPEC 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Prediction {
    /// Straight at the sensed velocity, reflected off the field walls (default, revision 2).
    #[default]
    Walls,
    /// Straight at the sensed velocity, walls ignored (revision 1).
    Straight,
}

impl Prediction {
    /// The prediction of recordings made before revision 2 (the field is missing).
    pub fn revision1() -> Self {
        Prediction::Straight
    }

    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            Prediction::Walls => "walls",
            Prediction::Straight => "straight",
        }
    }
}

impl std::fmt::Display for Prediction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where the acceleration terms are anchored when W2 changes (SPEC 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AccelAnchor {
    /// Revision 2 (default): VH at a_max, the others a_max - m W2 below it, so tuning W2
    /// never moves VH past a_max; outputs clamped to [a_min, a_max].
    #[default]
    Top,
    /// Revision 1: VL at a_min, the others a_min + m W2 above it (a W2 above nominal puts
    /// VH above a_max, an infeasible plan).
    Bottom,
}

impl AccelAnchor {
    /// The anchoring of knowledge bases written before revision 2 (the field is missing).
    pub fn revision1() -> Self {
        AccelAnchor::Bottom
    }
}

impl std::fmt::Display for AccelAnchor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AccelAnchor::Top => "top",
            AccelAnchor::Bottom => "bottom",
        })
    }
}

/// Model parameters the paper leaves open (documented in docs/MODEL.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelParams {
    /// Field side in m (default: 20).
    pub field_m: f64,
    /// Margin of the hypothetical field on each side in m (default: 0.025, a 19.95 m field).
    pub field_margin_m: f64,
    /// Start position (default: (1, 1)).
    pub start: [f64; 2],
    /// Goal position (default: (19, 19)).
    pub goal: [f64; 2],
    /// Initial heading in rad (default: 0, along +x).
    pub initial_heading_rad: f64,
    /// Obstacle integration sub-step in s (default: 0.05).
    pub substep_secs: f64,
    /// Maximum number of time steps before a timeout (default: 20).
    pub max_steps: u32,
    /// Goal tolerance in m (default: 0.05).
    pub goal_tolerance_m: f64,
    /// Half-angle of the critical-obstacle search cone in deg (default: 60).
    pub cone_half_angle_deg: f64,
    /// Extra clearance of the avoidance check in m (default: 0.05).
    pub avoidance_clearance_m: f64,
    /// Correction increment of the avoidance scheme in deg (default: 5).
    pub avoidance_step_deg: f64,
    /// Largest avoidance correction in deg (default: 90).
    pub avoidance_max_deg: f64,
    /// The avoidance scheme (default: single, the paper's).
    pub avoidance: AvoidanceMode,
    /// How the avoidance predicts obstacles (default: walls; recordings of format 1, which
    /// lack the field, ran `straight`).
    #[serde(default = "Prediction::revision1")]
    pub prediction: Prediction,
    /// Anchoring of the FLC's acceleration terms when W2 is tuned (default: top; format 1
    /// recordings, which lack the field, ran `bottom`).
    #[serde(default = "AccelAnchor::revision1")]
    pub accel_anchor: AccelAnchor,
    /// Heading change above which a step turns, in deg (default: 0.5).
    pub turn_threshold_deg: f64,
    /// Progress toward G below which a step counts toward a deadlock, in m (default: 0.05).
    pub deadlock_progress_m: f64,
    /// Consecutive low-progress steps that make a deadlock (default: 3).
    pub deadlock_steps: u32,
    /// Sampling interval of the avoidance prediction in s (default: 0.25).
    pub prediction_sample_secs: f64,
    /// Potential field: attractive gain xi_att (default: 1.0).
    pub pf_xi_att: f64,
    /// Potential field: repulsive gain xi_rep (default: 5.0).
    pub pf_xi_rep: f64,
    /// Potential field: acceleration per unit force k (default: 0.002).
    pub pf_accel_gain: f64,
    /// Which contacts end a run (default: paper).
    pub contacts: ContactPolicy,
    /// Approach 7, the velocity-obstacle planner (not in the paper; missing in recordings
    /// made before it existed, which read with its defaults).
    #[serde(default, skip_serializing_if = "learned_context")]
    pub velocity_obstacle: VoParams,
    /// The world the scenarios are drawn from: the obstacle generator's parameters (SPEC 2;
    /// missing in recordings of formats 1 and 2 and in older knowledge bases, which were all
    /// made in the default world).
    #[serde(default, skip_serializing_if = "default_world_in_learned_context")]
    pub world: WorldParams,
}

thread_local! {
    /// Set while a knowledge base's training model is written ([`serialize_learned`]).
    static LEARNED_CONTEXT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn learned_context<T>(_: &T) -> bool {
    LEARNED_CONTEXT.with(|c| c.get())
}

fn default_world_in_learned_context(w: &WorldParams) -> bool {
    learned_context(w) && *w == WorldParams::default()
}

/// Writes the model options a learned approach depends on: without Approach 7's options,
/// which no learned approach uses, and without the world when it is the default one (which
/// is what a reader fills in), so that a knowledge base written today has the bytes of one
/// written before those options existed. The field order is the struct's, as everywhere.
pub fn serialize_learned<S: serde::Serializer>(m: &ModelParams, s: S) -> Result<S::Ok, S::Error> {
    struct Reset(bool);
    impl Drop for Reset {
        fn drop(&mut self) {
            LEARNED_CONTEXT.with(|c| c.set(self.0));
        }
    }
    let _reset = Reset(LEARNED_CONTEXT.with(|c| c.replace(true)));
    m.serialize(s)
}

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

/// Parameters of Approach 7, the velocity-obstacle planner (docs/MODEL.md, "Approach 7").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VoParams {
    /// Sensing range, m: an obstacle whose circle reaches inside it is considered (default:
    /// null, the extended circle R_ext).
    pub range_m: Option<f64>,
    /// Spacing of the candidate deviations, deg; the candidates run from
    /// -`avoidance_max_deg` to +`avoidance_max_deg` (default: 10, 19 directions).
    pub deviation_step_deg: f64,
    /// Number of candidate accelerations, evenly spaced over the robot's range (default: 5).
    pub accel_levels: u32,
}

impl Default for VoParams {
    fn default() -> Self {
        Self {
            range_m: None,
            deviation_step_deg: 10.0,
            accel_levels: 5,
        }
    }
}

/// Which contacts between robot and obstacles end a run (SPEC 13).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ContactPolicy {
    /// The paper's view (default, revision 2): only the robot running into an obstacle
    /// counts; an obstacle hitting a stationary robot or hitting it from behind is
    /// recorded and ignored.
    #[default]
    Paper,
    /// Every contact is a collision and ends the run (revision 1's default).
    All,
}

impl std::fmt::Display for ContactPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ContactPolicy::All => "all",
            ContactPolicy::Paper => "paper",
        })
    }
}

impl Default for ModelParams {
    fn default() -> Self {
        Self {
            field_m: 20.0,
            field_margin_m: 0.025,
            start: [1.0, 1.0],
            goal: [19.0, 19.0],
            initial_heading_rad: 0.0,
            substep_secs: 0.05,
            max_steps: 20,
            goal_tolerance_m: 0.05,
            cone_half_angle_deg: 60.0,
            avoidance_clearance_m: 0.05,
            avoidance_step_deg: 5.0,
            avoidance_max_deg: 90.0,
            avoidance: AvoidanceMode::Single,
            prediction: Prediction::Walls,
            accel_anchor: AccelAnchor::Top,
            turn_threshold_deg: 0.5,
            deadlock_progress_m: 0.05,
            deadlock_steps: 3,
            prediction_sample_secs: 0.25,
            pf_xi_att: 1.0,
            pf_xi_rep: 5.0,
            pf_accel_gain: 0.002,
            contacts: ContactPolicy::Paper,
            velocity_obstacle: VoParams::default(),
            world: WorldParams::default(),
        }
    }
}

impl ModelParams {
    /// Revision 1's model (every default before the second issue round): avoidance `all`,
    /// prediction `straight`, contacts `all`, acceleration terms anchored at the bottom.
    pub fn revision1() -> Self {
        Self {
            avoidance: AvoidanceMode::All,
            prediction: Prediction::Straight,
            accel_anchor: AccelAnchor::Bottom,
            contacts: ContactPolicy::All,
            ..Self::default()
        }
    }

    /// Approach 7's sensing range, m (its `range_m`, or R_ext).
    pub fn vo_range(&self, robot: &RobotParams) -> f64 {
        self.velocity_obstacle
            .range_m
            .unwrap_or_else(|| self.extended_radius(robot))
    }

    /// Extended-circle radius R_ext: distance covered in one step at maximum acceleration
    /// from rest to cruise, a_max dT^2 / 4 = 3.2 m (SPEC 6).
    pub fn extended_radius(&self, robot: &RobotParams) -> f64 {
        robot.cruise_speed(robot.accel_max_mps2) * robot.dt_secs
    }

    /// Time limit of a run: the alignment plus `max_steps` steps (324 s by default).
    pub fn time_limit(&self, robot: &RobotParams) -> f64 {
        robot.dt_secs / 4.0 + self.max_steps as f64 * robot.dt_secs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motor_limit_matches_spec() {
        let p = RobotParams::default();
        assert!(
            (p.motor_accel_limit() - 0.0748).abs() < 5e-5,
            "{}",
            p.motor_accel_limit()
        );
        assert!((p.radius_m - 0.0501).abs() < 1e-4);
        let m = ModelParams::default();
        assert!((m.extended_radius(&p) - 3.2).abs() < 1e-12);
    }
}
