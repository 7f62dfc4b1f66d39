//! The robot's messages: `/robot/state` (its pose at a decision point or a phase boundary)
//! and `/robot/constraints` (the checks of the executed step).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::robot::{ConstraintCheck, Phase};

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
