//! Avoid: the planned motion predicted against the obstacles and its direction corrected
//! under the model's avoidance scheme (the search of [`crate::sim::avoidance`], or the computed
//! tangent of [`crate::sim::tangent`]), then, for the paper's schemes, checked against every
//! sensed obstacle.

use std::borrow::Cow;

use smallvec::SmallVec;

use crate::frame::{AvoidanceMsg, BlockedDirection, PlannedStepMsg};
use crate::math::apply_deviation;
use crate::params::AvoidanceMode;
use crate::robot::StepPlan;
use crate::sim::avoidance::{self, Choice, Conflicts};
use crate::sim::{tangent, Sim};
use crate::world::ObstacleSnapshot;

use super::{Planned, Sensed};

/// Indices of sensed obstacles (inline: no allocation for up to 32).
type Indices = SmallVec<[usize; 32]>;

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

impl Sim<'_> {
    /// Avoid: predict the planned motion (`base`, [`Sim::base_plan`]) against the obstacles
    /// and correct its direction.
    pub(in crate::sim) fn avoid<'p>(
        &self,
        sensed: &Sensed,
        planned: &Planned,
        base: &'p StepPlan,
    ) -> Avoided<'p> {
        let scheme = self.setup.model.avoidance;
        let everyone: Indices = (0..sensed.snapshot.len()).collect();
        let checked: Indices = match scheme {
            AvoidanceMode::All => everyone.clone(),
            AvoidanceMode::Critical
            | AvoidanceMode::Single
            | AvoidanceMode::Tangent
            | AvoidanceMode::NoCorrection => sensed.selection.critical.into_iter().collect(),
        };
        let mut msg = AvoidanceMsg {
            checked: self.ids(sensed, &checked),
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
            planned: self
                .mode
                .is_recorded()
                .then(|| self.planned_step(sensed, base, &everyone)),
        };
        if !base.kinematically_feasible() {
            return Avoided {
                base,
                choice: None,
                msg,
                conflict_with_critical: false,
            };
        }
        let (mut choice, conflicts0) = self.correct(sensed, planned, base, &checked, &mut msg);
        let conflict_with_critical = sensed
            .selection
            .critical
            .is_some_and(|c| conflicts0.contains(&c));
        msg.conflicts = self.ids(sensed, &conflicts0);
        msg.conflict_found = !conflicts0.is_empty();
        if scheme.verifies_everyone() {
            // The paper's one correction (or none), checked against every sensed obstacle:
            // a conflict that remains stops the robot for the step.
            msg.verified = self.ids(sensed, &everyone);
            choice = self.verify_choice(sensed, choice, &everyone, &mut msg);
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

    /// The predicted conflicts of `plan` with the sensed obstacles `of` and the smallest
    /// clearance among them (exact only with `need_min`: [`avoidance::conflicts_of`]).
    #[inline]
    fn conflicts(
        &self,
        sensed: &Sensed,
        plan: &StepPlan,
        of: &[usize],
        need_min: bool,
    ) -> (Conflicts, f64) {
        avoidance::conflicts_of(
            plan,
            sensed.state.pos,
            &sensed.snapshot,
            of,
            self.setup.robot.radius_m,
            &self.setup.model,
            need_min,
        )
    }

    /// The uncorrected step's length and its conflicts with every sensed obstacle (only
    /// ever recorded: it decides nothing).
    fn planned_step(&self, sensed: &Sensed, base: &StepPlan, everyone: &[usize]) -> PlannedStepMsg {
        let (conflicts, _) = self.conflicts(sensed, base, everyone, false);
        PlannedStepMsg {
            length_m: base.length(),
            conflicts: self.ids(sensed, &conflicts),
        }
    }

    /// The ids of sensed obstacles `of`: the checked, conflicting and verified obstacles
    /// (and the blocked directions) are only ever recorded, so empty when not recording.
    #[inline]
    fn ids(&self, sensed: &Sensed, of: &[usize]) -> Vec<u32> {
        if self.mode.is_recorded() {
            of.iter().map(|&i| sensed.snapshot[i].id).collect()
        } else {
            Vec::new()
        }
    }

    /// The scheme's correction of the planned direction against the `checked` obstacles:
    /// the choice (None: no free direction) and the uncorrected direction's conflicts.
    #[inline]
    fn correct<'p>(
        &self,
        sensed: &Sensed,
        planned: &Planned,
        base: &'p StepPlan,
        checked: &[usize],
        msg: &mut AvoidanceMsg,
    ) -> (Option<Choice<'p>>, Conflicts) {
        let plan_for = |corr: f64| {
            let h = apply_deviation(planned.heading_rad, corr);
            if h.to_bits() == planned.heading_rad.to_bits() {
                // The uncorrected direction, bit for bit: its plan is the base plan.
                return Cow::Borrowed(base);
            }
            Cow::Owned(self.make_plan(&sensed.state, sensed.t, h, planned.accel_mps2))
        };
        if self.setup.model.avoidance == AvoidanceMode::Tangent {
            self.tangent(sensed, planned.heading_rad, base, checked, plan_for, msg)
        } else if self.setup.model.avoidance == AvoidanceMode::NoCorrection {
            self.uncorrected(sensed, base, checked, msg)
        } else {
            avoidance::Search {
                plan_for,
                start: sensed.state.pos,
                snapshot: &sensed.snapshot,
                checked,
                robot_radius: self.setup.robot.radius_m,
                model: &self.setup.model,
                mode: self.mode,
            }
            .run(msg)
        }
    }

    /// The chosen direction checked against `everyone` (every sensed obstacle): None when a
    /// conflict remains (listed in `msg`), else the choice with its clearance among them.
    #[inline]
    fn verify_choice<'p>(
        &self,
        sensed: &Sensed,
        choice: Option<Choice<'p>>,
        everyone: &[usize],
        msg: &mut AvoidanceMsg,
    ) -> Option<Choice<'p>> {
        let mut c = choice?;
        let (left, min_clear) = self.conflicts(sensed, &c.plan, everyone, self.mode.is_recorded());
        c.min_clearance = min_clear;
        if left.is_empty() {
            return Some(c);
        }
        msg.verify_conflicts = self.ids(sensed, &left);
        if self.mode.is_recorded() {
            msg.blocked.push(BlockedDirection {
                correction_deg: c.correction_deg,
                obstacles: msg.verify_conflicts.clone(),
                field: false,
                infeasible: false,
            });
        }
        None
    }

    /// Avoidance `none`: the planned direction as it is, if it clears the critical obstacle,
    /// keeps the robot in the field and is feasible; else no direction (the robot waits).
    fn uncorrected<'p>(
        &self,
        sensed: &Sensed,
        base: &'p StepPlan,
        checked: &[usize],
        msg: &mut AvoidanceMsg,
    ) -> (Option<Choice<'p>>, Conflicts) {
        let (conflicts0, clear0) = self.conflicts(sensed, base, checked, self.mode.is_recorded());
        if conflicts0.is_empty() && base.inside_field() {
            let choice = Choice {
                correction_deg: 0.0,
                plan: Cow::Borrowed(base),
                min_clearance: clear0,
            };
            return (Some(choice), conflicts0);
        }
        if self.mode.is_recorded() {
            msg.blocked.push(BlockedDirection {
                correction_deg: 0.0,
                obstacles: self.ids(sensed, &conflicts0),
                field: !base.inside_field(),
                infeasible: false,
            });
        }
        (None, conflicts0)
    }

    /// Avoidance `tangent` (docs/MODEL.md, Revision 3; `sim::tangent`): the uncorrected
    /// direction if it clears the critical obstacle, else the one computed correction; no
    /// other direction is planned. Returns the choice (None: the correction does not exist, leaves the field or
    /// is infeasible) and the uncorrected direction's conflicts with the critical obstacle.
    fn tangent<'p>(
        &self,
        sensed: &Sensed,
        heading: f64,
        base: &'p StepPlan,
        checked: &[usize],
        plan_for: impl Fn(f64) -> Cow<'p, StepPlan>,
        msg: &mut AvoidanceMsg,
    ) -> (Option<Choice<'p>>, Conflicts) {
        let conflicts =
            |plan: &StepPlan| self.conflicts(sensed, plan, checked, self.mode.is_recorded());
        let (conflicts0, clear0) = conflicts(base);
        let ok = |p: &StepPlan| p.inside_field() && p.kinematically_feasible();
        if conflicts0.is_empty() {
            let choice = ok(base).then(|| Choice {
                correction_deg: 0.0,
                plan: Cow::Borrowed(base),
                min_clearance: clear0,
            });
            return (choice, conflicts0);
        }
        if self.mode.is_recorded() {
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
        let Some((corr_deg, plan)) = self.tangent_correction(sensed, heading, o, base, plan_for)
        else {
            return (None, conflicts0);
        };
        let (left, clear) = conflicts(&plan);
        if !left.is_empty() || !ok(&plan) {
            if self.mode.is_recorded() {
                msg.blocked.push(BlockedDirection {
                    correction_deg: corr_deg,
                    obstacles: left.iter().map(|&i| sensed.snapshot[i].id).collect(),
                    field: !plan.inside_field(),
                    infeasible: !plan.kinematically_feasible(),
                });
            }
            return (None, conflicts0);
        }
        let choice = Choice {
            correction_deg: corr_deg,
            plan,
            min_clearance: clear,
        };
        (Some(choice), conflicts0)
    }

    /// The tangent correction against the critical obstacle `o` (deg, negative = left) and
    /// its plan, computed again from each corrected plan's straight part until it settles;
    /// None when it does not exist or exceeds the largest correction.
    #[inline]
    fn tangent_correction<'p>(
        &self,
        sensed: &Sensed,
        heading: f64,
        o: &ObstacleSnapshot,
        base: &'p StepPlan,
        plan_for: impl Fn(f64) -> Cow<'p, StepPlan>,
    ) -> Option<(f64, Cow<'p, StepPlan>)> {
        let (robot, model) = (&self.setup.robot, &self.setup.model);
        let r = o.radius + robot.radius_m + model.avoidance_clearance_m + tangent::TANGENT_SLACK_M;
        let max = model.avoidance_max_deg.to_radians();
        // Corrections in deg, negative = left (as the search's): a counter-clockwise rotation
        // of the heading by c rad is a correction of -c in degrees.
        let mut corr_deg = 0.0;
        let mut plan = Cow::Borrowed(base);
        for _ in 0..tangent::ITERATIONS {
            let (ts, ps, v) = tangent::straight_part(&plan)?;
            let h_now = apply_deviation(heading, corr_deg);
            let o_at = o.pos + o.vel * (ts - sensed.t);
            let c = tangent::correction(ps, v, h_now, o_at, o.vel, r, max)?;
            let next = corr_deg - c.to_degrees();
            if next.abs() > model.avoidance_max_deg {
                return None;
            }
            if (next - corr_deg).abs() < 1e-9 {
                break;
            }
            corr_deg = next;
            plan = plan_for(corr_deg);
        }
        Some((corr_deg, plan))
    }
}
