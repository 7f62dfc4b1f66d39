//! The deadlocks of `explain`: the window of steps before each deadlock event, the
//! progress made in it, and the causes found there (the same obstacle critical, forces that
//! cancel, no free velocity, stalls, turning away from G, creeping).

use std::collections::BTreeMap;

use super::analyse::Ctx;
use super::types::*;
use crate::analysis::words::explain::*;
use crate::analysis::words::*;
use crate::frame::*;
use crate::math::norm;

/// How often each obstacle shows up among a window's causes.
type Counts = BTreeMap<u32, usize>;

impl Ctx<'_> {
    /// Progress toward G made by step `k` (m).
    fn progress(&self, k: u32) -> Option<f64> {
        let d = self.decision(k)?;
        let next = self
            .decision(k + 1)
            .map(|n| n.distance_to_goal_m)
            .unwrap_or(self.r.summary.distance_to_goal_m);
        Some(d.distance_to_goal_m - next)
    }

    /// The account of the deadlock that event `e` reported.
    pub(super) fn deadlock(&self, e: &EventMsg) -> DeadlockAccount {
        let m = &self.r.config.model;
        let last = e.step;
        let first = last.saturating_sub(m.deadlock_steps.saturating_sub(1));
        let window: Vec<&DecisionMsg> = (first..=last).filter_map(|k| self.decision(k)).collect();
        let progress_m: Vec<f64> = (first..=last).filter_map(|k| self.progress(k)).collect();
        let mut count = Counts::new();
        let mut causes = same_critical(&window, &mut count);
        causes.extend(force_causes(&window));
        causes.extend(no_free_velocity(&window));
        causes.extend(self.stalls_cause(&window, &mut count));
        causes.extend(turned_away(&window));
        causes.extend(creeping(&window, self.r.config.robot.accel_min_mps2));
        let obstacle = count
            .iter()
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
            .map(|(id, _)| *id)
            .or(e.obstacle);
        let text = deadlock_text(first, last, &progress_m, obstacle, &causes);
        DeadlockAccount {
            first_step: first,
            last_step: last,
            progress_m,
            obstacle,
            causes,
            text,
        }
    }

    /// The stalls of the window: their steps, the obstacles that blocked them (counted),
    /// the checks their rejected plans violated.
    fn stalls_cause(&self, window: &[&DecisionMsg], count: &mut Counts) -> Option<DeadlockCause> {
        let stalls: Vec<&&DecisionMsg> = window.iter().filter(|d| is_stall(d.kind)).collect();
        if stalls.is_empty() {
            return None;
        }
        let mut ids: Vec<u32> = stalls
            .iter()
            .flat_map(|d| d.avoidance.blocked.iter().flat_map(|b| b.obstacles.clone()))
            .collect();
        for &i in &ids {
            *count.entry(i).or_default() += 1;
        }
        ids.sort_unstable();
        ids.dedup();
        let mut violated: Vec<String> = stalls
            .iter()
            .filter_map(|d| self.constraints.get(&d.step))
            .filter(|c| c.plan_rejected)
            .flat_map(|c| {
                c.checks
                    .iter()
                    .filter(|k| !k.ok)
                    .map(|k| k.name.to_string())
            })
            .collect();
        violated.sort();
        violated.dedup();
        Some(DeadlockCause::Stalls {
            steps: stalls.iter().map(|d| d.step).collect(),
            obstacles: ids,
            violated,
        })
    }
}

/// The same obstacle critical in successive steps (each critical obstacle counted).
fn same_critical(window: &[&DecisionMsg], count: &mut Counts) -> Vec<DeadlockCause> {
    let crit: Vec<(u32, u32)> = window
        .iter()
        .filter_map(|d| d.critical.map(|c| (d.step, c)))
        .collect();
    for &(_, c) in &crit {
        *count.entry(c).or_default() += 1;
    }
    let mut same: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for w in crit.windows(2) {
        if w[0].1 == w[1].1 && w[0].0 + 1 == w[1].0 {
            let s = same.entry(w[0].1).or_default();
            for k in [w[0].0, w[1].0] {
                if !s.contains(&k) {
                    s.push(k);
                }
            }
        }
    }
    same.into_iter()
        .map(|(obstacle, steps)| DeadlockCause::SameCritical { obstacle, steps })
        .collect()
}

