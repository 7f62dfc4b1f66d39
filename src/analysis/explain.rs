//! `explain`: a per-step account of one run (where the robot was, which obstacle was critical
//! and why the others were not, rules fired, outputs, avoidance, the binding constraint) and
//! the cause of its outcome (stalls, deadlocks, collision, timeout), from the recording alone.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Serialize;

use super::words::*;
use super::AnalysisError;
use crate::frame::*;
use crate::record::Recording;

/// The account of one run.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Explanation {
    pub file: String,
    pub approach: String,
    pub seed: Option<u64>,
    pub obstacles: usize,
    /// Per decision step (only the requested one with `--step`).
    pub steps: Vec<StepAccount>,
    pub outcome: OutcomeAccount,
}

/// One decision step.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StepAccount {
    pub step: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub heading_deg: f64,
    pub distance_to_goal_m: f64,
    pub critical: Option<u32>,
    pub inputs: Option<InputsMsg>,
    /// Every other obstacle with the reason it was not critical.
    pub others: Vec<RejectedObstacle>,
    pub fired_rules: Vec<RuleFiring>,
    pub potential: Option<PotentialMsg>,
    /// `planner`, `no_critical_obstacle` or `no_rule_fired`.
    pub source: String,
    pub outputs: OutputsMsg,
    pub correction_deg: f64,
    /// Obstacles in conflict with the planned (uncorrected) direction.
    pub conflicts: Vec<u32>,
    pub no_free_direction: bool,
    pub final_deviation_deg: f64,
    pub final_accel: f64,
    pub kind: StepKind,
    /// The check with the smallest margin (a violated one if any).
    pub binding_constraint: Option<BindingConstraint>,
    /// Events of the step, as `kind: detail`.
    pub events: Vec<String>,
    /// The account in words, one line each.
    pub text: Vec<String>,
}

/// An obstacle that was not critical, and why.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RejectedObstacle {
    pub id: u32,
    pub reason: RejectReason,
    pub gap_m: f64,
    pub axis_angle_deg: f64,
    pub closing_mps: f64,
    pub why: String,
}

/// A fired rule and its strength.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RuleFiring {
    pub label: String,
    pub strength: f64,
}

/// The constraint check closest to its limit.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct BindingConstraint {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    pub ok: bool,
    /// Distance to the limit (negative when violated), in the check's unit.
    pub margin: f64,
    /// `margin / max(|limit|, |value|)`.
    pub relative_margin: f64,
    /// Whether these are the checks of a plan that was rejected.
    pub plan_rejected: bool,
}

/// How the run ended and why.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct OutcomeAccount {
    pub outcome: Outcome,
    pub travel_time_s: f64,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub collisions: u32,
    pub corrections: u32,
    pub path_length_m: f64,
    /// Straight-line distance S -> G, m.
    pub straight_line_m: f64,
    pub distance_to_goal_m: f64,
    pub stall_episodes: Vec<StallAccount>,
    pub deadlock_episodes: Vec<DeadlockAccount>,
    pub collision: Option<CollisionAccount>,
    /// The cause in words.
    pub text: Vec<String>,
}

/// Consecutive stationary steps.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StallAccount {
    pub first_step: u32,
    pub last_step: u32,
    pub steps: Vec<StallStep>,
    pub text: String,
}

/// Why one step was stationary.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StallStep {
    pub step: u32,
    pub kind: StepKind,
    /// Planned deviation the corrections were applied to, deg.
    pub planned_deviation_deg: f64,
    /// Per obstacle, the corrections (deg, relative to the planned direction) it blocked.
    pub blockers: Vec<Blocker>,
    /// Corrections that would have left the field.
    pub field_blocked_deg: Vec<f64>,
    /// Corrections that were kinematically infeasible.
    pub infeasible_deg: Vec<f64>,
    /// Number of directions tried, and how many the turn limit allows.
    pub tried: usize,
    pub allowed: usize,
    /// Violated constraints of a rejected plan (infeasible stalls).
    pub violated: Vec<String>,
    pub text: String,
}

