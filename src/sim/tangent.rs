//! The paper's one correction, computed (avoidance `tangent`, docs/MODEL.md, Revision 3;
//! paper 2.3.2, Fig. 7): the planned direction alpha' is rotated to alpha'', the smallest
//! rotation that makes the robot's path, relative to the critical obstacle, tangent to the
//! obstacle's circle enlarged by the robot's radius and the margin, on the side that passes
//! behind the obstacle's motion. No other direction is planned or tried.
//!
//! The geometry is the relative-velocity principle on the straight part of the step: a plan
//! brakes and arcs before it goes straight, so the tangent is taken from where the straight
//! part begins (at its mean speed), with the obstacle predicted straight to that time, and
//! computed again from the corrected plan's straight part (the turn changes where it begins)
//! until it settles ([`ITERATIONS`] at most).

use crate::math::{unit, Vec2};
use crate::robot::{Phase, StepPlan};

/// Extra clearance on top of the avoidance margin, m: the tangent is exact for the straight
/// part at its mean speed, while the robot accelerates along it, so it aims this much wide.
pub const TANGENT_SLACK_M: f64 = 0.02;
/// Steps of the correction computed from the corrected plan's own straight part.
pub const ITERATIONS: usize = 3;
/// Resolution of the bracket in which the tangent's root is refined, rad (0.25 deg).
const BRACKET_RAD: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// The straight part of a plan: its start time, start position and mean speed (None for a
/// plan with no straight motion, such as standing still).
pub fn straight_part(plan: &StepPlan) -> Option<(f64, Vec2, f64)> {
    let segs = &plan.segments;
    let first = segs
        .iter()
        .rposition(|s| {
            s.turn_rate_rps != 0.0 || matches!(s.phase, Phase::Rotation | Phase::Alignment)
        })
        .map_or(0, |i| i + 1);
    let rest = segs.get(first..)?;
    let s0 = rest.first()?;
    let length: f64 = rest.iter().map(|s| s.length()).sum();
    let duration: f64 = rest.iter().map(|s| s.duration).sum();
    (length > 1e-9 && duration > 0.0).then(|| (s0.t0, s0.p0, length / duration))
}

/// Closest approach of the relative motion `d + w tau` (tau >= 0) to the origin, and the
/// relative position there.
fn closest(d: Vec2, w: Vec2) -> (f64, Vec2) {
    let ww = w.dot(&w);
    let tau = if ww > 0.0 {
        (-d.dot(&w) / ww).max(0.0)
    } else {
        0.0
    };
    let q = d + w * tau;
    (q.norm(), q)
}

/// The signed correction (rad, positive = counter-clockwise) of `heading` that makes the
/// robot's straight motion from `p` at speed `v`, relative to an obstacle at `o` moving at
/// `vo`, pass it at exactly `r` on the side behind the obstacle's motion, or None when no
/// rotation up to `max_rad` does (or the robot is already inside `r`). A stationary obstacle
/// has no behind: the smaller rotation wins. Zero when the motion already clears it.
pub fn correction(
    p: Vec2,
    v: f64,
    heading: f64,
    o: Vec2,
    vo: Vec2,
    r: f64,
    max_rad: f64,
) -> Option<f64> {
    let d = p - o;
    if d.norm() <= r {
        return None;
    }
    let clearance = |c: f64| {
        let (dist, q) = closest(d, unit(heading + c) * v - vo);
        (dist - r, q)
    };
    if clearance(0.0).0 >= 0.0 {
        return Some(0.0);
    }
    let moving = vo.norm() > 1e-9;
    let mut best: Option<f64> = None;
    for side in [-1.0, 1.0] {
        // Bracket the first rotation on this side that clears, then refine it by bisection.
        let mut lo = 0.0;
        let mut hi = None;
        let mut c = BRACKET_RAD;
        while c <= max_rad + 1e-12 {
            if clearance(side * c).0 >= 0.0 {
                hi = Some(c);
                break;
            }
            lo = c;
            c += BRACKET_RAD;
        }
        let Some(mut hi) = hi else { continue };
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if clearance(side * mid).0 >= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let (_, q) = clearance(side * hi);
        if moving && q.dot(&vo) >= 0.0 {
            continue; // passes in front of the obstacle
        }
        if best.is_none_or(|b: f64| hi < b.abs()) {
            best = Some(side * hi);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closest approach of the corrected relative motion, for checking.
    fn pass(p: Vec2, v: f64, h: f64, o: Vec2, vo: Vec2) -> (f64, Vec2) {
        closest(p - o, unit(h) * v - vo)
    }

    #[test]
    fn a_crossing_is_corrected_to_the_tangent_behind_the_obstacle() {
        // The robot heads +x from the origin at 0.2 m/s; an obstacle 3 m ahead, 1 m to the
        // right, crosses its path moving +y (toward the robot's left) at 0.1 m/s.
        let (p, v, o, vo, r) = (
            Vec2::new(0.0, 0.0),
            0.2,
            Vec2::new(3.0, -1.0),
            Vec2::new(0.0, 0.1),
            0.6,
        );
        assert!(
            pass(p, v, 0.0, o, vo).0 < r,
            "the uncorrected motion conflicts"
        );
        let c = correction(p, v, 0.0, o, vo, r, 90f64.to_radians()).expect("a tangent");
        let (dist, q) = pass(p, v, c, o, vo);
        assert!(
            (dist - r).abs() < 1e-6,
            "tangent: passes at {dist}, not {r}"
        );
        assert!(
            q.dot(&vo) < 0.0,
            "passes behind the obstacle's motion: {q:?}"
        );
        // Behind a +y mover is its -y side: the robot turns right (clockwise).
        assert!(c < 0.0, "correction {c}");
        // The other tangent (in front) would need a rotation of the other sign, and no
        // smaller rotation of this sign clears.
        assert!(pass(p, v, c * 0.99, o, vo).0 < r);
    }

    #[test]
    fn a_clear_motion_needs_no_correction_and_an_impossible_one_none() {
        let p = Vec2::new(0.0, 0.0);
        let far = correction(
            p,
            0.2,
            0.0,
            Vec2::new(3.0, 5.0),
            Vec2::new(0.0, 0.0),
            0.5,
            1.5,
        );
        assert_eq!(far, Some(0.0));
        let inside = correction(
            p,
            0.2,
            0.0,
            Vec2::new(0.3, 0.0),
            Vec2::new(0.0, 0.0),
            0.5,
            1.5,
        );
        assert_eq!(inside, None);
        // A head-on obstacle faster than the robot cannot be passed within 5 degrees.
        let fast = correction(
            p,
            0.1,
            0.0,
            Vec2::new(3.0, 0.0),
            Vec2::new(-0.4, 0.0),
            1.0,
            5f64.to_radians(),
        );
        assert_eq!(fast, None);
    }

    #[test]
    fn a_stationary_obstacle_is_passed_by_the_smaller_rotation() {
        // Slightly left of the path: turning right is the smaller rotation.
        let p = Vec2::new(0.0, 0.0);
        let c = correction(
            p,
            0.2,
            0.0,
            Vec2::new(4.0, 0.2),
            Vec2::new(0.0, 0.0),
            0.5,
            1.5,
        )
        .unwrap();
        assert!(c < 0.0, "{c}");
        let (dist, _) = pass(p, 0.2, c, Vec2::new(4.0, 0.2), Vec2::new(0.0, 0.0));
        assert!((dist - 0.5).abs() < 1e-6);
    }
}
