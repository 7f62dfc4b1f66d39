//! The robot's state and one piece of its motion: a straight line with constant
//! acceleration, an arc at constant speed, a rotation in place or standing still, evaluated
//! exactly.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::math::{wrap_pi, Vec2};

/// Motion phase of a segment (recorded on `/robot/state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Initial rotation in place toward the goal (dT/4).
    Alignment,
    /// Rotation in place from rest toward a new direction.
    Rotation,
    /// Slowing down (before a turn, or to a lower cruise speed).
    Deceleration,
    /// Circular arc at constant speed.
    Turn,
    /// Speeding up at the planned acceleration.
    Acceleration,
    /// Constant speed.
    Cruise,
    /// Braking to stop at the goal.
    FinalApproach,
    /// Standing still for the step (a stall).
    Stationary,
    /// The run is over (a terminal state sample).
    Stopped,
}

/// Pose and speed of the robot at a decision point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    pub pos: Vec2,
    pub heading_rad: f64,
    pub speed_mps: f64,
}

/// One piece of motion: a straight line with constant acceleration, an arc at constant
/// speed, a rotation in place or standing still.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub phase: Phase,
    pub t0: f64,
    pub duration: f64,
    pub p0: Vec2,
    pub heading0_rad: f64,
    pub v0_mps: f64,
    pub accel_mps2: f64,
    pub turn_rate_rps: f64,
    /// `unit(heading0_rad)`, computed once when the segment is made (every position on it
    /// reads it).
    pub dir0: Vec2,
}

impl Segment {
    /// Pose and speed `tau` seconds into the segment (exact).
    pub fn at(&self, tau: f64) -> (Vec2, f64, f64) {
        let p = self.pos_at(tau);
        let tau = tau.clamp(0.0, self.duration);
        let heading = if self.turn_rate_rps != 0.0 {
            wrap_pi(self.heading0_rad + self.turn_rate_rps * tau)
        } else {
            self.heading0_rad
        };
        (p, heading, self.speed_at(tau))
    }

    /// The position of [`Segment::at`] alone (the same numbers, without the heading's wrap
    /// and the speed: what the samples, the field check and the contact check read).
    #[inline]
    pub fn pos_at(&self, tau: f64) -> Vec2 {
        let tau = tau.clamp(0.0, self.duration);
        let w = self.turn_rate_rps;
        if w != 0.0 && self.v0_mps > 0.0 {
            let th = self.heading0_rad + w * tau;
            let r = self.v0_mps / w;
            self.p0 + Vec2::new(r * (th.sin() - self.dir0.y), r * (self.dir0.x - th.cos()))
        } else if w != 0.0 {
            self.p0
        } else {
            let s = self.v0_mps * tau + 0.5 * self.accel_mps2 * tau * tau;
            self.p0 + self.dir0 * s
        }
    }

    /// The speed of [`Segment::at`] alone, `tau` within the segment.
    fn speed_at(&self, tau: f64) -> f64 {
        let w = self.turn_rate_rps;
        if w != 0.0 && self.v0_mps > 0.0 {
            self.v0_mps
        } else if w != 0.0 {
            0.0
        } else {
            (self.v0_mps + self.accel_mps2 * tau).max(0.0)
        }
    }

    /// The number of samples of [`Segment::sample`] at most `max_dt` apart (at least one).
    pub fn sample_count(&self, max_dt: f64) -> usize {
        ((self.duration / max_dt).ceil() as usize).max(1)
    }

    /// The `i`-th of `n` evenly spaced samples `(t, position)` from the segment's start
    /// (its end excluded): what [`crate::robot::StepPlan::samples`] lists.
    pub fn sample(&self, i: usize, n: usize) -> (f64, Vec2) {
        let tau = self.duration * i as f64 / n as f64;
        (self.t0 + tau, self.pos_at(tau))
    }

    /// Pose and speed at the end.
    pub fn end(&self) -> (Vec2, f64, f64) {
        self.at(self.duration)
    }

    /// Path length covered.
    pub fn length(&self) -> f64 {
        if self.turn_rate_rps != 0.0 {
            self.v0_mps * self.duration
        } else {
            self.v0_mps * self.duration + 0.5 * self.accel_mps2 * self.duration.powi(2)
        }
    }

    /// Largest speed in the segment.
    pub fn max_speed(&self) -> f64 {
        self.v0_mps.max(self.end_speed())
    }

    /// The speed of [`Segment::end`] alone (the same number, without the position and the
    /// heading).
    pub fn end_speed(&self) -> f64 {
        self.speed_at(self.duration)
    }
}
