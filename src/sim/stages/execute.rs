//! Execute: the step that runs (the chosen direction, or standing still), the checks
//! recorded for it and the events of the decision.

use std::borrow::Cow;
use std::collections::BTreeSet;

use crate::frame::{DecisionSource, EventData, StepKind};
use crate::math::controller_angle_deg;
use crate::robot::StepPlan;
use crate::sim::{Event, Sim};

use super::{Avoided, Planned, Sensed};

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

impl Sensed {
    /// An event of the decision (at the decision point).
    #[inline]
    fn event(&self, obstacle: Option<u32>, data: EventData) -> Event {
        Event {
            step: self.step,
            t: self.t,
            pos: self.state.pos,
            obstacle,
            data,
        }
    }
}

impl Sim<'_> {
    /// Execute: the step that runs (the chosen direction, or standing still), the checks
    /// recorded for it and the events of the decision.
    pub(in crate::sim) fn execute<'p>(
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
        let events = if self.mode.is_recorded() {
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
        let mut events = Vec::new();
        if planned.source == DecisionSource::NoRuleFired {
            // No rule fires only on an observation: the default is never used.
            let (distance_m, angle_deg) = sensed
                .observation
                .as_ref()
                .map(|o| (o.distance_m, o.angle_deg))
                .unwrap_or_default();
            events.push(sensed.event(
                sensed.critical_id(),
                EventData::NoRuleFired {
                    distance_m,
                    angle_deg,
                },
            ));
        }
        match kind {
            StepKind::StallInfeasible => infeasible_events(sensed, planned, avoided, &mut events),
            StepKind::StallNoFreeDirection => {
                events.push(self.no_free_direction_event(sensed, planned, avoided));
            }
            _ => {}
        }
        if avoided.msg.correction_applied {
            events.push(sensed.event(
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

    /// The stall of a step without a free direction, blamed on the obstacles that blocked
    /// the tried directions (in id order; the critical one if none did).
    fn no_free_direction_event(
        &self,
        sensed: &Sensed,
        planned: &Planned,
        avoided: &Avoided,
    ) -> Event {
        let blocked = &avoided.msg.blocked;
        let ids: Vec<u32> = blocked
            .iter()
            .flat_map(|b| b.obstacles.iter().copied())
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let field = blocked.iter().any(|b| b.field);
        sensed.event(
            ids.first().copied().or(sensed.critical_id()),
            EventData::StallNoFreeDirection {
                max_correction_deg: self.setup.model.largest_correction_deg(),
                deviation_deg: planned.deviation_deg,
                blocked_by: ids,
                field,
            },
        )
    }
}

/// The events of an infeasible plan: the plan with its first violated check, and the stall.
fn infeasible_events(
    sensed: &Sensed,
    planned: &Planned,
    avoided: &Avoided,
    events: &mut Vec<Event>,
) {
    let crit_id = sensed.critical_id();
    let violation = avoided.base.first_violation().cloned();
    events.push(sensed.event(
        crit_id,
        EventData::InfeasiblePlan {
            deviation_deg: planned.deviation_deg,
            accel_mps2: planned.accel_mps2,
            violation: violation.clone(),
        },
    ));
    events.push(sensed.event(
        crit_id,
        EventData::StallInfeasible {
            constraint: violation.map(|c| c.name.into_owned()),
        },
    ));
}