/// Forces cancelling, or repulsion dominating (potential field).
fn force_causes(window: &[&DecisionMsg]) -> Vec<DeadlockCause> {
    let mut causes = Vec::new();
    for d in window {
        if let Some(p) = &d.potential {
            let (att, rep, tot) = (norm(p.attractive), norm(p.repulsive), norm(p.total));
            // A norm is never negative, so this holds only with some attraction (not at G).
            if tot < 0.5 * att {
                causes.push(DeadlockCause::ForcesCancel {
                    step: d.step,
                    attractive: att,
                    repulsive: rep,
                    total: tot,
                });
            } else if rep > att {
                causes.push(DeadlockCause::RepulsionDominates {
                    step: d.step,
                    obstacle: d.critical,
                    attractive: att,
                    repulsive: rep,
                    deviation_deg: d.outputs.deviation_deg,
                });
            }
        }
    }
    causes
}

/// Velocity obstacles covering every candidate (Approach 7).
fn no_free_velocity(window: &[&DecisionMsg]) -> Option<DeadlockCause> {
    let blocked: Vec<&&DecisionMsg> = window
        .iter()
        .filter(|d| {
            d.velocity_obstacle
                .as_ref()
                .is_some_and(|v| v.no_free_candidate)
        })
        .collect();
    if blocked.is_empty() {
        return None;
    }
    let mut obstacles: Vec<u32> = blocked
        .iter()
        .flat_map(|d| {
            d.velocity_obstacle
                .iter()
                .flat_map(|v| v.considered.clone())
        })
        .collect();
    obstacles.sort_unstable();
    obstacles.dedup();
    Some(DeadlockCause::NoFreeVelocity {
        steps: blocked.iter().map(|d| d.step).collect(),
        obstacles,
    })
}

/// Steps that turned away from G (a final deviation of 60 deg or more).
fn turned_away(window: &[&DecisionMsg]) -> Option<DeadlockCause> {
    let away: Vec<&&DecisionMsg> = window
        .iter()
        .filter(|d| !is_stall(d.kind) && d.final_deviation_deg.abs() >= 60.0)
        .collect();
    (!away.is_empty()).then(|| DeadlockCause::TurnedAway {
        steps: away.iter().map(|d| d.step).collect(),
        deviations_deg: away.iter().map(|d| d.final_deviation_deg).collect(),
    })
}

