//! How the robot predicts an obstacle over a step (docs/MODEL.md, Critical obstacle and
//! collision avoidance: straight at its sensed velocity, with or without reflections off
//! the field walls) and the predicted clearance between a sampled robot motion and that
//! prediction. The world layer, below the planners: the avoidance scheme (sim) and the
//! velocity-obstacle planner (control) predict the same way.

use crate::math::Vec2;
use crate::params::{ModelParams, Prediction};
use crate::world::ObstacleSnapshot;

/// How the robot predicts an obstacle: straight at its sensed velocity from `t0`, and,
/// with `field` set, reflected off the walls of a field of that side (its centre stays in
/// [r, field - r], as the simulator's obstacles do).
#[derive(Debug, Clone, Copy)]
pub struct Predictor {
    pub t0: f64,
    pub field: Option<f64>,
}

/// The pieces of one predicted path (inline: a step sees a few bounces at most).
pub(crate) type Pieces = smallvec::SmallVec<[Piece; 8]>;

/// One straight piece of a predicted obstacle path: from `t` on, `p + v (t' - t)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Piece {
    pub(crate) t: f64,
    pub(crate) p: Vec2,
    pub(crate) v: Vec2,
}

impl Predictor {
    /// The predictor of a model at decision time `t0`.
    pub fn new(model: &ModelParams, t0: f64) -> Self {
        Self {
            t0,
            field: match model.prediction {
                Prediction::Walls => Some(model.field_m),
                Prediction::Straight => None,
            },
        }
    }

    /// Predicted centre at `t` (>= `t0`).
    pub fn at(&self, o: &ObstacleSnapshot, t: f64) -> Vec2 {
        let mut pieces = Pieces::new();
        self.pieces(o, t, &mut pieces);
        let k = pieces.iter().rposition(|q| q.t <= t).unwrap_or(0);
        let q = pieces[k];
        q.p + q.v * (t - q.t)
    }

    /// Whether the predicted path bounces off a wall before `t_end` (no allocation: most
    /// obstacles do not bounce within a step).
    pub(crate) fn bounces_before(&self, o: &ObstacleSnapshot, t_end: f64) -> bool {
        let Some(f) = self.field else { return false };
        let (lo, hi) = (o.radius, f - o.radius);
        let horizon = t_end - self.t0;
        (0..2).any(|axis| {
            let (p, v) = (o.pos[axis], o.vel[axis]);
            // Conservative by a nanometre: `false` means no bounce for certain.
            (v > 0.0 && p + v * horizon >= hi - 1e-9) || (v < 0.0 && p + v * horizon <= lo + 1e-9)
        })
    }

    /// The predicted path from `t0` to `t_end` as straight pieces, the first starting at
    /// `t0`, one more after every wall bounce.
    pub(crate) fn pieces(&self, o: &ObstacleSnapshot, t_end: f64, out: &mut Pieces) {
        out.clear();
        let mut cur = Piece {
            t: self.t0,
            p: o.pos,
            v: o.vel,
        };
        out.push(cur);
        let Some(f) = self.field else { return };
        let (lo, hi) = (o.radius, f - o.radius);
        if hi <= lo {
            return;
        }
        // At most a few bounces in one step; the cap guards against degenerate input.
        for _ in 0..64 {
            let mut next: Option<(f64, usize)> = None;
            for axis in 0..2 {
                let (p, v) = (cur.p[axis], cur.v[axis]);
                let dt = if v > 0.0 {
                    (hi - p) / v
                } else if v < 0.0 {
                    (lo - p) / v
                } else {
                    f64::INFINITY
                };
                let dt = dt.max(0.0);
                if next.is_none_or(|(d, _)| dt < d) {
                    next = Some((dt, axis));
                }
            }
            let Some((dt, axis)) = next else { break };
            let tb = cur.t + dt;
            let past_end = tb.is_nan() || tb >= t_end;
            if past_end || dt <= 0.0 && out.len() > 1 && out[out.len() - 2].t == tb {
                break;
            }
            let mut p = cur.p + cur.v * dt;
            p[axis] = if cur.v[axis] > 0.0 { hi } else { lo };
            let mut v = cur.v;
            v[axis] = -v[axis];
            cur = Piece { t: tb, p, v };
            out.push(cur);
        }
    }
}

