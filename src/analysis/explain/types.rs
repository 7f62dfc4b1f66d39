//! The result types of `explain` (the JSON of `navrec explain --json`).

use schemars::JsonSchema;
use serde::Serialize;

use crate::frame::*;

/// The account of one run.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Explanation {
    pub file: String,
    pub approach: String,
    pub seed: Option<u64>,
    pub obstacles: usize,
    /// Per decision step (only the requested one with `--step`).
    pub steps: Vec<StepAccount>,
    pub outcome: OutcomeAccount,
}

/// One decision step.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StepAccount {
    pub step: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub heading_deg: f64,
    pub distance_to_goal_m: f64,
    pub critical: Option<u32>,
    pub inputs: Option<InputsMsg>,
    /// Every other obstacle with the reason it was not critical.
    pub others: Vec<RejectedObstacle>,
    pub fired_rules: Vec<RuleFiring>,
    pub potential: Option<PotentialMsg>,
    /// Approach 7's candidates and choice.
    pub velocity_obstacle: Option<VoTraceMsg>,
    /// Where the outputs came from (`planner`, `no_critical_obstacle` or `no_rule_fired`).
    pub source: DecisionSource,
    pub outputs: OutputsMsg,
    pub correction_deg: f64,
    /// Obstacles in conflict with the planned (uncorrected) direction.
    pub conflicts: Vec<u32>,
    pub no_free_direction: bool,
    pub final_deviation_deg: f64,
    pub final_accel: f64,
    pub kind: StepKind,
    /// The check with the smallest margin (a violated one if any).
    pub binding_constraint: Option<BindingConstraint>,
    /// Events of the step, as `kind: detail`.
    pub events: Vec<String>,
    /// The account in words, one line each.
    pub text: Vec<String>,
}

/// An obstacle that was not critical, and why.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RejectedObstacle {
    pub id: u32,
    pub reason: RejectReason,
    pub gap_m: f64,
    pub axis_angle_deg: f64,
    pub closing_mps: f64,
    pub why: String,
}

/// A fired rule and its strength.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RuleFiring {
    pub label: String,
    pub strength: f64,
}

/// The constraint check closest to its limit.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct BindingConstraint {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    pub ok: bool,
    /// Distance to the limit (negative when violated), in the check's unit.
    pub margin: f64,
    /// `margin / max(|limit|, |value|)`.
    pub relative_margin: f64,
    /// Whether these are the checks of a plan that was rejected.
    pub plan_rejected: bool,
}

/// How the run ended and why.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct OutcomeAccount {
    pub outcome: Outcome,
    pub travel_time_s: f64,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub collisions: u32,
    pub corrections: u32,
    pub path_length_m: f64,
    /// Straight-line distance S -> G, m.
    pub straight_line_m: f64,
    pub distance_to_goal_m: f64,
    pub stall_episodes: Vec<StallAccount>,
    pub deadlock_episodes: Vec<DeadlockAccount>,
    pub collision: Option<CollisionAccount>,
    /// The cause in words.
    pub text: Vec<String>,
}

/// Consecutive stationary steps.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StallAccount {
    pub first_step: u32,
    pub last_step: u32,
    pub steps: Vec<StallStep>,
    pub text: String,
}

/// Why one step was stationary.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StallStep {
    pub step: u32,
    pub kind: StepKind,
    /// Planned deviation the corrections were applied to, deg.
    pub planned_deviation_deg: f64,
    /// Per obstacle, the corrections (deg, relative to the planned direction) it blocked.
    pub blockers: Vec<Blocker>,
    /// Corrections that would have left the field.
    pub field_blocked_deg: Vec<f64>,
    /// Corrections that were kinematically infeasible.
    pub infeasible_deg: Vec<f64>,
    /// Number of directions tried, and how many the turn limit allows.
    pub tried: usize,
    pub allowed: usize,
    /// Violated constraints of a rejected plan (infeasible stalls).
    pub violated: Vec<String>,
    pub text: String,
}

/// An obstacle and the corrections it blocked.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Blocker {
    pub obstacle: u32,
    pub corrections_deg: Vec<f64>,
}

/// A deadlock: what kept the robot from progressing.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DeadlockAccount {
    pub first_step: u32,
    pub last_step: u32,
    /// Progress toward G per step of the window, m.
    pub progress_m: Vec<f64>,
    /// The obstacle most involved (critical or blocking), if any.
    pub obstacle: Option<u32>,
    pub causes: Vec<DeadlockCause>,
    pub text: String,
}

/// One reason for a lack of progress.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum DeadlockCause {
    /// The potential field's attractive and repulsive forces (nearly) cancelled.
    ForcesCancel {
        step: u32,
        attractive: f64,
        repulsive: f64,
        total: f64,
    },
    /// The potential field's repulsion outweighed the attraction to G and turned the robot
    /// away (the planned deviation is given).
    RepulsionDominates {
        step: u32,
        obstacle: Option<u32>,
        attractive: f64,
        repulsive: f64,
        deviation_deg: f64,
    },
    /// Approach 7 found every candidate inside a velocity obstacle.
    NoFreeVelocity {
        steps: Vec<u32>,
        /// The obstacles it considered in those steps.
        obstacles: Vec<u32>,
    },
    /// The same obstacle was critical in successive steps.
    SameCritical { obstacle: u32, steps: Vec<u32> },
    /// The robot stood still.
    Stalls {
        steps: Vec<u32>,
        /// Obstacles that blocked directions (no-free-direction stalls).
        obstacles: Vec<u32>,
        /// Constraints the rejected plans violated (infeasible stalls).
        violated: Vec<String>,
    },
    /// The executed direction pointed far from G.
    TurnedAway {
        steps: Vec<u32>,
        deviations_deg: Vec<f64>,
    },
    /// The executed acceleration (hence the cruise speed) was at or near its minimum.
    Creeping { steps: Vec<u32>, accel: Vec<f64> },
}

/// A collision: who, from which side, and whether the avoidance saw it coming.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct CollisionAccount {
    pub obstacle: u32,
    pub step: Option<u32>,
    pub t: f64,
    pub contact_angle_deg: f64,
    pub side: String,
    pub from_behind: bool,
    pub robot_moving: bool,
    pub was_critical: bool,
    /// Whether the avoidance checked it at the step's decision.
    pub checked: bool,
    /// Whether the avoidance predicted a conflict with it for the planned direction.
    pub conflict_predicted: bool,
    /// Why it was not the critical obstacle at that step, if it was not.
    pub reason: Option<RejectReason>,
    pub text: String,
}
