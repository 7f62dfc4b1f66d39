//! The analysis of `explain`: for each step the critical obstacle and why the others were
//! not, the rules, outputs, avoidance and binding constraint; for the run its stalls,
//! deadlocks (their episodes are in `stall` and `deadlock`) and collision with their causes,
//! from the recording alone. The words come from `words::explain`.

use std::collections::BTreeMap;

use super::types::*;
use crate::analysis::words::explain::*;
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
pub(super) struct Ctx<'a> {
    pub(super) r: &'a Recording,
    pub(super) constraints: BTreeMap<u32, &'a ConstraintsMsg>,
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

    pub(super) fn decision(&self, step: u32) -> Option<&'a DecisionMsg> {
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
            source: d.source,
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
        let side = contact_side(c);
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

/// Where the obstacle touched the robot: `front` within 30 deg of its heading either way,
/// else `left` (a negative contact angle) or `right`; `behind-left` or `behind-right` when
/// it came from behind.
pub(super) fn contact_side(c: &CollisionMsg) -> &'static str {
    let left = c.contact_angle_deg < 0.0;
    match (c.from_behind, left) {
        (true, true) => "behind-left",
        (true, false) => "behind-right",
        _ if c.contact_angle_deg.abs() <= 30.0 => "front",
        (false, true) => "left",
        (false, false) => "right",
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
