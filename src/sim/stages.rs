//! The stages of one time step, each a function with a typed input and output (the layout of
//! rapier's `PhysicsPipeline::step`): [`Sim::sense`] (obstacles, candidates, critical
//! obstacle) -> [`Sim::plan`] (the approach's planner, with its trace) -> [`Sim::avoid`]
//! (prediction and correction) -> [`Sim::execute`] (the step that runs, its constraint
//! checks and events) -> [`Sim::verify`] (ground-truth contacts) -> [`Sim::emit`] (frames).

use std::borrow::Cow;
use std::collections::BTreeSet;

use smallvec::SmallVec;

use super::avoid::{self, Choice};
use super::contact;
use super::critical::{self, Selection};
use super::{Event, Sim};
use crate::control::{Observation, PlannerOutput, Scene};
use crate::frame::*;
use crate::math::{apply_deviation, bearing, controller_angle_deg, unit, Vec2};
use crate::params::{AvoidanceMode, ContactPolicy};
use crate::robot::{RobotState, StepPlan};
use crate::world::ObstacleSnapshot;

/// Distance between an obstacle's predicted and true centre above which its motion since the
/// decision is taken to have left the prediction (by a bounce), m.
const UNFORESEEN_M: f64 = 1e-6;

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

/// What the avoidance scheme decided for the planned direction.
#[derive(Debug, Clone)]
pub struct Avoided<'p> {
    /// The uncorrected plan (the planner's direction, [`Sim::base_plan`]).
    pub base: &'p StepPlan,
    /// The chosen direction, or None: the step is a stall (or the base plan is infeasible).
    pub choice: Option<Choice<'p>>,
    pub msg: AvoidanceMsg,
    /// The planner's own direction conflicted with the critical obstacle.
    pub conflict_with_critical: bool,
}

/// The step as it runs.
#[derive(Debug, Clone)]
pub struct Executed<'p> {
    pub kind: StepKind,
    /// The motion that runs (the chosen direction's, or stationary for a stall).
    pub plan: Cow<'p, StepPlan>,
    /// The checks recorded for the step (of the executed plan, or of the rejected one).
    pub checks: &'p crate::robot::Checks,
    pub plan_rejected: bool,
    pub final_heading: f64,
    pub events: Vec<Event>,
}

impl Executed<'_> {
    /// A stationary step.
    pub fn stalled(&self) -> bool {
        matches!(
            self.kind,
            StepKind::StallInfeasible | StepKind::StallNoFreeDirection
        )
    }
}

/// Ground-truth contacts of an executed motion.
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    /// The contact that ends the run.
    pub hit: Option<CollisionMsg>,
    /// Contacts the policy ignores, before the hit, in time order.
    pub ignored: Vec<CollisionMsg>,
}

