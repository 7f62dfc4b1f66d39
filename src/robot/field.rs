//! The field check of a step (docs/MODEL.md, Robot and constraints): the robot's clearance
//! to the hypothetical field's walls over its motion, exact or, where only whether it holds
//! is read, a bound.

use super::{ConstraintCheck, Segment, StepPlan, FIELD_CHECK};
use crate::math::Vec2;
use crate::params::{ModelParams, RobotParams};

/// What the field check of a plan records as its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldClearance {
    /// The smallest clearance to the field's walls over the step (as
    /// [`plan_step`](super::plan_step) records it).
    Exact,
    /// For a plan whose checks are read only for whether they hold (an unrecorded run): when
    /// a bound proves the robot inside the field over the whole step, that bound (a lower
    /// bound on the clearance, above 0) instead of the clearance itself. The check holds or
    /// fails as with [`FieldClearance::Exact`].
    LowerBound,
}

/// The field check (the robot's clearance to the hypothetical field's walls), its value as
/// `field` says.
pub(super) fn push_field_check(
    plan: &mut StepPlan,
    robot: &RobotParams,
    model: &ModelParams,
    field: FieldClearance,
) {
    let lo = model.field_margin_m + robot.radius_m;
    let hi = model.field_m - model.field_margin_m - robot.radius_m;
    // Every point of the motion lies within its length of the start, and the wall term is
    // 1-Lipschitz: the clearance is at least this.
    let bound = wall_distance(
        plan.segments.first().map_or(Vec2::zeros(), |s| s.p0),
        lo,
        hi,
    ) - plan.length()
        - FIELD_BOUND_SLACK_M;
    let clearance = if field == FieldClearance::LowerBound && bound > 0.0 {
        bound
    } else {
        field_clearance(plan, 0.5, lo, hi)
    };
    plan.checks
        .push(ConstraintCheck::lower(FIELD_CHECK, clearance, 0.0));
}

/// The smallest distance to the walls `lo`, `hi` (on both axes) over the points of
/// [`StepPlan::samples`]`(max_dt)`, bit for bit, reading on a straight segment whose speed
/// stays non-negative only its first and last sample: there the distance along the line
/// grows from one sample to the next (by about 0.1 mm at least, far above round-off),
/// each coordinate is a monotone function of it in floating point too (a product and a
/// sum with fixed operands), and so is each wall term, whose extremes are then at the ends.
fn field_clearance(plan: &StepPlan, max_dt: f64, lo: f64, hi: f64) -> f64 {
    let wall = |p: Vec2| wall_distance(p, lo, hi);
    let monotone = |s: &Segment| {
        s.turn_rate_rps == 0.0 && s.v0_mps >= 0.0 && s.v0_mps + s.accel_mps2 * s.duration >= 0.0
    };
    // The minimum does not depend on the order: the straight segments and the end first, so
    // that it is low when the others come.
    let mut best = plan
        .segments
        .last()
        .map_or(f64::INFINITY, |s| wall(s.end().0));
    for pass_monotone in [true, false] {
        for s in plan
            .segments
            .iter()
            .filter(|s| monotone(s) == pass_monotone)
        {
            let n = s.sample_count(max_dt);
            let at = |i: usize| wall(s.sample(i, n).1);
            if pass_monotone {
                best = best.min(at(0)).min(at(n - 1));
            } else if s.turn_rate_rps == 0.0
                || wall(s.p0) - s.length() - FIELD_BOUND_SLACK_M <= best
            {
                // Otherwise (an arc, or a rotation in place) none of its samples can lower
                // the minimum: each lies within the arc's length of its start, and the wall
                // term is 1-Lipschitz.
                for i in 0..n {
                    best = best.min(at(i));
                }
            }
        }
    }
    best
}

/// Distance from `p` to the nearest of the walls `lo`, `hi` (on both axes; negative
/// outside).
fn wall_distance(p: Vec2, lo: f64, hi: f64) -> f64 {
    (p.x - lo).min(hi - p.x).min(p.y - lo).min(hi - p.y)
}

/// Slack of the bounds in [`field_clearance`] and [`push_field_check`], m: far above the
/// round-off of a sample's position (O(1e-14) m).
const FIELD_BOUND_SLACK_M: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::step::spread_of_plans;

    #[test]
    fn field_clearance_is_the_minimum_over_every_sample() {
        let (lo, hi) = (0.075, 19.925);
        let mut n = 0;
        for (k, plan) in spread_of_plans(400).into_iter().enumerate() {
            let full = plan
                .samples(0.5)
                .iter()
                .map(|(_, p)| (p.x - lo).min(hi - p.x).min(p.y - lo).min(hi - p.y))
                .fold(f64::INFINITY, f64::min);
            let fast = field_clearance(&plan, 0.5, lo, hi);
            assert_eq!(fast.to_bits(), full.to_bits(), "plan {k}: {fast} vs {full}");
            n += plan.segments.len();
        }
        assert!(n > 1000);
    }
}
