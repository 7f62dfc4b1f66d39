//! One run of one approach on one scenario: the decision loop of the paper's Fig. 8, the
//! ground-truth collision check, events (as data, put into words by `crate::event_text`) and the
//! outcome. Emits every frame into a [`FrameSink`].
//!
//! One time step, in this order (the one place it is written; `step` runs it, `stages`
//! holds the stages):
//!
//! 1. decide: sense (obstacles, candidates, critical obstacle) -> plan (the approach's
//!    planner, with its trace) -> avoid (prediction and correction) -> execute (the step
//!    that will run, its constraint checks and events); nothing of the run changes here;
//! 2. emit: the obstacles as sensed, then the decision, its constraint checks and events;
//! 3. move: verify (the executed motion against the obstacles' true motion), emit the
//!    motion, then the run ends in a contact that counts or at G, or the step's progress
//!    counts toward a deadlock and the next step starts.

pub mod avoidance;
mod clearance;
pub mod contact;
pub mod critical;
#[cfg(test)]
mod fixtures;
mod proof;
pub mod stages;
mod step;
pub mod tangent;

use crate::control::{Approach, Controller, Observation};
use crate::frame::*;
use crate::math::Vec2;
use crate::params::{ModelParams, RobotParams};
use crate::robot::RobotState;
use crate::world::{ObstacleTrajectory, Scenario};
use stages::{Avoided, Executed, Planned, Sensed};

/// Everything that defines a run.
#[derive(Debug, Clone)]
pub struct RunSetup {
    pub approach: Approach,
    pub controller: Controller,
    /// The knowledge base of a learned approach's controller.
    pub kb: Option<KbIdentity>,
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
            kb: None,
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
            kb_id: self.kb.as_ref().map(|k| k.id.clone()),
            kb_digest: self.kb.as_ref().map(|k| k.digest.clone()),
            kb_mismatch: self
                .kb
                .as_ref()
                .map(|k| k.mismatch.clone())
                .unwrap_or_default(),
            kb_fitness: self.kb.as_ref().map(|k| k.fitness.clone()),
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

pub use crate::params::RunMode;

/// Runs the simulation, emitting frames into `sink` when `mode` is [`RunMode::Recorded`].
/// `traj` may be a precomputed trajectory of the same scenario (training reuses one per
/// scenario).
pub fn run<S: FrameSink>(
    setup: &RunSetup,
    traj: Option<&ObstacleTrajectory>,
    sink: &mut S,
    mode: RunMode,
) -> Result<RunResult, S::Error> {
    let owned;
    let traj = match traj {
        Some(t) => t,
        None => {
            owned = setup.trajectory();
            &owned
        }
    };
    Sim::new(setup, traj, mode).run(sink, None, &mut |_| {})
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
        ..Sim::new(setup, traj, RunMode::Unrecorded)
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
    /// Whether the run is recorded.
    mode: RunMode,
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
            detail: crate::event_text::event_detail(&self.data),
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

/// Steps a run makes room for in its per-step vectors when it starts or resumes (the
/// default run has 20; a longer one grows them as it goes).
const RESERVED_STEPS: usize = 64;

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
    fn new(setup: &'a RunSetup, traj: &'a ObstacleTrajectory, mode: RunMode) -> Self {
        let (robot, model) = (&setup.robot, &setup.model);
        Self {
            setup,
            controller: &setup.controller,
            traj,
            mode,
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
                if self.mode.is_recorded() {
                    sink.emit(Frame::Config(Box::new(self.setup.config())))?;
                }
                self.align(sink)?
            }
        };
        // A resumed state's vectors were copied at their length: room for the rest of the
        // run (at most [`RESERVED_STEPS`]) spares them growing step by step.
        let room = (model.max_steps.saturating_sub(st.step) as usize).min(RESERVED_STEPS);
        st.stats.reserve(room);
        st.cpu.reserve(room);
        while st.outcome.is_none() && st.step < model.max_steps {
            self.step(sink, &mut st, at_consultation)?;
        }
        self.finish(sink, st)
    }
}

#[cfg(test)]
mod tests;
