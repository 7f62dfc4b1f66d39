//! The step planner (SPEC 5): the exact segments of one time step for a new direction and
//! acceleration (alignment aside), with the turn, the speed change, the cruise and the final
//! approach that stops at G, and the checks of SPEC 4.

use super::{Checks, ConstraintCheck, Phase, RobotState, Segment, Segments, StepPlan, FIELD_CHECK};
use crate::math::{bearing, unit, wrap_pi, Vec2};
use crate::params::{ModelParams, RobotParams};

/// Everything the step planner needs besides the state.
pub struct StepRequest {
    pub t0: f64,
    /// New direction of motion, rad.
    pub heading_rad: f64,
    /// Planned acceleration a_k, m/s^2.
    pub accel_mps2: f64,
    /// If set, the step is the final approach and stops at this point.
    pub stop_at: Option<Vec2>,
}

/// Builds the exact motion of one step (SPEC 5) and checks it against SPEC 4.
pub fn plan_step(
    state: &RobotState,
    req: &StepRequest,
    robot: &RobotParams,
    model: &ModelParams,
) -> StepPlan {
    plan_step_with(state, req, robot, model, true)
}

/// [`plan_step`], with `exact_field` false for a plan whose checks are read only for whether
/// they hold (an unrecorded run): when a bound proves the robot inside the field over the
/// whole step, the field check's value is that bound (a lower bound on the clearance, above
/// 0) instead of the clearance itself. Every check holds or fails as in [`plan_step`], and
/// every other value is the same.
pub fn plan_step_with(
    state: &RobotState,
    req: &StepRequest,
    robot: &RobotParams,
    model: &ModelParams,
    exact_field: bool,
) -> StepPlan {
    // The plan is built where it will be returned (its segments and checks are a
    // kilobyte: they are not moved about).
    let mut plan = StepPlan {
        t0: req.t0,
        segments: Segments::new(),
        checks: Checks::new(),
        final_approach: req.stop_at.is_some(),
    };
    let turn = if let Some(goal) = req.stop_at {
        // Aim so that the straight part after the turn heads exactly at the goal: solve
        // f(h) = bearing(G - turn_end(h)) - h = 0 by the secant method. `plan` keeps the
        // turn of the last try.
        let f = |h: f64, plan: &mut StepPlan| {
            plan.segments.clear();
            plan.checks.clear();
            let turn = build(state, req, h, robot, model, plan);
            (wrap_pi(bearing(goal - turn.end.0) - h), turn)
        };
        let mut h0 = bearing(goal - state.pos);
        let (mut e0, mut turn) = f(h0, &mut plan);
        let mut h1 = wrap_pi(h0 + e0);
        for _ in 0..30 {
            if e0.abs() < 1e-12 {
                break;
            }
            let (e1, t1) = f(h1, &mut plan);
            turn = t1;
            if e1.abs() < 1e-12 || (e1 - e0).abs() < 1e-15 {
                break;
            }
            let h2 = wrap_pi(h1 - e1 * wrap_pi(h1 - h0) / (e1 - e0));
            h0 = h1;
            e0 = e1;
            h1 = h2;
        }
        turn
    } else {
        build(state, req, req.heading_rad, robot, model, &mut plan)
    };
    finish(&mut plan, turn, req, robot, model, exact_field);
    plan
}

/// Where the turn part of a step leaves the robot: its end (position, heading, speed) and
/// the time it took.
struct Turn {
    end: (Vec2, f64, f64),
    elapsed: f64,
}

fn push(
    segs: &mut Segments,
    t: &mut f64,
    phase: Phase,
    duration: f64,
    from: (Vec2, f64, f64),
    accel: f64,
    rate: f64,
) -> (Vec2, f64, f64) {
    let s = Segment {
        phase,
        t0: *t,
        duration,
        p0: from.0,
        heading0_rad: from.1,
        dir0: unit(from.1),
        v0_mps: from.2,
        accel_mps2: accel,
        turn_rate_rps: rate,
    };
    *t += duration;
    segs.push(s);
    s.end()
}

