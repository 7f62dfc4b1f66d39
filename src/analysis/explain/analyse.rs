//! The analysis of `explain`: for each step the critical obstacle and why the others were
//! not, the rules, outputs, avoidance and binding constraint; for the run its stalls,
//! deadlocks and collision with their causes, from the recording alone. The words come from
//! `words::explain`.

use crate::math::norm;
use std::collections::BTreeMap;

use super::types::*;
use crate::analysis::words::explain::*;
use crate::analysis::words::*;
use crate::analysis::AnalysisError;
use crate::frame::*;
use crate::record::Recording;

/// Explains a run; `only` restricts the per-step account to one step.
pub fn explain(r: &Recording, only: Option<u32>) -> Result<Explanation, AnalysisError> {
    if let Some(k) = only {
        if !r.decisions.iter().any(|d| d.step == k) {
            return Err(AnalysisError::StepOutOfRange {
                step: k,
                steps: r.decisions.len(),
            });
        }
    }
    let ctx = Ctx::new(r);
    let steps = r
        .decisions
        .iter()
        .filter(|d| only.is_none_or(|k| d.step == k))
        .map(|d| ctx.step(d))
        .collect();
    Ok(Explanation {
        file: r.path.display().to_string(),
        approach: r.config.approach.clone(),
        seed: r.config.seed,
        obstacles: r.config.obstacles,
        steps,
        outcome: ctx.outcome(),
    })
}

/// Lookups shared by the step and outcome accounts.
struct Ctx<'a> {
    r: &'a Recording,
    constraints: BTreeMap<u32, &'a ConstraintsMsg>,
    extended_m: f64,
}

impl<'a> Ctx<'a> {
    fn new(r: &'a Recording) -> Self {
        Self {
            r,
            constraints: r.constraints.iter().map(|c| (c.step, c)).collect(),
            extended_m: r.config.model.extended_radius(&r.config.robot),
        }
    }

