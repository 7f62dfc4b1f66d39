//! The stalls of `explain`: every episode of successive stalled steps, and for each step
//! which obstacles blocked which tried correction and which checks the plan violated.

use std::collections::BTreeMap;

use super::analyse::Ctx;
use super::types::*;
use crate::analysis::words::explain::*;
use crate::analysis::words::*;
use crate::frame::*;

impl Ctx<'_> {
    /// One stalled step: what blocked each tried correction, and the violated checks.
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
        let allowed = 2 * (m.largest_correction_deg() / m.avoidance_step_deg).floor() as usize + 1;
        // A step whose plan was not rejected (or has no constraints message) violated none.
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

    /// The run's stall episodes (successive stalled steps), each with its steps.
    pub(super) fn stall_episodes(&self) -> Vec<StallAccount> {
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
}
