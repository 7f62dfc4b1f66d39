//! The simulator's ground-truth contact check: the robot's exact motion in an executed step
//! against every obstacle's true motion over continuous time, by conservative advancement
//! after proofs of clearance, with contact times refined to [`CONTACT_RESOLUTION_S`].

use crate::math::Vec2;
use crate::robot::StepPlan;
use crate::world::predict::{min_distance_sq_linear, BOUND_SLACK_M};
use crate::world::ObstacleTrajectory;

use super::proof::{motion_clears, PROOF_SLACK_M};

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
    let (start, _, _) = plan.at(plan.t0);
    let check = ContactCheck {
        plan,
        traj,
        t_end,
        robot_speed: plan.max_speed(),
        start,
        length: plan.length(),
        duration: t_end - plan.t0,
        provable: t_end <= traj.horizon(),
    };
    let mut hit: Option<(f64, usize)> = None;
    for (i, at_t0) in traj.positions(plan.t0).enumerate() {
        let r = robot_radius + traj.radius(i);
        if check.proven_apart(i, at_t0, r) {
            continue;
        }
        if let Some(h) = check.advance(i, r, hit, &counts, ignored) {
            hit = Some(h);
        }
    }
    hit
}

/// One plan's contact check against the obstacles, one at a time.
struct ContactCheck<'a> {
    plan: &'a StepPlan,
    traj: &'a ObstacleTrajectory,
    t_end: f64,
    /// The robot's top speed over the plan, m/s.
    robot_speed: f64,
    /// Where the robot starts.
    start: Vec2,
    /// The plan's path length, m, and duration, s.
    length: f64,
    duration: f64,
    /// The plan ends within the trajectory's horizon (where its bends are known).
    provable: bool,
}

impl ContactCheck<'_> {
    /// `plan.at`, the position alone.
    #[inline]
    fn robot_at(&self, t: f64) -> Vec2 {
        let plan = self.plan;
        for s in &plan.segments {
            if t <= s.t0 + s.duration {
                return s.pos_at(t - s.t0);
            }
        }
        plan.segments
            .last()
            .map(|s| s.end().0)
            .unwrap_or_else(Vec2::zeros)
    }

    /// Whether obstacle `i` (at `at_t0` at the plan's start; `r` the sum of both radii)
    /// provably stays apart from the robot over the whole plan: skipping it changes nothing
    /// (the advancement would only find positive gaps).
    #[inline]
    fn proven_apart(&self, i: usize, at_t0: Vec2, r: f64) -> bool {
        let (traj, start, length) = (self.traj, self.start, self.length);
        // An obstacle farther than the robot's path plus its own largest travel cannot touch
        // the robot during the plan.
        let reach = length + traj.path_speed(i) * self.duration;
        if (start - at_t0).norm() - r - reach > BOUND_SLACK_M {
            return true;
        }
        // A robot that stays where it is (standing, or rotating in place) is as close to the
        // obstacle as its path's distance: the proof below cannot do better than that.
        self.provable
            && (path_distance(start, traj, i, (self.plan.t0, at_t0), self.t_end) - r - length
                > PROOF_SLACK_M
                || length > 0.0 && stays_clear(self.plan, traj, i, r))
    }

    /// The conservative advancement against obstacle `i` (`r` the sum of both radii): its
    /// first contact that counts, if it comes before `hit` (the first so far among the
    /// other obstacles); the contacts that do not count go to `ignored`.
    fn advance(
        &self,
        i: usize,
        r: f64,
        hit: Option<(f64, usize)>,
        counts: &impl Fn(f64, usize) -> bool,
        ignored: &mut Vec<(f64, usize)>,
    ) -> Option<(f64, usize)> {
        let (traj, t_end) = (self.traj, self.t_end);
        // The gap to this obstacle shrinks no faster than the robot's and its own top speeds.
        let v_rel = self.robot_speed + traj.path_speed(i);
        let gap_at = |t: f64| (self.robot_at(t) - traj.position(i, t)).norm() - r;
        let mut t = self.plan.t0;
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
                return None;
            }
            if inside && t < overlap_until {
                if t >= t_end {
                    return None;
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
                        return None;
                    }
                    if counts(t, i) {
                        return Some((t, i));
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
                return None;
            }
            t = next_look(t, gap, inside, v_rel, t_end);
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ModelParams, RobotParams};
    use crate::robot::{plan_step, RobotState, StepRequest};
    use crate::sim::fixtures::{one_obstacle, turning_step};
    use crate::world::{Obstacle, Scenario};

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

    /// A contact: its time and the obstacle's index.
    type Contact = (f64, usize);

    /// An independent reference for [`first_contact`] (sharing neither `next_look` nor
    /// `contact_time` with it): a scan of the gap at every 1024th multiple of
    /// [`CONTACT_RESOLUTION_S`] (about 1 ms, the advancement's floor), and at the first look
    /// that sees a contact, a walk back over every multiple since the last look for the first
    /// one with no gap. A contact that does not count is passed through until a look sees the
    /// circles apart. Returns the first counting contact and every passed-through one before
    /// it.
    fn scanned_contact(
        plan: &StepPlan,
        traj: &ObstacleTrajectory,
        robot_radius: f64,
        counts: impl Fn(f64, usize) -> bool,
    ) -> (Option<Contact>, Vec<Contact>) {
        const STRIDE: i64 = 1024;
        let q = CONTACT_RESOLUTION_S;
        let (k0, k_end) = (
            (plan.t0 / q).round() as i64,
            (plan.t_end() / q).floor() as i64,
        );
        assert_eq!(k0 as f64 * q, plan.t0, "t0 on the lattice");
        let mut hit: Option<Contact> = None;
        let mut passed = Vec::new();
        for i in 0..traj.len() {
            let r = robot_radius + traj.radius(i);
            let gap_at =
                |k: i64| (plan.at(k as f64 * q).0 - traj.position(i, k as f64 * q)).norm() - r;
            let (mut k, mut inside) = (k0, false);
            let mut prev: Option<i64> = None;
            while k <= k_end {
                if gap_at(k) <= 0.0 {
                    if !inside {
                        // The first multiple since the last look with no gap.
                        let first = match prev {
                            Some(p) => (p + 1..=k).find(|&j| gap_at(j) <= 0.0).unwrap_or(k),
                            None => k,
                        };
                        let t = first as f64 * q;
                        if counts(t, i) {
                            if hit.is_none_or(|(th, _)| t < th) {
                                hit = Some((t, i));
                            }
                            break;
                        }
                        passed.push((t, i));
                        inside = true;
                    }
                } else {
                    inside = false;
                }
                prev = Some(k);
                k += STRIDE;
            }
        }
        if let Some((th, _)) = hit {
            passed.retain(|&(t, _)| t < th);
        }
        passed.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (hit, passed)
    }

    #[test]
    fn contacts_are_those_of_a_lattice_scan() {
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
            let mut fast_ignored = Vec::new();
            let fast = first_contact(&plan, &traj, r.radius_m, counts, &mut fast_ignored);
            let (scanned, scanned_ignored) = scanned_contact(&plan, &traj, r.radius_m, counts);
            assert_eq!(fast, scanned, "scene {k}");
            // An obstacle checked before the hit was found records its passes to the end.
            if let Some((th, _)) = fast {
                fast_ignored.retain(|&(t, _)| t < th);
            }
            fast_ignored.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(fast_ignored, scanned_ignored, "scene {k}");
            contacts += usize::from(fast.is_some());
            passes += fast_ignored.len();
        }
        assert!(
            contacts > 30 && passes > 30,
            "{contacts} contacts, {passes} passes"
        );
    }
}
