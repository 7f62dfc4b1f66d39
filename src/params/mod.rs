//! Robot and model parameters (docs/MODEL.md), with the paper's values as defaults: the
//! robot's (`robot`), the model's here, with its closed choices (`modes`), the world's
//! (`world`) and Approach 7's (`velocity_obstacle`).

mod learned;
mod modes;
mod robot;
mod rules;
mod velocity_obstacle;
mod world;

pub use learned::LearnedModel;
pub use modes::*;
pub use robot::*;
pub use rules::*;
pub use velocity_obstacle::*;
pub use world::*;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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
    /// The manual FLC's acceleration rule table (default: ours; left out of a recording,
    /// and read back, when it is the default).
    #[serde(default, skip_serializing_if = "AccelRules::is_ours")]
    pub accel_rules: AccelRules,
    /// What the avoidance calls a conflict (default: clearance; left out when default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub conflict: ConflictTest,
    /// The same-point test's tolerance between the two arrival times at the crossing, s
    /// (default: 1; left out when default).
    #[serde(
        default = "default_same_point_tolerance",
        skip_serializing_if = "is_default_same_point_tolerance"
    )]
    pub same_point_tolerance_s: f64,
    /// The planners' distance input (default: the surface gap; left out when default).
    #[serde(default, skip_serializing_if = "is_default")]
    pub distance_input: DistanceInput,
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
    #[serde(default)]
    pub velocity_obstacle: VoParams,
    /// The world the scenarios are drawn from: the obstacle generator's parameters (docs/MODEL.md, World;
    /// missing in recordings of formats 1 and 2 and in older knowledge bases, which were all
    /// made in the default world).
    #[serde(default)]
    pub world: WorldParams,
}

/// The same-point test's default tolerance, s.
pub const SAME_POINT_TOLERANCE_S: f64 = 1.0;

fn default_same_point_tolerance() -> f64 {
    SAME_POINT_TOLERANCE_S
}

fn is_default_same_point_tolerance(t: &f64) -> bool {
    t.to_bits() == SAME_POINT_TOLERANCE_S.to_bits()
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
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
            accel_rules: AccelRules::OURS,
            conflict: ConflictTest::Clearance,
            same_point_tolerance_s: SAME_POINT_TOLERANCE_S,
            distance_input: DistanceInput::Gap,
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
    /// from rest to cruise, a_max dT^2 / 4 = 3.2 m (paper section 2).
    pub fn extended_radius(&self, robot: &RobotParams) -> f64 {
        robot.cruise_speed(robot.accel_max_mps2) * robot.dt_secs
    }

    /// The largest correction the avoidance scheme tries, deg: none under `none`.
    pub fn largest_correction_deg(&self) -> f64 {
        if self.avoidance == AvoidanceMode::NoCorrection {
            0.0
        } else {
            self.avoidance_max_deg
        }
    }

    /// Time limit of a run: the alignment plus `max_steps` steps (324 s by default).
    pub fn time_limit(&self, robot: &RobotParams) -> f64 {
        robot.dt_secs / 4.0 + self.max_steps as f64 * robot.dt_secs
    }
}

#[cfg(test)]
mod tests;