/// An obstacle and the corrections it blocked.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Blocker {
    pub obstacle: u32,
    pub corrections_deg: Vec<f64>,
}

/// A deadlock: what kept the robot from progressing.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DeadlockAccount {
    pub first_step: u32,
    pub last_step: u32,
    /// Progress toward G per step of the window, m.
    pub progress_m: Vec<f64>,
    /// The obstacle most involved (critical or blocking), if any.
    pub obstacle: Option<u32>,
    pub causes: Vec<DeadlockCause>,
    pub text: String,
}

/// One reason for a lack of progress.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum DeadlockCause {
    /// The potential field's attractive and repulsive forces (nearly) cancelled.
    ForcesCancel {
        step: u32,
        attractive: f64,
        repulsive: f64,
        total: f64,
    },
    /// The potential field's repulsion outweighed the attraction to G and turned the robot
    /// away (the planned deviation is given).
    RepulsionDominates {
        step: u32,
        obstacle: Option<u32>,
        attractive: f64,
        repulsive: f64,
        deviation_deg: f64,
    },
    /// The same obstacle was critical in successive steps.
    SameCritical { obstacle: u32, steps: Vec<u32> },
    /// The robot stood still.
    Stalls {
        steps: Vec<u32>,
        /// Obstacles that blocked directions (no-free-direction stalls).
        obstacles: Vec<u32>,
        /// Constraints the rejected plans violated (infeasible stalls).
        violated: Vec<String>,
    },
    /// The executed direction pointed far from G.
    TurnedAway {
        steps: Vec<u32>,
        deviations_deg: Vec<f64>,
    },
    /// The executed acceleration (hence the cruise speed) was at or near its minimum.
    Creeping { steps: Vec<u32>, accel: Vec<f64> },
}

