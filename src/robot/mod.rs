//! The car-like robot (SPEC 3-5): its state, the step model (alignment, deceleration, turn,
//! acceleration, cruise, final approach) as exact piecewise motion segments, and the
//! kinematic and dynamic constraint checks of every planned step.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::math::{bearing, unit, wrap_pi, Vec2};
use crate::params::{ModelParams, RobotParams};

/// Motion phase of a segment (recorded on `/robot/state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Initial rotation in place toward the goal (dT/4).
    Alignment,
    /// Rotation in place from rest toward a new direction.
    Rotation,
    /// Slowing down (before a turn, or to a lower cruise speed).
    Deceleration,
    /// Circular arc at constant speed.
    Turn,
    /// Speeding up at the planned acceleration.
    Acceleration,
    /// Constant speed.
    Cruise,
    /// Braking to stop at the goal.
    FinalApproach,
    /// Standing still for the step (a stall).
    Stationary,
    /// The run is over (a terminal state sample).
    Stopped,
}

/// Pose and speed of the robot at a decision point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    pub pos: Vec2,
    pub heading_rad: f64,
    pub speed_mps: f64,
}

/// One piece of motion: a straight line with constant acceleration, an arc at constant
/// speed, a rotation in place or standing still.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub phase: Phase,
    pub t0: f64,
    pub duration: f64,
    pub p0: Vec2,
    pub heading0_rad: f64,
    pub v0_mps: f64,
    pub accel_mps2: f64,
    pub turn_rate_rps: f64,
}

impl Segment {
    /// Pose and speed `tau` seconds into the segment (exact).
    pub fn at(&self, tau: f64) -> (Vec2, f64, f64) {
        self.at_dir(tau, unit(self.heading0_rad))
    }

    /// [`Segment::at`] with the unit vector of the start heading given (`unit(heading0_rad)`,
    /// computed once by callers that evaluate a segment many times; the same numbers).
    pub fn at_dir(&self, tau: f64, dir0: Vec2) -> (Vec2, f64, f64) {
        let tau = tau.clamp(0.0, self.duration);
        let w = self.turn_rate_rps;
        if w != 0.0 && self.v0_mps > 0.0 {
            let th = self.heading0_rad + w * tau;
            let r = self.v0_mps / w;
            let p = self.p0 + Vec2::new(r * (th.sin() - dir0.y), r * (dir0.x - th.cos()));
            (p, wrap_pi(th), self.v0_mps)
        } else if w != 0.0 {
            (self.p0, wrap_pi(self.heading0_rad + w * tau), 0.0)
        } else {
            let s = self.v0_mps * tau + 0.5 * self.accel_mps2 * tau * tau;
            let v = (self.v0_mps + self.accel_mps2 * tau).max(0.0);
            (self.p0 + dir0 * s, self.heading0_rad, v)
        }
    }

    /// Pose and speed at the end.
    pub fn end(&self) -> (Vec2, f64, f64) {
        self.at(self.duration)
    }

    /// Path length covered.
    pub fn length(&self) -> f64 {
        if self.turn_rate_rps != 0.0 {
            self.v0_mps * self.duration
        } else {
            self.v0_mps * self.duration + 0.5 * self.accel_mps2 * self.duration.powi(2)
        }
    }

    /// Largest speed in the segment.
    pub fn max_speed(&self) -> f64 {
        self.v0_mps.max(self.end().2)
    }
}

/// One constraint check: its value against its limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstraintCheck {
    /// Name, e.g. `steering_rate_dps`.
    pub name: String,
    /// Value the plan reaches.
    pub value: f64,
    /// The limit (upper bound unless the name ends in `_min`).
    pub limit: f64,
    pub ok: bool,
}

impl ConstraintCheck {
    fn upper(name: &str, value: f64, limit: f64) -> Self {
        Self {
            name: name.to_string(),
            value,
            limit,
            ok: value <= limit + 1e-9,
        }
    }
    fn lower(name: &str, value: f64, limit: f64) -> Self {
        Self {
            name: name.to_string(),
            value,
            limit,
            ok: value >= limit - 1e-9,
        }
    }
}

/// Names of the kinematic/dynamic checks (all but the field check).
pub const FIELD_CHECK: &str = "field_clearance_m";

/// A planned (or executed) step: its segments and its constraint checks.
#[derive(Debug, Clone, PartialEq)]
pub struct StepPlan {
    pub t0: f64,
    pub segments: Vec<Segment>,
    pub checks: Vec<ConstraintCheck>,
    /// Whether this step ends at the goal.
    pub final_approach: bool,
}

