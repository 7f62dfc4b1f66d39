//! Approach 7 (not in the paper): a velocity-obstacle planner after Fiorini and Shiller
//! (1998). The obstacles do not react to the robot, so the plain velocity obstacle is the
//! right one (the reciprocal variants, RVO and ORCA, share the avoidance between agents that
//! all reason alike).
//!
//! At each decision point it considers every sensed obstacle whose circle reaches inside its
//! sensing range. Each candidate is a deviation from the robot-goal line and an acceleration
//! (the two outputs of every planner); its velocity is the step's cruise velocity `v_k = a
//! dT / 4` in the deviated direction. A candidate lies inside an obstacle's velocity obstacle
//! when the step it makes the robot run (its exact segments, with the turn, as the simulator
//! would run them) comes closer to the obstacle, predicted as the avoidance predicts it, than
//! the avoidance's conflict margin within the step. Among the free candidates that are
//! feasible and keep the robot in the field it takes the one nearest the preferred velocity
//! (toward G at full speed); with none free, the one whose first conflict comes latest.
//! docs/MODEL.md, "Approach 7", maps this onto the paper's step.

use super::PlannerOutput;
use crate::control::trace::{VoCandidateMsg, VoConflictMsg, VoTraceMsg};
use crate::math::{apply_deviation, Vec2};
use crate::params::{ModelParams, RobotParams, RunMode};
use crate::robot::{RobotState, StepPlan};
use crate::world::predict::{first_conflict, predicted_clearance, Predictor};
use crate::world::ObstacleSnapshot;

/// What the planner sees at a decision point: the whole sensed scene and the step model.
pub struct Scene<'a> {
    /// Decision time, s.
    pub t: f64,
    pub state: RobotState,
    pub goal: Vec2,
    /// Bearing of the goal from the robot, rad.
    pub goal_bearing: f64,
    /// Every obstacle as sensed at `t`.
    pub snapshot: &'a [ObstacleSnapshot],
    /// The step the robot runs for a direction (rad) and an acceleration (the simulator's).
    pub step: &'a dyn Fn(f64, f64) -> StepPlan,
}

/// The planner with its candidate set.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityObstacle {
    /// Sensing range, m.
    pub range_m: f64,
    /// The robot (radius, cruise speed of an acceleration, a_max).
    pub robot: RobotParams,
    /// The model (the avoidance's margin, prediction and sampling).
    pub model: ModelParams,
    /// The candidates, not yet evaluated, in the order of the search: increasing cost; at
    /// equal cost the smaller deviation, left before right (the clearance decides between
    /// the two sides), the larger acceleration.
    candidates: Vec<Candidate>,
}

/// Why a model's Approach 7 parameters cannot make a planner.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VoParamsError {
    #[error("velocity obstacle: the sensing range must be a positive number of metres, got {0}")]
    Range(f64),
    #[error(
        "velocity obstacle: the deviation step must be positive and at most the largest deviation ({max} deg), got {step}"
    )]
    DeviationStep { step: f64, max: f64 },
    #[error("velocity obstacle: the number of accelerations must be 1 to 100, got {0}")]
    AccelLevels(u32),
}

/// One evaluated candidate (internal; recorded as a [`VoCandidateMsg`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    deviation_deg: f64,
    accel_mps2: f64,
    cost: f64,
    feasible: bool,
    inside_field: bool,
    /// Smallest predicted clearance of the considered obstacles (infinite if none; NaN
    /// before evaluation).
    min_clearance: f64,
    /// The earliest conflict: obstacle index and absolute time.
    conflict: Option<(usize, f64)>,
}

impl Candidate {
    fn usable(&self) -> bool {
        self.feasible && self.inside_field
    }
    fn free(&self) -> bool {
        self.usable() && self.conflict.is_none()
    }
}

