//! Plan: the approach's deviation and acceleration (or the default rule), with its trace,
//! and the step's motion for a direction.

use crate::control::{PlannerOutput, Scene};
use crate::frame::DecisionSource;
use crate::math::{apply_deviation, bearing, Vec2};
use crate::robot::{FieldClearance, RobotState, StepPlan};
use crate::sim::Sim;

use super::Sensed;

/// The planner's answer (or the default rule) for the step.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The planner's trace (empty when not recording).
    pub trace: PlannerOutput,
    pub source: DecisionSource,
    pub deviation_deg: f64,
    pub accel_mps2: f64,
    /// The planned direction of motion, rad.
    pub heading_rad: f64,
}

impl Sim<'_> {
    /// Plan: the approach's deviation and acceleration, or the default rule (deviation 0,
    /// maximum acceleration) when there is no critical obstacle or no rule fired. The trace
    /// is built only when recording; the outputs are the same either way.
    pub(in crate::sim) fn plan(&self, sensed: &Sensed) -> Planned {
        let a_max = self.setup.robot.accel_max_mps2;
        let controller = self.controller;
        let step =
            |heading: f64, accel: f64| self.make_plan(&sensed.state, sensed.t, heading, accel);
        let scene = Scene {
            t: sensed.t,
            state: sensed.state,
            goal: self.goal,
            goal_bearing: sensed.goal_bearing,
            snapshot: &sensed.snapshot,
            step: &step,
        };
        let trace = controller.decide(sensed.observation.as_ref(), &scene, a_max, self.mode);
        let (source, (dev, accel)) = match (&sensed.observation, trace.outputs) {
            (_, Some(o)) if controller.sees_scene() => (DecisionSource::Planner, o),
            (None, _) => (DecisionSource::NoCriticalObstacle, (0.0, a_max)),
            (Some(_), None) => (DecisionSource::NoRuleFired, (0.0, a_max)),
            (Some(_), Some(o)) => (DecisionSource::Planner, o),
        };
        Planned {
            trace,
            source,
            deviation_deg: dev,
            accel_mps2: accel,
            heading_rad: apply_deviation(sensed.goal_bearing, dev),
        }
    }

    /// The uncorrected plan of the step: the planner's direction and acceleration.
    pub(in crate::sim) fn base_plan(&self, sensed: &Sensed, planned: &Planned) -> StepPlan {
        self.make_plan(
            &sensed.state,
            sensed.t,
            planned.heading_rad,
            planned.accel_mps2,
        )
    }

    /// The step for a direction: the final approach when the direction aims at G and G is
    /// within reach this step, else a normal step.
    pub(in crate::sim) fn make_plan(
        &self,
        state: &RobotState,
        t: f64,
        heading: f64,
        accel: f64,
    ) -> StepPlan {
        let (robot, model) = (&self.setup.robot, &self.setup.model);
        let goal: Vec2 = self.goal;
        let req = crate::robot::StepRequest {
            t0: t,
            heading_rad: heading,
            accel_mps2: accel,
            stop_at: None,
        };
        // An unrecorded run reads a plan's checks only for whether they hold.
        let field = if self.mode.is_recorded() {
            FieldClearance::Exact
        } else {
            FieldClearance::LowerBound
        };
        let plan = crate::robot::plan_step_with(state, &req, robot, model, field);
        let aims = crate::math::wrap_pi(heading - bearing(goal - state.pos)).abs()
            < model.turn_threshold_deg.to_radians();
        if !aims {
            return plan;
        }
        let v_k = robot.cruise_speed(accel);
        let reach = plan.length() + v_k * v_k / (2.0 * accel.max(1e-9));
        if (goal - state.pos).norm() <= reach {
            crate::robot::plan_step_with(
                state,
                &crate::robot::StepRequest {
                    stop_at: Some(goal),
                    ..req
                },
                robot,
                model,
                field,
            )
        } else {
            plan
        }
    }
}