impl Sim<'_> {
    /// Sense: the obstacles at `t`, the candidates and the critical obstacle.
    pub(super) fn sense(&self, step: u32, t: f64, state: &RobotState) -> Sensed {
        let snapshot = self.traj.snapshot(t);
        let vel = unit(state.heading_rad) * state.speed_mps;
        let selection = critical::select(
            state.pos,
            state.heading_rad,
            vel,
            &snapshot,
            &self.search,
            self.record,
        );
        let goal_bearing = bearing(self.goal - state.pos);
        let robot_radius = self.setup.robot.radius_m;
        let observation = selection.critical.map(|i| {
            let o = &snapshot[i];
            Observation {
                distance_m: (o.pos - state.pos).norm() - o.radius - robot_radius,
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

    /// Plan: the approach's deviation and acceleration, or the default rule (deviation 0,
    /// maximum acceleration) when there is no critical obstacle or no rule fired. The trace
    /// is built only when recording; the outputs are the same either way.
    pub(super) fn plan(&self, sensed: &Sensed) -> Planned {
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
        let trace = controller.decide(sensed.observation.as_ref(), &scene, a_max, self.record);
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
    pub(super) fn base_plan(&self, sensed: &Sensed, planned: &Planned) -> StepPlan {
        self.make_plan(
            &sensed.state,
            sensed.t,
            planned.heading_rad,
            planned.accel_mps2,
        )
    }

    /// Avoid: predict the planned motion (`base`, [`Sim::base_plan`]) against the obstacles
    /// and correct its direction.
    pub(super) fn avoid<'p>(
        &self,
        sensed: &Sensed,
        planned: &Planned,
        base: &'p StepPlan,
    ) -> Avoided<'p> {
        let scheme = self.setup.model.avoidance;
        let everyone: SmallVec<[usize; 32]> = (0..sensed.snapshot.len()).collect();
        let checked: SmallVec<[usize; 32]> = match scheme {
            AvoidanceMode::All => everyone.clone(),
            AvoidanceMode::Critical | AvoidanceMode::Single | AvoidanceMode::Tangent => {
                sensed.selection.critical.into_iter().collect()
            }
        };
        // The ids of the checked, conflicting and verified obstacles (and the blocked
        // directions) are only ever recorded.
        let ids = |of: &[usize]| -> Vec<u32> {
            if self.record {
                of.iter().map(|&i| sensed.snapshot[i].id).collect()
            } else {
                Vec::new()
            }
        };
        let mut msg = AvoidanceMsg {
            checked: ids(&checked),
            conflicts: Vec::new(),
            conflict_found: false,
            correction_deg: 0.0,
            correction_applied: false,
            no_free_direction: false,
            blocked: Vec::new(),
            min_clearance_m: None,
            scheme: Some(scheme),
            verified: Vec::new(),
            verify_conflicts: Vec::new(),
        };
        if !base.kinematically_feasible() {
            return Avoided {
                base,
                choice: None,
                msg,
                conflict_with_critical: false,
            };
        }
        let plan_for = |corr: f64| {
            let h = apply_deviation(planned.heading_rad, corr);
            if h.to_bits() == planned.heading_rad.to_bits() {
                // The uncorrected direction, bit for bit: its plan is the base plan.
                return Cow::Borrowed(base);
            }
            Cow::Owned(self.make_plan(&sensed.state, sensed.t, h, planned.accel_mps2))
        };
        let (mut choice, conflicts0) = if scheme == AvoidanceMode::Tangent {
            self.tangent(
                sensed,
                planned.heading_rad,
                base,
                &checked,
                plan_for,
                &mut msg,
            )
        } else {
            avoid::search(
                plan_for,
                sensed.state.pos,
                &sensed.snapshot,
                &checked,
                self.setup.robot.radius_m,
                &self.setup.model,
                self.record,
                &mut msg,
            )
        };
        let conflict_with_critical = sensed
            .selection
            .critical
            .is_some_and(|c| conflicts0.contains(&c));
        msg.conflicts = ids(&conflicts0);
        msg.conflict_found = !conflicts0.is_empty();
        if matches!(scheme, AvoidanceMode::Single | AvoidanceMode::Tangent) {
            // The paper's one correction, checked against every sensed obstacle: a conflict
            // that remains stops the robot for the step (SPEC 6).
            msg.verified = ids(&everyone);
            if let Some(c) = choice.as_mut() {
                let (left, min_clear) = avoid::conflicts_of(
                    &c.plan,
                    sensed.state.pos,
                    &sensed.snapshot,
                    &everyone,
                    self.setup.robot.radius_m,
                    &self.setup.model,
                    self.record,
                );
                c.min_clearance = min_clear;
                if !left.is_empty() {
                    msg.verify_conflicts = ids(&left);
                    if self.record {
                        msg.blocked.push(BlockedDirection {
                            correction_deg: c.correction_deg,
                            obstacles: msg.verify_conflicts.clone(),
                            field: false,
                            infeasible: false,
                        });
                    }
                    choice = None;
                }
            }
        }
        match &choice {
            Some(c) => {
                msg.correction_deg = c.correction_deg;
                msg.correction_applied = c.correction_deg != 0.0;
                msg.min_clearance_m = c.min_clearance.is_finite().then_some(c.min_clearance);
            }
            None => msg.no_free_direction = true,
        }
        Avoided {
            base,
            choice,
            msg,
            conflict_with_critical,
        }
    }

    /// Execute: the step that runs (the chosen direction, or standing still), the checks
    /// recorded for it and the events of the decision.
    pub(super) fn execute<'p>(
        &self,
        sensed: &Sensed,
        planned: &Planned,
        avoided: &'p Avoided<'_>,
    ) -> Executed<'p> {
        let (t, state) = (sensed.t, &sensed.state);
        let dt = self.setup.robot.dt_secs;
        let feasible = avoided.base.kinematically_feasible();
        let (kind, plan, checks, plan_rejected) = match (&avoided.choice, feasible) {
            (_, false) => (
                StepKind::StallInfeasible,
                Cow::Owned(StepPlan::stationary(state, t, dt)),
                &avoided.base.checks,
                true,
            ),
            (Some(c), true) => (
                if c.plan.final_approach {
                    StepKind::FinalApproach
                } else {
                    StepKind::Move
                },
                Cow::Borrowed(&*c.plan),
                &c.plan.checks,
                false,
            ),
            // The checks are those of the planned direction, which did not run.
            (None, true) => (
                StepKind::StallNoFreeDirection,
                Cow::Owned(StepPlan::stationary(state, t, dt)),
                &avoided.base.checks,
                true,
            ),
        };
        let final_heading = match kind {
            StepKind::Move | StepKind::FinalApproach => plan.end_state().heading_rad,
            _ => planned.heading_rad,
        };
        // The events are only ever recorded.
        let events = if self.record {
            self.decision_events(sensed, planned, avoided, kind, final_heading)
        } else {
            Vec::new()
        };
        Executed {
            kind,
            plan,
            checks,
            plan_rejected,
            final_heading,
            events,
        }
    }

    /// The events of a decision: no rule fired, an infeasible plan or a stall, a correction.
    fn decision_events(
        &self,
        sensed: &Sensed,
        planned: &Planned,
        avoided: &Avoided,
        kind: StepKind,
        final_heading: f64,
    ) -> Vec<Event> {
        let (t, state) = (sensed.t, &sensed.state);
        let crit_id = sensed.critical_id();
        let ev = |obstacle: Option<u32>, data: EventData| Event {
            step: sensed.step,
            t,
            pos: state.pos,
            obstacle,
            data,
        };
        let mut events = Vec::new();
        if planned.source == DecisionSource::NoRuleFired {
            let (distance_m, angle_deg) = sensed
                .observation
                .as_ref()
                .map(|o| (o.distance_m, o.angle_deg))
                .unwrap_or_default();
            events.push(ev(
                crit_id,
                EventData::NoRuleFired {
                    distance_m,
                    angle_deg,
                },
            ));
        }
        match kind {
            StepKind::StallInfeasible => {
                let violation = avoided.base.first_violation().cloned();
                events.push(ev(
                    crit_id,
                    EventData::InfeasiblePlan {
                        deviation_deg: planned.deviation_deg,
                        accel_mps2: planned.accel_mps2,
                        violation: violation.clone(),
                    },
                ));
                events.push(ev(
                    crit_id,
                    EventData::StallInfeasible {
                        constraint: violation.map(|c| c.name.into_owned()),
                    },
                ));
            }
            StepKind::StallNoFreeDirection => {
                let ids: Vec<u32> = avoided
                    .msg
                    .blocked
                    .iter()
                    .flat_map(|b| b.obstacles.iter().copied())
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
                let field = avoided.msg.blocked.iter().any(|b| b.field);
                events.push(ev(
                    ids.first().copied().or(crit_id),
                    EventData::StallNoFreeDirection {
                        max_correction_deg: self.setup.model.avoidance_max_deg,
                        deviation_deg: planned.deviation_deg,
                        blocked_by: ids,
                        field,
                    },
                ));
            }
            _ => {}
        }
        if avoided.msg.correction_applied {
            events.push(ev(
                avoided.msg.conflicts.first().copied(),
                EventData::AvoidanceCorrection {
                    correction_deg: avoided.msg.correction_deg,
                    from_deg: planned.deviation_deg,
                    to_deg: controller_angle_deg(sensed.goal_bearing, final_heading),
                    conflicts: avoided.msg.conflicts.clone(),
                },
            ));
        }
        events
    }

    /// Verify: the ground-truth contacts of a motion over continuous time, under the
    /// contact policy.
    pub(super) fn verify(&self, plan: &StepPlan) -> Contacts {
        let policy = self.setup.model.contacts;
        let counts = |t: f64, i: usize| match policy {
            ContactPolicy::All => true,
            ContactPolicy::Paper => {
                let c = self.classify(plan, t, i);
                c.robot_moving && !c.from_behind
            }
        };
        let mut ignored = Vec::new();
        let hit = contact::first_contact(
            plan,
            self.traj,
            self.setup.robot.radius_m,
            counts,
            &mut ignored,
        )
        .map(|(t, i)| self.classify(plan, t, i));
        let end = hit.as_ref().map(|h| h.t).unwrap_or(f64::INFINITY);
        let mut ignored: Vec<CollisionMsg> = ignored
            .into_iter()
            .filter(|(t, _)| *t < end)
            .map(|(t, i)| self.classify(plan, t, i))
            .collect();
        ignored.sort_by(|a, b| a.t.total_cmp(&b.t));
        Contacts { hit, ignored }
    }

    /// Emit: the decision, its constraint checks and its events.
    pub(super) fn emit<S: FrameSink>(
        &self,
        sink: &mut S,
        sensed: &Sensed,
        planned: &Planned,
        avoided: &Avoided,
        executed: &Executed,
        cpu_time_ns: u64,
    ) -> Result<(), S::Error> {
        if !self.record {
            return Ok(());
        }
        let (state, t) = (&sensed.state, sensed.t);
        let dec = DecisionMsg {
            step: sensed.step,
            t,
            x: state.pos.x,
            y: state.pos.y,
            heading: state.heading_rad,
            goal_bearing: sensed.goal_bearing,
            distance_to_goal_m: sensed.distance_to_goal_m,
            candidates: sensed.selection.candidates.clone(),
            critical: sensed.critical_id(),
            inputs: sensed.observation.as_ref().map(|o| InputsMsg {
                distance_m: o.distance_m,
                angle_deg: o.angle_deg,
            }),
            memberships: planned.trace.memberships.clone(),
            fired_rules: planned.trace.fired_rules.clone(),
            no_rule_fired: planned.source == DecisionSource::NoRuleFired,
            potential: planned.trace.potential,
            velocity_obstacle: planned.trace.velocity_obstacle.clone(),
            outputs: OutputsMsg {
                deviation_deg: planned.deviation_deg,
                accel: planned.accel_mps2,
            },
            source: planned.source,
            avoidance: avoided.msg.clone(),
            final_heading: executed.final_heading,
            final_deviation_deg: controller_angle_deg(sensed.goal_bearing, executed.final_heading),
            final_accel: if executed.stalled() {
                0.0
            } else {
                planned.accel_mps2
            },
            kind: executed.kind,
            cpu_time_ns,
        };
        sink.emit(Frame::Decision(Box::new(dec)))?;
        sink.emit(Frame::Constraints(ConstraintsMsg {
            step: sensed.step,
            t,
            plan_rejected: executed.plan_rejected,
            checks: executed.checks.to_vec(),
        }))?;
        for e in &executed.events {
            self.emit_event(sink, e)?;
        }
        Ok(())
    }

    /// Classifies a contact of the plan with obstacle `i` at `tc`.
    fn classify(&self, plan: &StepPlan, tc: f64, i: usize) -> CollisionMsg {
        let (p, heading, speed) = plan.at(tc);
        let op = self.traj.position(i, tc);
        let angle = controller_angle_deg(heading, bearing(op - p));
        let at_decision = self.traj.snapshot_of(i, plan.t0);
        let predicted = avoid::Predictor::new(&self.setup.model, plan.t0).at(&at_decision, tc);
        CollisionMsg {
            obstacle: self.traj.id(i),
            t: tc,
            x: p.x,
            y: p.y,
            robot_moving: speed > 1e-9,
            contact_angle_deg: angle,
            from_behind: angle.abs() > 90.0,
            unforeseen_bounce: (predicted - op).norm() > UNFORESEEN_M,
        }
    }

    /// Avoidance `tangent` (SPEC 16, `sim::tangent`): the uncorrected direction if it clears
    /// the critical obstacle, else the one computed correction; no other direction is
    /// planned. Returns the choice (None: the correction does not exist, leaves the field or
    /// is infeasible) and the uncorrected direction's conflicts with the critical obstacle.
    fn tangent<'p>(
        &self,
        sensed: &Sensed,
        heading: f64,
        base: &'p StepPlan,
        checked: &[usize],
        plan_for: impl Fn(f64) -> Cow<'p, StepPlan>,
        msg: &mut AvoidanceMsg,
    ) -> (Option<avoid::Choice<'p>>, avoid::Conflicts) {
        let (robot, model) = (&self.setup.robot, &self.setup.model);
        let pos = sensed.state.pos;
        let conflicts = |plan: &StepPlan| {
            avoid::conflicts_of(
                plan,
                pos,
                &sensed.snapshot,
                checked,
                robot.radius_m,
                model,
                self.record,
            )
        };
        let (conflicts0, clear0) = conflicts(base);
        let ok = |p: &StepPlan| p.inside_field() && p.kinematically_feasible();
        if conflicts0.is_empty() {
            let choice = ok(base).then(|| avoid::Choice {
                correction_deg: 0.0,
                plan: Cow::Borrowed(base),
                min_clearance: clear0,
            });
            return (choice, conflicts0);
        }
        if self.record {
            msg.blocked.push(BlockedDirection {
                correction_deg: 0.0,
                obstacles: conflicts0.iter().map(|&i| sensed.snapshot[i].id).collect(),
                field: !base.inside_field(),
                infeasible: false,
            });
        }
        let Some(&critical) = checked.first() else {
            return (None, conflicts0);
        };
        let o = &sensed.snapshot[critical];
        let r = o.radius
            + robot.radius_m
            + model.avoidance_clearance_m
            + super::tangent::TANGENT_SLACK_M;
        let max = model.avoidance_max_deg.to_radians();
        // Corrections in deg, negative = left (as the search's): a counter-clockwise rotation
        // of the heading by c rad is a correction of -c in degrees.
        let mut corr_deg = 0.0;
        let mut plan = Cow::Borrowed(base);
        for _ in 0..super::tangent::ITERATIONS {
            let Some((ts, ps, v)) = super::tangent::straight_part(&plan) else {
                return (None, conflicts0);
            };
            let h_now = apply_deviation(heading, corr_deg);
            let o_at = o.pos + o.vel * (ts - sensed.t);
            let Some(c) = super::tangent::correction(ps, v, h_now, o_at, o.vel, r, max) else {
                return (None, conflicts0);
            };
            let next = corr_deg - c.to_degrees();
            if next.abs() > model.avoidance_max_deg {
                return (None, conflicts0);
            }
            if (next - corr_deg).abs() < 1e-9 {
                break;
            }
            corr_deg = next;
            plan = plan_for(corr_deg);
        }
        let (left, clear) = conflicts(&plan);
        if !left.is_empty() || !ok(&plan) {
            if self.record {
                msg.blocked.push(BlockedDirection {
                    correction_deg: corr_deg,
                    obstacles: left.iter().map(|&i| sensed.snapshot[i].id).collect(),
                    field: !plan.inside_field(),
                    infeasible: !plan.kinematically_feasible(),
                });
            }
            return (None, conflicts0);
        }
        (
            Some(avoid::Choice {
                correction_deg: corr_deg,
                plan,
                min_clearance: clear,
            }),
            conflicts0,
        )
    }

    /// The step for a direction: the final approach when the direction aims at G and G is
    /// within reach this step, else a normal step.
    pub(super) fn make_plan(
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
        let exact = self.record;
        let plan = crate::robot::plan_step_with(state, &req, robot, model, exact);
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
                exact,
            )
        } else {
            plan
        }
    }
}