impl VelocityObstacle {
    /// The planner of a model: its `velocity_obstacle` parameters, the avoidance's margin
    /// and prediction, the robot's acceleration range.
    pub fn from_model(robot: &RobotParams, model: &ModelParams) -> Result<Self, VoParamsError> {
        let p = model.velocity_obstacle;
        let range = model.vo_range(robot);
        if !(range.is_finite() && range > 0.0) {
            return Err(VoParamsError::Range(range));
        }
        let max = model.avoidance_max_deg;
        let step = p.deviation_step_deg;
        if !(step.is_finite() && step > 0.0 && step <= max.max(0.0)) {
            return Err(VoParamsError::DeviationStep { step, max });
        }
        if !(1..=100).contains(&p.accel_levels) {
            return Err(VoParamsError::AccelLevels(p.accel_levels));
        }
        let n = (max / step + 1e-9).floor() as i64;
        let (lo, hi) = (robot.accel_min_mps2, robot.accel_max_mps2);
        let levels = p.accel_levels as usize;
        let accels: Vec<f64> = if levels == 1 {
            vec![hi]
        } else {
            (0..levels)
                .map(|k| lo + (hi - lo) * k as f64 / (levels - 1) as f64)
                .collect()
        };
        let mut vo = Self {
            range_m: range,
            robot: robot.clone(),
            model: model.clone(),
            candidates: Vec::new(),
        };
        let mut candidates: Vec<Candidate> = accels
            .iter()
            .flat_map(|&a| (-n..=n).map(move |k| (k as f64 * step, a)))
            .map(|(d, a)| Candidate {
                deviation_deg: d,
                accel_mps2: a,
                cost: vo.cost(d, a),
                feasible: false,
                inside_field: false,
                min_clearance: f64::NAN,
                conflict: None,
            })
            .collect();
        candidates.sort_by(|a, b| {
            a.cost
                .total_cmp(&b.cost)
                .then(a.deviation_deg.abs().total_cmp(&b.deviation_deg.abs()))
                .then(a.deviation_deg.total_cmp(&b.deviation_deg))
                .then(b.accel_mps2.total_cmp(&a.accel_mps2))
        });
        vo.candidates = candidates;
        Ok(vo)
    }

    /// Distance of a candidate's velocity to the preferred one (toward G at full speed),
    /// m/s; even in the deviation, so that the two sides tie exactly.
    pub fn cost(&self, deviation_deg: f64, accel: f64) -> f64 {
        let v = self.robot.cruise_speed(accel);
        let vp = self.robot.cruise_speed(self.robot.accel_max_mps2);
        let c = deviation_deg.abs().to_radians().cos();
        (v * v + vp * vp - 2.0 * v * vp * c).max(0.0).sqrt()
    }

    /// The obstacles the planner considers: those whose circle reaches inside its range.
    pub fn considered(&self, scene: &Scene) -> Vec<usize> {
        scene
            .snapshot
            .iter()
            .enumerate()
            .filter(|(_, o)| (o.pos - scene.state.pos).norm() - o.radius < self.range_m)
            .map(|(i, _)| i)
            .collect()
    }

    /// Evaluates one candidate against the considered obstacles.
    fn evaluate(&self, scene: &Scene, considered: &[usize], c: &mut Candidate) {
        let heading = apply_deviation(scene.goal_bearing, c.deviation_deg);
        let plan = (scene.step)(heading, c.accel_mps2);
        c.feasible = plan.kinematically_feasible();
        c.inside_field = plan.inside_field();
        c.min_clearance = f64::INFINITY;
        if considered.is_empty() {
            return;
        }
        let pred = Predictor::new(&self.model, plan.t0);
        let samples = plan.samples(self.model.prediction_sample_secs);
        let (radius, margin) = (self.robot.radius_m, self.model.avoidance_clearance_m);
        for &i in considered {
            let o = &scene.snapshot[i];
            let clearance = predicted_clearance(&pred, &samples, o, radius);
            c.min_clearance = c.min_clearance.min(clearance);
            if clearance < margin {
                // The time of the conflict; at the boundary round-off may find none, then
                // the conflict is put at the end of the step.
                let t = first_conflict(&pred, &samples, o, radius, margin)
                    .unwrap_or_else(|| plan.t_end());
                if c.conflict.is_none_or(|(_, t0)| t < t0) {
                    c.conflict = Some((i, t));
                }
            }
        }
    }

    /// The candidate set in search order, as (deviation deg, acceleration m/s^2).
    pub fn candidate_set(&self) -> Vec<(f64, f64)> {
        self.candidates
            .iter()
            .map(|c| (c.deviation_deg, c.accel_mps2))
            .collect()
    }

