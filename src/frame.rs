//! The recorded messages (the MCAP contract) and the sink the simulator emits them into.
//! One struct per topic; the simulator knows nothing about MCAP.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::params::{AvoidanceMode, ModelParams, RobotParams};
use crate::robot::{ConstraintCheck, Phase};
use crate::world::Scenario;

/// Version of the recording format; readers refuse newer ones. Format 2 added revision 2's
/// model options, format 3 the world (`model.world`, the obstacle generator's parameters;
/// older recordings read with the default world, in which they were all made).
pub const FORMAT_VERSION: u32 = 3;

/// `/run/config`: everything needed to re-run the recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub format_version: u32,
    pub navrec_version: String,
    /// Approach name, e.g. `flc` (see `navrec record --help`).
    pub approach: String,
    /// Paper number of the approach (1-6).
    pub approach_number: u8,
    /// Knowledge-base id (learned approaches) or null.
    pub kb_id: Option<String>,
    /// SHA-256 of the knowledge-base file, or null.
    pub kb_digest: Option<String>,
    /// The knowledge base's training options this run differs from, e.g. `avoidance:
    /// trained single, run all` (empty when they agree; missing in format 1).
    #[serde(default)]
    pub kb_mismatch: Vec<String>,
    /// The knowledge base's fitness (`eq20`, `travel-time`), null for the approaches without
    /// one (missing in format 1).
    #[serde(default)]
    pub kb_fitness: Option<String>,
    /// Scenario seed (null for a hand-made scenario).
    pub seed: Option<u64>,
    /// Number of obstacles N.
    pub obstacles: usize,
    pub avoidance: AvoidanceMode,
    /// How the avoidance predicted obstacles (missing in format 1: straight).
    #[serde(default = "crate::params::Prediction::revision1")]
    pub prediction: crate::params::Prediction,
    /// Which contacts end the run.
    pub contacts: crate::params::ContactPolicy,
    /// Whether decision CPU times were measured (false: recorded as 0 for identical files).
    pub cpu_timing: bool,
    pub robot: RobotParams,
    pub model: ModelParams,
    pub scenario: Scenario,
}

/// One obstacle in `/world/obstacles`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstacleState {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub radius: f64,
}

/// `/world/obstacles`: every obstacle at a decision point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObstaclesMsg {
    pub step: u32,
    pub t: f64,
    pub obstacles: Vec<ObstacleState>,
}

/// `/robot/state`: pose at a decision point or a phase boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotStateMsg {
    pub step: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Heading, rad, counter-clockwise from +x.
    pub theta: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Signed tangential acceleration of the phase that starts here, m/s^2.
    pub accel: f64,
    /// Turn rate of the phase that starts here, rad/s.
    pub turn_rate: f64,
    /// The phase that starts here.
    pub phase: Phase,
}

impl RobotStateMsg {
    /// The exact motion segment that starts at this state and lasts `duration` seconds
    /// (the next recorded state is where it ends).
    pub fn segment(&self, duration: f64) -> crate::robot::Segment {
        crate::robot::Segment {
            phase: self.phase,
            t0: self.t,
            duration,
            p0: crate::math::Vec2::new(self.x, self.y),
            heading0_rad: self.theta,
            dir0: crate::math::unit(self.theta),
            v0_mps: self.speed,
            accel_mps2: self.accel,
            turn_rate_rps: self.turn_rate,
        }
    }
}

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

/// `/robot/constraints`: every check of the executed step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstraintsMsg {
    pub step: u32,
    pub t: f64,
    /// Whether these are the checks of a plan that was rejected (the robot stood still).
    pub plan_rejected: bool,
    pub checks: Vec<ConstraintCheck>,
}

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

/// What an event says, as data; [`crate::words::event_detail`] renders the recorded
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

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Reached,
    Collision,
    Timeout,
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Outcome::Reached => "reached",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
        })
    }
}

/// Details of a collision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CollisionMsg {
    pub obstacle: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub robot_moving: bool,
    /// Angle of the obstacle from the robot's heading at contact, deg (negative = left).
    pub contact_angle_deg: f64,
    /// Hit from behind (contact more than 90 deg off the heading).
    pub from_behind: bool,
    /// The obstacle was not where the avoidance predicted it at contact: it had bounced
    /// (off another obstacle, or off a wall the prediction ignored) after the decision.
    /// Missing in format 1 (not determined there).
    #[serde(default)]
    pub unforeseen_bounce: bool,
}

/// `/run/summary`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SummaryMsg {
    pub outcome: Outcome,
    /// Travel time, s (for failures: the time at which the run ended).
    pub travel_time_s: f64,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub collisions: u32,
    /// Contacts the contact policy ignored (paper policy only).
    pub ignored_contacts: u32,
    pub collision: Option<CollisionMsg>,
    pub path_length_m: f64,
    pub final_x: f64,
    pub final_y: f64,
    pub distance_to_goal_m: f64,
    pub cpu_time_ns_mean: f64,
    pub cpu_time_ns_max: u64,
}

/// One recorded message with its simulated time.
#[derive(Debug, Clone, PartialEq)]
pub enum Frame {
    Config(Box<RunConfig>),
    Obstacles(ObstaclesMsg),
    RobotState(RobotStateMsg),
    Decision(Box<DecisionMsg>),
    Constraints(ConstraintsMsg),
    Event(EventMsg),
    Summary(SummaryMsg),
}