impl StepPlan {
    /// A step standing still for `duration` at `state`.
    pub fn stationary(state: &RobotState, t0: f64, duration: f64) -> Self {
        Self {
            t0,
            segments: vec![Segment {
                phase: Phase::Stationary,
                t0,
                duration,
                p0: state.pos,
                heading0_rad: state.heading_rad,
                v0_mps: 0.0,
                accel_mps2: 0.0,
                turn_rate_rps: 0.0,
            }],
            checks: Vec::new(),
            final_approach: false,
        }
    }

    /// Total duration.
    pub fn duration(&self) -> f64 {
        self.segments.iter().map(|s| s.duration).sum()
    }

    /// End time.
    pub fn t_end(&self) -> f64 {
        self.t0 + self.duration()
    }

    /// Pose and speed at absolute time `t` (clamped to the plan).
    pub fn at(&self, t: f64) -> (Vec2, f64, f64) {
        for s in &self.segments {
            if t <= s.t0 + s.duration {
                return s.at(t - s.t0);
            }
        }
        self.segments
            .last()
            .map(|s| s.end())
            .unwrap_or((Vec2::zeros(), 0.0, 0.0))
    }

    /// The state at the end.
    pub fn end_state(&self) -> RobotState {
        let (pos, heading_rad, speed_mps) =
            self.segments
                .last()
                .map(|s| s.end())
                .unwrap_or((Vec2::zeros(), 0.0, 0.0));
        RobotState {
            pos,
            heading_rad,
            speed_mps,
        }
    }

    /// Path length.
    pub fn length(&self) -> f64 {
        self.segments.iter().map(Segment::length).sum()
    }

    /// Largest speed.
    pub fn max_speed(&self) -> f64 {
        self.segments
            .iter()
            .map(Segment::max_speed)
            .fold(0.0, f64::max)
    }

    /// Whether every kinematic and dynamic check holds (the field check aside).
    pub fn kinematically_feasible(&self) -> bool {
        self.checks
            .iter()
            .filter(|c| c.name != FIELD_CHECK)
            .all(|c| c.ok)
    }

    /// Whether the robot stays inside the field.
    pub fn inside_field(&self) -> bool {
        self.checks
            .iter()
            .filter(|c| c.name == FIELD_CHECK)
            .all(|c| c.ok)
    }

    /// The first failing check, if any.
    pub fn first_violation(&self) -> Option<&ConstraintCheck> {
        self.checks.iter().find(|c| !c.ok)
    }

    /// The number of [`StepPlan::samples`].
    fn samples_len(&self, max_dt: f64) -> usize {
        self.segments
            .iter()
            .map(|s| ((s.duration / max_dt).ceil() as usize).max(1))
            .sum::<usize>()
            + 1
    }

    /// Samples of (t, position) along the plan, at most `max_dt` apart, plus the end.
    pub fn samples(&self, max_dt: f64) -> Vec<(f64, Vec2)> {
        let mut out = Vec::with_capacity(self.samples_len(max_dt));
        for s in &self.segments {
            let n = ((s.duration / max_dt).ceil() as usize).max(1);
            let dir0 = unit(s.heading0_rad);
            for i in 0..n {
                let tau = s.duration * i as f64 / n as f64;
                out.push((s.t0 + tau, s.at_dir(tau, dir0).0));
            }
        }
        if let Some(s) = self.segments.last() {
            out.push((s.t0 + s.duration, s.end().0));
        }
        out
    }
}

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
    if let Some(goal) = req.stop_at {
        // Aim so that the straight part after the turn heads exactly at the goal: solve
        // f(h) = bearing(G - turn_end(h)) - h = 0 by the secant method.
        let f = |h: f64| {
            let plan = build(state, req, h, robot, model);
            let e = wrap_pi(bearing(goal - plan.turn_end.0) - h);
            (e, plan)
        };
        let mut h0 = bearing(goal - state.pos);
        let (mut e0, mut plan) = f(h0);
        let mut h1 = wrap_pi(h0 + e0);
        for _ in 0..30 {
            if e0.abs() < 1e-12 {
                break;
            }
            let (e1, p1) = f(h1);
            plan = p1;
            if e1.abs() < 1e-12 || (e1 - e0).abs() < 1e-15 {
                break;
            }
            let h2 = wrap_pi(h1 - e1 * wrap_pi(h1 - h0) / (e1 - e0));
            h0 = h1;
            e0 = e1;
            h1 = h2;
        }
        finish(plan, req, robot, model)
    } else {
        let plan = build(state, req, req.heading_rad, robot, model);
        finish(plan, req, robot, model)
    }
}

