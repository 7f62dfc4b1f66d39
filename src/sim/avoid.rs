//! The collision-avoidance scheme (paper section 2.3.2, SPEC 6) and the simulator's
//! ground-truth collision check over continuous time.

use crate::frame::{AvoidanceMsg, BlockedDirection};
use crate::math::Vec2;
use crate::params::ModelParams;
use crate::robot::StepPlan;
pub use crate::world::predict::{
    clearance_lower_bound, predicted_clearance, Predictor, BOUND_SLACK_M,
};
use crate::world::{ObstacleSnapshot, ObstacleTrajectory};

/// A direction the avoidance scheme accepted.
#[derive(Debug, Clone)]
pub struct Choice {
    /// Correction of the planned direction, deg (negative = left).
    pub correction_deg: f64,
    pub plan: StepPlan,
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
) -> (Vec<usize>, f64) {
    let margin = model.avoidance_clearance_m;
    let mut conflicts = Vec::new();
    let mut min_clear = f64::INFINITY;
    let (reach, horizon) = (plan.length(), plan.duration());
    let bound = |i: usize| {
        clearance_lower_bound(start, reach, horizon, &snapshot[i], robot_radius) - BOUND_SLACK_M
    };
    let pred = Predictor::new(model, plan.t0);
    let mut samples: Option<Vec<(f64, Vec2)>> = None;
    let mut exact = |i: usize| {
        let samples = samples.get_or_insert_with(|| plan.samples(model.prediction_sample_secs));
        predicted_clearance(&pred, samples, &snapshot[i], robot_radius)
    };
    if !need_min {
        for &i in checked {
            if bound(i) < margin && exact(i) < margin {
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
    let mut order: Vec<(f64, usize)> = checked.iter().map(|&i| (bound(i), i)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (b, i) in order {
        if b > min_clear && b >= margin {
            // Every later obstacle has a larger bound: none can conflict or lower the minimum.
            break;
        }
        let c = exact(i);
        min_clear = min_clear.min(c);
        if c < margin {
            conflicts.push(i);
        }
    }
    conflicts.sort_by_key(|&i| checked.iter().position(|&j| j == i));
    (conflicts, min_clear)
}

/// The avoidance search: the smallest correction (in `avoidance_step_deg` steps, either
/// side, up to `avoidance_max_deg`) whose plan (`plan_for(correction_deg)`) is free of
/// predicted conflicts with the `checked` obstacles, keeps the robot in the field and is
/// feasible. Every rejected direction is recorded in `msg.blocked`. Returns the choice (None:
/// no free direction) and the conflicts of the uncorrected direction. With `record` false the
/// clearances are computed only where they decide (both sides of a magnitude free).
#[allow(clippy::too_many_arguments)]
pub fn search(
    plan_for: impl Fn(f64) -> StepPlan,
    start: Vec2,
    snapshot: &[ObstacleSnapshot],
    checked: &[usize],
    robot_radius: f64,
    model: &ModelParams,
    record: bool,
    msg: &mut AvoidanceMsg,
) -> (Option<Choice>, Vec<usize>) {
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
    msg.blocked.push(BlockedDirection {
        correction_deg: 0.0,
        obstacles: conflicts0.iter().map(|&i| snapshot[i].id).collect(),
        field: !plan0.inside_field(),
        infeasible: false,
    });
    let n = (model.avoidance_max_deg / model.avoidance_step_deg).floor() as usize;
    for k in 1..=n {
        let mag = k as f64 * model.avoidance_step_deg;
        let mut pair: Vec<(f64, StepPlan, Vec<usize>, f64)> = [-mag, mag]
            .into_iter()
            .map(|c| {
                let p = plan_for(c);
                let (cf, mc) = conflicts(&p, record);
                (c, p, cf, mc)
            })
            .collect();
        let ok = |p: &StepPlan, cf: &[usize]| {
            cf.is_empty() && p.inside_field() && p.kinematically_feasible()
        };
        if !record && pair.iter().all(|(_, p, cf, _)| ok(p, cf)) {
            // Both sides free: the larger clearance decides, so compute it.
            for e in pair.iter_mut() {
                e.3 = conflicts(&e.1, true).1;
            }
        }
        // At equal magnitude, prefer the side with the larger predicted clearance.
        pair.sort_by(|a, b| {
            b.3.partial_cmp(&a.3)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal))
        });
        for (c, p, cf, mc) in pair {
            if ok(&p, &cf) {
                return (
                    Some(Choice {
                        correction_deg: c,
                        plan: p,
                        min_clearance: mc,
                    }),
                    conflicts0,
                );
            }
            msg.blocked.push(BlockedDirection {
                correction_deg: c,
                obstacles: cf.iter().map(|&i| snapshot[i].id).collect(),
                field: !p.inside_field(),
                infeasible: !p.kinematically_feasible(),
            });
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
    let v_rel = plan.max_speed() + traj.speed_bound();
    let mut hit: Option<(f64, usize)> = None;
    // An obstacle farther than the robot's path plus its own largest travel cannot touch
    // the robot during the plan: skipping it changes nothing (the advancement below would
    // only find positive gaps).
    let (start, _, _) = plan.at(plan.t0);
    let reach = plan.length() + traj.speed_bound() * (t_end - plan.t0);
    // `plan.at`, with every segment's start direction computed once.
    let dirs: Vec<Vec2> = plan
        .segments
        .iter()
        .map(|s| crate::math::unit(s.heading0_rad))
        .collect();
    let robot_at = |t: f64| -> Vec2 {
        for (s, &d) in plan.segments.iter().zip(&dirs) {
            if t <= s.t0 + s.duration {
                return s.at_dir(t - s.t0, d).0;
            }
        }
        plan.segments
            .last()
            .map(|s| s.end().0)
            .unwrap_or_else(Vec2::zeros)
    };
    for i in 0..traj.len() {
        let r = robot_radius + traj.radius(i);
        if (start - traj.position(i, plan.t0)).norm() - r - reach > BOUND_SLACK_M {
            continue;
        }
        let mut t = plan.t0;
        let mut inside = false;
        loop {
            if hit.is_some_and(|(th, _)| t >= th) {
                break;
            }
            let gap = (robot_at(t) - traj.position(i, t)).norm() - r;
            if gap <= 0.0 {
                if !inside {
                    if counts(t, i) {
                        hit = Some((t, i));
                        break;
                    }
                    ignored.push((t, i));
                    inside = true;
                }
            } else {
                inside = false;
            }
            if t >= t_end {
                break;
            }
            let adv = if inside {
                0.01
            } else if v_rel > 0.0 {
                (gap / v_rel).max(1e-3)
            } else {
                t_end - t
            };
            t = (t + adv).min(t_end);
        }
    }
    hit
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
        // At contact the gap is ~0 (within the 1 ms resolution).
        let gap = (plan.at(t).0 - traj.position(0, t)).norm() - r.radius_m - 0.3;
        assert!(gap <= 0.0 && gap > -0.001, "{gap}");
    }
}
