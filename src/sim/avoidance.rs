//! The collision-avoidance scheme (paper section 2.3.2; docs/MODEL.md): the predicted conflicts of a
//! planned step and the search for the smallest free correction. The ground-truth check of
//! the executed motion is in [`super::contact`].

use std::borrow::Cow;

use smallvec::SmallVec;

use crate::frame::{AvoidanceMsg, BlockedDirection};
use crate::math::Vec2;
use crate::params::{ConflictTest, ModelParams, RunMode};
use crate::robot::{Samples, StepPlan};
pub use crate::world::predict::{
    clearance_lower_bound, predicted_clearance, predicted_within, same_point_conflict, Predictor,
    BOUND_SLACK_M,
};
use crate::world::ObstacleSnapshot;

use super::clearance::{
    passes_clear, prediction_clears, robot_sweep, sweeps_clear, within_at_closest, Sweep,
};

/// One point a segment of a plan, e.g. its end (inline, as its segments).
type PerSegment = SmallVec<[Vec2; 6]>;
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
    let mut check = ConflictCheck {
        plan,
        start,
        snapshot,
        robot_radius,
        margin: model.avoidance_clearance_m,
        reach: plan.length(),
        horizon: plan.duration(),
        t_end: plan.t_end(),
        pred: Predictor::new(model, plan.t0),
        sample_secs: model.prediction_sample_secs,
        samples: Samples::new(),
        sweep: None,
    };
    match (model.conflict, need_min) {
        (ConflictTest::Clearance, true) => check.conflicts_and_min(checked),
        (ConflictTest::Clearance, false) => (check.conflicts(checked), f64::INFINITY),
        // The paper's same-point test decides the conflicts; the smallest clearance
        // (recorded, and the tie-break between two free sides) stays the clearance test's.
        (ConflictTest::SamePoint, _) => {
            let min = if need_min {
                check.conflicts_and_min(checked).1
            } else {
                f64::INFINITY
            };
            let tolerance = model.same_point_tolerance_s;
            (check.same_point_conflicts(checked, tolerance), min)
        }
    }
}

/// One direction's plan checked against the sensed obstacles, with the proofs of clearance
/// it tries before the samples, and what it makes only when an obstacle first needs it.
struct ConflictCheck<'a> {
    plan: &'a StepPlan,
    start: Vec2,
    snapshot: &'a [ObstacleSnapshot],
    robot_radius: f64,
    /// The avoidance's margin, m.
    margin: f64,
    /// The plan's path length, m, duration, s, and end time.
    reach: f64,
    horizon: f64,
    t_end: f64,
    pred: Predictor,
    sample_secs: f64,
    /// The plan's samples (empty: not made yet).
    samples: Samples,
    sweep: Option<Sweep>,
}