/// Calls `f(ta, tb, robot_a, robot_b, obstacle_a, obstacle_b)` for every interval on which
/// both the sampled robot motion (linear between its samples) and the obstacle as `pred`
/// predicts it are linear: the sample intervals, split where a predicted bounce falls inside
/// one. Stops early when `f` returns `false`.
fn for_each_linear_piece(
    pred: &Predictor,
    samples: &[(f64, Vec2)],
    o: &ObstacleSnapshot,
    mut f: impl FnMut(f64, f64, Vec2, Vec2, Vec2, Vec2) -> bool,
) {
    let t_end = samples.last().map(|s| s.0).unwrap_or(pred.t0);
    let mut pieces = Pieces::new();
    if pred.bounces_before(o, t_end) {
        pred.pieces(o, t_end, &mut pieces);
    }
    if pieces.len() <= 1 {
        // Straight: the obstacle is linear over every sample interval.
        let at = |t: f64| o.pos + o.vel * (t - pred.t0);
        for w in samples.windows(2) {
            let (ta, pa) = w[0];
            let (tb, pb) = w[1];
            if !f(ta, tb, pa, pb, at(ta), at(tb)) {
                return;
            }
        }
        return;
    }
    let at = |t: f64| {
        let k = pieces.iter().rposition(|q| q.t <= t).unwrap_or(0);
        let q = pieces[k];
        q.p + q.v * (t - q.t)
    };
    for w in samples.windows(2) {
        let (ta, pa) = w[0];
        let (tb, pb) = w[1];
        let robot = |t: f64| pa + (pb - pa) * ((t - ta) / (tb - ta));
        let mut t_prev = ta;
        let cuts = pieces.iter().map(|q| q.t).filter(|&t| t > ta && t < tb);
        for tc in cuts.chain(std::iter::once(tb)) {
            let (ra, rb) = if t_prev == ta && tc == tb {
                (pa, pb)
            } else {
                (robot(t_prev), robot(tc))
            };
            if !f(t_prev, tc, ra, rb, at(t_prev), at(tc)) {
                return;
            }
            t_prev = tc;
        }
    }
}

/// Smallest predicted centre-distance margin between the planned motion (its samples,
/// linear in between) and an obstacle as `pred` predicts it: `min |p_R(t) - p_O(t)| - r_R -
/// r_O`. A predicted bounce inside a sample interval splits it, so that both motions are
/// linear on every piece.
pub fn predicted_clearance(
    pred: &Predictor,
    samples: &[(f64, Vec2)],
    o: &ObstacleSnapshot,
    robot_radius: f64,
) -> f64 {
    let mut best_sq = f64::INFINITY;
    for_each_linear_piece(pred, samples, o, |_, _, ra, rb, oa, ob| {
        best_sq = best_sq.min(min_distance_sq_linear(ra, rb, oa, ob));
        true
    });
    let best = if samples.len() == 1 {
        (samples[0].1 - o.pos).norm()
    } else {
        best_sq.sqrt()
    };
    best - robot_radius - o.radius
}

/// Whether [`predicted_clearance`] is below `margin`, answered at the first piece that comes
/// closer: `sqrt` and the two subtractions are monotone, so the minimum is below the margin
/// exactly when one piece's value is (the same answer, bit for bit, without the rest).
pub fn predicted_within(
    pred: &Predictor,
    samples: &[(f64, Vec2)],
    o: &ObstacleSnapshot,
    robot_radius: f64,
    margin: f64,
) -> bool {
    if samples.len() == 1 {
        return predicted_clearance(pred, samples, o, robot_radius) < margin;
    }
    let mut within = false;
    for_each_linear_piece(pred, samples, o, |_, _, ra, rb, oa, ob| {
        within = piece_within(ra, rb, oa, ob, (robot_radius, o.radius), margin);
        !within
    });
    within
}

/// Whether one linear piece (robot from `ra` to `rb`, obstacle from `oa` to `ob`) comes
/// closer than `margin` beyond the robot's and the obstacle's radius: the comparison
/// [`predicted_within`] makes piece by piece, the radii taken off one after the other as
/// [`predicted_clearance`] does (shared, so that every caller answers alike, bit for bit).
pub(crate) fn piece_within(
    ra: Vec2,
    rb: Vec2,
    oa: Vec2,
    ob: Vec2,
    (robot_radius, obstacle_radius): (f64, f64),
    margin: f64,
) -> bool {
    min_distance_sq_linear(ra, rb, oa, ob).sqrt() - robot_radius - obstacle_radius < margin
}

