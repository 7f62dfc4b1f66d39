//! What a planner says about its decision, as recorded in `/planner/decision`: memberships,
//! fired rules with their strengths and centre-of-sums contributions, potential-field forces,
//! the velocity-obstacle candidates.
//! Types of the control layer, re-exported by `frame` as part of the recording contract.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Membership of an input in one term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TermValue {
    pub term: String,
    pub value: f64,
}

/// Input memberships.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MembershipsMsg {
    pub distance: Vec<TermValue>,
    pub angle: Vec<TermValue>,
}

/// Area and centre of a fired Mamdani rule for one output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AreaCentre {
    pub area: f64,
    pub centre: f64,
}

/// One fired rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FiredRuleMsg {
    /// Index in the 4 x 5 table (distance * 5 + angle).
    pub rule: usize,
    /// Label, e.g. `VN&AL->AR,H` (Mamdani) or `VN&AL` (ANFIS).
    pub label: String,
    /// Antecedent terms (distance, angle).
    pub antecedents: [String; 2],
    /// Firing strength (min for Mamdani, product for ANFIS).
    pub strength: f64,
    /// Consequent terms (deviation, acceleration), Mamdani only.
    pub consequents: Option<[String; 2]>,
    /// Centre-of-sums contribution to the deviation, Mamdani only.
    pub deviation: Option<AreaCentre>,
    /// Centre-of-sums contribution to the acceleration, Mamdani only.
    pub accel: Option<AreaCentre>,
    /// Normalised firing strength, ANFIS only.
    pub normalized: Option<f64>,
    /// Consequent values (deviation deg, acceleration m/s^2), ANFIS only.
    pub consequent_values: Option<[f64; 2]>,
}

/// Forces of the potential field, N-like units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PotentialMsg {
    pub attractive: [f64; 2],
    pub repulsive: [f64; 2],
    pub total: [f64; 2],
}

/// Approach 7's decision: every candidate it weighed and the one it chose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VoTraceMsg {
    /// Sensing range, m.
    pub range_m: f64,
    /// Obstacles whose circle reaches inside the range (their velocity obstacles count).
    pub considered: Vec<u32>,
    /// Size of the candidate set.
    pub candidate_count: usize,
    /// The candidates evaluated, in search order (cheapest first) up to the chosen one and
    /// its equal-cost partners; all of them when none was free.
    pub candidates: Vec<VoCandidateMsg>,
    /// Index of the chosen candidate in `candidates`.
    pub chosen: usize,
    /// Cost of the chosen candidate, m/s.
    pub chosen_cost: f64,
    /// No candidate was free: the chosen one is the usable one whose first conflict comes
    /// latest.
    pub no_free_candidate: bool,
}

/// One candidate of Approach 7.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VoCandidateMsg {
    /// Deviation from the robot-goal line, deg (negative = left).
    pub deviation_deg: f64,
    pub accel_mps2: f64,
    /// Cruise speed of the step, m/s.
    pub speed_mps: f64,
    /// Distance of its velocity to the preferred velocity (toward G at full speed), m/s.
    pub cost: f64,
    /// Feasible, inside the field and outside every velocity obstacle.
    pub free: bool,
    /// Its step satisfies the robot's constraints.
    pub feasible: bool,
    /// Its step keeps the robot inside the field.
    pub inside_field: bool,
    /// Smallest predicted clearance of the considered obstacles, m (null if none considered).
    pub min_clearance_m: Option<f64>,
    /// The earliest predicted conflict (inside a velocity obstacle), if any.
    pub conflict: Option<VoConflictMsg>,
}

/// Where a candidate meets a velocity obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VoConflictMsg {
    pub obstacle: u32,
    /// Time from the decision to the conflict, s.
    pub time_to_conflict_s: f64,
}
