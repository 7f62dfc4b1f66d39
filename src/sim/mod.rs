//! One run of one approach on one scenario: the decision loop of the paper's Fig. 8 (sense,
//! pick the critical obstacle, plan, avoid, check the constraints, move), the ground-truth
//! collision check, events and the outcome. Emits every frame into a [`FrameSink`].

pub mod avoid;
pub mod critical;

use std::time::Instant;

use crate::control::{Approach, Controller, Observation, PlannerOutput};
use crate::frame::*;
use crate::math::{apply_deviation, bearing, controller_angle_deg, unit, wrap_pi, Vec2};
use crate::params::{AvoidanceMode, ContactPolicy, ModelParams, RobotParams};
use crate::robot::{alignment, plan_step, Phase, RobotState, StepPlan, StepRequest};
use crate::world::{ObstacleSnapshot, ObstacleTrajectory, Scenario};

/// Everything that defines a run.
#[derive(Debug, Clone)]
pub struct RunSetup {
    pub approach: Approach,
    pub controller: Controller,
    pub kb_id: Option<String>,
    pub kb_digest: Option<String>,
    pub scenario: Scenario,
    pub robot: RobotParams,
    pub model: ModelParams,
    /// Measure decision CPU time (default: true); off gives byte-identical recordings.
    pub cpu_timing: bool,
}

impl RunSetup {
    /// A run with default parameters.
    pub fn new(approach: Approach, controller: Controller, scenario: Scenario) -> Self {
        Self {
            approach,
            controller,
            kb_id: None,
            kb_digest: None,
            scenario,
            robot: RobotParams::default(),
            model: ModelParams::default(),
            cpu_timing: true,
        }
    }

    /// Obstacle trajectory long enough for any run of this setup.
    pub fn trajectory(&self) -> ObstacleTrajectory {
        let horizon = self.model.time_limit(&self.robot) + self.robot.dt_secs;
        ObstacleTrajectory::new(
            &self.scenario,
            self.model.field_m,
            self.model.substep_secs,
            horizon,
        )
    }

    /// The `/run/config` message.
    pub fn config(&self) -> RunConfig {
        RunConfig {
            format_version: FORMAT_VERSION,
            navrec_version: env!("CARGO_PKG_VERSION").to_string(),
            approach: self.approach.name().to_string(),
            approach_number: self.approach.number(),
            kb_id: self.kb_id.clone(),
            kb_digest: self.kb_digest.clone(),
            seed: self.scenario.seed,
            obstacles: self.scenario.obstacles.len(),
            avoidance: self.model.avoidance,
            contacts: self.model.contacts,
            cpu_timing: self.cpu_timing,
            robot: self.robot.clone(),
            model: self.model.clone(),
            scenario: self.scenario.clone(),
        }
    }
}

/// Per-step facts for training (the quantities of Eq. 13-20).
#[derive(Debug, Clone, PartialEq)]
pub struct StepStat {
    pub step: u32,
    /// The planner's observation, when there was a critical obstacle.
    pub observation: Option<Observation>,
    /// Planner outputs (deviation deg, accel), None if no rule fired or no critical obstacle.
    pub outputs: Option<(f64, f64)>,
    /// The motion planned by the planner was kinematically infeasible.
    pub infeasible: bool,
    /// The planner's own direction would have conflicted with the critical obstacle.
    pub conflict_with_critical: bool,
    /// The step was a stall.
    pub stalled: bool,
}

/// What a run produced besides its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub summary: SummaryMsg,
    pub steps: Vec<StepStat>,
}

/// Runs the simulation, emitting frames into `sink`. `traj` may be a precomputed trajectory
/// of the same scenario (training reuses one per scenario).
pub fn run<S: FrameSink>(
    setup: &RunSetup,
    traj: Option<&ObstacleTrajectory>,
    sink: &mut S,
    record: bool,
) -> Result<RunResult, S::Error> {
    let owned;
    let traj = match traj {
        Some(t) => t,
        None => {
            owned = setup.trajectory();
            &owned
        }
    };
    Sim {
        setup,
        traj,
        record,
    }
    .run(sink)
}