/// The first time at which the sampled robot motion comes closer to the obstacle, as `pred`
/// predicts it, than `r_R + r_O + margin`: the earliest root of the squared distance on the
/// first linear piece that reaches inside, or None if no piece does. It agrees with
/// [`predicted_clearance`] `< margin` up to round-off at the boundary.
pub fn first_conflict(
    pred: &Predictor,
    samples: &[(f64, Vec2)],
    o: &ObstacleSnapshot,
    robot_radius: f64,
    margin: f64,
) -> Option<f64> {
    let reach = robot_radius + o.radius + margin;
    if samples.len() == 1 {
        let inside = (samples[0].1 - o.pos).norm() < reach;
        return inside.then_some(samples[0].0);
    }
    let mut found = None;
    for_each_linear_piece(pred, samples, o, |ta, tb, ra, rb, oa, ob| {
        // Relative position d(s) = d0 + dd s, s in [0, 1]; |d(s)|^2 = reach^2.
        let d0 = ra - oa;
        let dd = (rb - ra) - (ob - oa);
        let c = d0.norm_squared() - reach * reach;
        if c < 0.0 {
            found = Some(ta);
            return false;
        }
        let a = dd.norm_squared();
        let b = 2.0 * d0.dot(&dd);
        let disc = b * b - 4.0 * a * c;
        if a > 1e-18 && b < 0.0 && disc > 0.0 {
            let s = (-b - disc.sqrt()) / (2.0 * a);
            if s <= 1.0 {
                found = Some(ta + s.max(0.0) * (tb - ta));
                return false;
            }
        }
        true
    });
    found
}

/// The paper's conflict (section 2.3.2: "both the robot and the obstacle have reached the
/// same point (C) at the same instant of time"), within a tolerance: the robot's centre path
/// (its samples, linear in between) and the obstacle's predicted centre path (straight
/// pieces between wall bounces, over the same span) cross at a point C that the two reach
/// less than `tolerance_s` apart. An obstacle that stands still is at its point at every
/// instant: the robot's path conflicts with it when it comes within `r_R + r_O` of it.
/// Parallel paths never cross. A robot that stands still (one sample) conflicts when the
/// obstacle's path crosses within `r_R + r_O` of it.
pub fn same_point_conflict(
    pred: &Predictor,
    samples: &[(f64, Vec2)],
    o: &ObstacleSnapshot,
    robot_radius: f64,
    tolerance_s: f64,
) -> bool {
    let reach = robot_radius + o.radius;
    let t_end = samples.last().map(|s| s.0).unwrap_or(pred.t0);
    if o.vel.norm_squared() == 0.0 {
        let d_sq = match samples {
            [only] => (only.1 - o.pos).norm_squared(),
            _ => samples
                .windows(2)
                .map(|w| min_distance_sq_linear(w[0].1, w[1].1, o.pos, o.pos))
                .fold(f64::INFINITY, f64::min),
        };
        return d_sq < reach * reach;
    }
    let mut pieces = Pieces::new();
    pred.pieces(o, t_end, &mut pieces);
    // The obstacle's path as (t_a, a, t_b, b) spans over the step.
    let spans: smallvec::SmallVec<[(f64, Vec2, f64, Vec2); 8]> = pieces
        .iter()
        .enumerate()
        .map(|(k, q)| {
            let tb = pieces.get(k + 1).map_or(t_end, |n| n.t);
            (q.t, q.p, tb, q.p + q.v * (tb - q.t))
        })
        .filter(|s| s.2 > s.0)
        .collect();
    if let [only] = samples {
        return spans
            .iter()
            .any(|&(_, a, _, b)| min_distance_sq_linear(only.1, only.1, a, b) < reach * reach);
    }
    samples.windows(2).any(|w| {
        let ((ta, pa), (tb, pb)) = (w[0], w[1]);
        spans.iter().any(|&(sa, a, sb, b)| {
            crossing(pa, pb, a, b).is_some_and(|(s, u)| {
                let t_robot = ta + s * (tb - ta);
                let t_obstacle = sa + u * (sb - sa);
                (t_robot - t_obstacle).abs() < tolerance_s
            })
        })
    })
}

/// Where segment `p0 p1` crosses segment `q0 q1`: the fractions (s, u) along each, or None
/// when they do not cross or are parallel.
fn crossing(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> Option<(f64, f64)> {
    let (r, d) = (p1 - p0, q1 - q0);
    let denom = r.perp(&d);
    if denom.abs() < 1e-15 {
        return None;
    }
    let w = q0 - p0;
    let (s, u) = (w.perp(&d) / denom, w.perp(&r) / denom);
    ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&u)).then_some((s, u))
}

