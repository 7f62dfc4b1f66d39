//! The step planner (docs/MODEL.md, One time step): the exact segments of one time step for
//! a new direction and acceleration (alignment aside), with the turn, the speed change, the
//! cruise and the final approach that stops at G, and the constraint checks (docs/MODEL.md,
//! Robot and constraints).

use super::field::{push_field_check, FieldClearance};
use super::{Checks, ConstraintCheck, Phase, RobotState, Segment, Segments, StepPlan};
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

/// Builds the exact motion of one step and checks it against the constraints.
pub fn plan_step(
    state: &RobotState,
    req: &StepRequest,
    robot: &RobotParams,
    model: &ModelParams,
) -> StepPlan {
    plan_step_with(state, req, robot, model, FieldClearance::Exact)
}

/// [`plan_step`], with the field check's value as `field` says. Every check holds or fails
/// as in [`plan_step`], and every other value is the same.
pub fn plan_step_with(
    state: &RobotState,
    req: &StepRequest,
    robot: &RobotParams,
    model: &ModelParams,
    field: FieldClearance,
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
            let turn = plan_turn(state, req, h, robot, model, plan);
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
        plan_turn(state, req, req.heading_rad, robot, model, &mut plan)
    };
    plan_straight(&mut plan, turn, req, robot, model, field);
    plan
}

/// Where the turn part of a step leaves the robot: its end (position, heading, speed) and
/// the time it took.
struct Turn {
    end: (Vec2, f64, f64),
    elapsed: f64,
}

/// A position, heading (rad) and speed (m/s): where a segment starts or ends.
type Pose = (Vec2, f64, f64);

/// The segments of a step as they are appended one after the other, and the time at which
/// the next one starts.
struct Timeline<'p> {
    segments: &'p mut Segments,
    t: f64,
}

impl Timeline<'_> {
    /// Appends a segment of `duration` from `from` and returns where it ends.
    #[inline]
    fn push(&mut self, phase: Phase, duration: f64, from: Pose, accel: f64, rate: f64) -> Pose {
        // Every segment's `dir0` is `unit(heading0_rad)`: a segment that starts on the last
        // one's heading (after a straight one, the same bits) takes its direction as it is,
        // without a sine and cosine.
        let dir0 = match self.segments.last() {
            Some(last) if last.heading0_rad.to_bits() == from.1.to_bits() => last.dir0,
            _ => unit(from.1),
        };
        let s = Segment {
            phase,
            t0: self.t,
            duration,
            p0: from.0,
            heading0_rad: from.1,
            dir0,
            v0_mps: from.2,
            accel_mps2: accel,
            turn_rate_rps: rate,
        };
        self.t += duration;
        self.segments.push(s);
        s.end()
    }
}

/// What the turn part of a step asks of the robot, as its checks read it.
struct TurnDemand {
    /// Steering rate, rad/s.
    steer_rps: f64,
    /// Speed the turn's curvature needs (Eq. 7: rho_min phi_dot), m/s.
    curvature_needed_mps: f64,
    /// Speed on the arc, m/s (infinite: no arc).
    turn_speed_mps: f64,
    /// Lateral acceleration on the arc, m/s^2.
    lateral_mps2: f64,
}

impl TurnDemand {
    /// No turn, or a rotation at `steer_rps` from rest (no arc).
    fn without_arc(steer_rps: f64) -> Self {
        Self {
            steer_rps,
            curvature_needed_mps: 0.0,
            turn_speed_mps: f64::INFINITY,
            lateral_mps2: 0.0,
        }
    }
}

/// The turn part of a step (deceleration + arc, or rotation from rest), with its checks,
/// into `plan` (empty).
fn plan_turn(
    state: &RobotState,
    req: &StepRequest,
    heading: f64,
    robot: &RobotParams,
    model: &ModelParams,
    plan: &mut StepPlan,
) -> Turn {
    let mut timeline = Timeline {
        segments: &mut plan.segments,
        t: req.t0,
    };
    let cur = (state.pos, state.heading_rad, state.speed_mps);
    let dtheta = wrap_pi(heading - state.heading_rad);
    let (end, demand) = if dtheta.abs() > model.turn_threshold_deg.to_radians() {
        if state.speed_mps < robot.speed_min_mps {
            rotate_in_place(&mut timeline, cur, dtheta, robot)
        } else {
            brake_and_arc(&mut timeline, cur, dtheta, robot)
        }
    } else {
        (cur, TurnDemand::without_arc(0.0))
    };
    let elapsed = timeline.t - req.t0;
    push_turn_checks(&mut plan.checks, &demand, robot);
    Turn { end, elapsed }
}