    /// The planner's choice at a decision point. The candidates are evaluated in cost
    /// order until the first free one (and its equal-cost partners, which the clearance may
    /// prefer); with none free, all of them. In a recorded run the trace lists the evaluated
    /// candidates; the choice and the work are the same either way.
    pub fn plan(&self, scene: &Scene, mode: RunMode) -> PlannerOutput {
        let considered = self.considered(scene);
        let mut cands = self.candidates.clone();
        let total = cands.len();
        let mut end = total;
        for k in 0..total {
            self.evaluate(scene, &considered, &mut cands[k]);
            if cands[k].free() {
                let cost = cands[k].cost;
                end = k + 1;
                while end < total && cands[end].cost == cost {
                    self.evaluate(scene, &considered, &mut cands[end]);
                    end += 1;
                }
                break;
            }
        }
        let cands = &cands[..end];
        let chosen = choose(cands);
        let pick = cands[chosen];
        let trace = mode.is_recorded().then(|| VoTraceMsg {
            range_m: self.range_m,
            considered: considered.iter().map(|&i| scene.snapshot[i].id).collect(),
            candidate_count: total,
            candidates: cands
                .iter()
                .map(|c| VoCandidateMsg {
                    deviation_deg: c.deviation_deg,
                    accel_mps2: c.accel_mps2,
                    speed_mps: self.robot.cruise_speed(c.accel_mps2),
                    cost: c.cost,
                    free: c.free(),
                    feasible: c.feasible,
                    inside_field: c.inside_field,
                    min_clearance_m: c.min_clearance.is_finite().then_some(c.min_clearance),
                    conflict: c.conflict.map(|(i, t)| VoConflictMsg {
                        obstacle: scene.snapshot[i].id,
                        time_to_conflict_s: t - scene.t,
                    }),
                })
                .collect(),
            chosen,
            chosen_cost: pick.cost,
            no_free_candidate: !pick.free(),
        });
        PlannerOutput {
            outputs: Some((pick.deviation_deg, pick.accel_mps2)),
            velocity_obstacle: trace,
            ..Default::default()
        }
    }
}

