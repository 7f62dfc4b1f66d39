//! One run of one approach on one scenario: the decision loop of the paper's Fig. 8, one
//! time step a pipeline of named stages (`stages`: sense -> plan -> avoid -> execute ->
//! verify -> emit), the ground-truth collision check, events (as data, put into words by
//! `crate::words`) and the outcome. Emits every frame into a [`FrameSink`].

pub mod avoid;
pub mod contact;
pub mod critical;
#[cfg(test)]
mod fixtures;
mod proof;
pub mod stages;
pub mod tangent;

use std::time::Instant;

use crate::control::{Approach, Controller, Observation};
use crate::frame::*;
use crate::math::Vec2;
use crate::params::{ModelParams, RobotParams};
use crate::robot::{alignment, Phase, RobotState, StepPlan};
use crate::world::{ObstacleSnapshot, ObstacleTrajectory, Scenario};
use stages::{Avoided, Contacts, Executed, Planned, Sensed};

/// Everything that defines a run.
#[derive(Debug, Clone)]
pub struct RunSetup {
    pub approach: Approach,
    pub controller: Controller,
    pub kb_id: Option<String>,
    pub kb_digest: Option<String>,
    /// Options of the knowledge base's training this run differs from.
    pub kb_mismatch: Vec<String>,
    /// The knowledge base's fitness.
    pub kb_fitness: Option<String>,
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
            kb_mismatch: Vec::new(),
            kb_fitness: None,
            scenario,
            robot: RobotParams::default(),
            model: ModelParams::default(),
            cpu_timing: true,
        }
    }

    /// A run of a non-learning approach (default, flc, potential-field) under `model` and
    /// `robot`.
    pub fn builtin(
        approach: Approach,
        scenario: Scenario,
        robot: RobotParams,
        model: ModelParams,
    ) -> Result<Self, crate::control::BuiltinError> {
        let controller = Controller::builtin(approach, &robot, &model)?;
        let mut s = RunSetup::new(approach, controller, scenario);
        s.model = model;
        s.robot = robot;
        Ok(s)
    }

    /// Obstacle trajectory long enough for any run of this setup.
    pub fn trajectory(&self) -> ObstacleTrajectory {
        let (field, substep, horizon) = self.trajectory_params();
        ObstacleTrajectory::new(&self.scenario, field, substep, horizon)
    }

    /// What [`RunSetup::trajectory`] depends on besides the scenario: the field side, the
    /// sub-step and the horizon (long enough for any run of this setup), s.
    pub fn trajectory_params(&self) -> (f64, f64, f64) {
        let horizon = self.model.time_limit(&self.robot) + self.robot.dt_secs;
        (self.model.field_m, self.model.substep_secs, horizon)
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
            kb_mismatch: self.kb_mismatch.clone(),
            kb_fitness: self.kb_fitness.clone(),
            seed: self.scenario.seed,
            obstacles: self.scenario.obstacles.len(),
            avoidance: self.model.avoidance,
            prediction: self.model.prediction,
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
    Sim::new(setup, traj, record).run(sink, None, &mut |_| {})
}

/// A run paused at the start of a step, before its sensing: everything a run carries from
/// one step to the next. Resuming it under a controller gives, bit for bit, the run of that
/// controller from the start, provided the controller answers as the paused run's did at
/// every consultation before the step (training's decision trees see to that).
#[derive(Debug, Clone)]
pub struct Checkpoint(RunState);

/// A run paused before a step whose planner is consulted, as [`run_unrecorded`] hands it
/// out: [`Paused::checkpoint`] copies it, for those who want to resume from there.
pub struct Paused<'a>(&'a RunState);

impl Paused<'_> {
    /// A copy of the paused run to resume from.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint(self.0.clone())
    }
}