/// At rest: rotate in place by `dtheta` like the alignment, at most at the steering-rate
/// limit.
fn rotate_in_place(
    timeline: &mut Timeline,
    cur: Pose,
    dtheta: f64,
    robot: &RobotParams,
) -> (Pose, TurnDemand) {
    let max_rate = robot.steer_rate_max_dps.to_radians();
    let dur = (robot.dt_secs / 4.0).max(dtheta.abs() / max_rate);
    let end = timeline.push(Phase::Rotation, dur, (cur.0, cur.1, 0.0), 0.0, dtheta / dur);
    (end, TurnDemand::without_arc(dtheta.abs() / dur))
}

/// Moving: brake to half the speed over dT/8, then turn by `dtheta` on an arc over dT/4.
fn brake_and_arc(
    timeline: &mut Timeline,
    cur: Pose,
    dtheta: f64,
    robot: &RobotParams,
) -> (Pose, TurnDemand) {
    let dt = robot.dt_secs;
    let v_turn = cur.2 / 2.0;
    let decel = -(cur.2 - v_turn) / (dt / 8.0);
    let cur = timeline.push(Phase::Deceleration, dt / 8.0, cur, decel, 0.0);
    let rate = dtheta / (dt / 4.0);
    let end = timeline.push(Phase::Turn, dt / 4.0, (cur.0, cur.1, v_turn), 0.0, rate);
    let demand = TurnDemand {
        steer_rps: rate.abs(),
        curvature_needed_mps: robot.rho_min_m * rate.abs(),
        turn_speed_mps: v_turn,
        lateral_mps2: v_turn * rate.abs(),
    };
    (end, demand)
}

/// The checks of the turn part: steering rate, curvature and turn speed (on an arc), sliding.
fn push_turn_checks(checks: &mut Checks, demand: &TurnDemand, robot: &RobotParams) {
    checks.push(ConstraintCheck::upper(
        "steering_rate_dps",
        demand.steer_rps.to_degrees(),
        robot.steer_rate_max_dps,
    ));
    if demand.turn_speed_mps.is_finite() {
        // Eq. 7: v >= rho_min phi_dot (equivalently rho = v / phi_dot >= rho_min).
        checks.push(ConstraintCheck::lower(
            "curvature_speed_mps",
            demand.turn_speed_mps,
            demand.curvature_needed_mps,
        ));
        checks.push(ConstraintCheck::lower(
            "turn_speed_mps",
            demand.turn_speed_mps,
            robot.speed_min_mps,
        ));
    }
    // Eq. 3 during the turn (tangential accel 0 on the arc): sqrt(a^2 + (v^2/rho)^2).
    checks.push(ConstraintCheck::upper(
        "sliding_mps2",
        demand.lateral_mps2,
        robot.sliding_limit(),
    ));
}

/// Appends the straight part (the final approach, or the speed change and cruise) and the
/// remaining checks.
fn plan_straight(
    plan: &mut StepPlan,
    turn: Turn,
    req: &StepRequest,
    robot: &RobotParams,
    model: &ModelParams,
    field: FieldClearance,
) {
    let a = req.accel_mps2;
    let v_k = robot.cruise_speed(a);
    let a_pos = a.max(1e-9);
    let mut timeline = Timeline {
        segments: &mut plan.segments,
        t: req.t0 + turn.elapsed,
    };
    let brake_needed = match req.stop_at {
        Some(goal) => approach_goal(&mut timeline, turn.end, goal, v_k, a_pos),
        None => {
            let remaining = (robot.dt_secs - turn.elapsed).max(0.0);
            change_speed_and_cruise(&mut timeline, turn.end, remaining, v_k, a_pos);
            0.0
        }
    };
    push_speed_checks(plan, a, v_k, brake_needed, robot);
    push_field_check(plan, robot, model, field);
}