/// A collision: who, from which side, and whether the avoidance saw it coming.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct CollisionAccount {
    pub obstacle: u32,
    pub step: Option<u32>,
    pub t: f64,
    pub contact_angle_deg: f64,
    pub side: String,
    pub from_behind: bool,
    pub robot_moving: bool,
    pub was_critical: bool,
    /// Whether the avoidance checked it at the step's decision.
    pub checked: bool,
    /// Whether the avoidance predicted a conflict with it for the planned direction.
    pub conflict_predicted: bool,
    /// Why it was not the critical obstacle at that step, if it was not.
    pub reason: Option<RejectReason>,
    pub text: String,
}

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
        let cone = self.r.config.model.cone_half_angle_deg;
        match reason {
            RejectReason::TooFar => format!(
                "too far: gap {:.2} m, its circle does not reach the {:.1} m extended circle",
                c.gap_m, self.extended_m
            ),
            RejectReason::OutsideCone => format!(
                "outside the cone: {:.0} deg off the main axis (limit +-{cone:.0})",
                c.axis_angle_deg
            ),
            RejectReason::MovingAway => format!(
                "moving away: closing speed {:.3} m/s at gap {:.2} m",
                c.closing_mps, c.gap_m
            ),
            RejectReason::NotNearest => {
                format!("a candidate but not the nearest: gap {:.2} m", c.gap_m)
            }
        }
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
            .map(|e| format!("{}: {}", kind_name(e.kind), e.detail))
            .chain(
                self.r
                    .events
                    .iter()
                    .filter(|e| e.step == d.step && e.kind == EventKind::Collision)
                    .map(|e| format!("collision: {}", e.detail)),
            )
            .collect();
        let mut text = Vec::new();
        text.push(format!(
            "step {} t={:.1} s: at ({:.2}, {:.2}) heading {:.0} deg, {:.2} m from G",
            d.step,
            d.t,
            d.x,
            d.y,
            d.heading.to_degrees(),
            d.distance_to_goal_m
        ));
        match (d.critical, d.inputs) {
            (Some(id), Some(i)) => text.push(format!(
                "  critical obstacle {id}: gap {:.2} m, {:.1} deg from the goal line ({})",
                i.distance_m,
                i.angle_deg,
                situation_words(d).unwrap_or_default()
            )),
            _ => text.push("  no critical obstacle".into()),
        }
        let mut by_reason: BTreeMap<&str, Vec<u32>> = BTreeMap::new();
        for o in &others {
            by_reason
                .entry(reason_name(o.reason))
                .or_default()
                .push(o.id);
        }
        if !by_reason.is_empty() {
            let parts: Vec<String> = by_reason
                .iter()
                .map(|(k, ids)| format!("{k} {ids:?}"))
                .collect();
            text.push(format!("  others: {}", parts.join("; ")));
        }
        for o in others.iter().filter(|o| {
            matches!(
                o.reason,
                RejectReason::NotNearest | RejectReason::MovingAway
            )
        }) {
            text.push(format!("    obstacle {}: {}", o.id, o.why));
        }
        if !d.fired_rules.is_empty() {
            text.push(format!("  fired: {}", rules_list(&d.fired_rules)));
        } else if d.no_rule_fired {
            text.push("  no rule fired: default deviation 0, maximum acceleration".into());
        }
        if let Some(p) = &d.potential {
            text.push(format!(
                "  forces: attractive {:.3}, repulsive {:.3}, total {:.3}",
                norm(p.attractive),
                norm(p.repulsive),
                norm(p.total)
            ));
        }
        text.push(format!(
            "  outputs ({}): deviation {:.2} deg, acceleration {:.4} m/s^2",
            d.source, d.outputs.deviation_deg, d.outputs.accel
        ));
        let a = &d.avoidance;
        if a.no_free_direction {
            text.push(format!(
                "  avoidance: conflicts {:?}; no free direction among {} tried",
                a.conflicts,
                a.blocked.len()
            ));
        } else if a.correction_applied {
            text.push(format!(
                "  avoidance: conflicts {:?}, corrected {:+.0} deg -> deviation {:.2} deg",
                a.conflicts, a.correction_deg, d.final_deviation_deg
            ));
        }
        text.push(format!(
            "  executed: {}, deviation {:.2} deg, acceleration {:.4} m/s^2",
            kind_name_step(d.kind),
            unsigned_zero(d.final_deviation_deg),
            d.final_accel
        ));
        if let Some(b) = &binding {
            text.push(format!(
                "  binding constraint{}: {} = {:.4} against {:.4} (margin {:.4}{})",
                if b.plan_rejected {
                    " of the rejected plan"
                } else {
                    ""
                },
                b.name,
                b.value,
                b.limit,
                b.margin,
                if b.ok { "" } else { ", violated" }
            ));
        }
        for e in &events {
            text.push(format!("  event {e}"));
        }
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
        let text = match d.kind {
            StepKind::StallInfeasible => format!(
                "step {}: the planned motion (deviation {:.1} deg, acceleration {:.4} m/s^2) violates {}; the robot stood still",
                d.step,
                d.outputs.deviation_deg,
                d.outputs.accel,
                if violated.is_empty() { "a constraint".to_string() } else { violated.join(", ") }
            ),
            _ => {
                let mut parts: Vec<String> = blockers
                    .iter()
                    .map(|b| {
                        format!(
                            "obstacle {} blocked {}",
                            b.obstacle,
                            correction_ranges(b.corrections_deg.clone(), m.avoidance_step_deg)
                        )
                    })
                    .collect();
                if !field.is_empty() {
                    parts.push(format!(
                        "the field boundary blocked {}",
                        correction_ranges(field.clone(), m.avoidance_step_deg)
                    ));
                }
                if !infeasible.is_empty() {
                    parts.push(format!(
                        "{} infeasible (turn limits)",
                        correction_ranges(infeasible.clone(), m.avoidance_step_deg)
                    ));
                }
                format!(
                    "step {}: every direction within +-{:.0} deg of the planned deviation {:.1} deg was blocked ({} of {} tried): {}",
                    d.step,
                    m.avoidance_max_deg,
                    d.outputs.deviation_deg,
                    d.avoidance.blocked.len(),
                    allowed,
                    parts.join("; ")
                )
            }
        };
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
                let text = format!(
                    "stall at {}: {}",
                    step_range(first, last),
                    if infeasible && ids.is_empty() {
                        "the planned motion was infeasible".to_string()
                    } else {
                        format!("no free direction, blocked by obstacles {ids:?}")
                    }
                );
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
                .flat_map(|c| c.checks.iter().filter(|k| !k.ok).map(|k| k.name.clone()))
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
        let parts: Vec<String> = causes.iter().map(cause_words).collect();
        let text = format!(
            "deadlock at {} (progress toward G {} m){}: {}",
            step_range(first, last),
            progress_m
                .iter()
                .map(|p| format!("{p:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            obstacle
                .map(|o| format!(", held by obstacle {o}"))
                .unwrap_or_default(),
            if parts.is_empty() {
                "no single cause recorded".to_string()
            } else {
                parts.join("; ")
            }
        );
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
        let prediction = match d {
            None => "no decision preceded it (during the initial alignment)".to_string(),
            Some(d) if !checked => format!(
                "the avoidance did not check it (mode {}, critical obstacle {:?})",
                self.r.config.avoidance, d.critical
            ),
            Some(d) if conflict_predicted && d.avoidance.no_free_direction => {
                "the avoidance predicted the conflict but found no free direction, so the robot stood still".to_string()
            }
            Some(d) if conflict_predicted => format!(
                "the avoidance predicted a conflict for the planned direction and corrected by {:+.0} deg, which was not enough",
                d.avoidance.correction_deg
            ),
            Some(d) => format!(
                "the avoidance checked it and predicted no conflict (smallest predicted clearance {}); the straight-line prediction missed it{}",
                d.avoidance
                    .min_clearance_m
                    .map(|m| format!("{m:.3} m"))
                    .unwrap_or_else(|| "n/a".into()),
                if d.final_deviation_deg.abs() > 0.5 || d.avoidance.correction_applied { " (the robot turned, or the obstacle bounced)" } else { " (the obstacle changed course by bouncing)" }
            ),
        };
        let text = format!(
            "collision with obstacle {} at t={:.1} s{}: contact {:.0} deg {} ({}), robot {}; {}{}; {}",
            c.obstacle,
            c.t,
            step.map(|s| format!(" in step {s}")).unwrap_or_default(),
            c.contact_angle_deg.abs(),
            if c.contact_angle_deg < 0.0 { "left" } else { "right" },
            if c.from_behind { "from behind" } else { "frontal" },
            if c.robot_moving { "moving" } else { "stationary" },
            if was_critical {
                "it was the critical obstacle".to_string()
            } else {
                "it was not the critical obstacle".to_string()
            },
            reason
                .map(|r| format!(" ({})", reason_name(r)))
                .unwrap_or_default(),
            prediction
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
        let mut text = vec![match s.outcome {
            Outcome::Reached => format!(
                "reached G in {:.3} s after {} steps: path {:.2} m against {:.2} m straight ({:+.1}%), {} avoidance corrections, {} stationary steps ({:.0} s standing)",
                s.travel_time_s,
                s.steps,
                s.path_length_m,
                straight,
                100.0 * (s.path_length_m / straight - 1.0),
                corrections,
                s.stalls,
                s.stalls as f64 * r.config.robot.dt_secs
            ),
            Outcome::Collision => format!(
                "collision after {:.3} s in {} steps, {:.2} m from G",
                s.travel_time_s, s.steps, s.distance_to_goal_m
            ),
            Outcome::Timeout => format!(
                "timeout: G not reached in {} steps ({:.1} s), {:.2} m to go; {} stationary steps, {} deadlocks, {} corrections",
                s.steps, s.travel_time_s, s.distance_to_goal_m, s.stalls, s.deadlocks, corrections
            ),
        }];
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

/// `x`, with values that print as -0.00 printed as 0.00.
fn unsigned_zero(x: f64) -> f64 {
    if x.abs() < 5e-3 {
        0.0
    } else {
        x
    }
}

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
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
                name: k.name.clone(),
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

fn reason_name(r: RejectReason) -> &'static str {
    match r {
        RejectReason::TooFar => "too far",
        RejectReason::OutsideCone => "outside the cone",
        RejectReason::MovingAway => "moving away",
        RejectReason::NotNearest => "not nearest",
    }
}

pub(crate) fn kind_name(k: EventKind) -> &'static str {
    match k {
        EventKind::Stall => "stall",
        EventKind::Deadlock => "deadlock",
        EventKind::InfeasiblePlan => "infeasible_plan",
        EventKind::NoRuleFired => "no_rule_fired",
        EventKind::AvoidanceCorrection => "avoidance_correction",
        EventKind::Collision => "collision",
        EventKind::IgnoredContact => "ignored_contact",
        EventKind::GoalReached => "goal_reached",
        EventKind::Timeout => "timeout",
    }
}

fn kind_name_step(k: StepKind) -> &'static str {
    match k {
        StepKind::Move => "move",
        StepKind::FinalApproach => "final approach",
        StepKind::StallNoFreeDirection => "stationary (no free direction)",
        StepKind::StallInfeasible => "stationary (infeasible plan)",
    }
}