struct Partial {
    segments: Vec<Segment>,
    checks: Vec<ConstraintCheck>,
    turn_end: (Vec2, f64, f64),
    elapsed: f64,
}

fn push(
    segs: &mut Vec<Segment>,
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
        v0_mps: from.2,
        accel_mps2: accel,
        turn_rate_rps: rate,
    };
    *t += duration;
    segs.push(s);
    s.end()
}

/// The turn part of a step (deceleration + arc, or rotation from rest).
fn build(
    state: &RobotState,
    req: &StepRequest,
    heading: f64,
    robot: &RobotParams,
    model: &ModelParams,
) -> Partial {
    let dt = robot.dt_secs;
    let mut segs = Vec::new();
    let mut checks = Vec::new();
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
                &mut segs,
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
            cur = push(
                &mut segs,
                &mut t,
                Phase::Deceleration,
                dt / 8.0,
                cur,
                decel,
                0.0,
            );
            let rate = dtheta / (dt / 4.0);
            steer = rate.abs();
            cur = push(
                &mut segs,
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
    Partial {
        elapsed: t - req.t0,
        segments: segs,
        checks,
        turn_end: cur,
    }
}

/// Appends the straight part and the remaining checks.
fn finish(p: Partial, req: &StepRequest, robot: &RobotParams, model: &ModelParams) -> StepPlan {
    let dt = robot.dt_secs;
    let a = req.accel_mps2;
    let v_k = robot.cruise_speed(a);
    let Partial {
        mut segments,
        mut checks,
        turn_end,
        elapsed,
    } = p;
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
                push(
                    &mut segments,
                    &mut t,
                    Phase::FinalApproach,
                    u / b,
                    cur,
                    -b,
                    0.0,
                );
            }
        } else {
            let d_brake_k = v_k * v_k / (2.0 * a_pos);
            let d_change = (v_k * v_k - u * u).abs() / (2.0 * a_pos);
            if u <= v_k && d_change + d_brake_k > length {
                // Triangular profile: accelerate to v_p, then brake at a.
                let vp = ((2.0 * a_pos * length + u * u) / 2.0).sqrt();
                cur = push(
                    &mut segments,
                    &mut t,
                    Phase::Acceleration,
                    (vp - u) / a_pos,
                    cur,
                    a_pos,
                    0.0,
                );
                push(
                    &mut segments,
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
                        &mut segments,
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
                        &mut segments,
                        &mut t,
                        Phase::Cruise,
                        d_cruise / v_k,
                        (cur.0, cur.1, v_k),
                        0.0,
                        0.0,
                    );
                }
                push(
                    &mut segments,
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
            cur = push(
                &mut segments,
                &mut t,
                Phase::Acceleration,
                d,
                cur,
                a_pos,
                0.0,
            );
            if remaining - d > 0.0 {
                push(
                    &mut segments,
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
            cur = push(
                &mut segments,
                &mut t,
                Phase::Deceleration,
                d,
                cur,
                -rate,
                0.0,
            );
            if remaining - d > 0.0 {
                push(
                    &mut segments,
                    &mut t,
                    Phase::Cruise,
                    remaining - d,
                    (cur.0, cur.1, v_k),
                    0.0,
                    0.0,
                );
            }
        } else if remaining > 0.0 {
            push(
                &mut segments,
                &mut t,
                Phase::Cruise,
                remaining,
                cur,
                0.0,
                0.0,
            );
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
    let mut plan = StepPlan {
        t0: req.t0,
        segments,
        checks,
        final_approach: req.stop_at.is_some(),
    };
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
    let clearance = plan
        .samples(0.5)
        .iter()
        .map(|(_, p)| (p.x - lo).min(hi - p.x).min(p.y - lo).min(hi - p.y))
        .fold(f64::INFINITY, f64::min);
    plan.checks
        .push(ConstraintCheck::lower(FIELD_CHECK, clearance, 0.0));
    plan
}

/// The alignment at the start of a run: rotate in place toward `goal` in dT/4.
pub fn alignment(state: &RobotState, goal: Vec2, robot: &RobotParams) -> StepPlan {
    let dur = robot.dt_secs / 4.0;
    let dtheta = wrap_pi(bearing(goal - state.pos) - state.heading_rad);
    let seg = Segment {
        phase: Phase::Alignment,
        t0: 0.0,
        duration: dur,
        p0: state.pos,
        heading0_rad: state.heading_rad,
        v0_mps: 0.0,
        accel_mps2: 0.0,
        turn_rate_rps: dtheta / dur,
    };
    StepPlan {
        t0: 0.0,
        segments: vec![seg],
        checks: vec![ConstraintCheck::upper(
            "steering_rate_dps",
            (dtheta / dur).abs().to_degrees(),
            robot.steer_rate_max_dps,
        )],
        final_approach: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (RobotParams, ModelParams) {
        (RobotParams::default(), ModelParams::default())
    }

    #[test]
    fn straight_step_from_rest_covers_2_8_m() {
        let (r, m) = setup();
        let s = RobotState {
            pos: Vec2::new(1.0, 1.0),
            heading_rad: 0.0,
            speed_mps: 0.0,
        };
        let p = plan_step(
            &s,
            &StepRequest {
                t0: 4.0,
                heading_rad: 0.0,
                accel_mps2: 0.05,
                stop_at: None,
            },
            &r,
            &m,
        );
        assert!((p.duration() - 16.0).abs() < 1e-9);
        assert!((p.length() - 2.8).abs() < 1e-9, "{}", p.length());
        assert!(p.kinematically_feasible());
        let e = p.end_state();
        assert!((e.speed_mps - 0.2).abs() < 1e-12);
        assert!((e.pos.x - 3.8).abs() < 1e-9);
    }

    #[test]
    fn turn_is_decelerate_arc_accelerate_cruise() {
        let (r, m) = setup();
        let s = RobotState {
            pos: Vec2::new(5.0, 5.0),
            heading_rad: 0.0,
            speed_mps: 0.2,
        };
        let p = plan_step(
            &s,
            &StepRequest {
                t0: 0.0,
                heading_rad: 0.5,
                accel_mps2: 0.05,
                stop_at: None,
            },
            &r,
            &m,
        );
        let phases: Vec<_> = p.segments.iter().map(|s| s.phase).collect();
        assert_eq!(
            phases,
            vec![
                Phase::Deceleration,
                Phase::Turn,
                Phase::Acceleration,
                Phase::Cruise
            ]
        );
        let e = p.end_state();
        assert!((e.heading_rad - 0.5).abs() < 1e-12);
        // Positions are continuous across segments.
        for w in p.segments.windows(2) {
            let (a, th, v) = w[0].end();
            assert!((a - w[1].p0).norm() < 1e-12);
            assert!((th - w[1].heading0_rad).abs() < 1e-12);
            assert!((v - w[1].v0_mps).abs() < 1e-12);
        }
        assert!(p.kinematically_feasible(), "{:?}", p.first_violation());
    }

    #[test]
    fn sharp_turn_is_infeasible() {
        let (r, m) = setup();
        let s = RobotState {
            pos: Vec2::new(5.0, 5.0),
            heading_rad: 0.0,
            speed_mps: 0.2,
        };
        let p = plan_step(
            &s,
            &StepRequest {
                t0: 0.0,
                heading_rad: 2.5,
                accel_mps2: 0.05,
                stop_at: None,
            },
            &r,
            &m,
        );
        assert!(!p.kinematically_feasible());
        assert_eq!(p.first_violation().unwrap().name, "steering_rate_dps");
    }

    #[test]
    fn final_approach_stops_at_goal() {
        let (r, m) = setup();
        let goal = Vec2::new(19.0, 19.0);
        // A real turn first: the aim is solved so that the robot stops exactly at G.
        let s = RobotState {
            pos: Vec2::new(17.0, 17.3),
            heading_rad: 0.3,
            speed_mps: 0.2,
        };
        let p = plan_step(
            &s,
            &StepRequest {
                t0: 0.0,
                heading_rad: 0.0,
                accel_mps2: 0.05,
                stop_at: Some(goal),
            },
            &r,
            &m,
        );
        assert_eq!(p.segments[1].phase, Phase::Turn);
        let e = p.end_state();
        assert!((e.pos - goal).norm() < 1e-6, "{:?}", e.pos);
        assert!(e.speed_mps.abs() < 1e-9);
        assert!(p.kinematically_feasible(), "{:?}", p.first_violation());
        // Misaligned by less than the 0.5 deg turn threshold: no turn, within the tolerance.
        let s = RobotState {
            pos: Vec2::new(17.0, 17.3),
            heading_rad: 0.7,
            speed_mps: 0.2,
        };
        let p = plan_step(
            &s,
            &StepRequest {
                t0: 0.0,
                heading_rad: 0.0,
                accel_mps2: 0.05,
                stop_at: Some(goal),
            },
            &r,
            &m,
        );
        assert!(p.segments.iter().all(|s| s.turn_rate_rps == 0.0));
        assert!((p.end_state().pos - goal).norm() < m.goal_tolerance_m);
    }
}
