//! The planner's message: `/planner/decision`, one decision with its full trace (the
//! critical-obstacle search, the planner's inputs, trace and outputs, the avoidance and the
//! step's kind).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Why an obstacle is not a candidate for the critical obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RejectReason {
    /// Its circle does not reach inside the extended circle.
    TooFar,
    /// Its centre is outside the +-60 deg cone about the robot's main axis.
    OutsideCone,
    /// It is not closing in (relative velocity pointing away).
    MovingAway,
    /// A candidate, but another candidate is nearer.
    NotNearest,
}

/// One obstacle as the critical-obstacle search saw it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CandidateMsg {
    pub id: u32,
    /// Chosen as the critical obstacle.
    pub accepted: bool,
    pub reason: Option<RejectReason>,
    /// Surface gap to the robot, m.
    pub gap_m: f64,
    /// Angle of its centre from the robot's main axis, deg (negative = left).
    pub axis_angle_deg: f64,
    /// Closing speed (positive = closing in), m/s.
    pub closing_mps: f64,
}

/// Planner inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InputsMsg {
    /// Surface gap to the critical obstacle, m.
    pub distance_m: f64,
    /// Angle from the robot-goal line to the robot-obstacle line, deg (negative = left).
    pub angle_deg: f64,
}

// The planner traces are the control layer's types (`control::trace`); the recorded
// decision carries them as they are.
pub use crate::control::trace::{
    AreaCentre, FiredRuleMsg, MembershipsMsg, PotentialMsg, TermValue, VoCandidateMsg,
    VoConflictMsg, VoTraceMsg,
};

/// Raw planner outputs before avoidance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputsMsg {
    /// Deviation from the robot-goal line, deg (negative = left).
    pub deviation_deg: f64,
    /// Acceleration, m/s^2.
    pub accel: f64,
}

/// What the collision-avoidance scheme did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AvoidanceMsg {
    /// Obstacles checked against the predicted motion.
    pub checked: Vec<u32>,
    /// Obstacles in conflict with the planned direction.
    pub conflicts: Vec<u32>,
    pub conflict_found: bool,
    /// Correction applied to the planned direction, deg (negative = left), 0 if none.
    pub correction_deg: f64,
    pub correction_applied: bool,
    /// No free direction within the limits (a stall).
    pub no_free_direction: bool,
    /// Per tried correction, the obstacles (or `field`) that blocked it.
    pub blocked: Vec<BlockedDirection>,
    /// Smallest predicted clearance over the step for the chosen direction, m.
    pub min_clearance_m: Option<f64>,
    /// The scheme that ran (missing in format 1: revision 1's `all` or `critical`, as in
    /// `/run/config`).
    #[serde(default)]
    pub scheme: Option<crate::params::AvoidanceMode>,
    /// `single`: the obstacles the corrected (or uncorrected) direction was checked against
    /// after the correction (every sensed obstacle), and those it still conflicted with
    /// (a stall). Empty for the other schemes.
    #[serde(default)]
    pub verified: Vec<u32>,
    #[serde(default)]
    pub verify_conflicts: Vec<u32>,
    /// The planner's uncorrected step, whatever the scheme: its path length and every
    /// sensed obstacle whose predicted path conflicts with it (missing in recordings made
    /// before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planned: Option<PlannedStepMsg>,
}

/// The planner's uncorrected step as the avoidance predicted it: how far it goes and how
/// many obstacles' predicted paths conflict with it (the paper's "number of critical
/// obstacles in a particular time step", section 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlannedStepMsg {
    /// Path length of the step, m.
    pub length_m: f64,
    /// Every sensed obstacle in conflict with it under the model's conflict test.
    pub conflicts: Vec<u32>,
}

/// A direction the avoidance scheme rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BlockedDirection {
    pub correction_deg: f64,
    pub obstacles: Vec<u32>,
    pub field: bool,
    pub infeasible: bool,
}

/// How the step is executed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum StepKind {
    Move,
    FinalApproach,
    /// Stationary: no free direction.
    StallNoFreeDirection,
    /// Stationary: the plan violates a constraint.
    StallInfeasible,
}

/// Where a decision's outputs came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DecisionSource {
    /// The approach's planner answered.
    Planner,
    /// No critical obstacle: the default rule (deviation 0, maximum acceleration).
    NoCriticalObstacle,
    /// The planner was consulted but no rule fired: the default rule.
    NoRuleFired,
}

impl DecisionSource {
    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            DecisionSource::Planner => "planner",
            DecisionSource::NoCriticalObstacle => "no_critical_obstacle",
            DecisionSource::NoRuleFired => "no_rule_fired",
        }
    }
}

impl std::fmt::Display for DecisionSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `/planner/decision`: one decision with its full trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DecisionMsg {
    pub step: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Heading at the decision point, rad.
    pub heading: f64,
    /// Bearing of the goal, rad.
    pub goal_bearing: f64,
    pub distance_to_goal_m: f64,
    pub candidates: Vec<CandidateMsg>,
    pub critical: Option<u32>,
    pub inputs: Option<InputsMsg>,
    pub memberships: Option<MembershipsMsg>,
    pub fired_rules: Vec<FiredRuleMsg>,
    pub no_rule_fired: bool,
    pub potential: Option<PotentialMsg>,
    /// Approach 7's candidates and choice (absent for the other approaches, and in
    /// recordings made before Approach 7).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_obstacle: Option<VoTraceMsg>,
    /// Planner outputs (the default rule when there is no critical obstacle).
    pub outputs: OutputsMsg,
    /// Where the outputs came from: `planner`, `no_critical_obstacle`, `no_rule_fired`.
    #[schemars(with = "String")]
    pub source: DecisionSource,
    pub avoidance: AvoidanceMsg,
    /// Final direction, rad, and as deviation from the goal line, deg.
    pub final_heading: f64,
    pub final_deviation_deg: f64,
    pub final_accel: f64,
    pub kind: StepKind,
    /// CPU time of the decision, ns (0 when timing is off).
    pub cpu_time_ns: u64,
}

impl DecisionMsg {
    /// The direction the planner asked for, before the avoidance, rad: the goal bearing
    /// turned by the planner's deviation.
    pub fn planned_heading(&self) -> f64 {
        crate::math::apply_deviation(self.goal_bearing, self.outputs.deviation_deg)
    }

    /// The direction the avoidance rejected, rad: the planner's, when a correction was
    /// applied.
    pub fn rejected_heading(&self) -> Option<f64> {
        self.avoidance
            .correction_applied
            .then(|| self.planned_heading())
    }

    /// The role obstacle `id` played in this decision.
    pub fn obstacle_role(&self, id: u32) -> ObstacleRole {
        let a = &self.avoidance;
        if self.critical == Some(id) {
            ObstacleRole::Critical
        } else if a.conflicts.contains(&id) || a.verify_conflicts.contains(&id) {
            ObstacleRole::Conflicting
        } else {
            ObstacleRole::Other
        }
    }
}

/// An obstacle's role in a decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleRole {
    /// The critical obstacle, the planner's input.
    Critical,
    /// In conflict with the planned direction (`avoidance.conflicts`), or with the corrected
    /// one after the correction (`avoidance.verify_conflicts`).
    Conflicting,
    Other,
}

impl ObstacleRole {
    pub fn name(self) -> &'static str {
        match self {
            ObstacleRole::Critical => "critical",
            ObstacleRole::Conflicting => "conflicting",
            ObstacleRole::Other => "other",
        }
    }
}
