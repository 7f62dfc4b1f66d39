//! Test fixtures of the simulator's checks: one-obstacle scenarios and turning steps.

use crate::math::Vec2;
use crate::params::{ModelParams, RobotParams};
use crate::robot::{plan_step, RobotState, StepPlan, StepRequest};
use crate::world::{Obstacle, Scenario};

/// A scenario of case 1 with one obstacle at `(x, y)` moving at `(vx, vy)`.
pub fn one_obstacle(x: f64, y: f64, vx: f64, vy: f64, radius: f64) -> Scenario {
    Scenario {
        case: 1,
        seed: None,
        obstacles: vec![Obstacle {
            id: 0,
            x,
            y,
            vx,
            vy,
            radius,
        }],
    }
}

/// A step from `pos` at 0.2 m/s heading +x, starting at `t0`, that turns to `heading_rad`
/// (deceleration, arc, acceleration, cruise).
pub fn turning_step(pos: Vec2, t0: f64, heading_rad: f64, accel_mps2: f64) -> StepPlan {
    let s = RobotState {
        pos,
        heading_rad: 0.0,
        speed_mps: 0.2,
    };
    let req = StepRequest {
        t0,
        heading_rad,
        accel_mps2,
        stop_at: None,
    };
    plan_step(&s, &req, &RobotParams::default(), &ModelParams::default())
}
