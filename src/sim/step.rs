//! One time step around its decision: the alignment that starts a run, the decision's CPU
//! timing, the bookkeeping of the run's state, the move (verified against the obstacles'
//! true motion), the goal and deadlock checks, and the run's end with its summary.

use std::time::Instant;

use crate::frame::*;
use crate::math::Vec2;
use crate::robot::{alignment, Phase, RobotState, StepPlan};

use super::stages::{obstacles_msg, Sensed};
use super::{Decision, Event, RunResult, RunState, Sim, StepStat};

impl RunState {
    /// The state of a run that starts, after its alignment, with `robot` at `t`.
    fn start(robot: RobotState, t: f64) -> Self {
        RunState {
            robot,
            t,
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
        }
    }

    /// Books a step's decision: its CPU time, its facts for training and a stall.
    #[inline]
    fn book(&mut self, d: &Decision<'_>, cpu_ns: u64) {
        let (planned, executed) = (d.planned, d.executed);
        self.cpu.push(cpu_ns);
        self.stats.push(StepStat {
            step: self.step,
            observation: d.sensed.observation,
            outputs: (planned.source == DecisionSource::Planner)
                .then_some((planned.deviation_deg, planned.accel_mps2)),
            infeasible: executed.kind == StepKind::StallInfeasible,
            conflict_with_critical: d.avoided.conflict_with_critical,
            stalled: executed.stalled(),
        });
        self.stalls += u32::from(executed.stalled());
    }

    /// The run ends in contact `c` during `plan`: the path up to it and the robot's state
    /// there (so that the final `/robot/state` is the robot's at the contact).
    fn end_in_contact(&mut self, plan: &StepPlan, c: CollisionMsg) {
        let (pos, heading_rad, speed_mps) = plan.at(c.t);
        self.path += plan
            .segments
            .iter()
            .filter(|s| s.t0 < c.t)
            .map(|s| {
                let mut s2 = *s;
                s2.duration = (c.t - s.t0).min(s.duration);
                s2.length()
            })
            .sum::<f64>();
        self.robot = RobotState {
            pos,
            heading_rad,
            speed_mps,
        };
        self.t = c.t;
        self.collision = Some(c);
        self.outcome = Some(Outcome::Collision);
    }
}

impl Sim<'_> {
    /// The alignment: rotate in place toward G.
    pub(super) fn align<S: FrameSink>(&self, sink: &mut S) -> Result<RunState, S::Error> {
        let model = &self.setup.model;
        let start = RobotState {
            pos: Vec2::new(model.start[0], model.start[1]),
            heading_rad: model.initial_heading_rad,
            speed_mps: 0.0,
        };
        let align = alignment(&start, self.goal, &self.setup.robot);
        let mut st = RunState::start(align.end_state(), align.t_end());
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

    /// One time step, in the order of the module `sim`'s documentation.
    pub(super) fn step<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        at_consultation: &mut impl FnMut(&RunState),
    ) -> Result<(), S::Error> {
        let (step, t, robot) = (st.step, st.t, st.robot);
        // The decision's CPU time: sensing with the critical-obstacle search, the planner,
        // the avoidance and the step's plan with its checks, as the robot makes it. A
        // recorded run times the unrecorded decision (the same, bit for bit) and then makes
        // it again with its trace, so that the recorder's bookkeeping is not counted; and it
        // makes it once untimed before, so that the time is not that of caches the
        // recorder's encoding and compression emptied since the last step (the robot does
        // nothing else between its decisions).
        if !self.setup.cpu_timing {
            return self.decide(step, t, &robot, |d| {
                self.after_decision(sink, st, at_consultation, d, 0)
            });
        }
        if self.mode.is_recorded() {
            let quiet = Sim {
                mode: super::RunMode::Unrecorded,
                ..*self
            };
            quiet.decide(step, t, &robot, |_| ());
            let started = Instant::now();
            let cpu_ns = quiet.decide(step, t, &robot, |_| started.elapsed().as_nanos() as u64);
            self.decide(step, t, &robot, |d| {
                self.after_decision(sink, st, at_consultation, d, cpu_ns)
            })
        } else {
            let started = Instant::now();
            self.decide(step, t, &robot, |d| {
                let cpu_ns = started.elapsed().as_nanos() as u64;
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
        let Decision {
            sensed, executed, ..
        } = decision;
        if sensed.observation.is_some() {
            // Deciding changes nothing: `st` is still the state before the step.
            at_consultation(st);
        }
        if self.mode.is_recorded() {
            sink.emit(Frame::Obstacles(obstacles_msg(
                st.step,
                st.t,
                &sensed.snapshot,
            )))?;
        }
        st.book(&decision, cpu_ns);
        self.emit(sink, &decision, cpu_ns)?;
        self.move_robot(sink, st, sensed, &executed.plan)
    }

    /// Move: the executed motion `plan`, verified against the obstacles' true motion; the
    /// run ends in a contact that counts or at G, else the step's progress toward G counts
    /// toward a deadlock.
    fn move_robot<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        sensed: &Sensed,
        plan: &StepPlan,
    ) -> Result<(), S::Error> {
        let model = &self.setup.model;
        let step = st.step;
        st.steps_done = step + 1;
        let contacts = self.verify(plan);
        self.emit_motion(sink, st, plan, step, &contacts)?;
        if let Some(c) = contacts.hit {
            st.end_in_contact(plan, c);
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
    pub(super) fn finish<S: FrameSink>(
        &self,
        sink: &mut S,
        st: RunState,
    ) -> Result<RunResult, S::Error> {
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
        if self.mode.is_recorded() {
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
        if self.mode.is_recorded() {
            sink.emit(Frame::Summary(summary.clone()))?;
        }
        Ok(RunResult {
            summary,
            steps: st.stats,
        })
    }
}
