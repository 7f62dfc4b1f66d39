//! The `/events` message, and what an event says as data ([`EventData`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::CollisionMsg;
use crate::robot::ConstraintCheck;

/// Kinds of events.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, PartialOrd, Ord,
)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    Stall,
    Deadlock,
    InfeasiblePlan,
    NoRuleFired,
    AvoidanceCorrection,
    Collision,
    /// A contact the paper's contact policy does not count (robot stationary or hit from behind).
    IgnoredContact,
    GoalReached,
    Timeout,
}

impl EventKind {
    /// The recorded name (`avoidance_correction`).
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Stall => "stall",
            EventKind::Deadlock => "deadlock",
            EventKind::InfeasiblePlan => "infeasible_plan",
            EventKind::NoRuleFired => "no_rule_fired",
            EventKind::AvoidanceCorrection => "avoidance_correction",
            EventKind::Collision => "collision",
            EventKind::IgnoredContact => "ignored_contact",
            EventKind::GoalReached => "goal_reached",
            EventKind::Timeout => "timeout",
        }
    }
}

/// `/events`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EventMsg {
    pub kind: EventKind,
    pub step: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Obstacle involved, if any.
    pub obstacle: Option<u32>,
    pub detail: String,
}

/// What an event says, as data; [`crate::event_text::event_detail`] renders the recorded
/// `detail` sentence from it, so the simulator emits data and the words live in one place.
#[derive(Debug, Clone, PartialEq)]
pub enum EventData {
    /// The planner was consulted and no rule fired.
    NoRuleFired {
        distance_m: f64,
        angle_deg: f64,
    },
    /// The planned step violates a constraint; the robot stays for the step.
    InfeasiblePlan {
        deviation_deg: f64,
        accel_mps2: f64,
        violation: Option<ConstraintCheck>,
    },
    /// A stationary step because the plan was infeasible.
    StallInfeasible {
        constraint: Option<String>,
    },
    /// A stationary step because no direction within the search was free.
    StallNoFreeDirection {
        max_correction_deg: f64,
        deviation_deg: f64,
        blocked_by: Vec<u32>,
        field: bool,
    },
    /// The avoidance scheme corrected the planned direction.
    AvoidanceCorrection {
        correction_deg: f64,
        from_deg: f64,
        to_deg: f64,
        conflicts: Vec<u32>,
    },
    /// A contact of the robot with an obstacle: the collision that ends the run, or one the
    /// contact policy ignores.
    Contact {
        contact: CollisionMsg,
        ignored: bool,
    },
    GoalReached {
        t: f64,
        steps: u32,
    },
    Deadlock {
        steps: u32,
        first_step: u32,
        last_step: u32,
        progress_m: f64,
        critical: Vec<Option<u32>>,
    },
    Timeout {
        max_steps: u32,
        remaining_m: f64,
    },
}

impl EventData {
    /// The recorded kind.
    pub fn kind(&self) -> EventKind {
        match self {
            EventData::NoRuleFired { .. } => EventKind::NoRuleFired,
            EventData::InfeasiblePlan { .. } => EventKind::InfeasiblePlan,
            EventData::StallInfeasible { .. } | EventData::StallNoFreeDirection { .. } => {
                EventKind::Stall
            }
            EventData::AvoidanceCorrection { .. } => EventKind::AvoidanceCorrection,
            EventData::Contact { ignored: false, .. } => EventKind::Collision,
            EventData::Contact { ignored: true, .. } => EventKind::IgnoredContact,
            EventData::GoalReached { .. } => EventKind::GoalReached,
            EventData::Deadlock { .. } => EventKind::Deadlock,
            EventData::Timeout { .. } => EventKind::Timeout,
        }
    }
}
