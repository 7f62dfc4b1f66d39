//! The recorded messages (the MCAP contract) and the sink the simulator emits them into.
//! One struct per topic, grouped by what they describe (`run`: the configuration and the
//! summary; `world`, `robot`, `decision`, `events`); the simulator knows nothing about MCAP.

mod decision;
mod events;
mod robot;
mod run;
mod world;

pub use decision::*;
pub use events::*;
pub use robot::*;
pub use run::*;
pub use world::*;

/// Version of the recording format; readers refuse newer ones. Format 2 added revision 2's
/// model options, format 3 the world (`model.world`, the obstacle generator's parameters;
/// older recordings read with the default world, in which they were all made).
pub const FORMAT_VERSION: u32 = 3;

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
            let v = schemars::Schema::to_value;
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