fn cause_words(c: &DeadlockCause) -> String {
    match c {
        DeadlockCause::ForcesCancel {
            step,
            attractive,
            repulsive,
            total,
        } => format!(
            "at step {step} the potential forces cancelled (attractive {attractive:.3}, repulsive {repulsive:.3}, total {total:.3} = {:.0}% of the attraction)",
            100.0 * total / attractive
        ),
        DeadlockCause::RepulsionDominates {
            step,
            obstacle,
            attractive,
            repulsive,
            deviation_deg,
        } => format!(
            "at step {step} the repulsion of {} ({repulsive:.3}) outweighed the attraction to G ({attractive:.3}) and asked for a {deviation_deg:.0} deg deviation",
            obstacle.map(|o| format!("obstacle {o}")).unwrap_or_else(|| "the obstacle".into())
        ),
        DeadlockCause::SameCritical { obstacle, steps } => format!(
            "obstacle {obstacle} was critical in successive steps {steps:?}"
        ),
        DeadlockCause::Stalls {
            steps,
            obstacles,
            violated,
        } => {
            let mut why = Vec::new();
            if !obstacles.is_empty() {
                why.push(format!("no free direction past obstacles {obstacles:?}"));
            }
            if !violated.is_empty() {
                why.push(format!("infeasible plans violating {}", violated.join(", ")));
            }
            format!(
                "the robot stood still in steps {steps:?} ({})",
                why.join("; ")
            )
        }
        DeadlockCause::TurnedAway {
            steps,
            deviations_deg,
        } => format!(
            "it moved far off the goal line in steps {steps:?} (deviations {})",
            deviations_deg
                .iter()
                .map(|d| format!("{d:.0}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        DeadlockCause::Creeping { steps, accel } => format!(
            "it crept at near-minimum acceleration in steps {steps:?} ({})",
            accel
                .iter()
                .map(|a| format!("{a:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The explanation as text (`only`: the step that was asked for).
pub fn render(e: &Explanation) -> String {
    let mut t = format!(
        "{}: {} N={} seed {}\n",
        e.file,
        e.approach,
        e.obstacles,
        e.seed
            .map(|s| s.to_string())
            .unwrap_or_else(|| "custom".into())
    );
    for s in &e.steps {
        for l in &s.text {
            t += l;
            t += "\n";
        }
    }
    t += "outcome:\n";
    for l in &e.outcome.text {
        t += "  ";
        t += l;
        t += "\n";
    }
    t
}