/// The choice among evaluated candidates in search order: the cheapest free candidate, at
/// equal cost the one with the larger clearance (then the earlier in order); with none free
/// the usable one whose first conflict comes latest (then the cheaper); with none usable the
/// cheapest (its step will not run).
fn choose(cands: &[Candidate]) -> usize {
    let free = cands
        .iter()
        .enumerate()
        .filter(|(_, c)| c.free())
        .min_by(|(i, a), (j, b)| {
            a.cost
                .total_cmp(&b.cost)
                .then(b.min_clearance.total_cmp(&a.min_clearance))
                .then(i.cmp(j))
        });
    if let Some((i, _)) = free {
        return i;
    }
    let latest = cands
        .iter()
        .enumerate()
        .filter(|(_, c)| c.usable())
        .max_by(|(i, a), (j, b)| {
            let ta = a.conflict.map_or(f64::INFINITY, |c| c.1);
            let tb = b.conflict.map_or(f64::INFINITY, |c| c.1);
            ta.total_cmp(&tb)
                .then(b.cost.total_cmp(&a.cost))
                .then(j.cmp(i))
        });
    latest.map_or(0, |(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{bearing, unit};
    use crate::robot::{plan_step, StepRequest};
    use rand::{Rng, SeedableRng};

    const T0: f64 = 20.0;

    fn params() -> (RobotParams, ModelParams) {
        (RobotParams::default(), ModelParams::default())
    }

    /// The robot in the middle of the field, heading for G at full cruise speed.
    fn state() -> RobotState {
        let pos = Vec2::new(8.0, 8.0);
        RobotState {
            pos,
            heading_rad: bearing(Vec2::new(19.0, 19.0) - pos),
            speed_mps: 0.2,
        }
    }

    fn obstacle(id: u32, pos: Vec2, vel: Vec2, radius: f64) -> ObstacleSnapshot {
        ObstacleSnapshot {
            id,
            pos,
            vel,
            radius,
        }
    }

    /// Plans with the robot's step model (no final approach: G is far).
    fn decide(snapshot: &[ObstacleSnapshot]) -> (VelocityObstacle, PlannerOutput) {
        let (robot, model) = params();
        let vo = VelocityObstacle::from_model(&robot, &model).unwrap();
        let st = state();
        let step = |h: f64, a: f64| step_of(&st, h, a);
        let goal = Vec2::new(19.0, 19.0);
        let scene = Scene {
            t: T0,
            state: st,
            goal,
            goal_bearing: bearing(goal - st.pos),
            snapshot,
            step: &step,
        };
        let out = vo.plan(&scene, RunMode::Recorded);
        (vo, out)
    }

    fn step_of(st: &RobotState, heading: f64, accel: f64) -> StepPlan {
        let (robot, model) = params();
        let req = StepRequest {
            t0: T0,
            heading_rad: heading,
            accel_mps2: accel,
            stop_at: None,
        };
        plan_step(st, &req, &robot, &model)
    }

    /// Independent check of one candidate: the smallest centre distance to each obstacle
    /// (moving straight; the tests keep them clear of the walls) minus both radii and the
    /// margin, over the step's exact motion (`StepPlan::at`) every 5 ms.
    fn brute_clearance(dev: f64, accel: f64, snapshot: &[ObstacleSnapshot]) -> (f64, bool) {
        let st = state();
        let gb = bearing(Vec2::new(19.0, 19.0) - st.pos);
        let plan = step_of(&st, apply_deviation(gb, dev), accel);
        let usable = plan.kinematically_feasible() && plan.inside_field();
        let (robot, model) = params();
        let range = model.vo_range(&robot);
        let mut worst = f64::INFINITY;
        let n = (plan.duration() / 0.005).ceil() as usize;
        for o in snapshot {
            if (o.pos - st.pos).norm() - o.radius >= range {
                continue;
            }
            for k in 0..=n {
                let t = T0 + plan.duration() * k as f64 / n as f64;
                let p = plan.at(t).0;
                let q = o.pos + o.vel * (t - T0);
                let gap = (p - q).norm() - o.radius - robot.radius_m - model.avoidance_clearance_m;
                worst = worst.min(gap);
            }
        }
        (worst, usable)
    }

    fn outputs(out: &PlannerOutput) -> (f64, f64) {
        out.outputs.unwrap()
    }

    /// An obstacle on the robot's line to G, `offset` m to the left (negative: right) of it,
    /// coming toward the robot.
    fn head_on(offset: f64) -> Vec<ObstacleSnapshot> {
        let st = state();
        let ahead = unit(st.heading_rad);
        let left = Vec2::new(-ahead.y, ahead.x);
        vec![obstacle(
            0,
            st.pos + ahead * 2.5 + left * offset,
            -ahead * 0.1,
            0.5,
        )]
    }

    #[test]
    fn no_obstacle_means_straight_to_goal_at_full_speed() {
        let (vo, out) = decide(&[]);
        assert_eq!(outputs(&out), (0.0, vo.robot.accel_max_mps2));
        let trace = out.velocity_obstacle.unwrap();
        assert_eq!(trace.chosen, 0);
        assert_eq!(trace.chosen_cost, 0.0);
        assert!(!trace.no_free_candidate);
    }

    #[test]
    fn head_on_obstacle_makes_it_deviate_to_the_cheaper_side() {
        // Slightly left of the line: passing it on the right needs the smaller deviation.
        let (_, right) = decide(&head_on(0.15));
        let (dev, _) = outputs(&right);
        assert!(dev > 0.0, "deviation {dev} should be to the right");
        let (_, left) = decide(&head_on(-0.15));
        let (dev_l, _) = outputs(&left);
        assert!(dev_l < 0.0, "deviation {dev_l} should be to the left");
        // Mirror images cost the same.
        let (tr, tl) = (
            right.velocity_obstacle.unwrap(),
            left.velocity_obstacle.unwrap(),
        );
        assert_eq!(tr.chosen_cost, tl.chosen_cost);
        // The straight-ahead candidate was rejected because of the obstacle.
        let straight = &tr.candidates[0];
        assert_eq!((straight.deviation_deg, straight.free), (0.0, false));
        let c = straight.conflict.unwrap();
        assert_eq!(c.obstacle, 0);
        assert!(
            c.time_to_conflict_s > 0.0 && c.time_to_conflict_s < 16.0,
            "{c:?}"
        );
    }

    #[test]
    fn crossing_obstacle_makes_it_slow_down_or_pass_behind() {
        // An obstacle crossing from the right that reaches the robot's line where the robot
        // would be at full speed after 8 s.
        let st = state();
        let ahead = unit(st.heading_rad);
        let right = Vec2::new(ahead.y, -ahead.x);
        let meet = st.pos + ahead * 1.6;
        let vel = -right * 0.15;
        let o = obstacle(3, meet - vel * 8.0, vel, 0.4);
        let (vo, out) = decide(&[o]);
        let (dev, accel) = outputs(&out);
        assert!(
            accel < vo.robot.accel_max_mps2 || dev > 0.0,
            "neither slower nor behind: deviation {dev}, acceleration {accel}"
        );
        let (gap, usable) = brute_clearance(dev, accel, &[o]);
        assert!(
            usable && gap > -1e-3,
            "chosen step comes within {gap} m of the margin"
        );
    }

    #[test]
    fn never_inside_a_velocity_obstacle_while_a_free_candidate_exists() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut with_free, mut blocked_choices) = (0, 0);
        for _ in 0..120 {
            let n = rng.random_range(1..=6);
            let obstacles: Vec<ObstacleSnapshot> = (0..n)
                .map(|i| {
                    let ang = rng.random_range(-1.2..1.2) + state().heading_rad;
                    let d = rng.random_range(0.9..3.5);
                    let vang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                    let speed = rng.random_range(0.05..0.2);
                    obstacle(
                        i,
                        state().pos + unit(ang) * d,
                        unit(vang) * speed,
                        rng.random_range(0.25..0.6),
                    )
                })
                .collect();
            let (vo, out) = decide(&obstacles);
            let (dev, accel) = outputs(&out);
            let trace = out.velocity_obstacle.unwrap();
            // Brute force over the whole candidate set.
            let tol = 2e-3;
            let clearly_free: Vec<(f64, f64)> = vo
                .candidate_set()
                .into_iter()
                .filter(|&(d, a)| {
                    let (gap, usable) = brute_clearance(d, a, &obstacles);
                    usable && gap >= tol
                })
                .collect();
            if clearly_free.is_empty() {
                continue;
            }
            with_free += 1;
            assert!(
                !trace.no_free_candidate,
                "a free candidate exists: {clearly_free:?}"
            );
            let (gap, usable) = brute_clearance(dev, accel, &obstacles);
            assert!(
                usable && gap > -tol,
                "chose ({dev}, {accel}) {gap} m inside"
            );
            // And it is the cheapest of the free ones (up to the sampling tolerance).
            let cheapest = clearly_free
                .iter()
                .map(|&(d, a)| vo.cost(d, a))
                .fold(f64::INFINITY, f64::min);
            assert!(
                trace.chosen_cost <= cheapest + 1e-12,
                "{} > {cheapest}",
                trace.chosen_cost
            );
            if trace.candidates.len() > 1 {
                blocked_choices += 1;
            }
        }
        // The scenes exercise the search: most have free candidates, many after rejections.
        assert!(with_free > 60, "{with_free}");
        assert!(blocked_choices > 20, "{blocked_choices}");
    }

    #[test]
    fn fully_blocked_picks_the_latest_conflict_and_says_so() {
        // A ring of obstacles closing in from every side.
        let st = state();
        let ring: Vec<ObstacleSnapshot> = (0..12)
            .map(|k| {
                let dir = unit(k as f64 * std::f64::consts::TAU / 12.0);
                obstacle(k, st.pos + dir * 1.2, -dir * 0.1, 0.35)
            })
            .collect();
        let (vo, out) = decide(&ring);
        let trace = out.velocity_obstacle.unwrap();
        assert!(trace.no_free_candidate);
        assert_eq!(trace.candidates.len(), vo.candidate_set().len());
        let chosen = &trace.candidates[trace.chosen];
        let t_chosen = chosen.conflict.unwrap().time_to_conflict_s;
        for c in trace
            .candidates
            .iter()
            .filter(|c| c.feasible && c.inside_field)
        {
            assert!(c.conflict.unwrap().time_to_conflict_s <= t_chosen, "{c:?}");
        }
    }

    #[test]
    fn decisions_are_deterministic() {
        let obstacles = head_on(0.05);
        let (_, a) = decide(&obstacles);
        let (_, b) = decide(&obstacles);
        assert_eq!(a, b);
    }

    #[test]
    fn impossible_parameters_are_errors() {
        let (robot, mut model) = params();
        model.velocity_obstacle.deviation_step_deg = 0.0;
        assert!(VelocityObstacle::from_model(&robot, &model).is_err());
        model.velocity_obstacle.deviation_step_deg = 10.0;
        model.velocity_obstacle.range_m = Some(f64::NAN);
        assert!(VelocityObstacle::from_model(&robot, &model).is_err());
        model.velocity_obstacle.range_m = None;
        model.velocity_obstacle.accel_levels = 0;
        assert!(VelocityObstacle::from_model(&robot, &model).is_err());
        model.velocity_obstacle.accel_levels = 5;
        let vo = VelocityObstacle::from_model(&robot, &model).unwrap();
        assert_eq!(vo.candidate_set().len(), 19 * 5);
        assert!((vo.range_m - 3.2).abs() < 1e-12);
    }
}