/// The turn part of a step (deceleration + arc, or rotation from rest), with its checks,
/// into `plan` (empty).
fn build(
    state: &RobotState,
    req: &StepRequest,
    heading: f64,
    robot: &RobotParams,
    model: &ModelParams,
    plan: &mut StepPlan,
) -> Turn {
    let dt = robot.dt_secs;
    let (segs, checks) = (&mut plan.segments, &mut plan.checks);
    let mut t = req.t0;
    let mut cur = (state.pos, state.heading_rad, state.speed_mps);
    let dtheta = wrap_pi(heading - state.heading_rad);
    let max_rate = robot.steer_rate_max_dps.to_radians();
    let mut steer = 0.0f64;
    let mut curvature_needed = 0.0f64;
    let mut turn_speed = f64::INFINITY;
    let mut lateral = 0.0f64;
    if dtheta.abs() > model.turn_threshold_deg.to_radians() {
        if state.speed_mps < robot.speed_min_mps {
            // At rest: rotate in place like the alignment, at most at the steering-rate limit.
            let dur = (dt / 4.0).max(dtheta.abs() / max_rate);
            steer = dtheta.abs() / dur;
            cur = push(
                segs,
                &mut t,
                Phase::Rotation,
                dur,
                (cur.0, cur.1, 0.0),
                0.0,
                dtheta / dur,
            );
        } else {
            let v_turn = state.speed_mps / 2.0;
            let decel = -(state.speed_mps - v_turn) / (dt / 8.0);
            cur = push(segs, &mut t, Phase::Deceleration, dt / 8.0, cur, decel, 0.0);
            let rate = dtheta / (dt / 4.0);
            steer = rate.abs();
            cur = push(
                segs,
                &mut t,
                Phase::Turn,
                dt / 4.0,
                (cur.0, cur.1, v_turn),
                0.0,
                rate,
            );
            curvature_needed = robot.rho_min_m * rate.abs();
            turn_speed = v_turn;
            lateral = v_turn * rate.abs();
        }
    }
    checks.push(ConstraintCheck::upper(
        "steering_rate_dps",
        steer.to_degrees(),
        robot.steer_rate_max_dps,
    ));
    if turn_speed.is_finite() {
        // Eq. 7: v >= rho_min phi_dot (equivalently rho = v / phi_dot >= rho_min).
        checks.push(ConstraintCheck::lower(
            "curvature_speed_mps",
            turn_speed,
            curvature_needed,
        ));
        checks.push(ConstraintCheck::lower(
            "turn_speed_mps",
            turn_speed,
            robot.speed_min_mps,
        ));
    }
    // Eq. 3 during the turn (tangential accel 0 on the arc): sqrt(a^2 + (v^2/rho)^2).
    checks.push(ConstraintCheck::upper(
        "sliding_mps2",
        lateral,
        robot.sliding_limit(),
    ));
    Turn {
        end: cur,
        elapsed: t - req.t0,
    }
}

