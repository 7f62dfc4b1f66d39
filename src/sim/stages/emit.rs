//! Emit: the frames of a step (the decision with its trace, its constraint checks, its
//! events, the obstacles and the robot's motion), only when the run is recorded.

use crate::frame::*;
use crate::math::controller_angle_deg;
use crate::robot::StepPlan;
use crate::sim::{Decision, Event, RunState, Sim};
use crate::world::ObstacleSnapshot;

use super::Contacts;

impl Sim<'_> {
    /// Emit: the decision, its constraint checks and its events.
    pub(in crate::sim) fn emit<S: FrameSink>(
        &self,
        sink: &mut S,
        decision: &Decision<'_>,
        cpu_time_ns: u64,
    ) -> Result<(), S::Error> {
        if !self.mode.is_recorded() {
            return Ok(());
        }
        let Decision {
            sensed,
            planned,
            avoided,
            executed,
        } = *decision;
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

    /// Emits an event (when recording).
    pub(in crate::sim) fn emit_event<S: FrameSink>(
        &self,
        sink: &mut S,
        e: &Event,
    ) -> Result<(), S::Error> {
        if self.mode.is_recorded() {
            sink.emit(Frame::Event(e.to_msg()))?;
        }
        Ok(())
    }

    /// Emits a motion: the state at the start of every segment (that starts before the
    /// contact that ends the run, if any), the ignored contacts and the collision.
    pub(in crate::sim) fn emit_motion<S: FrameSink>(
        &self,
        sink: &mut S,
        st: &mut RunState,
        plan: &StepPlan,
        step: u32,
        contacts: &Contacts,
    ) -> Result<(), S::Error> {
        st.ignored_contacts += contacts.ignored.len() as u32;
        if !self.mode.is_recorded() {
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
pub(in crate::sim) fn obstacles_msg(
    step: u32,
    t: f64,
    snapshot: &[ObstacleSnapshot],
) -> ObstaclesMsg {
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
