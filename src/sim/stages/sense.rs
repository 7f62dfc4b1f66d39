//! Sense: the obstacles at the decision time, the candidates and the critical obstacle, and
//! the planner's observation of it.

use crate::control::Observation;
use crate::math::{bearing, controller_angle_deg, unit};
use crate::params::DistanceInput;
use crate::robot::RobotState;
use crate::sim::critical::{self, Selection};
use crate::sim::Sim;
use crate::world::ObstacleSnapshot;

/// What the robot senses at a decision point.
#[derive(Debug, Clone)]
pub struct Sensed {
    pub step: u32,
    pub t: f64,
    pub state: RobotState,
    pub snapshot: Vec<ObstacleSnapshot>,
    pub selection: Selection,
    /// The planner's view of the critical obstacle, if there is one.
    pub observation: Option<Observation>,
    pub goal_bearing: f64,
    pub distance_to_goal_m: f64,
}

impl Sensed {
    /// The critical obstacle's snapshot.
    pub fn critical(&self) -> Option<&ObstacleSnapshot> {
        self.selection.critical.map(|i| &self.snapshot[i])
    }

    /// The critical obstacle's id.
    pub fn critical_id(&self) -> Option<u32> {
        self.critical().map(|o| o.id)
    }
}

impl Sim<'_> {
    /// Sense: the obstacles at `t`, the candidates and the critical obstacle.
    pub(in crate::sim) fn sense(&self, step: u32, t: f64, state: &RobotState) -> Sensed {
        let snapshot = self.traj.snapshot(t);
        let vel = unit(state.heading_rad) * state.speed_mps;
        let selection = critical::select(
            state.pos,
            state.heading_rad,
            vel,
            &snapshot,
            &self.search,
            self.mode,
        );
        let goal_bearing = bearing(self.goal - state.pos);
        let robot_radius = self.setup.robot.radius_m;
        let distance_input = self.setup.model.distance_input;
        let observation = selection.critical.map(|i| {
            let o = &snapshot[i];
            let centres = (o.pos - state.pos).norm();
            Observation {
                distance_m: match distance_input {
                    DistanceInput::Gap => centres - o.radius - robot_radius,
                    DistanceInput::Centre => centres,
                },
                angle_deg: controller_angle_deg(goal_bearing, bearing(o.pos - state.pos)),
                robot: state.pos,
                goal: self.goal,
                obstacle: o.pos,
                obstacle_radius: o.radius,
                robot_radius,
            }
        });
        Sensed {
            step,
            t,
            state: *state,
            distance_to_goal_m: (self.goal - state.pos).norm(),
            snapshot,
            selection,
            observation,
            goal_bearing,
        }
    }
}
