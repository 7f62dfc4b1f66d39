//! Cheap proofs that a planned step clears an obstacle's predicted motion, which the
//! avoidance ([`super::avoidance`]) tries before the step's samples: the closest sample interval
//! (a conflict found at once), the robot's sweep against the obstacle's predicted path, and
//! the proof of clearance against the predicted motion.

use crate::math::Vec2;
use crate::robot::StepPlan;
use crate::world::predict::{piece_within, Pieces, Predictor, BOUND_SLACK_M};
#[cfg(any(test, doc))]
use crate::world::predict::{predicted_clearance, predicted_within};
use crate::world::ObstacleSnapshot;

use super::proof::{motion_clears, segment_accel_bound, PROOF_SLACK_M};

/// A plan's [`robot_sweep`] (inline, one piece a segment).
pub(super) type Sweep = smallvec::SmallVec<[(Vec2, Vec2, f64); 6]>;

/// Whether one sample interval, the one about the time the robot's segment chords come
/// closest to obstacle `o`, is already inside the margin: then [`predicted_within`] holds
/// (it asks whether any interval is), without the other samples. Nearly every obstacle that
/// gets this far conflicts. Only for an obstacle predicted straight over the whole step,
/// whose predicted position on an interval is then read exactly as `predicted_within` reads
/// it; false (not known) otherwise. `ends` are the segments' end positions.
pub(super) fn within_at_closest(
    plan: &StepPlan,
    ends: &[Vec2],
    pred: &Predictor,
    o: &ObstacleSnapshot,
    robot_radius: f64,
    margin: f64,
    sample_secs: f64,
) -> bool {
    let Some(last) = plan.segments.last() else {
        return false;
    };
    // The time of the last sample, as `predicted_within` takes the end of the prediction.
    if pred.bounces_before(o, last.t0 + last.duration) {
        return false;
    }
    let at = |t: f64| o.pos + o.vel * (t - pred.t0);
    let mut best = (f64::INFINITY, plan.t0);
    for (s, &end) in plan.segments.iter().zip(ends) {
        let t1 = s.t0 + s.duration;
        let d0 = s.p0 - at(s.t0);
        let dd = (end - s.p0) - (at(t1) - at(s.t0));
        let denom = dd.norm_squared();
        let u = if denom < 1e-18 {
            0.0
        } else {
            (-d0.dot(&dd) / denom).clamp(0.0, 1.0)
        };
        let d = (d0 + dd * u).norm_squared();
        if d < best.0 {
            best = (d, s.t0 + u * s.duration);
        }
    }
    let Some([(ta, pa), (tb, pb)]) = plan.sample_window(sample_secs, best.1) else {
        return false;
    };
    piece_within(pa, pb, at(ta), at(tb), (robot_radius, o.radius), margin)
}

/// Where the robot can be during `plan`, as pieces `(a, b, r)`: every point of the motion,
/// and of the polyline through its samples, lies within `r` of the segment `a`-`b`. A
/// straight segment is its own line (`r` = 0); an arc or a rotation in place lies within
/// its path length of its start.
pub(super) fn robot_sweep(plan: &StepPlan) -> Sweep {
    plan.segments
        .iter()
        .map(|s| {
            if s.turn_rate_rps == 0.0 {
                (s.p0, s.p0 + s.dir0 * s.length(), 0.0)
            } else {
                (s.p0, s.p0, s.length())
            }
        })
        .collect()
}

/// Whether every point of the robot's `sweep` stays farther than `threshold` (+ the
/// obstacle's radius and [`BOUND_SLACK_M`]) from every point of the obstacle's predicted
/// path up to `t_end`, whatever the times: then no pair of simultaneous positions, sampled
/// or exact, comes that close, and [`predicted_clearance`] exceeds `threshold` less the
/// robot's radius (the caller adds it to `threshold`).
pub(super) fn sweeps_clear(
    sweep: &[(Vec2, Vec2, f64)],
    pred: &Predictor,
    o: &ObstacleSnapshot,
    t_end: f64,
    threshold: f64,
) -> bool {
    let need = threshold + o.radius + BOUND_SLACK_M;
    let clears = |q0: Vec2, q1: Vec2| {
        sweep
            .iter()
            .all(|&(a, b, r)| segment_distance(a, b, q0, q1) - r > need)
    };
    if !pred.bounces_before(o, t_end) {
        return clears(o.pos, o.pos + o.vel * (t_end - pred.t0));
    }
    let mut pieces = Pieces::new();
    pred.pieces(o, t_end, &mut pieces);
    pieces.iter().enumerate().all(|(k, q)| {
        let end = pieces
            .get(k + 1)
            .map_or_else(|| q.p + q.v * (t_end - q.t), |n| n.p);
        clears(q.p, end)
    })
}