/// An unrecorded run from `from` (None: from the start) to its end, showing
/// `at_consultation` the run paused before every step whose planner is consulted (the steps
/// with a critical obstacle, the first from `from` on included). `traj` is the scenario's
/// trajectory. The result is that of [`run`] unrecorded from the start.
pub fn run_unrecorded(
    setup: &RunSetup,
    traj: &ObstacleTrajectory,
    from: Option<&Checkpoint>,
    at_consultation: impl FnMut(Paused<'_>),
) -> RunResult {
    run_unrecorded_with(setup, &setup.controller, traj, from, at_consultation)
}

/// [`run_unrecorded`] with `controller` deciding instead of the setup's own (whose
/// controller is then not used).
pub fn run_unrecorded_with(
    setup: &RunSetup,
    controller: &Controller,
    traj: &ObstacleTrajectory,
    from: Option<&Checkpoint>,
    mut at_consultation: impl FnMut(Paused<'_>),
) -> RunResult {
    let mut hook = |st: &RunState| at_consultation(Paused(st));
    let sim = Sim {
        controller,
        ..Sim::new(setup, traj, false)
    };
    match sim.run(&mut NullSink, from.map(|c| c.0.clone()), &mut hook) {
        Ok(r) => r,
        Err(never) => match never {},
    }
}

/// One run in progress: the setup, the obstacles' motion and the search parameters.
pub(crate) struct Sim<'a> {
    setup: &'a RunSetup,
    /// The controller that decides (the setup's, or one lent to the run: training's
    /// candidates are not copied into a setup of their own for every run).
    controller: &'a Controller,
    traj: &'a ObstacleTrajectory,
    record: bool,
    goal: Vec2,
    search: critical::SearchParams,
}

/// An event of the run, as data (its sentence is rendered only when it is recorded).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub step: u32,
    pub t: f64,
    pub pos: Vec2,
    pub obstacle: Option<u32>,
    pub data: EventData,
}

impl Event {
    /// The recorded `/events` message.
    pub fn to_msg(&self) -> EventMsg {
        EventMsg {
            kind: self.data.kind(),
            step: self.step,
            t: self.t,
            x: self.pos.x,
            y: self.pos.y,
            obstacle: self.obstacle,
            detail: crate::words::event_detail(&self.data),
        }
    }

    /// The event of a contact (at the contact point).
    fn contact(step: u32, c: &CollisionMsg, ignored: bool) -> Self {
        Event {
            step,
            t: c.t,
            pos: Vec2::new(c.x, c.y),
            obstacle: Some(c.obstacle),
            data: EventData::Contact {
                contact: c.clone(),
                ignored,
            },
        }
    }
}

/// The mutable state of a run between two steps.
#[derive(Debug, Clone)]
struct RunState {
    robot: RobotState,
    t: f64,
    step: u32,
    stats: Vec<StepStat>,
    cpu: Vec<u64>,
    path: f64,
    stalls: u32,
    deadlocks: u32,
    /// The current streak of low-progress steps: (step, critical obstacle).
    low_progress: Vec<(u32, Option<u32>)>,
    outcome: Option<Outcome>,
    collision: Option<CollisionMsg>,
    steps_done: u32,
    ignored_contacts: u32,
}

/// A step's decision, the stages' outputs by reference ([`Sim::decide`]).
#[derive(Clone, Copy)]
struct Decision<'d> {
    sensed: &'d Sensed,
    planned: &'d Planned,
    avoided: &'d Avoided<'d>,
    executed: &'d Executed<'d>,
}

impl<'a> Sim<'a> {
    fn new(setup: &'a RunSetup, traj: &'a ObstacleTrajectory, record: bool) -> Self {
        let (robot, model) = (&setup.robot, &setup.model);
        Self {
            setup,
            controller: &setup.controller,
            traj,
            record,
            goal: Vec2::new(model.goal[0], model.goal[1]),
            search: critical::SearchParams {
                extended_radius_m: model.extended_radius(robot),
                cone_half_angle_deg: model.cone_half_angle_deg,
                robot_radius_m: robot.radius_m,
            },
        }
    }

    /// The run from `from` (None: from the start, with its configuration and alignment),
    /// `at_consultation` seeing the state before every step whose planner is consulted.
    fn run<S: FrameSink>(
        &self,
        sink: &mut S,
        from: Option<RunState>,
        at_consultation: &mut impl FnMut(&RunState),
    ) -> Result<RunResult, S::Error> {
        let model = &self.setup.model;
        let mut st = match from {
            Some(st) => st,
            None => {
                if self.record {
                    sink.emit(Frame::Config(Box::new(self.setup.config())))?;
                }
                self.align(sink)?
            }
        };
        while st.outcome.is_none() && st.step < model.max_steps {
            self.step(sink, &mut st, at_consultation)?;
        }
        self.finish(sink, st)
    }

    /// The alignment: rotate in place toward G.
    fn align<S: FrameSink>(&self, sink: &mut S) -> Result<RunState, S::Error> {
        let model = &self.setup.model;
        let start = RobotState {
            pos: Vec2::new(model.start[0], model.start[1]),
            heading_rad: model.initial_heading_rad,
            speed_mps: 0.0,
        };
        let align = alignment(&start, self.goal, &self.setup.robot);
        let mut st = RunState {
            robot: align.end_state(),
            t: align.t_end(),
            step: 0,
            stats: Vec::new(),
            cpu: Vec::new(),
            path: 0.0,
            stalls: 0,
            deadlocks: 0,
            low_progress: Vec::new(),
            outcome: None,
            collision: None,
            steps_done: 0,
            ignored_contacts: 0,
        };
        let contacts = self.verify(&align);
        self.emit_motion(sink, &mut st, &align, 0, &contacts)?;
        if let Some(c) = contacts.hit {
            st.t = c.t;
            st.collision = Some(c);
            st.outcome = Some(Outcome::Collision);
        }
        Ok(st)
    }

