//! Approach 6: the potential field method (paper section 3.6; docs/MODEL.md, Approaches): a
//! parabolic-well attraction to the goal and a hyperbolic repulsion from the critical
//! obstacle.

use super::{Observation, PlannerOutput};
use crate::control::trace::PotentialMsg;
use crate::math::{bearing, controller_angle_deg};

/// Gains of the potential field (documented in docs/MODEL.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PotentialField {
    /// xi_att (default: 1.0).
    pub xi_att: f64,
    /// xi_rep (default: 5.0).
    pub xi_rep: f64,
    /// Distance of influence d0, m (default: R_ext = 3.2).
    pub d0_m: f64,
    /// Acceleration per unit force (default: 0.002).
    pub accel_gain: f64,
    pub accel_min: f64,
    pub accel_max: f64,
    /// Largest deviation the planner asks for, deg (default: 90).
    pub max_deviation_deg: f64,
}

impl PotentialField {
    /// The planner with the model's gains: d0 = R_ext, the acceleration range of
    /// the robot, deviations within the avoidance's largest correction.
    pub fn from_model(
        robot: &crate::params::RobotParams,
        model: &crate::params::ModelParams,
    ) -> Self {
        Self {
            xi_att: model.pf_xi_att,
            xi_rep: model.pf_xi_rep,
            d0_m: model.extended_radius(robot),
            accel_gain: model.pf_accel_gain,
            accel_min: robot.accel_min_mps2,
            accel_max: robot.accel_max_mps2,
            max_deviation_deg: model.avoidance_max_deg,
        }
    }

    /// Plans from the resultant force.
    pub fn plan(&self, obs: &Observation) -> PlannerOutput {
        let to_goal = obs.goal - obs.robot;
        let f_att = to_goal * self.xi_att; // Eq. 28: xi_att d_goal toward G
        let away = obs.robot - obs.obstacle;
        let d = obs.distance_m.max(1e-3);
        let mag = if d < self.d0_m {
            self.xi_rep * (1.0 / d - 1.0 / self.d0_m) / (d * d)
        } else {
            0.0
        };
        let f_rep = if away.norm() > 0.0 {
            away.normalize() * mag
        } else {
            away * 0.0
        };
        let total = f_att + f_rep;
        let accel = (self.accel_gain * total.norm()).clamp(self.accel_min, self.accel_max);
        let dev = if total.norm() > 0.0 {
            controller_angle_deg(bearing(to_goal), bearing(total))
        } else {
            0.0
        };
        let dev = dev.clamp(-self.max_deviation_deg, self.max_deviation_deg);
        PlannerOutput {
            outputs: Some((dev, accel)),
            potential: Some(PotentialMsg {
                attractive: [f_att.x, f_att.y],
                repulsive: [f_rep.x, f_rep.y],
                total: [total.x, total.y],
            }),
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    fn pf() -> PotentialField {
        PotentialField {
            xi_att: 1.0,
            xi_rep: 5.0,
            d0_m: 3.2,
            accel_gain: 0.002,
            accel_min: 0.005,
            accel_max: 0.05,
            max_deviation_deg: 90.0,
        }
    }

    fn obs(obstacle: Vec2, gap: f64) -> Observation {
        Observation {
            distance_m: gap,
            angle_deg: 0.0,
            robot: Vec2::new(5.0, 5.0),
            goal: Vec2::new(19.0, 19.0),
            obstacle,
            obstacle_radius: 0.5,
            robot_radius: 0.05,
        }
    }

    #[test]
    fn obstacle_dead_ahead_gives_zero_deviation_and_less_accel() {
        // The paper's deadlock: repulsion straight against attraction.
        let ahead = Vec2::new(5.0, 5.0) + Vec2::new(1.0, 1.0).normalize() * 0.7;
        let out = pf().plan(&obs(ahead, 0.8));
        let (dev, acc) = out.outputs.unwrap();
        assert!(dev.abs() < 1e-9, "{dev}");
        let free = pf().plan(&obs(ahead, 5.0)).outputs.unwrap().1;
        assert!(acc < free, "{acc} vs {free}");
    }

    #[test]
    fn obstacle_on_the_left_pushes_right() {
        // Obstacle left of the goal line (counter-clockwise side): deviation positive (right).
        let left = Vec2::new(5.0, 6.0);
        let (dev, _) = pf().plan(&obs(left, 0.4)).outputs.unwrap();
        assert!(dev > 0.0, "{dev}");
    }
}
