//! The collision-avoidance scheme (paper section 2.3.2, SPEC 6) and the simulator's
//! ground-truth collision check over continuous time.

use std::borrow::Cow;

use smallvec::SmallVec;

use crate::frame::{AvoidanceMsg, BlockedDirection};
use crate::math::Vec2;
use crate::params::ModelParams;
use crate::robot::{Samples, StepPlan};
pub use crate::world::predict::{
    clearance_lower_bound, predicted_clearance, predicted_within, Predictor, BOUND_SLACK_M,
};
use crate::world::predict::{min_distance_sq_linear, piece_within, Pieces};
use crate::world::{ObstacleSnapshot, ObstacleTrajectory};

/// One point a segment of a plan, e.g. its end (inline, as its segments).
type PerSegment = SmallVec<[Vec2; 6]>;
/// A plan's [`robot_sweep`] (inline, one piece a segment).
type Sweep = SmallVec<[(Vec2, Vec2, f64); 6]>;
/// Indices of conflicting obstacles (inline: no allocation for up to 16).
pub type Conflicts = SmallVec<[usize; 16]>;

/// A direction the avoidance scheme accepted.
#[derive(Debug, Clone)]
pub struct Choice<'p> {
    /// Correction of the planned direction, deg (negative = left).
    pub correction_deg: f64,
    /// Its plan: the uncorrected direction's is borrowed (the planned step's own).
    pub plan: Cow<'p, StepPlan>,
    /// Smallest predicted clearance of the checked obstacles, m (infinite if none).
    pub min_clearance: f64,
}

/// The predicted conflicts of one direction with the `checked` obstacles and the smallest
/// clearance among them. With `need_min` false (an unrecorded run, where the minimum is
/// never read) only the conflicts are exact and the minimum is returned as infinite: every
/// obstacle whose lower bound reaches the margin is skipped, which leaves the conflicts, and
/// so every decision, bit-identical.
pub fn conflicts_of(
    plan: &StepPlan,
    start: Vec2,
    snapshot: &[ObstacleSnapshot],
    checked: &[usize],
    robot_radius: f64,
    model: &ModelParams,
    need_min: bool,
) -> (Conflicts, f64) {
    let margin = model.avoidance_clearance_m;
    let mut conflicts = Conflicts::new();
    let mut min_clear = f64::INFINITY;
    let (reach, horizon) = (plan.length(), plan.duration());
    let bound = |i: usize| {
        clearance_lower_bound(start, reach, horizon, &snapshot[i], robot_radius) - BOUND_SLACK_M
    };
    let pred = Predictor::new(model, plan.t0);
    let sample_secs = model.prediction_sample_secs;
    // The plan's samples, made when an obstacle first needs them.
    let mut samples = Samples::new();
    let proven = |i: usize, threshold: f64| {
        prediction_clears(
            plan,
            &pred,
            &snapshot[i],
            robot_radius,
            sample_secs,
            threshold,
        )
    };
    let t_end = plan.t_end();
    let mut sweep: Option<Sweep> = None;
    let mut swept_clear = |i: usize, threshold: f64| {
        let o = &snapshot[i];
        if passes_clear(start, reach, &pred, o, t_end, threshold + robot_radius) {
            return true;
        }
        let sweep = sweep.get_or_insert_with(|| robot_sweep(plan));
        sweeps_clear(sweep, &pred, o, t_end, threshold + robot_radius)
    };
    if !need_min {
        let mut ends = PerSegment::new();
        for &i in checked {
            if bound(i) >= margin || swept_clear(i, margin) {
                continue;
            }
            // Nearly every obstacle that gets here conflicts: the quick look first, then
            // the proof of clearance, then every sample.
            let o = &snapshot[i];
            if ends.is_empty() {
                ends.extend(plan.segments.iter().map(|s| s.end().0));
            }
            if within_at_closest(plan, &ends, &pred, o, robot_radius, margin, sample_secs)
                || !proven(i, margin)
                    && predicted_within(
                        &pred,
                        sampled(&mut samples, plan, sample_secs),
                        o,
                        robot_radius,
                        margin,
                    )
            {
                conflicts.push(i);
            }
        }
        return (conflicts, min_clear);
    }
    // Exact clearances only where they can matter: an obstacle whose lower bound exceeds
    // both the margin and the running minimum can neither conflict nor lower the minimum, so
    // skipping it leaves every result bit-identical. The obstacle of the smallest bound goes
    // first to set the minimum early.
    // In order of increasing bound, so that the minimum falls early and more obstacles are
    // skipped; the minimum does not depend on the order, and the conflicts are reported in
    // the order of `checked`.
    let mut order: SmallVec<[(f64, usize); 64]> = checked.iter().map(|&i| (bound(i), i)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (b, i) in order {
        if b > min_clear && b >= margin {
            // Every later obstacle has a larger bound: none can conflict or lower the minimum.
            break;
        }
        let threshold = margin.max(min_clear);
        if swept_clear(i, threshold) || proven(i, threshold) {
            // Neither a conflict nor below the minimum so far.
            continue;
        }
        let list = sampled(&mut samples, plan, sample_secs);
        let c = predicted_clearance(&pred, list, &snapshot[i], robot_radius);
        min_clear = min_clear.min(c);
        if c < margin {
            conflicts.push(i);
        }
    }
    conflicts.sort_by_key(|&i| checked.iter().position(|&j| j == i));
    (conflicts, min_clear)
}

/// `plan`'s samples every `sample_secs` in `buf`, made there the first time (empty: not yet).
fn sampled<'s>(buf: &'s mut Samples, plan: &StepPlan, sample_secs: f64) -> &'s Samples {
    if buf.is_empty() {
        plan.samples_into(sample_secs, buf);
    }
    buf
}