    /// The decision of a step (sense -> plan -> avoid -> execute) from the robot's state at
    /// `t`, handed to `then` where it was made: the stages' outputs (kilobytes of plans) are
    /// not moved about.
    fn decide<R>(
        &self,
        step: u32,
        t: f64,
        robot: &RobotState,
        then: impl FnOnce(Decision<'_>) -> R,
    ) -> R {
        let sensed = self.sense(step, t, robot);
        let planned = self.plan(&sensed);
        let base = self.base_plan(&sensed, &planned);
        let avoided = self.avoid(&sensed, &planned, &base);
        let executed = self.execute(&sensed, &planned, &avoided);
        then(Decision {
            sensed: &sensed,
            planned: &planned,
            avoided: &avoided,
            executed: &executed,
        })
    }

    /// One time step: sense -> plan -> avoid -> execute -> emit -> verify -> move.
    fn step<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        at_consultation: &mut impl FnMut(&RunState),
    ) -> Result<(), S::Error> {
        let (step, t, robot) = (st.step, st.t, st.robot);
        // The decision's CPU time: sensing with the critical-obstacle search, the planner,
        // the avoidance and the step's plan with its checks, as the robot makes it. A
        // recorded run times the unrecorded decision (the same, bit for bit) and then makes
        // it again with its trace, so that the recorder's bookkeeping is not counted.
        if !self.setup.cpu_timing {
            return self.decide(step, t, &robot, |d| {
                self.after_decision(sink, st, at_consultation, d, 0)
            });
        }
        let started = Instant::now();
        let elapsed = || started.elapsed().as_nanos() as u64;
        if self.record {
            let quiet = Sim {
                record: false,
                ..*self
            };
            let cpu_ns = quiet.decide(step, t, &robot, |_| elapsed());
            self.decide(step, t, &robot, |d| {
                self.after_decision(sink, st, at_consultation, d, cpu_ns)
            })
        } else {
            self.decide(step, t, &robot, |d| {
                let cpu_ns = elapsed();
                self.after_decision(sink, st, at_consultation, d, cpu_ns)
            })
        }
    }