/// Steps creeping at (about) the minimum acceleration `accel_min_mps2`.
fn creeping(window: &[&DecisionMsg], accel_min_mps2: f64) -> Option<DeadlockCause> {
    let slow: Vec<&&DecisionMsg> = window
        .iter()
        .filter(|d| !is_stall(d.kind) && d.final_accel <= 2.0 * accel_min_mps2)
        .collect();
    (!slow.is_empty()).then(|| DeadlockCause::Creeping {
        steps: slow.iter().map(|d| d.step).collect(),
        accel: slow.iter().map(|d| d.final_accel).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fixtures::decision;
    use crate::control::trace::{PotentialMsg, VoTraceMsg};

    fn window(d: &[DecisionMsg]) -> Vec<&DecisionMsg> {
        d.iter().collect()
    }

    #[test]
    fn the_same_critical_obstacle_counts_only_in_successive_steps() {
        let mut d: Vec<DecisionMsg> = (3..9).map(decision).collect();
        // Obstacle 4 critical at 3, 4, 5 and again at 8 (not successive); 6 at 6; none at 7.
        for (k, c) in [
            (0, Some(4)),
            (1, Some(4)),
            (2, Some(4)),
            (3, Some(6)),
            (4, None),
        ] {
            d[k].critical = c;
        }
        d[5].critical = Some(4);
        let mut count = Counts::new();
        let causes = same_critical(&window(&d), &mut count);
        assert_eq!(
            causes,
            [DeadlockCause::SameCritical {
                obstacle: 4,
                steps: vec![3, 4, 5],
            }]
        );
        // Every critical step counts toward the window's obstacle, successive or not.
        assert_eq!(count, Counts::from([(4, 4), (6, 1)]));
        // The same obstacle two steps apart (a step missing from the window) is not successive.
        let mut gap = vec![decision(1), decision(3)];
        gap[0].critical = Some(2);
        gap[1].critical = Some(2);
        assert!(same_critical(&window(&gap), &mut Counts::new()).is_empty());
    }

    fn potential(attractive: [f64; 2], repulsive: [f64; 2], total: [f64; 2]) -> DecisionMsg {
        let mut d = decision(5);
        d.potential = Some(PotentialMsg {
            attractive,
            repulsive,
            total,
        });
        d.critical = Some(9);
        d.outputs.deviation_deg = 33.0;
        d
    }

    #[test]
    fn forces_cancel_below_half_the_attraction_and_repulsion_dominates_above_it() {
        // |total| = 0.4 < 0.5 * |attractive| = 0.5: cancelling.
        let d = [potential([1.0, 0.0], [-0.6, 0.0], [0.4, 0.0])];
        assert_eq!(
            force_causes(&window(&d)),
            [DeadlockCause::ForcesCancel {
                step: 5,
                attractive: 1.0,
                repulsive: 0.6,
                total: 0.4,
            }]
        );
        // Half of an attraction of 2 is 1: a total of 0.9 is below it.
        let d = [potential([2.0, 0.0], [-1.1, 0.0], [0.9, 0.0])];
        assert_eq!(
            force_causes(&window(&d)),
            [DeadlockCause::ForcesCancel {
                step: 5,
                attractive: 2.0,
                repulsive: 1.1,
                total: 0.9,
            }]
        );
        // Exactly half: not cancelling; repulsion 0.5 below attraction 1: no cause.
        let d = [potential([1.0, 0.0], [-0.5, 0.0], [0.5, 0.0])];
        assert!(force_causes(&window(&d)).is_empty());
        // Repulsion (3-4-5: 5) above attraction 2, total 3 not below 1: dominating.
        let d = [potential([2.0, 0.0], [0.0, 5.0], [0.0, 3.0])];
        assert_eq!(
            force_causes(&window(&d)),
            [DeadlockCause::RepulsionDominates {
                step: 5,
                obstacle: Some(9),
                attractive: 2.0,
                repulsive: 5.0,
                deviation_deg: 33.0,
            }]
        );
        // As strong as the attraction: not dominating.
        let d = [potential([2.0, 0.0], [0.0, 2.0], [2.0, 2.0])];
        assert!(force_causes(&window(&d)).is_empty());
        // No attraction (at G): never cancelling; no trace: nothing.
        let d = [potential([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]), decision(6)];
        assert!(force_causes(&window(&d)).is_empty());
    }

    #[test]
    fn no_free_velocity_lists_the_blocked_steps_and_the_obstacles_they_considered() {
        let vo = |free: bool, considered: Vec<u32>| VoTraceMsg {
            range_m: 3.2,
            considered,
            candidate_count: 5,
            candidates: vec![],
            chosen: 0,
            chosen_cost: 0.0,
            no_free_candidate: !free,
        };
        let mut d: Vec<DecisionMsg> = (1..5).map(decision).collect();
        d[0].velocity_obstacle = Some(vo(false, vec![7, 2]));
        d[1].velocity_obstacle = Some(vo(true, vec![1]));
        d[2].velocity_obstacle = Some(vo(false, vec![2, 5]));
        assert_eq!(
            no_free_velocity(&window(&d)),
            Some(DeadlockCause::NoFreeVelocity {
                steps: vec![1, 3],
                obstacles: vec![2, 5, 7],
            })
        );
        assert_eq!(no_free_velocity(&window(&d[1..2])), None);
        assert_eq!(no_free_velocity(&window(&d[3..])), None);
    }

    #[test]
    fn turning_away_is_60_deg_or_more_and_creeping_twice_the_minimum_or_less_outside_stalls() {
        let mut d: Vec<DecisionMsg> = (1..6).map(decision).collect();
        for (k, dev, accel) in [
            (0, 60.0, 0.05),
            (1, -75.0, 0.021),
            (2, 59.9, 0.02),
            (3, -10.0, 0.0),
            (4, 90.0, 0.0),
        ] {
            d[k].final_deviation_deg = dev;
            d[k].final_accel = accel;
        }
        d[4].kind = StepKind::StallNoFreeDirection;
        assert_eq!(
            turned_away(&window(&d)),
            Some(DeadlockCause::TurnedAway {
                steps: vec![1, 2],
                deviations_deg: vec![60.0, -75.0],
            })
        );
        // Minimum 0.01: creeping at 0.02 or less (the stall does not count).
        assert_eq!(
            creeping(&window(&d), 0.01),
            Some(DeadlockCause::Creeping {
                steps: vec![3, 4],
                accel: vec![0.02, 0.0],
            })
        );
        assert_eq!(turned_away(&window(&d[2..4])), None);
        assert_eq!(creeping(&window(&d[..2]), 0.01), None);
    }
}