impl ConflictCheck<'_> {
    /// A lower bound on obstacle `i`'s predicted clearance.
    #[inline]
    fn bound(&self, i: usize) -> f64 {
        let o = &self.snapshot[i];
        clearance_lower_bound(self.start, self.reach, self.horizon, o, self.robot_radius)
            - BOUND_SLACK_M
    }

    /// Whether the proof of [`prediction_clears`] puts obstacle `i` above `threshold`.
    #[inline]
    fn proven(&self, i: usize, threshold: f64) -> bool {
        prediction_clears(
            self.plan,
            &self.pred,
            &self.snapshot[i],
            self.robot_radius,
            self.sample_secs,
            threshold,
        )
    }

    /// Whether obstacle `i`'s predicted path stays above `threshold` from everywhere the
    /// robot can be ([`passes_clear`], then [`sweeps_clear`]).
    #[inline]
    fn swept_clear(&mut self, i: usize, threshold: f64) -> bool {
        let o = &self.snapshot[i];
        let need = threshold + self.robot_radius;
        if passes_clear(self.start, self.reach, &self.pred, o, self.t_end, need) {
            return true;
        }
        let plan = self.plan;
        let sweep = self.sweep.get_or_insert_with(|| robot_sweep(plan));
        sweeps_clear(sweep, &self.pred, o, self.t_end, need)
    }

    /// The obstacles of `checked` whose predicted path crosses the robot's at a point both
    /// reach less than `tolerance_s` apart ([`same_point_conflict`]), in the order of
    /// `checked`.
    fn same_point_conflicts(&mut self, checked: &[usize], tolerance_s: f64) -> Conflicts {
        let samples = sampled(&mut self.samples, self.plan, self.sample_secs);
        checked
            .iter()
            .copied()
            .filter(|&i| {
                same_point_conflict(
                    &self.pred,
                    samples,
                    &self.snapshot[i],
                    self.robot_radius,
                    tolerance_s,
                )
            })
            .collect()
    }

    /// The conflicts alone, in the order of `checked`.
    fn conflicts(&mut self, checked: &[usize]) -> Conflicts {
        let (plan, margin, sample_secs) = (self.plan, self.margin, self.sample_secs);
        let mut conflicts = Conflicts::new();
        let mut ends = PerSegment::new();
        for &i in checked {
            if self.bound(i) >= margin || self.swept_clear(i, margin) {
                continue;
            }
            // Nearly every obstacle that gets here conflicts: the quick look first, then
            // the proof of clearance, then every sample.
            let o = &self.snapshot[i];
            if ends.is_empty() {
                ends.extend(plan.segments.iter().map(|s| s.end().0));
            }
            let rr = self.robot_radius;
            if within_at_closest(plan, &ends, &self.pred, o, rr, margin, sample_secs)
                || !self.proven(i, margin)
                    && predicted_within(
                        &self.pred,
                        sampled(&mut self.samples, plan, sample_secs),
                        o,
                        rr,
                        margin,
                    )
            {
                conflicts.push(i);
            }
        }
        conflicts
    }

    /// The conflicts (in the order of `checked`) and the smallest clearance.
    fn conflicts_and_min(&mut self, checked: &[usize]) -> (Conflicts, f64) {
        let margin = self.margin;
        let mut conflicts = Conflicts::new();
        let mut min_clear = f64::INFINITY;
        // Exact clearances only where they can matter: an obstacle whose lower bound exceeds
        // both the margin and the running minimum can neither conflict nor lower the minimum,
        // so skipping it leaves every result bit-identical. The obstacle of the smallest
        // bound goes first to set the minimum early.
        // In order of increasing bound, so that the minimum falls early and more obstacles
        // are skipped; the minimum does not depend on the order, and the conflicts are
        // reported in the order of `checked`.
        let mut order: SmallVec<[(f64, usize); 64]> =
            checked.iter().map(|&i| (self.bound(i), i)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (b, i) in order {
            if b > min_clear && b >= margin {
                // Every later obstacle has a larger bound: none can conflict or lower the
                // minimum.
                break;
            }
            let threshold = margin.max(min_clear);
            if self.swept_clear(i, threshold) || self.proven(i, threshold) {
                // Neither a conflict nor below the minimum so far.
                continue;
            }
            let list = sampled(&mut self.samples, self.plan, self.sample_secs);
            let c = predicted_clearance(&self.pred, list, &self.snapshot[i], self.robot_radius);
            min_clear = min_clear.min(c);
            if c < margin {
                conflicts.push(i);
            }
        }
        conflicts.sort_by_key(|&i| checked.iter().position(|&j| j == i));
        (conflicts, min_clear)
    }
}

/// `plan`'s samples every `sample_secs` in `buf`, made there the first time (empty: not yet).
fn sampled<'s>(buf: &'s mut Samples, plan: &StepPlan, sample_secs: f64) -> &'s Samples {
    if buf.is_empty() {
        plan.samples_into(sample_secs, buf);
    }
    buf
}

/// The avoidance search's inputs: the plan of each correction (`plan_for(correction_deg)`),
/// where the robot starts, the sensed obstacles and those of them the plan is checked
/// against, the robot's radius, the model and whether the run is recorded.
pub struct Search<'a, F> {
    pub plan_for: F,
    pub start: Vec2,
    pub snapshot: &'a [ObstacleSnapshot],
    pub checked: &'a [usize],
    pub robot_radius: f64,
    pub model: &'a ModelParams,
    pub mode: RunMode,
}

