//! What a planner says about its decision, as recorded in `/planner/decision`: memberships,
//! fired rules with their strengths and centre-of-sums contributions, potential-field forces.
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