/// The cheap form of [`sweeps_clear`] for an obstacle predicted straight up to `t_end`: the
/// robot stays within `reach` (its path length) of `start`, so it stays farther than
/// `threshold` (+ the obstacle's radius and [`BOUND_SLACK_M`]) from the obstacle's predicted
/// segment when `start` is that much farther than `reach` from it. One point-segment
/// distance instead of one segment distance a robot segment; false (not known) otherwise.
pub(super) fn passes_clear(
    start: Vec2,
    reach: f64,
    pred: &Predictor,
    o: &ObstacleSnapshot,
    t_end: f64,
    threshold: f64,
) -> bool {
    if pred.bounces_before(o, t_end) {
        return false;
    }
    let (q0, q1) = (o.pos, o.pos + o.vel * (t_end - pred.t0));
    point_segment_distance(start, q0, q1) - reach > threshold + o.radius + BOUND_SLACK_M
}

/// Distance from `x` to the segment `a`-`b`.
fn point_segment_distance(x: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let s = if l2 > 0.0 {
        ((x - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - (a + ab * s)).norm()
}

/// Smallest distance between the segments `p0`-`p1` and `q0`-`q1` (0 when they cross).
fn segment_distance(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> f64 {
    let cross = |a: Vec2, b: Vec2, c: Vec2| (b - a).perp(&(c - a));
    let (d1, d2) = (cross(q0, q1, p0), cross(q0, q1, p1));
    let (d3, d4) = (cross(p0, p1, q0), cross(p0, p1, q1));
    if d1 * d2 <= 0.0 && d3 * d4 <= 0.0 {
        return 0.0;
    }
    point_segment_distance(p0, q0, q1)
        .min(point_segment_distance(p1, q0, q1))
        .min(point_segment_distance(q0, p0, p1))
        .min(point_segment_distance(q1, p0, p1))
}

/// Whether [`predicted_clearance`] of obstacle `o` against `plan`'s samples every
/// `sample_secs` provably exceeds `threshold` (by [`PROOF_SLACK_M`]): the samples' polyline
/// is within `A hs^2 / 8` of the exact motion on a segment whose samples are `hs` apart, so
/// the proof of [`motion_clears`] against the predicted motion, with that as its extra
/// margin, bounds the clearance from below.
pub(super) fn prediction_clears(
    plan: &StepPlan,
    pred: &Predictor,
    o: &ObstacleSnapshot,
    robot_radius: f64,
    sample_secs: f64,
    threshold: f64,
) -> bool {
    let Some(t_end) = plan.segments.last().map(|s| s.t0 + s.duration) else {
        return false;
    };
    let extra = |s: &crate::robot::Segment| {
        let hs = s.duration / s.sample_count(sample_secs) as f64;
        segment_accel_bound(s) * hs * hs / 8.0
    };
    let threshold = threshold + robot_radius + o.radius + PROOF_SLACK_M;
    if !pred.bounces_before(o, t_end) {
        let at = |t: f64| o.pos + o.vel * (t - pred.t0);
        return motion_clears(plan, at, |_, _, _, _| 0.0, extra, threshold);
    }
    let mut pieces = Pieces::new();
    pred.pieces(o, t_end, &mut pieces);
    let at = |t: f64| {
        let k = pieces.iter().rposition(|q| q.t <= t).unwrap_or(0);
        let q = pieces[k];
        q.p + q.v * (t - q.t)
    };
    let bend_error = |ta: f64, tb: f64, oa: Vec2, ob: Vec2| {
        pieces
            .iter()
            .filter(|q| q.t > ta && q.t < tb)
            .map(|q| (at(q.t) - (oa + (ob - oa) * ((q.t - ta) / (tb - ta)))).norm())
            .fold(0.0, f64::max)
    };
    motion_clears(plan, at, bend_error, extra, threshold)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ModelParams, RobotParams};
    use crate::sim::fixtures::turning_step;

    #[test]
    fn prediction_clears_only_above_the_predicted_clearance() {
        let r = RobotParams::default();
        let m = ModelParams::default();
        let plan = turning_step(Vec2::new(15.0, 10.0), 3.0, -0.7, 0.04);
        let samples = plan.samples(m.prediction_sample_secs);
        let mut proven = 0;
        for k in 0..200 {
            let f = k as f64;
            // Around the path, some heading into the wall at x = 20 (a predicted bounce).
            let o = ObstacleSnapshot {
                id: 0,
                pos: Vec2::new(14.0 + (f * 0.37) % 5.5, 6.0 + (f * 0.53) % 5.0),
                vel: Vec2::new(0.2 * ((f * 0.7).cos()), 0.2 * ((f * 0.7).sin())),
                radius: 0.25 + (f * 0.11) % 0.5,
            };
            for field in [Some(20.0), None] {
                let pred = Predictor { t0: 3.0, field };
                let exact = predicted_clearance(&pred, &samples, &o, r.radius_m);
                for thr in [0.05, 0.3, exact - 0.01] {
                    let p = prediction_clears(
                        &plan,
                        &pred,
                        &o,
                        r.radius_m,
                        m.prediction_sample_secs,
                        thr,
                    );
                    assert!(
                        !p || exact > thr,
                        "obstacle {k}: proven above {thr}, is {exact}"
                    );
                    proven += usize::from(p);
                }
            }
        }
        assert!(proven > 100, "{proven}");
    }

    #[test]
    fn the_closest_interval_finds_only_real_conflicts() {
        let r = RobotParams::default();
        let m = ModelParams::default();
        let (mut quick, mut conflicts) = (0, 0);
        for (start, t0, heading, accel) in [
            (Vec2::new(15.0, 10.0), 3.0, -0.7, 0.04),
            (Vec2::new(5.0, 5.0), 8.0, 0.3, 0.01),
            (Vec2::new(10.0, 14.0), 20.0, 1.4, 0.05),
        ] {
            let plan = turning_step(start, t0, heading, accel);
            let samples = plan.samples(m.prediction_sample_secs);
            let ends: Vec<Vec2> = plan.segments.iter().map(|s| s.end().0).collect();
            for k in 0..300 {
                let f = k as f64;
                let o = ObstacleSnapshot {
                    id: 0,
                    pos: start + Vec2::new((f * 0.37) % 6.0 - 1.0, (f * 0.53) % 6.0 - 3.0),
                    vel: Vec2::new(0.2 * (f * 0.7).cos(), 0.2 * (f * 0.7).sin()),
                    radius: 0.1 + (f * 0.11) % 0.4,
                };
                for field in [Some(20.0), None] {
                    let pred = Predictor { t0, field };
                    for margin in [0.05, 0.5] {
                        let q =
                            within_at_closest(&plan, &ends, &pred, &o, r.radius_m, margin, 0.25);
                        let full = predicted_within(&pred, &samples, &o, r.radius_m, margin);
                        assert!(!q || full, "obstacle {k}: a quick conflict that is none");
                        assert_eq!(
                            full,
                            predicted_clearance(&pred, &samples, &o, r.radius_m) < margin
                        );
                        quick += usize::from(q);
                        conflicts += usize::from(full);
                    }
                }
            }
        }
        // The quick look answers most conflicts.
        assert!(
            conflicts > 300 && quick * 10 > conflicts * 7,
            "{quick} of {conflicts}"
        );
    }

    #[test]
    fn segment_distance_matches_a_dense_scan() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut crossing = 0;
        for _ in 0..300 {
            let mut p = || Vec2::new(rng.random_range(0.0..4.0), rng.random_range(0.0..4.0));
            let (p0, p1, q0, q1) = (p(), p(), p(), p());
            let d = segment_distance(p0, p1, q0, q1);
            let n = 400;
            let mut best = f64::INFINITY;
            for a in 0..=n {
                let x = p0 + (p1 - p0) * (a as f64 / n as f64);
                for b in 0..=n {
                    let y = q0 + (q1 - q0) * (b as f64 / n as f64);
                    best = best.min((x - y).norm());
                }
            }
            crossing += usize::from(d == 0.0);
            // Never above the true distance, and close to it.
            assert!(d <= best + 1e-12, "{d} > {best}");
            assert!(best - d < 0.02, "{d} vs {best}");
        }
        assert!(crossing > 10 && crossing < 290, "{crossing}");
    }

    /// 40 turning steps from `pos` (heading +x at 0.2 m/s) to headings from -1.2 rad up.
    fn fan_of_turns(pos: Vec2) -> impl Iterator<Item = (usize, StepPlan)> {
        (0..40).map(move |k| (k, turning_step(pos, 0.0, -1.2 + 0.06 * k as f64, 0.05)))
    }

    #[test]
    fn a_clear_pass_is_never_closer_than_the_sampled_clearance() {
        // Turning and straight steps against obstacles passing by at many distances:
        // whenever the start's distance to an obstacle's predicted path, less the step's
        // length, proves a threshold, the sampled clearance is above it.
        let model = ModelParams::default();
        let (mut proven, mut tried) = (0, 0);
        for (k, plan) in fan_of_turns(Vec2::new(10.0, 10.0)) {
            let (start, reach) = (plan.segments[0].p0, plan.length());
            let samples = plan.samples(model.prediction_sample_secs);
            let pred = Predictor::new(&model, plan.t0);
            for j in 0..60 {
                let a = 0.105 * j as f64;
                let o = ObstacleSnapshot {
                    id: 0,
                    pos: start + crate::math::unit(a) * (1.5 + 0.15 * (j % 30) as f64),
                    vel: crate::math::unit(a + 1.3 + 0.05 * k as f64) * 0.15,
                    radius: 0.3,
                };
                let clear = predicted_clearance(&pred, &samples, &o, 0.05);
                for threshold in [0.05, 0.5, 1.0] {
                    tried += 1;
                    if passes_clear(start, reach, &pred, &o, plan.t_end(), threshold + 0.05) {
                        proven += 1;
                        assert!(clear > threshold, "{clear} <= {threshold} (k {k}, j {j})");
                    }
                }
            }
        }
        assert!(proven > 300 && proven < tried, "{proven} of {tried}");
    }

    #[test]
    fn a_swept_clearance_never_exceeds_the_sampled_one() {
        // Turning steps against obstacles around them, straight and wall-bouncing: whenever
        // the sweep proves a threshold, the sampled clearance is above it.
        let model = ModelParams::default();
        let (mut proven, mut tried) = (0, 0);
        for (k, plan) in fan_of_turns(Vec2::new(16.5, 10.0)) {
            let sweep = robot_sweep(&plan);
            let samples = plan.samples(model.prediction_sample_secs);
            let pred = Predictor::new(&model, plan.t0);
            for j in 0..30 {
                let pos = Vec2::new(14.0 + 0.18 * j as f64, 9.0 + 0.1 * j as f64);
                let o = ObstacleSnapshot {
                    id: 0,
                    pos,
                    vel: Vec2::new(0.15, 0.08 - 0.006 * j as f64),
                    radius: 0.3,
                };
                let clear = predicted_clearance(&pred, &samples, &o, 0.05);
                for threshold in [0.05, 0.5, 1.0] {
                    tried += 1;
                    if sweeps_clear(&sweep, &pred, &o, plan.t_end(), threshold + 0.05) {
                        proven += 1;
                        assert!(clear > threshold, "{clear} <= {threshold} (k {k}, j {j})");
                    }
                }
            }
            // Resting obstacles just outside the margin of the middle of the turn, on every
            // side.
            let arc = plan.segments.iter().find(|s| s.turn_rate_rps != 0.0);
            let Some(mid) = arc.map(|s| s.at(0.5 * s.duration).0) else {
                continue;
            };
            for j in 0..24 {
                let o = ObstacleSnapshot {
                    id: 1,
                    pos: mid + crate::math::unit(j as f64 * 0.2618) * (0.05 + 0.05 + 0.02),
                    vel: Vec2::zeros(),
                    radius: 0.05,
                };
                let clear = predicted_clearance(&pred, &samples, &o, 0.05);
                for threshold in [0.01, 0.05] {
                    tried += 1;
                    if sweeps_clear(&sweep, &pred, &o, plan.t_end(), threshold + 0.05) {
                        proven += 1;
                        assert!(clear > threshold, "{clear} <= {threshold} (k {k}, j {j})");
                    }
                }
            }
        }
        assert!(proven > 200 && proven < tried, "{proven} of {tried}");
    }
}
