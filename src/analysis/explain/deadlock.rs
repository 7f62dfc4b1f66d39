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
            if att > 0.0 && tot < 0.5 * att {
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