/// Topic names, exactly as the MCAP files carry them.
pub mod topics {
    pub const CONFIG: &str = "/run/config";
    pub const OBSTACLES: &str = "/world/obstacles";
    pub const ROBOT_STATE: &str = "/robot/state";
    pub const DECISION: &str = "/planner/decision";
    pub const CONSTRAINTS: &str = "/robot/constraints";
    pub const EVENTS: &str = "/events";
    pub const SUMMARY: &str = "/run/summary";
    /// All run topics in channel order.
    pub const ALL: [&str; 7] = [
        CONFIG,
        OBSTACLES,
        ROBOT_STATE,
        DECISION,
        CONSTRAINTS,
        EVENTS,
        SUMMARY,
    ];
}

impl Frame {
    /// Topic of the frame.
    pub fn topic(&self) -> &'static str {
        match self {
            Frame::Config(_) => topics::CONFIG,
            Frame::Obstacles(_) => topics::OBSTACLES,
            Frame::RobotState(_) => topics::ROBOT_STATE,
            Frame::Decision(_) => topics::DECISION,
            Frame::Constraints(_) => topics::CONSTRAINTS,
            Frame::Event(_) => topics::EVENTS,
            Frame::Summary(_) => topics::SUMMARY,
        }
    }

    /// Simulated time of the frame, s.
    pub fn time(&self) -> f64 {
        match self {
            Frame::Config(_) => 0.0,
            Frame::Obstacles(m) => m.t,
            Frame::RobotState(m) => m.t,
            Frame::Decision(m) => m.t,
            Frame::Constraints(m) => m.t,
            Frame::Event(m) => m.t,
            Frame::Summary(m) => m.travel_time_s,
        }
    }

    /// The message as JSON.
    pub fn to_json(&self) -> serde_json::Result<Vec<u8>> {
        match self {
            Frame::Config(m) => serde_json::to_vec(m),
            Frame::Obstacles(m) => serde_json::to_vec(m),
            Frame::RobotState(m) => serde_json::to_vec(m),
            Frame::Decision(m) => serde_json::to_vec(m),
            Frame::Constraints(m) => serde_json::to_vec(m),
            Frame::Event(m) => serde_json::to_vec(m),
            Frame::Summary(m) => serde_json::to_vec(m),
        }
    }

    /// Parses a message of `topic`; `None` for an unknown topic.
    pub fn from_json(topic: &str, data: &[u8]) -> Option<serde_json::Result<Frame>> {
        Some(match topic {
            topics::CONFIG => serde_json::from_slice(data).map(|m| Frame::Config(Box::new(m))),
            topics::OBSTACLES => serde_json::from_slice(data).map(Frame::Obstacles),
            topics::ROBOT_STATE => serde_json::from_slice(data).map(Frame::RobotState),
            topics::DECISION => serde_json::from_slice(data).map(|m| Frame::Decision(Box::new(m))),
            topics::CONSTRAINTS => serde_json::from_slice(data).map(Frame::Constraints),
            topics::EVENTS => serde_json::from_slice(data).map(Frame::Event),
            topics::SUMMARY => serde_json::from_slice(data).map(Frame::Summary),
            _ => return None,
        })
    }
}

/// Where the simulator sends its frames.
pub trait FrameSink {
    type Error;
    fn emit(&mut self, frame: Frame) -> Result<(), Self::Error>;
}

impl FrameSink for Vec<Frame> {
    type Error = std::convert::Infallible;
    fn emit(&mut self, frame: Frame) -> Result<(), Self::Error> {
        self.push(frame);
        Ok(())
    }
}

/// A sink that drops everything (runs without recording, e.g. training).
pub struct NullSink;

impl FrameSink for NullSink {
    type Error = std::convert::Infallible;
    fn emit(&mut self, _frame: Frame) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// JSON Schemas of every run topic, `(topic, schema name, schema JSON)` (generated once).
pub fn schemas() -> Vec<(&'static str, &'static str, serde_json::Value)> {
    static SCHEMAS: std::sync::OnceLock<Vec<(&'static str, &'static str, serde_json::Value)>> =
        std::sync::OnceLock::new();
    SCHEMAS
        .get_or_init(|| {
            let v = |s: schemars::Schema| serde_json::to_value(s).unwrap_or_default();
            vec![
                (
                    topics::CONFIG,
                    "navrec.RunConfig",
                    v(schemars::schema_for!(RunConfig)),
                ),
                (
                    topics::OBSTACLES,
                    "navrec.Obstacles",
                    v(schemars::schema_for!(ObstaclesMsg)),
                ),
                (
                    topics::ROBOT_STATE,
                    "navrec.RobotState",
                    v(schemars::schema_for!(RobotStateMsg)),
                ),
                (
                    topics::DECISION,
                    "navrec.Decision",
                    v(schemars::schema_for!(DecisionMsg)),
                ),
                (
                    topics::CONSTRAINTS,
                    "navrec.Constraints",
                    v(schemars::schema_for!(ConstraintsMsg)),
                ),
                (
                    topics::EVENTS,
                    "navrec.Event",
                    v(schemars::schema_for!(EventMsg)),
                ),
                (
                    topics::SUMMARY,
                    "navrec.Summary",
                    v(schemars::schema_for!(SummaryMsg)),
                ),
            ]
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn event_kind_names_are_the_recorded_ones() {
        for k in [
            EventKind::Stall,
            EventKind::Deadlock,
            EventKind::InfeasiblePlan,
            EventKind::NoRuleFired,
            EventKind::AvoidanceCorrection,
            EventKind::Collision,
            EventKind::IgnoredContact,
            EventKind::GoalReached,
            EventKind::Timeout,
        ] {
            assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        }
    }
}