/// The final approach from `cur` to a stop at `goal` (at `a_pos`, or braking harder when the
/// robot is too fast for that). Returns the braking it needs beyond the segments' own (0 if
/// none), for the brake check.
fn approach_goal(timeline: &mut Timeline, cur: Pose, goal: Vec2, v_k: f64, a_pos: f64) -> f64 {
    let mut cur = cur;
    if timeline.segments.is_empty() {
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
        if b > 0.0 {
            timeline.push(Phase::FinalApproach, u / b, cur, -b, 0.0);
        }
        return b;
    }
    let d_brake_k = v_k * v_k / (2.0 * a_pos);
    let d_change = (v_k * v_k - u * u).abs() / (2.0 * a_pos);
    if u <= v_k && d_change + d_brake_k > length {
        // Triangular profile: accelerate to v_p, then brake at a.
        let vp = ((2.0 * a_pos * length + u * u) / 2.0).sqrt();
        let cur = timeline.push(Phase::Acceleration, (vp - u) / a_pos, cur, a_pos, 0.0);
        timeline.push(Phase::FinalApproach, vp / a_pos, cur, -a_pos, 0.0);
    } else {
        let (phase, sign) = if u <= v_k {
            (Phase::Acceleration, 1.0)
        } else {
            (Phase::Deceleration, -1.0)
        };
        let d_cruise = length - d_change - d_brake_k;
        if (v_k - u).abs() > 1e-12 {
            let duration = (v_k - u).abs() / a_pos;
            cur = timeline.push(phase, duration, cur, sign * a_pos, 0.0);
        }
        if d_cruise > 0.0 && v_k > 0.0 {
            cur = timeline.push(Phase::Cruise, d_cruise / v_k, (cur.0, cur.1, v_k), 0.0, 0.0);
        }
        let from = (cur.0, cur.1, v_k);
        timeline.push(Phase::FinalApproach, v_k / a_pos, from, -a_pos, 0.0);
    }
    0.0
}

/// A normal step's straight part over the `remaining` time: accelerate (at `a_pos`) or
/// decelerate to the cruise speed `v_k`, then cruise.
fn change_speed_and_cruise(
    timeline: &mut Timeline,
    cur: Pose,
    remaining: f64,
    v_k: f64,
    a_pos: f64,
) {
    let u = cur.2;
    let (phase, d, rate) = if u < v_k {
        (
            Phase::Acceleration,
            ((v_k - u) / a_pos).min(remaining),
            a_pos,
        )
    } else if u > v_k {
        let rate = a_pos.max((u - v_k) / remaining.max(1e-9));
        (
            Phase::Deceleration,
            ((u - v_k) / rate).min(remaining),
            -rate,
        )
    } else {
        if remaining > 0.0 {
            timeline.push(Phase::Cruise, remaining, cur, 0.0, 0.0);
        }
        return;
    };
    let cur = timeline.push(phase, d, cur, rate, 0.0);
    if remaining - d > 0.0 {
        timeline.push(Phase::Cruise, remaining - d, (cur.0, cur.1, v_k), 0.0, 0.0);
    }
}

/// The checks of the planned acceleration `a` and of the motion's accelerations and speeds
/// (`brake_needed`: braking the final approach needs beyond its segments').
fn push_speed_checks(
    plan: &mut StepPlan,
    a: f64,
    v_k: f64,
    brake_needed: f64,
    robot: &RobotParams,
) {
    let checks = &mut plan.checks;
    checks.push(ConstraintCheck::lower(
        "accel_min_mps2",
        a,
        robot.accel_min_mps2,
    ));
    checks.push(ConstraintCheck::upper(
        "accel_max_mps2",
        a,
        robot.accel_max_mps2,
    ));
    let segments = &plan.segments;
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
}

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
    use crate::robot::FIELD_CHECK;

    #[test]
    fn an_inexact_field_check_holds_exactly_when_the_exact_one_does() {
        let (r, m) = (RobotParams::default(), ModelParams::default());
        let (mut bounded, mut exact) = (0, 0);
        for (state, req) in spread_of_requests(600) {
            let a = plan_step(&state, &req, &r, &m);
            let b = plan_step_with(&state, &req, &r, &m, FieldClearance::LowerBound);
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
}