impl<'p, F: Fn(f64) -> Cow<'p, StepPlan>> Search<'_, F> {
    /// The smallest correction (in `avoidance_step_deg` steps, either side, up to
    /// `avoidance_max_deg`) whose plan is free of predicted conflicts with the `checked`
    /// obstacles, keeps the robot in the field and is feasible. When recording, every
    /// rejected direction is listed in `msg.blocked`. Returns the choice (None: no free
    /// direction) and the conflicts of the uncorrected direction. Unrecorded, the clearances
    /// are computed only where they decide (both sides of a magnitude free).
    pub fn run(&self, msg: &mut AvoidanceMsg) -> (Option<Choice<'p>>, Conflicts) {
        let (model, snapshot, mode) = (self.model, self.snapshot, self.mode);
        let plan0 = (self.plan_for)(0.0);
        let (conflicts0, clear0) = self.conflicts(&plan0, mode.is_recorded());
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
        if mode.is_recorded() {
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
            if let Some(choice) = self.at_magnitude(mag, msg) {
                return (Some(choice), conflicts0);
            }
        }
        (None, conflicts0)
    }
}

/// One tried direction: its correction, plan, conflicts and smallest clearance.
struct Side<'p> {
    correction_deg: f64,
    plan: Cow<'p, StepPlan>,
    conflicts: Conflicts,
    min_clearance: f64,
}

impl Side<'_> {
    /// Free of conflicts, in the field and feasible.
    #[inline]
    fn is_free(&self) -> bool {
        self.conflicts.is_empty() && runs(&self.plan)
    }

    /// Whether this side goes before `other` at equal magnitude: the larger predicted
    /// clearance first, then the left (the order a stable sort of the pair would give).
    #[inline]
    fn before(&self, other: &Side) -> bool {
        other
            .min_clearance
            .partial_cmp(&self.min_clearance)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(
                self.correction_deg
                    .partial_cmp(&other.correction_deg)
                    .unwrap_or(std::cmp::Ordering::Equal),
            )
            .is_lt()
    }
}

/// A plan that keeps the robot in the field and is feasible.
#[inline]
fn runs(plan: &StepPlan) -> bool {
    plan.inside_field() && plan.kinematically_feasible()
}

impl<'p, F: Fn(f64) -> Cow<'p, StepPlan>> Search<'_, F> {
    #[inline]
    fn conflicts(&self, plan: &StepPlan, need_min: bool) -> (Conflicts, f64) {
        conflicts_of(
            plan,
            self.start,
            self.snapshot,
            self.checked,
            self.robot_radius,
            self.model,
            need_min,
        )
    }

    /// The direction of correction `c`, deg.
    #[inline]
    fn side(&self, c: f64) -> Side<'p> {
        let plan = (self.plan_for)(c);
        // Unrecorded, the conflicts of a direction that is out anyway are never read.
        let (conflicts, min_clearance) = if self.mode.is_recorded() || runs(&plan) {
            self.conflicts(&plan, self.mode.is_recorded())
        } else {
            (Conflicts::new(), f64::INFINITY)
        };
        Side {
            correction_deg: c,
            plan,
            conflicts,
            min_clearance,
        }
    }

    /// Both sides of correction magnitude `mag`, deg: the free one (the one with the larger
    /// clearance if both are), or None, the rejected ones listed in `msg` when recording.
    fn at_magnitude(&self, mag: f64, msg: &mut AvoidanceMsg) -> Option<Choice<'p>> {
        let mut pair = [self.side(-mag), self.side(mag)];
        if !self.mode.is_recorded() && pair.iter().all(Side::is_free) {
            // Both sides free: the larger clearance decides, so compute it.
            for e in pair.iter_mut() {
                e.min_clearance = self.conflicts(&e.plan, true).1;
            }
        }
        // The plans stay where they are: the pair is read in order.
        let order = if pair[1].before(&pair[0]) {
            [1, 0]
        } else {
            [0, 1]
        };
        for j in order {
            let side = &pair[j];
            if side.is_free() {
                let [a, b] = pair;
                let side = if j == 0 { a } else { b };
                return Some(Choice {
                    correction_deg: side.correction_deg,
                    plan: side.plan,
                    min_clearance: side.min_clearance,
                });
            }
            if self.mode.is_recorded() {
                msg.blocked.push(BlockedDirection {
                    correction_deg: side.correction_deg,
                    obstacles: side
                        .conflicts
                        .iter()
                        .map(|&i| self.snapshot[i].id)
                        .collect(),
                    field: !side.plan.inside_field(),
                    infeasible: !side.plan.kinematically_feasible(),
                });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ModelParams, RobotParams};
    use crate::robot::{plan_step, RobotState, StepRequest};
    use crate::sim::fixtures::one_obstacle;
    use crate::world::ObstacleTrajectory;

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
}