/// Whether one sample interval, the one about the time the robot's segment chords come
/// closest to obstacle `o`, is already inside the margin: then [`predicted_within`] holds
/// (it asks whether any interval is), without the other samples. Nearly every obstacle that
/// gets this far conflicts. Only for an obstacle predicted straight over the whole step,
/// whose predicted position on an interval is then read exactly as `predicted_within` reads
/// it; false (not known) otherwise. `ends` are the segments' end positions.
fn within_at_closest(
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
fn robot_sweep(plan: &StepPlan) -> Sweep {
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
fn sweeps_clear(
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
fn passes_clear(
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

/// The avoidance search: the smallest correction (in `avoidance_step_deg` steps, either
/// side, up to `avoidance_max_deg`) whose plan (`plan_for(correction_deg)`) is free of
/// predicted conflicts with the `checked` obstacles, keeps the robot in the field and is
/// feasible. When recording, every rejected direction is listed in `msg.blocked`. Returns
/// the choice (None: no free direction) and the conflicts of the uncorrected direction. With `record` false the
/// clearances are computed only where they decide (both sides of a magnitude free).
#[allow(clippy::too_many_arguments)]
pub fn search<'p>(
    plan_for: impl Fn(f64) -> Cow<'p, StepPlan>,
    start: Vec2,
    snapshot: &[ObstacleSnapshot],
    checked: &[usize],
    robot_radius: f64,
    model: &ModelParams,
    record: bool,
    msg: &mut AvoidanceMsg,
) -> (Option<Choice<'p>>, Conflicts) {
    let conflicts = |plan: &StepPlan, need_min: bool| {
        conflicts_of(
            plan,
            start,
            snapshot,
            checked,
            robot_radius,
            model,
            need_min,
        )
    };
    let plan0 = plan_for(0.0);
    let (conflicts0, clear0) = conflicts(&plan0, record);
    if conflicts0.is_empty() && plan0.inside_field() {
        return (
            Some(Choice {
                correction_deg: 0.0,
                plan: plan0,
                min_clearance: clear0,
            }),
            conflicts0,
        );
    }
    // The blocked directions are only ever recorded.
    if record {
        msg.blocked.push(BlockedDirection {
            correction_deg: 0.0,
            obstacles: conflicts0.iter().map(|&i| snapshot[i].id).collect(),
            field: !plan0.inside_field(),
            infeasible: false,
        });
    }
    let n = (model.avoidance_max_deg / model.avoidance_step_deg).floor() as usize;
    for k in 1..=n {
        let mag = k as f64 * model.avoidance_step_deg;
        let ok = |p: &StepPlan, cf: &[usize]| {
            cf.is_empty() && p.inside_field() && p.kinematically_feasible()
        };
        let side = |c: f64| {
            let p = plan_for(c);
            // Unrecorded, the conflicts of a direction that is out anyway are never read.
            let (cf, mc) = if record || ok(&p, &[]) {
                conflicts(&p, record)
            } else {
                (Conflicts::new(), f64::INFINITY)
            };
            (c, p, cf, mc)
        };
        let mut pair = [side(-mag), side(mag)];
        if !record && pair.iter().all(|(_, p, cf, _)| ok(p, cf)) {
            // Both sides free: the larger clearance decides, so compute it.
            for e in pair.iter_mut() {
                e.3 = conflicts(&e.1, true).1;
            }
        }
        // At equal magnitude, prefer the side with the larger predicted clearance (the
        // order a stable sort of the pair would give; the plans stay where they are).
        let before = |a: &(f64, Cow<StepPlan>, Conflicts, f64),
                      b: &(f64, Cow<StepPlan>, Conflicts, f64)| {
            b.3.partial_cmp(&a.3)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal))
                .is_lt()
        };
        let order = if before(&pair[1], &pair[0]) {
            [1, 0]
        } else {
            [0, 1]
        };
        for j in order {
            let (c, p, cf, _) = &pair[j];
            if ok(p, cf) {
                let [a, b] = pair;
                let (c, p, _, mc) = if j == 0 { a } else { b };
                return (
                    Some(Choice {
                        correction_deg: c,
                        plan: p,
                        min_clearance: mc,
                    }),
                    conflicts0,
                );
            }
            if record {
                msg.blocked.push(BlockedDirection {
                    correction_deg: *c,
                    obstacles: cf.iter().map(|&i| snapshot[i].id).collect(),
                    field: !p.inside_field(),
                    infeasible: !p.kinematically_feasible(),
                });
            }
        }
    }
    (None, conflicts0)
}

/// First contact of the robot's executed motion with any obstacle that `counts(t, i)`
/// accepts, found by conservative advancement (the gap can shrink no faster than the bound
/// on the relative speed) with a 1 ms floor on the advance. Contacts that do not count are
/// collected in `ignored` (time, obstacle index) and skipped until the circles separate.
pub fn first_contact(
    plan: &StepPlan,
    traj: &ObstacleTrajectory,
    robot_radius: f64,
    counts: impl Fn(f64, usize) -> bool,
    ignored: &mut Vec<(f64, usize)>,
) -> Option<(f64, usize)> {
    let t_end = plan.t_end();
    let robot_speed = plan.max_speed();
    let mut hit: Option<(f64, usize)> = None;
    // An obstacle farther than the robot's path plus its own largest travel cannot touch
    // the robot during the plan: skipping it changes nothing (the advancement below would
    // only find positive gaps).
    let (start, _, _) = plan.at(plan.t0);
    let (length, duration) = (plan.length(), t_end - plan.t0);
    // `plan.at`, the position alone.
    let robot_at = |t: f64| -> Vec2 {
        for s in &plan.segments {
            if t <= s.t0 + s.duration {
                return s.pos_at(t - s.t0);
            }
        }
        plan.segments
            .last()
            .map(|s| s.end().0)
            .unwrap_or_else(Vec2::zeros)
    };
    let provable = t_end <= traj.horizon();
    for (i, at_t0) in traj.positions(plan.t0).enumerate() {
        let r = robot_radius + traj.radius(i);
        let reach = length + traj.path_speed(i) * duration;
        if (start - at_t0).norm() - r - reach > BOUND_SLACK_M {
            continue;
        }
        // A robot that stays where it is (standing, or rotating in place) is as close to the
        // obstacle as its path's distance: the proof below cannot do better than that.
        if provable
            && (path_distance(start, traj, i, (plan.t0, at_t0), t_end) - r - length > PROOF_SLACK_M
                || length > 0.0 && stays_clear(plan, traj, i, r))
        {
            // The gap is positive over the whole motion: the advancement below would only
            // find positive gaps.
            continue;
        }
        // The gap to this obstacle shrinks no faster than the robot's and its own top speeds.
        let v_rel = robot_speed + traj.path_speed(i);
        let gap_at = |t: f64| (robot_at(t) - traj.position(i, t)).norm() - r;
        let mut t = plan.t0;
        let mut inside = false;
        // The last look that saw the circles apart, if any.
        let mut apart_at: Option<f64> = None;
        // While inside, the circles overlap for certain until this time: the gap grows no
        // faster than `v_rel`, so the steps before it need not look (they would change
        // nothing), which leaves every step's time, and the result, the same.
        let mut overlap_until = f64::NEG_INFINITY;
        loop {
            // A contact at `th` or later is not the first: stop once the circles are known
            // apart or touching from before it (a look after `th` that follows an apart one
            // before it can still find an earlier contact in between).
            if hit.is_some_and(|(th, _)| t >= th && (inside || apart_at.is_none_or(|a| a >= th))) {
                break;
            }
            if inside && t < overlap_until {
                if t >= t_end {
                    break;
                }
                t = next_look(t, 0.0, true, v_rel, t_end);
                continue;
            }
            let mut gap = gap_at(t);
            if gap <= 0.0 {
                if !inside {
                    if let Some(lo) = apart_at {
                        t = contact_time(lo, t, t_end, gap_at);
                        gap = gap_at(t);
                    }
                    if hit.is_some_and(|(th, _)| t >= th) {
                        break;
                    }
                    if counts(t, i) {
                        hit = Some((t, i));
                        break;
                    }
                    ignored.push((t, i));
                    inside = true;
                }
            } else {
                inside = false;
                apart_at = Some(t);
            }
            if inside && v_rel > 0.0 {
                overlap_until = t + (-gap - OVERLAP_SLACK_M) / v_rel;
            }
            if t >= t_end {
                break;
            }
            t = next_look(t, gap, inside, v_rel, t_end);
        }
    }
    hit
}

/// Resolution of a contact's time, s (2^-20 s, about 1 us: the robot and an obstacle move
/// about 1 um in it).
pub const CONTACT_RESOLUTION_S: f64 = 1.0 / 1_048_576.0;

/// The time of a contact the advancement found between a look at `apart` that saw a gap
/// and one at `touching` (at most `t_end`) that saw none: the first multiple of
/// [`CONTACT_RESOLUTION_S`] at or after the circles touch, found by bisection over the
/// multiples with the gap taken to change sign once in between (the interval is one
/// advancement step, 1 ms when the circles are about to touch), or `touching` when the
/// multiple after it is past `t_end` or sees the circles apart again. The answer does not
/// depend on where in the approach the looks fell, only on the motion.
fn contact_time(apart: f64, touching: f64, t_end: f64, gap_at: impl Fn(f64) -> f64) -> f64 {
    let q = CONTACT_RESOLUTION_S;
    // Multiples k q with apart < k q, the last at or after `touching`.
    let (mut lo, mut hi) = ((apart / q).floor() as i64, (touching / q).ceil() as i64);
    let last = hi as f64 * q;
    if hi <= lo || last > touching && (last > t_end || gap_at(last) > 0.0) {
        return touching;
    }
    // gap(lo q) > 0 (or lo q <= apart) and gap(hi q) <= 0.
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if gap_at(mid as f64 * q) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi as f64 * q
}

/// The time of the advancement's look after one at `t` that saw `gap`: 10 ms on while the
/// circles overlap (`inside`), else as far as the gap can close at `v_rel`, 1 ms at least.
fn next_look(t: f64, gap: f64, inside: bool, v_rel: f64, t_end: f64) -> f64 {
    let adv = if inside {
        0.01
    } else if v_rel > 0.0 {
        (gap / v_rel).max(1e-3)
    } else {
        t_end - t
    };
    (t + adv).min(t_end)
}

/// Depth of overlap below which [`first_contact`] does not rely on the circles overlapping
/// between looks, m: far above the round-off of a gap (O(1e-15) m).
const OVERLAP_SLACK_M: f64 = 1e-9;

/// Margin by which [`stays_clear`] must prove the gap positive, m: far above the round-off
/// of its bounds (O(1e-13)) and of the obstacles' straightness (O(1e-8) over a run).
const PROOF_SLACK_M: f64 = 1e-6;

/// Halvings of a segment piece in [`stays_clear`] before it gives up (pieces of 1/64 of a
/// segment at most).
const PROOF_DEPTH: u32 = 6;

/// The distance from `p` to obstacle `i`'s path from `ta` (where it is at `from`) to `tb` (a
/// polyline through its bends): a robot that stays within its path length of `p` (its start)
/// comes no closer to the obstacle than this less that length.
fn path_distance(
    p: Vec2,
    traj: &ObstacleTrajectory,
    i: usize,
    (ta, from): (f64, Vec2),
    tb: f64,
) -> f64 {
    let mut from = from;
    let mut best = f64::INFINITY;
    for t in traj.bends_between(i, ta, tb).chain(std::iter::once(tb)) {
        let to = traj.position(i, t);
        best = best.min(min_distance_sq_linear(p, p, from, to));
        from = to;
    }
    best.sqrt()
}

/// Whether the robot's motion under `plan` stays more than [`PROOF_SLACK_M`] away from
/// contact with obstacle `i` (`r`: the sum of both radii) over the whole plan; false when
/// that is not proven (the caller then checks exactly).
fn stays_clear(plan: &StepPlan, traj: &ObstacleTrajectory, i: usize, r: f64) -> bool {
    let bend_error = |ta: f64, tb: f64, oa: Vec2, ob: Vec2| {
        traj.bends_between(i, ta, tb)
            .map(|t| (traj.position(i, t) - (oa + (ob - oa) * ((t - ta) / (tb - ta)))).norm())
            .fold(0.0, f64::max)
    };
    motion_clears(
        plan,
        |t| traj.position(i, t),
        bend_error,
        |_| 0.0,
        r + PROOF_SLACK_M,
    )
}

/// Whether [`predicted_clearance`] of obstacle `o` against `plan`'s samples every
/// `sample_secs` provably exceeds `threshold` (by [`PROOF_SLACK_M`]): the samples' polyline
/// is within `A hs^2 / 8` of the exact motion on a segment whose samples are `hs` apart, so
/// the proof of [`motion_clears`] against the predicted motion, with that as its extra
/// margin, bounds the clearance from below.
fn prediction_clears(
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

/// Whether the distance between the robot's motion under `plan` and an obstacle's centre
/// moving as `obstacle(t)` provably exceeds `threshold` plus, on each segment, `extra(s)`
/// over the whole plan. `bend_error(ta, tb, o(ta), o(tb))` bounds the obstacle's distance
/// from its chord over `[ta, tb]` (0 where its motion is linear). On a piece of a segment
/// the robot's position is within `A h^2 / 8` of its chord (`A` the bound on its
/// acceleration: `|a|` on a straight line, `v w` on an arc, 0 in place), so the distance of
/// the two chords' relative motion (exact for two linear motions) less both errors is a
/// lower bound of the true distance. Pieces whose bound fails are halved, down to
/// [`PROOF_DEPTH`].
fn motion_clears(
    plan: &StepPlan,
    obstacle: impl Fn(f64) -> Vec2,
    bend_error: impl Fn(f64, f64, Vec2, Vec2) -> f64,
    extra: impl Fn(&crate::robot::Segment) -> f64,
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
fn segment_accel_bound(s: &crate::robot::Segment) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ModelParams, RobotParams};
    use crate::robot::{plan_step, RobotState, StepRequest};
    use crate::world::{Obstacle, Scenario};

    fn one_obstacle(x: f64, y: f64, vx: f64, vy: f64, radius: f64) -> Scenario {
        Scenario {
            case: 1,
            seed: None,
            obstacles: vec![Obstacle {
                id: 0,
                x,
                y,
                vx,
                vy,
                radius,
            }],
        }
    }

    #[test]
    fn wall_prediction_follows_the_simulated_reflections() {
        // Into the corner: two wall bounces within 30 s.
        let sc = one_obstacle(19.0, 18.5, 0.2, 0.15, 0.5);
        let traj = ObstacleTrajectory::new(&sc, 20.0, 0.05, 40.0);
        let m = ModelParams::default();
        for t0 in [0.0, 3.0, 7.5] {
            let o = traj.snapshot(t0)[0];
            let pred = Predictor::new(&m, t0);
            for k in 0..=60 {
                let t = t0 + k as f64 * 0.5;
                let d = (pred.at(&o, t) - traj.position(0, t)).norm();
                assert!(d < 1e-9, "t0 {t0} t {t}: {d}");
            }
        }
        // The straight prediction leaves the field.
        let straight = Predictor {
            t0: 0.0,
            field: None,
        };
        let o = traj.snapshot(0.0)[0];
        assert!(straight.at(&o, 20.0).x > 20.0);
    }

    #[test]
    fn bounce_off_the_wall_ahead_is_a_conflict_only_under_walls() {
        // Robot drives up along x = 17 from y = 10 at 0.2 m/s; an obstacle near the right
        // wall moves right, bounces back at t = 1 s and crosses x = 17 at t = 13.5 s, when
        // the robot is at its height. Straight, it would leave the field.
        let r = RobotParams::default();
        let s = RobotState {
            pos: Vec2::new(17.0, 10.0),
            heading_rad: std::f64::consts::FRAC_PI_2,
            speed_mps: 0.2,
        };
        let plan = plan_step(
            &s,
            &StepRequest {
                t0: 0.0,
                heading_rad: std::f64::consts::FRAC_PI_2,
                accel_mps2: 0.05,
                stop_at: None,
            },
            &r,
            &ModelParams::default(),
        );
        let o = ObstacleSnapshot {
            id: 0,
            pos: Vec2::new(19.3, 12.7),
            vel: Vec2::new(0.2, 0.0),
            radius: 0.5,
        };
        let samples = plan.samples(0.25);
        let walls = Predictor {
            t0: 0.0,
            field: Some(20.0),
        };
        let straight = Predictor {
            t0: 0.0,
            field: None,
        };
        let cw = predicted_clearance(&walls, &samples, &o, r.radius_m);
        let cs = predicted_clearance(&straight, &samples, &o, r.radius_m);
        assert!(cw < 0.05, "walls: {cw}");
        assert!(cs > 0.5, "straight: {cs}");
        // And against a brute-force scan of the reflected motion at 1 ms.
        let mut brute = f64::INFINITY;
        for k in 0..=16000 {
            let t = k as f64 * 0.001;
            let ox = 19.5 - (19.3 + 0.2 * t - 19.5).abs();
            let d = (plan.at(t).0 - Vec2::new(ox, 12.7)).norm() - r.radius_m - 0.5;
            brute = brute.min(d);
        }
        assert!(
            (cw - brute).abs() < 0.02,
            "walls {cw} vs brute force {brute}"
        );
    }

    /// A step from `pos` at 0.2 m/s heading +x, starting at `t0`, that turns to `heading_rad`
    /// (deceleration, arc, acceleration, cruise).
    fn turning_step(pos: Vec2, t0: f64, heading_rad: f64, accel_mps2: f64) -> StepPlan {
        let s = RobotState {
            pos,
            heading_rad: 0.0,
            speed_mps: 0.2,
        };
        let req = StepRequest {
            t0,
            heading_rad,
            accel_mps2,
            stop_at: None,
        };
        plan_step(&s, &req, &RobotParams::default(), &ModelParams::default())
    }

    #[test]
    fn stays_clear_only_when_a_fine_scan_finds_no_contact() {
        // A turning step (deceleration, arc, acceleration, cruise) against obstacles that
        // cross its path at many offsets, some bouncing off the wall at x = 20.
        let r = RobotParams::default();
        let plan = turning_step(Vec2::new(14.0, 10.0), 0.0, 0.6, 0.05);
        let (mut proven, mut touching) = (0, 0);
        for k in 0..60 {
            let x = 11.0 + 0.14 * k as f64;
            let sc = one_obstacle(x, 12.8, 0.15, -0.12, 0.3);
            let traj = ObstacleTrajectory::new(&sc, 20.0, 0.05, 20.0);
            let rsum = r.radius_m + 0.3;
            let min_gap = (0..=16000)
                .map(|j| {
                    let t = j as f64 * 0.001;
                    (plan.at(t).0 - traj.position(0, t)).norm() - rsum
                })
                .fold(f64::INFINITY, f64::min);
            if stays_clear(&plan, &traj, 0, rsum) {
                proven += 1;
                assert!(min_gap > 0.0, "x {x}: proven clear, min gap {min_gap}");
            }
            touching += usize::from(min_gap <= 0.0);
        }
        assert!(
            proven > 10 && touching > 3,
            "{proven} proven, {touching} touching"
        );
    }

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
    fn ground_truth_finds_a_crossing_obstacle_mid_step() {
        let r = RobotParams::default();
        let m = ModelParams::default();
        let s = RobotState {
            pos: Vec2::new(2.0, 10.0),
            heading_rad: 0.0,
            speed_mps: 0.2,
        };
        let plan = plan_step(
            &s,
            &StepRequest {
                t0: 0.0,
                heading_rad: 0.0,
                accel_mps2: 0.05,
                stop_at: None,
            },
            &r,
            &m,
        );
        // Robot at x = 2 + 0.2 t; obstacle crosses y = 10 at x = 3.6 at t = 8 s.
        let sc = Scenario {
            case: 1,
            seed: None,
            obstacles: vec![Obstacle {
                id: 0,
                x: 3.6,
                y: 11.6,
                vx: 0.0,
                vy: -0.2,
                radius: 0.3,
            }],
        };
        let traj = ObstacleTrajectory::new(&sc, 20.0, 0.05, 20.0);
        let (t, i) = first_contact(&plan, &traj, r.radius_m, |_, _| true, &mut Vec::new())
            .expect("collision");
        assert_eq!(i, 0);
        assert!(t > 5.0 && t < 8.0, "{t}");
        // The contact time is the first multiple of the resolution at which the circles
        // touch: no gap there, a gap one multiple before.
        let gap = |t: f64| (plan.at(t).0 - traj.position(0, t)).norm() - r.radius_m - 0.3;
        assert_eq!((t / CONTACT_RESOLUTION_S).fract(), 0.0, "{t}");
        assert!(gap(t) <= 0.0 && gap(t) > -1e-5, "{}", gap(t));
        assert!(gap(t - CONTACT_RESOLUTION_S) > 0.0);
    }

    /// The advancement of [`first_contact`] without its shortcuts (no bound, no proof, a look
    /// at every step while inside) and with the looser bound on the relative speed that holds
    /// for every obstacle at once: it looks at other times, but the contacts it finds, with
    /// their times refined on the same lattice, must be the same.
    fn plain_contact(
        plan: &StepPlan,
        traj: &ObstacleTrajectory,
        robot_radius: f64,
        counts: impl Fn(f64, usize) -> bool,
        ignored: &mut Vec<(f64, usize)>,
    ) -> Option<(f64, usize)> {
        let t_end = plan.t_end();
        let v_rel = plan.max_speed() + traj.speed_bound();
        let mut hit: Option<(f64, usize)> = None;
        for i in 0..traj.len() {
            let r = robot_radius + traj.radius(i);
            let gap_at = |t: f64| (plan.at(t).0 - traj.position(i, t)).norm() - r;
            let (mut t, mut inside, mut apart_at) = (plan.t0, false, None);
            loop {
                if hit
                    .is_some_and(|(th, _)| t >= th && (inside || apart_at.is_none_or(|a| a >= th)))
                {
                    break;
                }
                let mut gap = gap_at(t);
                if gap <= 0.0 {
                    if !inside {
                        if let Some(lo) = apart_at {
                            t = contact_time(lo, t, t_end, gap_at);
                            gap = gap_at(t);
                        }
                        if hit.is_some_and(|(th, _)| t >= th) {
                            break;
                        }
                        if counts(t, i) {
                            hit = Some((t, i));
                            break;
                        }
                        ignored.push((t, i));
                        inside = true;
                    }
                } else {
                    inside = false;
                    apart_at = Some(t);
                }
                if t >= t_end {
                    break;
                }
                t = next_look(t, gap, inside, v_rel, t_end);
            }
        }
        hit
    }

    #[test]
    fn contacts_are_those_of_the_plain_advancement() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (r, m) = (RobotParams::default(), ModelParams::default());
        let (mut contacts, mut passes) = (0, 0);
        for k in 0..300 {
            let pos = Vec2::new(rng.random_range(4.0..16.0), rng.random_range(4.0..16.0));
            let state = RobotState {
                pos,
                heading_rad: rng.random_range(-3.1..3.1),
                speed_mps: [0.0, 0.1, 0.2][k % 3],
            };
            let t0 = 4.0;
            let plan = if k % 2 == 0 {
                StepPlan::stationary(&state, t0, r.dt_secs)
            } else {
                let req = StepRequest {
                    t0,
                    heading_rad: rng.random_range(-3.1..3.1),
                    accel_mps2: 0.05,
                    stop_at: None,
                };
                plan_step(&state, &req, &r, &m)
            };
            // Obstacles aimed at the robot's start, some fast enough to pass through it.
            let obstacles = (0..4)
                .map(|id| {
                    let a: f64 = rng.random_range(-3.1..3.1);
                    let d: f64 = rng.random_range(0.2..3.0);
                    let speed: f64 = rng.random_range(0.02..0.3);
                    let (x, y) = (pos.x + d * a.cos(), pos.y + d * a.sin());
                    Obstacle {
                        id,
                        x: x.clamp(0.5, 19.5),
                        y: y.clamp(0.5, 19.5),
                        vx: -speed * a.cos(),
                        vy: -speed * a.sin(),
                        radius: rng.random_range(0.1..0.4),
                    }
                })
                .collect();
            let sc = Scenario {
                case: 1,
                seed: None,
                obstacles,
            };
            let traj = ObstacleTrajectory::new(&sc, 20.0, 0.05, 30.0);
            // Contacts count only after 10 s, so that earlier ones are passed through.
            let counts = |t: f64, _: usize| t > 10.0;
            let (mut fast_ignored, mut plain_ignored) = (Vec::new(), Vec::new());
            let fast = first_contact(&plan, &traj, r.radius_m, counts, &mut fast_ignored);
            let plain = plain_contact(&plan, &traj, r.radius_m, counts, &mut plain_ignored);
            assert_eq!(fast, plain, "scene {k}");
            assert_eq!(fast_ignored, plain_ignored, "scene {k}");
            contacts += usize::from(fast.is_some());
            passes += fast_ignored.len();
        }
        assert!(
            contacts > 30 && passes > 30,
            "{contacts} contacts, {passes} passes"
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