struct Sim<'a> {
    setup: &'a RunSetup,
    traj: &'a ObstacleTrajectory,
    record: bool,
}

/// Candidate direction evaluated by the avoidance scheme.
struct Choice {
    correction_deg: f64,
    plan: StepPlan,
    min_clearance: f64,
}

impl Sim<'_> {
    fn run<S: FrameSink>(&self, sink: &mut S) -> Result<RunResult, S::Error> {
        let (robot, model) = (&self.setup.robot, &self.setup.model);
        let goal = Vec2::new(model.goal[0], model.goal[1]);
        let mut state = RobotState {
            pos: Vec2::new(model.start[0], model.start[1]),
            heading_rad: model.initial_heading_rad,
            speed_mps: 0.0,
        };
        if self.record {
            sink.emit(Frame::Config(Box::new(self.setup.config())))?;
        }
        let mut events: Vec<EventMsg> = Vec::new();
        let mut stats = Vec::new();
        let mut cpu: Vec<u64> = Vec::new();
        let mut path = 0.0;
        let mut stalls = 0;
        let mut deadlocks = 0;
        let mut low_progress: Vec<(u32, Option<u32>)> = Vec::new();
        let mut outcome = None;
        let mut collision = None;
        let mut steps_done = 0;
        let mut ignored_contacts = 0u32;

        // Alignment: rotate in place toward G.
        let align = alignment(&state, goal, robot);
        let mut t = align.t_end();
        let (hit, ignored) = self.contact(&align, 0);
        ignored_contacts += ignored.len() as u32;
        self.emit_plan_states(sink, &align, 0, hit.as_ref().map(|h| h.0.t))?;
        for e in ignored {
            self.emit_event(sink, &mut events, e)?;
        }
        if let Some((c, e)) = hit {
            self.emit_event(sink, &mut events, e)?;
            t = c.t;
            collision = Some(c);
            outcome = Some(Outcome::Collision);
        }
        state = align.end_state();

        let search = critical::SearchParams {
            extended_radius_m: model.extended_radius(robot),
            cone_half_angle_deg: model.cone_half_angle_deg,
            robot_radius_m: robot.radius_m,
        };
        let mut step = 0u32;
        while outcome.is_none() && step < model.max_steps {
            let snapshot = self.traj.snapshot(t);
            if self.record {
                sink.emit(Frame::Obstacles(ObstaclesMsg {
                    step,
                    t,
                    obstacles: snapshot
                        .iter()
                        .map(|o| ObstacleState {
                            id: o.id,
                            x: o.pos.x,
                            y: o.pos.y,
                            vx: o.vel.x,
                            vy: o.vel.y,
                            radius: o.radius,
                        })
                        .collect(),
                }))?;
            }
            let started = Instant::now();
            let vel = unit(state.heading_rad) * state.speed_mps;
            let sel = critical::select(state.pos, state.heading_rad, vel, &snapshot, &search);
            let goal_bearing = bearing(goal - state.pos);
            let d_goal = (goal - state.pos).norm();
            let crit = sel.critical.map(|i| snapshot[i]);
            let observation = crit.map(|o| Observation {
                distance_m: (o.pos - state.pos).norm() - o.radius - robot.radius_m,
                angle_deg: controller_angle_deg(goal_bearing, bearing(o.pos - state.pos)),
                robot: state.pos,
                goal,
                obstacle: o.pos,
                obstacle_radius: o.radius,
                robot_radius: robot.radius_m,
            });
            let planned: PlannerOutput = match &observation {
                Some(obs) => self.setup.controller.plan(obs, robot.accel_max_mps2),
                None => PlannerOutput::default(),
            };
            let (source, (dev, accel)) = match (&observation, planned.outputs) {
                (None, _) => ("no_critical_obstacle", (0.0, robot.accel_max_mps2)),
                (Some(_), None) => ("no_rule_fired", (0.0, robot.accel_max_mps2)),
                (Some(_), Some(o)) => ("planner", o),
            };
            let no_rule = source == "no_rule_fired";
            let heading = apply_deviation(goal_bearing, dev);
            let base = self.make_plan(&state, t, heading, accel, goal);
            let mut avoidance = AvoidanceMsg {
                checked: Vec::new(),
                conflicts: Vec::new(),
                conflict_found: false,
                correction_deg: 0.0,
                correction_applied: false,
                no_free_direction: false,
                blocked: Vec::new(),
                min_clearance_m: None,
            };
            let checked: Vec<usize> = match model.avoidance {
                AvoidanceMode::All => (0..snapshot.len()).collect(),
                AvoidanceMode::Critical => sel.critical.into_iter().collect(),
            };
            avoidance.checked = checked.iter().map(|&i| snapshot[i].id).collect();
            let mut conflict_with_critical = false;
            let (kind, executed, constraints_of, rejected) = if !base.kinematically_feasible() {
                (
                    "infeasible",
                    StepPlan::stationary(&state, t, robot.dt_secs),
                    base.clone(),
                    true,
                )
            } else {
                let (choice, conflicts0) = self.avoid(
                    &state,
                    t,
                    heading,
                    accel,
                    goal,
                    &snapshot,
                    &checked,
                    &mut avoidance,
                );
                conflict_with_critical = sel.critical.is_some_and(|c| conflicts0.contains(&c));
                avoidance.conflicts = conflicts0.iter().map(|&i| snapshot[i].id).collect();
                avoidance.conflict_found = !conflicts0.is_empty();
                match choice {
                    Some(c) => {
                        avoidance.correction_deg = c.correction_deg;
                        avoidance.correction_applied = c.correction_deg != 0.0;
                        avoidance.min_clearance_m =
                            c.min_clearance.is_finite().then_some(c.min_clearance);
                        let k = if c.plan.final_approach {
                            "final"
                        } else {
                            "move"
                        };
                        let p = c.plan;
                        (k, p.clone(), p, false)
                    }
                    None => {
                        avoidance.no_free_direction = true;
                        (
                            "stall",
                            StepPlan::stationary(&state, t, robot.dt_secs),
                            base.clone(),
                            false,
                        )
                    }
                }
            };
            let cpu_ns = if self.setup.cpu_timing {
                started.elapsed().as_nanos() as u64
            } else {
                0
            };
            cpu.push(cpu_ns);
            let final_heading = match kind {
                "move" | "final" => executed.end_state().heading_rad,
                _ => heading,
            };
            let step_kind = match kind {
                "move" => StepKind::Move,
                "final" => StepKind::FinalApproach,
                "stall" => StepKind::StallNoFreeDirection,
                _ => StepKind::StallInfeasible,
            };
            let stalled = matches!(
                step_kind,
                StepKind::StallInfeasible | StepKind::StallNoFreeDirection
            );
            stats.push(StepStat {
                step,
                observation,
                outputs: if source == "planner" {
                    Some((dev, accel))
                } else {
                    None
                },
                infeasible: step_kind == StepKind::StallInfeasible,
                conflict_with_critical,
                stalled,
            });
            // Events of the decision.
            let ev = |kind: EventKind, obstacle: Option<u32>, detail: String| EventMsg {
                kind,
                step,
                t,
                x: state.pos.x,
                y: state.pos.y,
                obstacle,
                detail,
            };
            let crit_id = crit.map(|o| o.id);
            let mut new_events = Vec::new();
            if no_rule {
                let o = observation
                    .as_ref()
                    .map(|o| (o.distance_m, o.angle_deg))
                    .unwrap_or_default();
                new_events.push(ev(EventKind::NoRuleFired, crit_id, format!("no rule fired for distance {:.3} m, angle {:.1} deg; default: deviation 0, maximum acceleration", o.0, o.1)));
            }
            match step_kind {
                StepKind::StallInfeasible => {
                    stalls += 1;
                    let v = base
                        .first_violation()
                        .map(|c| {
                            format!("{} = {:.4} against limit {:.4}", c.name, c.value, c.limit)
                        })
                        .unwrap_or_default();
                    new_events.push(ev(EventKind::InfeasiblePlan, crit_id, format!("planned deviation {dev:.1} deg, acceleration {accel:.4} m/s^2 violates {v}; robot stopped for the step")));
                    new_events.push(ev(
                        EventKind::Stall,
                        crit_id,
                        format!(
                            "stationary: infeasible plan ({})",
                            base.first_violation()
                                .map(|c| c.name.as_str())
                                .unwrap_or("?")
                        ),
                    ));
                }
                StepKind::StallNoFreeDirection => {
                    stalls += 1;
                    let ids: Vec<u32> = avoidance
                        .blocked
                        .iter()
                        .flat_map(|b| b.obstacles.iter().copied())
                        .collect::<std::collections::BTreeSet<_>>()
                        .into_iter()
                        .collect();
                    let field = avoidance.blocked.iter().any(|b| b.field);
                    new_events.push(ev(EventKind::Stall, ids.first().copied().or(crit_id), format!(
                        "stationary: no free direction within +-{:.0} deg of the planned {:.1} deg; blocked by obstacles {:?}{}",
                        model.avoidance_max_deg, dev, ids, if field { " and the field boundary" } else { "" }
                    )));
                }
                _ => {}
            }
            if avoidance.correction_applied {
                let from = dev;
                let to = controller_angle_deg(goal_bearing, final_heading);
                let forced = avoidance.conflicts.first().copied();
                new_events.push(ev(EventKind::AvoidanceCorrection, forced, format!(
                    "direction corrected by {:+.0} deg (deviation {from:.1} -> {to:.1} deg) to clear obstacles {:?}",
                    avoidance.correction_deg, avoidance.conflicts
                )));
            }
            if self.record {
                let dec = DecisionMsg {
                    step,
                    t,
                    x: state.pos.x,
                    y: state.pos.y,
                    heading: state.heading_rad,
                    goal_bearing,
                    distance_to_goal_m: d_goal,
                    candidates: sel.candidates.clone(),
                    critical: crit_id,
                    inputs: observation.as_ref().map(|o| InputsMsg {
                        distance_m: o.distance_m,
                        angle_deg: o.angle_deg,
                    }),
                    memberships: planned.memberships.clone(),
                    fired_rules: planned.fired_rules.clone(),
                    no_rule_fired: no_rule,
                    potential: planned.potential,
                    outputs: OutputsMsg {
                        deviation_deg: dev,
                        accel,
                    },
                    source: source.to_string(),
                    avoidance,
                    final_heading,
                    final_deviation_deg: controller_angle_deg(goal_bearing, final_heading),
                    final_accel: if stalled { 0.0 } else { accel },
                    kind: step_kind,
                    cpu_time_ns: cpu_ns,
                };
                sink.emit(Frame::Decision(Box::new(dec)))?;
                sink.emit(Frame::Constraints(ConstraintsMsg {
                    step,
                    t,
                    plan_rejected: rejected,
                    checks: constraints_of.checks.clone(),
                }))?;
                for e in &new_events {
                    sink.emit(Frame::Event(e.clone()))?;
                }
            }
            events.extend(new_events);
            // Move.
            steps_done = step + 1;
            let (hit, ignored) = self.contact(&executed, step);
            ignored_contacts += ignored.len() as u32;
            self.emit_plan_states(sink, &executed, step, hit.as_ref().map(|h| h.0.t))?;
            for e in ignored {
                self.emit_event(sink, &mut events, e)?;
            }
            if let Some((c, e)) = hit {
                self.emit_event(sink, &mut events, e)?;
                let (p, _, _) = executed.at(c.t);
                path += executed
                    .segments
                    .iter()
                    .filter(|s| s.t0 < c.t)
                    .map(|s| {
                        let tau = (c.t - s.t0).min(s.duration);
                        let mut s2 = *s;
                        s2.duration = tau;
                        s2.length()
                    })
                    .sum::<f64>();
                state.pos = p;
                t = c.t;
                collision = Some(c);
                outcome = Some(Outcome::Collision);
                break;
            }
            path += executed.length();
            let next = executed.end_state();
            let progress = d_goal - (goal - next.pos).norm();
            state = next;
            t = executed.t_end();
            if executed.final_approach
                && (goal - state.pos).norm() <= model.goal_tolerance_m
                && state.speed_mps < 1e-6
            {
                let e = EventMsg {
                    kind: EventKind::GoalReached,
                    step,
                    t,
                    x: state.pos.x,
                    y: state.pos.y,
                    obstacle: None,
                    detail: format!("goal reached at t = {t:.3} s after {} steps", step + 1),
                };
                self.emit_event(sink, &mut events, e)?;
                outcome = Some(Outcome::Reached);
                break;
            }
            if progress < model.deadlock_progress_m {
                low_progress.push((step, crit_id));
                if low_progress.len() == model.deadlock_steps as usize {
                    deadlocks += 1;
                    let first = low_progress[0].0;
                    let crits: Vec<Option<u32>> = low_progress.iter().map(|l| l.1).collect();
                    let e = EventMsg {
                        kind: EventKind::Deadlock,
                        step,
                        t,
                        x: state.pos.x,
                        y: state.pos.y,
                        obstacle: crits.iter().flatten().next().copied(),
                        detail: format!(
                            "{} consecutive steps ({first}-{step}) with less than {:.2} m progress toward G; critical obstacles {:?}",
                            model.deadlock_steps, model.deadlock_progress_m, crits
                        ),
                    };
                    self.emit_event(sink, &mut events, e)?;
                }
            } else {
                low_progress.clear();
            }
            step += 1;
        }
        let outcome = outcome.unwrap_or(Outcome::Timeout);
        if outcome == Outcome::Timeout {
            let e = EventMsg {
                kind: EventKind::Timeout,
                step: steps_done.saturating_sub(1),
                t,
                x: state.pos.x,
                y: state.pos.y,
                obstacle: None,
                detail: format!(
                    "goal not reached in {} time steps; {:.3} m to go",
                    model.max_steps,
                    (goal - state.pos).norm()
                ),
            };
            self.emit_event(sink, &mut events, e)?;
        }
        if self.record {
            sink.emit(Frame::RobotState(RobotStateMsg {
                step: steps_done.saturating_sub(1),
                t,
                x: state.pos.x,
                y: state.pos.y,
                theta: state.heading_rad,
                speed: if outcome == Outcome::Reached {
                    0.0
                } else {
                    state.speed_mps
                },
                accel: 0.0,
                turn_rate: 0.0,
                phase: Phase::Stopped,
            }))?;
        }
        let summary = SummaryMsg {
            outcome,
            travel_time_s: t,
            steps: steps_done,
            stalls,
            deadlocks,
            collisions: u32::from(collision.is_some()),
            ignored_contacts,
            collision,
            path_length_m: path,
            final_x: state.pos.x,
            final_y: state.pos.y,
            distance_to_goal_m: (goal - state.pos).norm(),
            cpu_time_ns_mean: if cpu.is_empty() {
                0.0
            } else {
                cpu.iter().sum::<u64>() as f64 / cpu.len() as f64
            },
            cpu_time_ns_max: cpu.iter().copied().max().unwrap_or(0),
        };
        if self.record {
            sink.emit(Frame::Summary(summary.clone()))?;
        }
        Ok(RunResult {
            summary,
            steps: stats,
        })
    }

    fn emit_event<S: FrameSink>(
        &self,
        sink: &mut S,
        events: &mut Vec<EventMsg>,
        e: EventMsg,
    ) -> Result<(), S::Error> {
        if self.record {
            sink.emit(Frame::Event(e.clone()))?;
        }
        events.push(e);
        Ok(())
    }

    /// Emits the state at the start of every segment (that starts before `until`).
    fn emit_plan_states<S: FrameSink>(
        &self,
        sink: &mut S,
        plan: &StepPlan,
        step: u32,
        until: Option<f64>,
    ) -> Result<(), S::Error> {
        if !self.record {
            return Ok(());
        }
        for s in plan
            .segments
            .iter()
            .filter(|s| until.is_none_or(|u| s.t0 < u))
        {
            sink.emit(Frame::RobotState(RobotStateMsg {
                step,
                t: s.t0,
                x: s.p0.x,
                y: s.p0.y,
                theta: s.heading0_rad,
                speed: s.v0_mps,
                accel: s.accel_mps2,
                turn_rate: s.turn_rate_rps,
                phase: s.phase,
            }))?;
        }
        Ok(())
    }

    /// Classifies a contact of the plan with obstacle `i` at `tc`.
    fn classify(&self, plan: &StepPlan, tc: f64, i: usize) -> CollisionMsg {
        let (p, heading, speed) = plan.at(tc);
        let op = self.traj.position(i, tc);
        let angle = controller_angle_deg(heading, bearing(op - p));
        CollisionMsg {
            obstacle: self.traj.id(i),
            t: tc,
            x: p.x,
            y: p.y,
            robot_moving: speed > 1e-9,
            contact_angle_deg: angle,
            from_behind: angle.abs() > 90.0,
        }
    }

    /// Ground-truth check of an executed plan: the collision that ends the run (with its
    /// event), and the events of contacts the contact policy ignores.
    fn contact(
        &self,
        plan: &StepPlan,
        step: u32,
    ) -> (Option<(CollisionMsg, EventMsg)>, Vec<EventMsg>) {
        let policy = self.setup.model.contacts;
        let counts = |t: f64, i: usize| match policy {
            ContactPolicy::All => true,
            ContactPolicy::Paper => {
                let c = self.classify(plan, t, i);
                c.robot_moving && !c.from_behind
            }
        };
        let mut ignored = Vec::new();
        let hit = avoid::first_contact(
            plan,
            self.traj,
            self.setup.robot.radius_m,
            counts,
            &mut ignored,
        );
        let event = |c: &CollisionMsg, kind: EventKind| {
            let what = if kind == EventKind::Collision {
                "collision"
            } else {
                "contact ignored by the paper's contact policy"
            };
            EventMsg {
                kind,
                step,
                t: c.t,
                x: c.x,
                y: c.y,
                obstacle: Some(c.obstacle),
                detail: format!(
                    "{what}: obstacle {} at t = {:.3} s, contact {:.0} deg {} of the heading ({}), robot {}",
                    c.obstacle,
                    c.t,
                    c.contact_angle_deg.abs(),
                    if c.contact_angle_deg < 0.0 { "left" } else { "right" },
                    if c.from_behind { "from behind" } else { "frontal" },
                    if c.robot_moving { "moving" } else { "stationary" }
                ),
            }
        };
        let hit = hit.map(|(t, i)| {
            let c = self.classify(plan, t, i);
            let e = event(&c, EventKind::Collision);
            (c, e)
        });
        let end = hit.as_ref().map(|h| h.0.t).unwrap_or(f64::INFINITY);
        let mut ignored: Vec<EventMsg> = ignored
            .into_iter()
            .filter(|(t, _)| *t < end)
            .map(|(t, i)| event(&self.classify(plan, t, i), EventKind::IgnoredContact))
            .collect();
        ignored.sort_by(|a, b| a.t.total_cmp(&b.t));
        (hit, ignored)
    }

    /// The step for a direction: the final approach when the direction aims at G and G is
    /// within reach this step, else a normal step.
    fn make_plan(
        &self,
        state: &RobotState,
        t: f64,
        heading: f64,
        accel: f64,
        goal: Vec2,
    ) -> StepPlan {
        let (robot, model) = (&self.setup.robot, &self.setup.model);
        let req = StepRequest {
            t0: t,
            heading_rad: heading,
            accel_mps2: accel,
            stop_at: None,
        };
        let plan = plan_step(state, &req, robot, model);
        let aims = wrap_pi(heading - bearing(goal - state.pos)).abs()
            < model.turn_threshold_deg.to_radians();
        if !aims {
            return plan;
        }
        let v_k = robot.cruise_speed(accel);
        let reach = plan.length() + v_k * v_k / (2.0 * accel.max(1e-9));
        if (goal - state.pos).norm() <= reach {
            plan_step(
                state,
                &StepRequest {
                    stop_at: Some(goal),
                    ..req
                },
                robot,
                model,
            )
        } else {
            plan
        }
    }

    /// The avoidance scheme: the smallest correction (in steps, either side) that is free of
    /// predicted conflicts with the checked obstacles, keeps the robot in the field and is
    /// feasible. Returns the choice and the conflicts of the uncorrected direction.
    #[allow(clippy::too_many_arguments)]
    fn avoid(
        &self,
        state: &RobotState,
        t: f64,
        heading: f64,
        accel: f64,
        goal: Vec2,
        snapshot: &[ObstacleSnapshot],
        checked: &[usize],
        msg: &mut AvoidanceMsg,
    ) -> (Option<Choice>, Vec<usize>) {
        let (robot, model) = (&self.setup.robot, &self.setup.model);
        let margin = model.avoidance_clearance_m;
        let evaluate = |corr: f64| {
            let h = apply_deviation(heading, corr);
            let plan = self.make_plan(state, t, h, accel, goal);
            let samples = plan.samples(model.prediction_sample_secs);
            let mut conflicts = Vec::new();
            let mut min_clear = f64::INFINITY;
            // Exact clearances only where they can matter: an obstacle whose lower bound
            // exceeds both the margin and the running minimum can neither conflict nor
            // lower the minimum, so skipping it leaves every result bit-identical. The
            // obstacle of the smallest bound goes first to set the minimum early.
            let (reach, horizon) = (plan.length(), plan.duration());
            let start = state.pos;
            let bounds: Vec<f64> = checked
                .iter()
                .map(|&i| {
                    avoid::clearance_lower_bound(
                        start,
                        reach,
                        horizon,
                        &snapshot[i],
                        robot.radius_m,
                    ) - avoid::BOUND_SLACK_M
                })
                .collect();
            let first = (0..checked.len()).min_by(|&a, &b| bounds[a].total_cmp(&bounds[b]));
            let exact = |i: usize| {
                avoid::predicted_clearance(&plan, &samples, &snapshot[i], robot.radius_m)
            };
            let first_clear = first.map(|k| exact(checked[k]));
            if let Some(c) = first_clear {
                min_clear = c;
            }
            for (k, &i) in checked.iter().enumerate() {
                let c = if Some(k) == first {
                    first_clear.unwrap_or(f64::INFINITY)
                } else if bounds[k] > min_clear && bounds[k] >= margin {
                    continue;
                } else {
                    exact(i)
                };
                min_clear = min_clear.min(c);
                if c < margin {
                    conflicts.push(i);
                }
            }
            (plan, conflicts, min_clear)
        };
        let (plan0, conflicts0, clear0) = evaluate(0.0);
        if conflicts0.is_empty() && plan0.inside_field() {
            return (
                Some(Choice {
                    correction_deg: 0.0,
                    plan: plan0,
                    min_clearance: clear0,
                }),
                conflicts0,
            );
        }
        msg.blocked.push(BlockedDirection {
            correction_deg: 0.0,
            obstacles: conflicts0.iter().map(|&i| snapshot[i].id).collect(),
            field: !plan0.inside_field(),
            infeasible: false,
        });
        let n = (model.avoidance_max_deg / model.avoidance_step_deg).floor() as usize;
        for k in 1..=n {
            let mag = k as f64 * model.avoidance_step_deg;
            let mut pair: Vec<(f64, StepPlan, Vec<usize>, f64)> = [-mag, mag]
                .into_iter()
                .map(|c| {
                    let (p, cf, mc) = evaluate(c);
                    (c, p, cf, mc)
                })
                .collect();
            // At equal magnitude, prefer the side with the larger predicted clearance.
            pair.sort_by(|a, b| {
                b.3.partial_cmp(&a.3)
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal))
            });
            for (c, p, cf, mc) in pair {
                let ok = cf.is_empty() && p.inside_field() && p.kinematically_feasible();
                if ok {
                    return (
                        Some(Choice {
                            correction_deg: c,
                            plan: p,
                            min_clearance: mc,
                        }),
                        conflicts0,
                    );
                }
                msg.blocked.push(BlockedDirection {
                    correction_deg: c,
                    obstacles: cf.iter().map(|&i| snapshot[i].id).collect(),
                    field: !p.inside_field(),
                    infeasible: !p.kinematically_feasible(),
                });
            }
        }
        (None, conflicts0)
    }
}

#[cfg(test)]
mod tests;
