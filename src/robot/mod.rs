//! The car-like robot (docs/MODEL.md, Robot and constraints; One time step): its state, the
//! step model (alignment, deceleration, turn, acceleration, cruise, final approach) as
//! exact piecewise motion segments, and the kinematic and dynamic constraint checks of
//! every planned step.

mod checks;
mod field;
mod segment;
mod step;

pub use checks::{ConstraintCheck, FIELD_CHECK};
pub use field::FieldClearance;
pub use segment::{Phase, RobotState, Segment};
pub use step::{plan_step, plan_step_with, StepRequest};

use smallvec::{smallvec, SmallVec};

use crate::math::{bearing, unit, wrap_pi, Vec2};
use crate::params::RobotParams;

/// The segments of one step, inline: a step has at most five (a turn of two, then at most
/// three of speed change, cruise and final approach), so planning one allocates nothing.
pub type Segments = SmallVec<[Segment; 6]>;
/// The constraint checks of one step, inline (a step makes at most twelve).
pub type Checks = SmallVec<[ConstraintCheck; 12]>;

/// The samples `(t, position)` of one step, inline up to a step of 16 s at the default 0.25 s
/// (65 samples); longer or finer ones spill to the heap.
pub type Samples = SmallVec<[(f64, Vec2); 72]>;

/// A planned (or executed) step: its segments and its constraint checks.
#[derive(Debug, Clone, PartialEq)]
pub struct StepPlan {
    pub t0: f64,
    pub segments: Segments,
    pub checks: Checks,
    /// Whether this step ends at the goal.
    pub final_approach: bool,
}

impl StepPlan {
    /// A step standing still for `duration` at `state`.
    pub fn stationary(state: &RobotState, t0: f64, duration: f64) -> Self {
        Self {
            t0,
            segments: smallvec![Segment {
                phase: Phase::Stationary,
                t0,
                duration,
                p0: state.pos,
                heading0_rad: state.heading_rad,
                dir0: unit(state.heading_rad),
                v0_mps: 0.0,
                accel_mps2: 0.0,
                turn_rate_rps: 0.0,
            }],
            checks: Checks::new(),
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

    /// The points of [`StepPlan::samples`], without collecting them.
    pub fn sample_points(&self, max_dt: f64) -> impl Iterator<Item = (f64, Vec2)> + '_ {
        let inner = self.segments.iter().flat_map(move |s| {
            let n = s.sample_count(max_dt);
            (0..n).map(move |i| s.sample(i, n))
        });
        inner.chain(self.segments.last().map(end_sample))
    }

    /// Two consecutive points of [`StepPlan::samples`]`(max_dt)`, about those whose interval
    /// holds `t` (clamped to the plan), computed alone: the same numbers, bit for bit, as in
    /// the full list. None for a plan without segments.
    pub fn sample_window(&self, max_dt: f64, t: f64) -> Option<[(f64, Vec2); 2]> {
        let last = self.segments.len().checked_sub(1)?;
        let k = self
            .segments
            .iter()
            .position(|s| t < s.t0 + s.duration)
            .unwrap_or(last);
        let s = &self.segments[k];
        let n = s.sample_count(max_dt);
        // About the sample at or before `t` (a window of the list either way, which is what
        // callers rely on; `t` only picks it).
        let frac = if s.duration > 0.0 {
            (t - s.t0) / s.duration
        } else {
            0.0
        };
        let i = ((frac * n as f64).max(0.0) as usize).min(n - 1);
        let b = if i + 1 < n {
            s.sample(i + 1, n)
        } else if let Some(next) = self.segments.get(k + 1) {
            next.sample(0, next.sample_count(max_dt))
        } else {
            end_sample(s)
        };
        Some([s.sample(i, n), b])
    }

    /// The number of [`StepPlan::samples`].
    fn samples_len(&self, max_dt: f64) -> usize {
        self.segments
            .iter()
            .map(|s| s.sample_count(max_dt))
            .sum::<usize>()
            + 1
    }

    /// Samples of (t, position) along the plan, at most `max_dt` apart, plus the end.
    pub fn samples(&self, max_dt: f64) -> Samples {
        let mut out = Samples::new();
        self.samples_into(max_dt, &mut out);
        out
    }

    /// [`StepPlan::samples`] written into `out` (cleared first), where it lives: the inline
    /// samples are too large to move around cheaply.
    pub fn samples_into(&self, max_dt: f64, out: &mut Samples) {
        out.clear();
        out.reserve(self.samples_len(max_dt));
        out.extend(self.sample_points(max_dt));
    }
}

/// The last of [`StepPlan::samples`]: the end of the plan's last segment `s`.
fn end_sample(s: &Segment) -> (f64, Vec2) {
    (s.t0 + s.duration, s.end().0)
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
        dir0: unit(state.heading_rad),
        v0_mps: 0.0,
        accel_mps2: 0.0,
        turn_rate_rps: dtheta / dur,
    };
    StepPlan {
        t0: 0.0,
        segments: smallvec![seg],
        checks: smallvec![ConstraintCheck::upper(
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
    use crate::params::ModelParams;

    #[test]
    fn the_end_speed_is_that_of_the_end_bit_for_bit() {
        let mut n = 0;
        for plan in step::spread_of_plans(300) {
            for s in plan.segments.iter().chain(
                alignment(
                    &RobotState {
                        pos: Vec2::new(3.0, 4.0),
                        heading_rad: 2.0,
                        speed_mps: 0.0,
                    },
                    Vec2::new(19.0, 19.0),
                    &RobotParams::default(),
                )
                .segments
                .iter(),
            ) {
                assert_eq!(s.end_speed().to_bits(), s.end().2.to_bits(), "{s:?}");
                n += 1;
            }
        }
        assert!(n > 900, "{n}");
    }

    #[test]
    fn a_sample_window_is_two_consecutive_samples_bit_for_bit() {
        let m = ModelParams::default();
        let mut checked = 0;
        for (k, plan) in step::spread_of_plans(300).into_iter().enumerate() {
            let samples = plan.samples(m.prediction_sample_secs);
            let bits = |(t, p): (f64, Vec2)| [t.to_bits(), p.x.to_bits(), p.y.to_bits()];
            for j in 0..40 {
                let t = plan.t0 - 1.0 + (plan.duration() + 2.0) * j as f64 / 39.0;
                let [a, b] = plan.sample_window(m.prediction_sample_secs, t).unwrap();
                let found = samples
                    .windows(2)
                    .any(|w| bits(w[0]) == bits(a) && bits(w[1]) == bits(b));
                assert!(found, "plan {k}, t = {t}: {a:?} {b:?} is not a window");
                checked += 1;
            }
        }
        assert_eq!(checked, 12_000);
        assert!(StepPlan {
            t0: 0.0,
            segments: Segments::new(),
            checks: Checks::new(),
            final_approach: false
        }
        .sample_window(0.25, 1.0)
        .is_none());
    }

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