    /// The rest of a step once decided: emit -> verify -> move.
    fn after_decision<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        at_consultation: &mut impl FnMut(&RunState),
        decision: Decision<'_>,
        cpu_ns: u64,
    ) -> Result<(), S::Error> {
        let model = &self.setup.model;
        let step = st.step;
        let Decision {
            sensed,
            planned,
            avoided,
            executed,
        } = decision;
        if sensed.observation.is_some() {
            // Deciding changes nothing: `st` is still the state before the step.
            at_consultation(st);
        }
        if self.record {
            sink.emit(Frame::Obstacles(obstacles_msg(
                step,
                st.t,
                &sensed.snapshot,
            )))?;
        }
        st.cpu.push(cpu_ns);
        st.stats.push(StepStat {
            step,
            observation: sensed.observation,
            outputs: (planned.source == DecisionSource::Planner)
                .then_some((planned.deviation_deg, planned.accel_mps2)),
            infeasible: executed.kind == StepKind::StallInfeasible,
            conflict_with_critical: avoided.conflict_with_critical,
            stalled: executed.stalled(),
        });
        st.stalls += u32::from(executed.stalled());
        self.emit(sink, sensed, planned, avoided, executed, cpu_ns)?;
        // Move.
        st.steps_done = step + 1;
        let plan = &executed.plan;
        let contacts = self.verify(plan);
        self.emit_motion(sink, st, plan, step, &contacts)?;
        if let Some(c) = contacts.hit {
            let (pos, heading_rad, speed_mps) = plan.at(c.t);
            st.path += plan
                .segments
                .iter()
                .filter(|s| s.t0 < c.t)
                .map(|s| {
                    let mut s2 = *s;
                    s2.duration = (c.t - s.t0).min(s.duration);
                    s2.length()
                })
                .sum::<f64>();
            // The state at contact, so that the final `/robot/state` is the robot's there.
            st.robot = RobotState {
                pos,
                heading_rad,
                speed_mps,
            };
            st.t = c.t;
            st.collision = Some(c);
            st.outcome = Some(Outcome::Collision);
            return Ok(());
        }
        st.path += plan.length();
        let next = plan.end_state();
        let progress = sensed.distance_to_goal_m - (self.goal - next.pos).norm();
        st.robot = next;
        st.t = plan.t_end();
        if plan.final_approach
            && (self.goal - st.robot.pos).norm() <= model.goal_tolerance_m
            && st.robot.speed_mps < 1e-6
        {
            let e = Event {
                step,
                t: st.t,
                pos: st.robot.pos,
                obstacle: None,
                data: EventData::GoalReached {
                    t: st.t,
                    steps: step + 1,
                },
            };
            self.emit_event(sink, &e)?;
            st.outcome = Some(Outcome::Reached);
            return Ok(());
        }
        self.track_progress(sink, st, progress, sensed.critical_id())?;
        st.step += 1;
        Ok(())
    }

    /// Deadlock detection: `deadlock_steps` consecutive steps with too little progress.
    fn track_progress<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        progress: f64,
        critical: Option<u32>,
    ) -> Result<(), S::Error> {
        let model = &self.setup.model;
        if progress >= model.deadlock_progress_m {
            st.low_progress.clear();
            return Ok(());
        }
        st.low_progress.push((st.step, critical));
        if st.low_progress.len() == model.deadlock_steps as usize {
            st.deadlocks += 1;
            let crits: Vec<Option<u32>> = st.low_progress.iter().map(|l| l.1).collect();
            let e = Event {
                step: st.step,
                t: st.t,
                pos: st.robot.pos,
                obstacle: crits.iter().flatten().next().copied(),
                data: EventData::Deadlock {
                    steps: model.deadlock_steps,
                    first_step: st.low_progress[0].0,
                    last_step: st.step,
                    progress_m: model.deadlock_progress_m,
                    critical: crits,
                },
            };
            self.emit_event(sink, &e)?;
        }
        Ok(())
    }

    /// The end of the run: the timeout event, the final state and the summary.
    fn finish<S: FrameSink>(&self, sink: &mut S, st: RunState) -> Result<RunResult, S::Error> {
        let model = &self.setup.model;
        let outcome = st.outcome.unwrap_or(Outcome::Timeout);
        let remaining_m = (self.goal - st.robot.pos).norm();
        if outcome == Outcome::Timeout {
            let e = Event {
                step: st.steps_done.saturating_sub(1),
                t: st.t,
                pos: st.robot.pos,
                obstacle: None,
                data: EventData::Timeout {
                    max_steps: model.max_steps,
                    remaining_m,
                },
            };
            self.emit_event(sink, &e)?;
        }
        if self.record {
            sink.emit(Frame::RobotState(RobotStateMsg {
                step: st.steps_done.saturating_sub(1),
                t: st.t,
                x: st.robot.pos.x,
                y: st.robot.pos.y,
                theta: st.robot.heading_rad,
                speed: if outcome == Outcome::Reached {
                    0.0
                } else {
                    st.robot.speed_mps
                },
                accel: 0.0,
                turn_rate: 0.0,
                phase: Phase::Stopped,
            }))?;
        }
        let cpu = &st.cpu;
        let summary = SummaryMsg {
            outcome,
            travel_time_s: st.t,
            steps: st.steps_done,
            stalls: st.stalls,
            deadlocks: st.deadlocks,
            collisions: u32::from(st.collision.is_some()),
            ignored_contacts: st.ignored_contacts,
            collision: st.collision,
            path_length_m: st.path,
            final_x: st.robot.pos.x,
            final_y: st.robot.pos.y,
            distance_to_goal_m: remaining_m,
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
            steps: st.stats,
        })
    }

    fn emit_event<S: FrameSink>(&self, sink: &mut S, e: &Event) -> Result<(), S::Error> {
        if self.record {
            sink.emit(Frame::Event(e.to_msg()))?;
        }
        Ok(())
    }

    /// Emits a motion: the state at the start of every segment (that starts before the
    /// contact that ends the run, if any), the ignored contacts and the collision.
    fn emit_motion<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        plan: &StepPlan,
        step: u32,
        contacts: &Contacts,
    ) -> Result<(), S::Error> {
        st.ignored_contacts += contacts.ignored.len() as u32;
        if !self.record {
            return Ok(());
        }
        let until = contacts.hit.as_ref().map(|h| h.t);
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
        for c in &contacts.ignored {
            self.emit_event(sink, &Event::contact(step, c, true))?;
        }
        if let Some(c) = &contacts.hit {
            self.emit_event(sink, &Event::contact(step, c, false))?;
        }
        Ok(())
    }
}

/// The `/world/obstacles` message of a snapshot.
fn obstacles_msg(step: u32, t: f64, snapshot: &[ObstacleSnapshot]) -> ObstaclesMsg {
    ObstaclesMsg {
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
    }
}

#[cfg(test)]
mod tests;