    fn decision(&self, step: u32) -> Option<&'a DecisionMsg> {
        self.r.decisions.iter().find(|d| d.step == step)
    }

    fn why(&self, c: &CandidateMsg, reason: RejectReason) -> String {
        why(
            c,
            reason,
            self.extended_m,
            self.r.config.model.cone_half_angle_deg,
        )
    }

    fn step(&self, d: &DecisionMsg) -> StepAccount {
        let others: Vec<RejectedObstacle> = d
            .candidates
            .iter()
            .filter(|c| !c.accepted)
            .filter_map(|c| {
                let reason = c.reason?;
                Some(RejectedObstacle {
                    id: c.id,
                    reason,
                    gap_m: c.gap_m,
                    axis_angle_deg: c.axis_angle_deg,
                    closing_mps: c.closing_mps,
                    why: self.why(c, reason),
                })
            })
            .collect();
        let binding = self
            .constraints
            .get(&d.step)
            .and_then(|c| binding_constraint(c));
        let events: Vec<String> = self
            .r
            .events
            .iter()
            .filter(|e| e.step == d.step && e.kind != EventKind::Collision)
            .map(|e| format!("{}: {}", e.kind.name(), e.detail))
            .chain(
                self.r
                    .events
                    .iter()
                    .filter(|e| e.step == d.step && e.kind == EventKind::Collision)
                    .map(|e| format!("collision: {}", e.detail)),
            )
            .collect();
        let text = step_text(d, &others, binding.as_ref(), &events);
        let a = &d.avoidance;
        StepAccount {
            step: d.step,
            t: d.t,
            x: d.x,
            y: d.y,
            heading_deg: d.heading.to_degrees(),
            distance_to_goal_m: d.distance_to_goal_m,
            critical: d.critical,
            inputs: d.inputs,
            others,
            fired_rules: d
                .fired_rules
                .iter()
                .map(|f| RuleFiring {
                    label: f.label.clone(),
                    strength: f.strength,
                })
                .collect(),
            potential: d.potential,
            velocity_obstacle: d.velocity_obstacle.clone(),
            source: d.source.to_string(),
            outputs: d.outputs,
            correction_deg: a.correction_deg,
            conflicts: a.conflicts.clone(),
            no_free_direction: a.no_free_direction,
            final_deviation_deg: d.final_deviation_deg,
            final_accel: d.final_accel,
            kind: d.kind,
            binding_constraint: binding,
            events,
            text,
        }
    }

    fn stall_step(&self, d: &DecisionMsg) -> StallStep {
        let m = &self.r.config.model;
        let mut per: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
        let mut field = Vec::new();
        let mut infeasible = Vec::new();
        for b in &d.avoidance.blocked {
            for &o in &b.obstacles {
                per.entry(o).or_default().push(b.correction_deg);
            }
            if b.field {
                field.push(b.correction_deg);
            }
            if b.infeasible {
                infeasible.push(b.correction_deg);
            }
        }
        let allowed = 2 * (m.avoidance_max_deg / m.avoidance_step_deg).floor() as usize + 1;
        let violated: Vec<String> = self
            .constraints
            .get(&d.step)
            .filter(|c| c.plan_rejected)
            .map(|c| {
                c.checks
                    .iter()
                    .filter(|k| !k.ok)
                    .map(|k| format!("{} = {:.4} against {:.4}", k.name, k.value, k.limit))
                    .collect()
            })
            .unwrap_or_default();
        let blockers: Vec<Blocker> = per
            .into_iter()
            .map(|(obstacle, corrections_deg)| Blocker {
                obstacle,
                corrections_deg,
            })
            .collect();
        let text = stall_step_text(d, m, &blockers, &field, &infeasible, &violated, allowed);
        StallStep {
            step: d.step,
            kind: d.kind,
            planned_deviation_deg: d.outputs.deviation_deg,
            blockers,
            field_blocked_deg: field,
            infeasible_deg: infeasible,
            tried: d.avoidance.blocked.len(),
            allowed,
            violated,
            text,
        }
    }

    fn stall_episodes(&self) -> Vec<StallAccount> {
        let stalled: Vec<u32> = self
            .r
            .decisions
            .iter()
            .filter(|d| is_stall(d.kind))
            .map(|d| d.step)
            .collect();
        runs(&stalled)
            .into_iter()
            .map(|(first, last)| {
                let steps: Vec<StallStep> = (first..=last)
                    .filter_map(|k| self.decision(k))
                    .map(|d| self.stall_step(d))
                    .collect();
                let mut ids: Vec<u32> = steps
                    .iter()
                    .flat_map(|s| s.blockers.iter().map(|b| b.obstacle))
                    .collect();
                ids.sort_unstable();
                ids.dedup();
                let infeasible = steps.iter().any(|s| s.kind == StepKind::StallInfeasible);
                let text = stall_episode_text(first, last, infeasible, &ids);
                StallAccount {
                    first_step: first,
                    last_step: last,
                    steps,
                    text,
                }
            })
            .collect()
    }

    /// Progress toward G made by step `k` (m).
    fn progress(&self, k: u32) -> Option<f64> {
        let d = self.decision(k)?;
        let next = self
            .decision(k + 1)
            .map(|n| n.distance_to_goal_m)
            .unwrap_or(self.r.summary.distance_to_goal_m);
        Some(d.distance_to_goal_m - next)
    }

    fn deadlock(&self, e: &EventMsg) -> DeadlockAccount {
        let m = &self.r.config.model;
        let robot = &self.r.config.robot;
        let last = e.step;
        let first = last.saturating_sub(m.deadlock_steps.saturating_sub(1));
        let window: Vec<&DecisionMsg> = (first..=last).filter_map(|k| self.decision(k)).collect();
        let progress_m: Vec<f64> = (first..=last).filter_map(|k| self.progress(k)).collect();
        let mut causes = Vec::new();
        let mut count: BTreeMap<u32, usize> = BTreeMap::new();
        // The same obstacle critical in successive steps.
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
        for (obstacle, steps) in same {
            causes.push(DeadlockCause::SameCritical { obstacle, steps });
        }
        // Forces cancelling (potential field).
        for d in &window {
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
        // Velocity obstacles covering every candidate (Approach 7).
        let blocked: Vec<&&DecisionMsg> = window
            .iter()
            .filter(|d| {
                d.velocity_obstacle
                    .as_ref()
                    .is_some_and(|v| v.no_free_candidate)
            })
            .collect();
        if !blocked.is_empty() {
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
            causes.push(DeadlockCause::NoFreeVelocity {
                steps: blocked.iter().map(|d| d.step).collect(),
                obstacles,
            });
        }
        // Stalls.
        let stalls: Vec<&&DecisionMsg> = window.iter().filter(|d| is_stall(d.kind)).collect();
        if !stalls.is_empty() {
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
            causes.push(DeadlockCause::Stalls {
                steps: stalls.iter().map(|d| d.step).collect(),
                obstacles: ids,
                violated,
            });
        }
        // Turned away from G.
        let away: Vec<&&DecisionMsg> = window
            .iter()
            .filter(|d| !is_stall(d.kind) && d.final_deviation_deg.abs() >= 60.0)
            .collect();
        if !away.is_empty() {
            causes.push(DeadlockCause::TurnedAway {
                steps: away.iter().map(|d| d.step).collect(),
                deviations_deg: away.iter().map(|d| d.final_deviation_deg).collect(),
            });
        }
        // Creeping at minimum acceleration.
        let slow: Vec<&&DecisionMsg> = window
            .iter()
            .filter(|d| !is_stall(d.kind) && d.final_accel <= 2.0 * robot.accel_min_mps2)
            .collect();
        if !slow.is_empty() {
            causes.push(DeadlockCause::Creeping {
                steps: slow.iter().map(|d| d.step).collect(),
                accel: slow.iter().map(|d| d.final_accel).collect(),
            });
        }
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

    fn collision(&self) -> Option<CollisionAccount> {
        let c = self.r.summary.collision.as_ref()?;
        let step = self
            .r
            .events
            .iter()
            .find(|e| e.kind == EventKind::Collision)
            .map(|e| e.step);
        let d = step.and_then(|k| self.decision(k));
        let checked = d.is_some_and(|d| d.avoidance.checked.contains(&c.obstacle));
        let conflict_predicted = d.is_some_and(|d| d.avoidance.conflicts.contains(&c.obstacle));
        let was_critical = d.is_some_and(|d| d.critical == Some(c.obstacle));
        let reason = d.and_then(|d| {
            d.candidates
                .iter()
                .find(|k| k.id == c.obstacle)
                .and_then(|k| k.reason)
        });
        let side = if c.from_behind {
            if c.contact_angle_deg < 0.0 {
                "behind-left"
            } else {
                "behind-right"
            }
        } else if c.contact_angle_deg.abs() <= 30.0 {
            "front"
        } else if c.contact_angle_deg < 0.0 {
            "left"
        } else {
            "right"
        };
        let text = collision_text(
            c,
            step,
            d,
            &self.r.config.avoidance,
            (checked, conflict_predicted, was_critical),
            reason,
        );
        Some(CollisionAccount {
            obstacle: c.obstacle,
            step,
            t: c.t,
            contact_angle_deg: c.contact_angle_deg,
            side: side.into(),
            from_behind: c.from_behind,
            robot_moving: c.robot_moving,
            was_critical,
            checked,
            conflict_predicted,
            reason,
            text,
        })
    }

    fn outcome(&self) -> OutcomeAccount {
        let r = self.r;
        let s = &r.summary;
        let m = &r.config.model;
        let straight = ((m.goal[0] - m.start[0]).powi(2) + (m.goal[1] - m.start[1]).powi(2)).sqrt();
        let corrections = r
            .decisions
            .iter()
            .filter(|d| d.avoidance.correction_applied)
            .count() as u32;
        let stall_episodes = self.stall_episodes();
        let deadlock_episodes: Vec<DeadlockAccount> = r
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Deadlock)
            .map(|e| self.deadlock(e))
            .collect();
        let collision = self.collision();
        let mut text = vec![outcome_line(
            s,
            straight,
            corrections,
            r.config.robot.dt_secs,
        )];
        text.extend(stall_episodes.iter().map(|e| e.text.clone()));
        for e in &stall_episodes {
            text.extend(e.steps.iter().map(|s| format!("  {}", s.text)));
        }
        text.extend(deadlock_episodes.iter().map(|e| e.text.clone()));
        text.extend(collision.iter().map(|c| c.text.clone()));
        OutcomeAccount {
            outcome: s.outcome,
            travel_time_s: s.travel_time_s,
            steps: s.steps,
            stalls: s.stalls,
            deadlocks: s.deadlocks,
            collisions: s.collisions,
            corrections,
            path_length_m: s.path_length_m,
            straight_line_m: straight,
            distance_to_goal_m: s.distance_to_goal_m,
            stall_episodes,
            deadlock_episodes,
            collision,
            text,
        }
    }
}

/// The check with the smallest relative margin of a step (violated checks first).
pub fn binding_constraint(c: &ConstraintsMsg) -> Option<BindingConstraint> {
    c.checks
        .iter()
        .map(|k| {
            let gap = (k.limit - k.value).abs();
            let margin = if k.ok { gap } else { -gap };
            let scale = k.limit.abs().max(k.value.abs()).max(1e-12);
            BindingConstraint {
                name: k.name.to_string(),
                value: k.value,
                limit: k.limit,
                ok: k.ok,
                margin,
                relative_margin: margin / scale,
                plan_rejected: c.plan_rejected,
            }
        })
        .min_by(|a, b| {
            a.ok.cmp(&b.ok)
                .then(a.relative_margin.total_cmp(&b.relative_margin))
        })
}
