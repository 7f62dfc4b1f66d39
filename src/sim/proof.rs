//! Proofs of clearance between the robot's exact motion in a step and a moving point, by
//! chord bounds with halving: shared by the avoidance's conflict check and the ground-truth
//! contact check. A proof that fails says nothing; the caller then computes exactly.

use crate::math::Vec2;
use crate::robot::{Segment, StepPlan};
use crate::world::predict::min_distance_sq_linear;

/// Margin by which a proof must show the gap positive, m: far above the round-off
/// of its bounds (O(1e-13)) and of the obstacles' straightness (O(1e-8) over a run).
pub(super) const PROOF_SLACK_M: f64 = 1e-6;

/// Halvings of a segment piece in [`motion_clears`] before it gives up (pieces of 1/64 of a
/// segment at most).
const PROOF_DEPTH: u32 = 6;

/// Whether the distance between the robot's motion under `plan` and an obstacle's centre
/// moving as `obstacle(t)` provably exceeds `threshold` plus, on each segment, `extra(s)`
/// over the whole plan. `bend_error(ta, tb, o(ta), o(tb))` bounds the obstacle's distance
/// from its chord over `[ta, tb]` (0 where its motion is linear). On a piece of a segment
/// the robot's position is within `A h^2 / 8` of its chord (`A` the bound on its
/// acceleration: `|a|` on a straight line, `v w` on an arc, 0 in place), so the distance of
/// the two chords' relative motion (exact for two linear motions) less both errors is a
/// lower bound of the true distance. Pieces whose bound fails are halved, down to
/// [`PROOF_DEPTH`].
pub(super) fn motion_clears(
    plan: &StepPlan,
    obstacle: impl Fn(f64) -> Vec2,
    bend_error: impl Fn(f64, f64, Vec2, Vec2) -> f64,
    extra: impl Fn(&Segment) -> f64,
    threshold: f64,
) -> bool {
    plan.segments.iter().all(|s| {
        let proof = Proof {
            robot: |t: f64| s.pos_at(t - s.t0),
            accel: segment_accel_bound(s),
            obstacle: &obstacle,
            bend_error: &bend_error,
            threshold: threshold + extra(s),
        };
        let t1 = s.t0 + s.duration;
        proof.piece((s.t0, (proof.robot)(s.t0)), (t1, (proof.robot)(t1)), 0)
    })
}

/// The bound on the robot's acceleration along a segment, m/s^2: `|a|` on a straight line,
/// `v w` (centripetal) on an arc at constant speed, 0 for a rotation in place.
pub(super) fn segment_accel_bound(s: &Segment) -> f64 {
    if s.turn_rate_rps == 0.0 {
        s.accel_mps2.abs()
    } else if s.v0_mps > 0.0 {
        s.v0_mps * s.turn_rate_rps.abs()
    } else {
        0.0
    }
}

/// One segment's part of [`motion_clears`].
struct Proof<R, O, B> {
    robot: R,
    accel: f64,
    obstacle: O,
    bend_error: B,
    threshold: f64,
}

impl<R, O, B> Proof<R, O, B>
where
    R: Fn(f64) -> Vec2,
    O: Fn(f64) -> Vec2,
    B: Fn(f64, f64, Vec2, Vec2) -> f64,
{
    /// The proof on the piece `[a.0, b.0]`, with the robot's positions at its ends.
    fn piece(&self, a: (f64, Vec2), b: (f64, Vec2), depth: u32) -> bool {
        let h = b.0 - a.0;
        let oa = (self.obstacle)(a.0);
        if h <= 0.0 {
            return (a.1 - oa).norm() > self.threshold;
        }
        let ob = (self.obstacle)(b.0);
        let bound = min_distance_sq_linear(a.1, b.1, oa, ob).sqrt()
            - self.accel * h * h / 8.0
            - (self.bend_error)(a.0, b.0, oa, ob);
        if bound > self.threshold {
            return true;
        }
        if depth >= PROOF_DEPTH {
            return false;
        }
        let tm = a.0 + 0.5 * h;
        let m = (tm, (self.robot)(tm));
        self.piece(a, m, depth + 1) && self.piece(m, b, depth + 1)
    }
}