/// Squared `math::min_distance_linear` (the minimum of the square roots is the square root
/// of the minimum, bit for bit, so callers take one root at the end).
pub(crate) fn min_distance_sq_linear(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> f64 {
    let d0 = a0 - b0;
    let dd = (a1 - a0) - (b1 - b0);
    let denom = dd.norm_squared();
    let s = if denom < 1e-18 {
        0.0
    } else {
        (-d0.dot(&dd) / denom).clamp(0.0, 1.0)
    };
    (d0 + dd * s).norm_squared()
}

/// A lower bound of [`predicted_clearance`] that needs no samples: the robot stays within
/// its path length `reach_m` of `start` and the obstacle within `|v| horizon_s` of its
/// position, so no sampled pair of points comes closer than the start distance minus both.
pub fn clearance_lower_bound(
    start: Vec2,
    reach_m: f64,
    horizon_s: f64,
    o: &ObstacleSnapshot,
    robot_radius: f64,
) -> f64 {
    (start - o.pos).norm() - reach_m - o.vel.norm() * horizon_s - robot_radius - o.radius
}

/// Slack on the lower bounds for round-off, m (positions are O(10) m, errors O(1e-14)).
pub const BOUND_SLACK_M: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;

    fn crossing_obstacle(vx: f64, vy: f64) -> ObstacleSnapshot {
        ObstacleSnapshot {
            id: 0,
            pos: Vec2::new(5.0, 3.0),
            vel: Vec2::new(vx, vy),
            radius: 0.3,
        }
    }

    /// The robot along y = 5 from x = 3 at 0.2 m/s for 16 s, sampled every 0.25 s.
    fn robot_line() -> Vec<(f64, Vec2)> {
        (0..=64)
            .map(|k| {
                let t = k as f64 * 0.25;
                (t, Vec2::new(3.0 + 0.2 * t, 5.0))
            })
            .collect()
    }

    #[test]
    fn same_point_needs_the_same_point_at_nearly_the_same_instant() {
        let pred = Predictor {
            t0: 0.0,
            field: None,
        };
        let samples = robot_line();
        // The robot is at (5, 5) at t = 10 s; an obstacle from (5, 3) up at 0.2 m/s is
        // there at t = 10 s too: a conflict at any tolerance.
        let o = crossing_obstacle(0.0, 0.2);
        assert!(same_point_conflict(&pred, &samples, &o, 0.05, 0.1));
        // At 0.25 m/s it is there at t = 8 s: 2 s apart.
        let o = crossing_obstacle(0.0, 0.25);
        assert!(!same_point_conflict(&pred, &samples, &o, 0.05, 1.0));
        assert!(same_point_conflict(&pred, &samples, &o, 0.05, 2.5));
        // Whereas the clearance test sees it: the circles come within 0.35 m.
        assert!(predicted_clearance(&pred, &samples, &o, 0.05) < 0.05);
        // Moving along beside the robot's path, never crossing it: no conflict.
        let o = crossing_obstacle(0.2, 0.0);
        assert!(!same_point_conflict(&pred, &samples, &o, 0.05, 100.0));
    }

    #[test]
    fn a_standing_obstacle_conflicts_where_the_path_comes_within_both_radii() {
        let pred = Predictor {
            t0: 0.0,
            field: None,
        };
        let samples = robot_line();
        let mut o = crossing_obstacle(0.0, 0.0);
        o.pos = Vec2::new(6.0, 5.3);
        assert!(same_point_conflict(&pred, &samples, &o, 0.05, 1.0));
        o.pos = Vec2::new(6.0, 5.4);
        assert!(!same_point_conflict(&pred, &samples, &o, 0.05, 1.0));
    }

    #[test]
    fn same_point_follows_the_predicted_wall_bounce() {
        // Towards the wall at y = 0 (radius 0.3: it bounces at y = 0.3 at t = 1 s), then
        // back up through the robot's path y = 1.3 at t = 6 s; the robot is at x = 4.2 then.
        let samples: Vec<(f64, Vec2)> = (0..=64)
            .map(|k| {
                let t = k as f64 * 0.25;
                (t, Vec2::new(3.0 + 0.2 * t, 1.3))
            })
            .collect();
        let o = ObstacleSnapshot {
            id: 0,
            pos: Vec2::new(4.2, 0.5),
            vel: Vec2::new(0.0, -0.2),
            radius: 0.3,
        };
        let walls = Predictor {
            t0: 0.0,
            field: Some(20.0),
        };
        let straight = Predictor {
            t0: 0.0,
            field: None,
        };
        assert!(same_point_conflict(&walls, &samples, &o, 0.05, 0.5));
        assert!(!same_point_conflict(&straight, &samples, &o, 0.05, 0.5));
    }
}