/// Appends the straight part and the remaining checks.
fn finish(
    plan: &mut StepPlan,
    turn: Turn,
    req: &StepRequest,
    robot: &RobotParams,
    model: &ModelParams,
    exact_field: bool,
) {
    let dt = robot.dt_secs;
    let a = req.accel_mps2;
    let v_k = robot.cruise_speed(a);
    let Turn {
        end: turn_end,
        elapsed,
    } = turn;
    let (segments, checks) = (&mut plan.segments, &mut plan.checks);
    let mut t = req.t0 + elapsed;
    let mut cur = turn_end;
    let remaining = (dt - elapsed).max(0.0);
    let a_pos = a.max(1e-9);
    let mut brake_needed = 0.0f64;
    if let Some(goal) = req.stop_at {
        if segments.is_empty() {
            // No turn: the heading is within the turn threshold (0.5 deg) of G's bearing.
            // The final approach absorbs that residue (a steering of at most 0.5 deg, far
            // inside every limit) so that the robot stops at G, not up to ~3 cm beside it.
            cur.1 = bearing(goal - cur.0);
        }
        let length = (goal - cur.0).dot(&unit(cur.1)).max(0.0);
        let u = cur.2;
        if u * u / (2.0 * a_pos) > length + 1e-12 {
            // Too fast to stop at a: brake harder, straight away (checked below).
            let b = if length > 0.0 {
                u * u / (2.0 * length)
            } else {
                0.0
            };
            brake_needed = b;
            if b > 0.0 {
                push(segments, &mut t, Phase::FinalApproach, u / b, cur, -b, 0.0);
            }
        } else {
            let d_brake_k = v_k * v_k / (2.0 * a_pos);
            let d_change = (v_k * v_k - u * u).abs() / (2.0 * a_pos);
            if u <= v_k && d_change + d_brake_k > length {
                // Triangular profile: accelerate to v_p, then brake at a.
                let vp = ((2.0 * a_pos * length + u * u) / 2.0).sqrt();
                cur = push(
                    segments,
                    &mut t,
                    Phase::Acceleration,
                    (vp - u) / a_pos,
                    cur,
                    a_pos,
                    0.0,
                );
                push(
                    segments,
                    &mut t,
                    Phase::FinalApproach,
                    vp / a_pos,
                    cur,
                    -a_pos,
                    0.0,
                );
            } else {
                let (phase, sign) = if u <= v_k {
                    (Phase::Acceleration, 1.0)
                } else {
                    (Phase::Deceleration, -1.0)
                };
                let d_cruise = length - d_change - d_brake_k;
                if (v_k - u).abs() > 1e-12 {
                    cur = push(
                        segments,
                        &mut t,
                        phase,
                        (v_k - u).abs() / a_pos,
                        cur,
                        sign * a_pos,
                        0.0,
                    );
                }
                if d_cruise > 0.0 && v_k > 0.0 {
                    cur = push(
                        segments,
                        &mut t,
                        Phase::Cruise,
                        d_cruise / v_k,
                        (cur.0, cur.1, v_k),
                        0.0,
                        0.0,
                    );
                }
                push(
                    segments,
                    &mut t,
                    Phase::FinalApproach,
                    v_k / a_pos,
                    (cur.0, cur.1, v_k),
                    -a_pos,
                    0.0,
                );
            }
        }
    } else {
        let u = cur.2;
        if u < v_k {
            let d = ((v_k - u) / a_pos).min(remaining);
            cur = push(segments, &mut t, Phase::Acceleration, d, cur, a_pos, 0.0);
            if remaining - d > 0.0 {
                push(
                    segments,
                    &mut t,
                    Phase::Cruise,
                    remaining - d,
                    (cur.0, cur.1, v_k),
                    0.0,
                    0.0,
                );
            }
        } else if u > v_k {
            let rate = a_pos.max((u - v_k) / remaining.max(1e-9));
            let d = ((u - v_k) / rate).min(remaining);
            cur = push(segments, &mut t, Phase::Deceleration, d, cur, -rate, 0.0);
            if remaining - d > 0.0 {
                push(
                    segments,
                    &mut t,
                    Phase::Cruise,
                    remaining - d,
                    (cur.0, cur.1, v_k),
                    0.0,
                    0.0,
                );
            }
        } else if remaining > 0.0 {
            push(segments, &mut t, Phase::Cruise, remaining, cur, 0.0, 0.0);
        }
    }
    let plan_accel_ok_min = ConstraintCheck::lower("accel_min_mps2", a, robot.accel_min_mps2);
    checks.push(plan_accel_ok_min);
    checks.push(ConstraintCheck::upper(
        "accel_max_mps2",
        a,
        robot.accel_max_mps2,
    ));
    let max_push = segments.iter().map(|s| s.accel_mps2).fold(0.0, f64::max);
    // Eq. 6 as an upper bound on what the motors can deliver.
    checks.push(ConstraintCheck::upper(
        "motor_accel_mps2",
        max_push,
        robot.motor_accel_limit(),
    ));
    let max_brake = segments
        .iter()
        .map(|s| -s.accel_mps2)
        .fold(brake_needed, f64::max);
    checks.push(ConstraintCheck::upper(
        "brake_decel_mps2",
        max_brake,
        robot.accel_max_mps2,
    ));
    let vmax = plan.max_speed();
    plan.checks.push(ConstraintCheck::upper(
        "speed_max_mps",
        vmax,
        robot.speed_max_mps,
    ));
    plan.checks.push(ConstraintCheck::lower(
        "cruise_speed_min_mps",
        v_k,
        robot.speed_min_mps,
    ));
    // Eq. 1: no velocity across the heading; holds by construction of the segments.
    plan.checks.push(ConstraintCheck::upper(
        "nonholonomic_lateral_mps",
        0.0,
        1e-9,
    ));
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
    let clearance = if !exact_field && bound > 0.0 {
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

/// Slack of the bounds in [`field_clearance`] and [`plan_step_with`], m: far above the
/// round-off of a sample's position (O(1e-14) m).
const FIELD_BOUND_SLACK_M: f64 = 1e-9;

/// `count` plans of every kind over the field: from rest and moving, turning or not, some
/// final approaches (a deterministic spread for tests).
#[cfg(test)]
pub(crate) fn spread_of_plans(count: usize) -> Vec<StepPlan> {
    let (r, m) = (RobotParams::default(), ModelParams::default());
    spread_of_requests(count)
        .iter()
        .map(|(state, req)| plan_step(state, req, &r, &m))
        .collect()
}

/// The states and requests of [`spread_of_plans`].
#[cfg(test)]
fn spread_of_requests(count: usize) -> Vec<(RobotState, StepRequest)> {
    (0..count)
        .map(|k| {
            let f = k as f64;
            let state = RobotState {
                pos: Vec2::new(0.5 + (f * 0.37) % 19.0, 0.5 + (f * 0.61) % 19.0),
                heading_rad: (f * 0.9) % 6.2 - 3.1,
                speed_mps: [0.0, 0.05, 0.2][k % 3],
            };
            let req = StepRequest {
                t0: 4.0 + f,
                heading_rad: (f * 1.3) % 6.2 - 3.1,
                accel_mps2: 0.005 + (f * 0.007) % 0.045,
                stop_at: (k % 5 == 0).then(|| Vec2::new(19.0, 19.0)),
            };
            (state, req)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_inexact_field_check_holds_exactly_when_the_exact_one_does() {
        let (r, m) = (RobotParams::default(), ModelParams::default());
        let (mut bounded, mut exact) = (0, 0);
        for (state, req) in spread_of_requests(600) {
            let a = plan_step(&state, &req, &r, &m);
            let b = plan_step_with(&state, &req, &r, &m, false);
            assert_eq!(a.segments, b.segments);
            assert_eq!(a.checks.len(), b.checks.len());
            for (x, y) in a.checks.iter().zip(&b.checks) {
                assert_eq!((&x.name, x.limit, x.ok), (&y.name, y.limit, y.ok));
                if x.name == FIELD_CHECK {
                    // A lower bound on the clearance, or the clearance itself.
                    assert!(y.value <= x.value, "{} > {}", y.value, x.value);
                    if y.value == x.value {
                        exact += 1;
                    } else {
                        bounded += 1;
                    }
                } else {
                    assert_eq!(x.value.to_bits(), y.value.to_bits(), "{}", x.name);
                }
            }
        }
        assert!(
            bounded > 100 && exact > 50,
            "{bounded} bounded, {exact} exact"
        );
    }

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
