//! Approach 5's planner: a Takagi-Sugeno ANFIS over the FLC's input terms.

use super::{Observation, PlannerOutput};
use crate::control::flc::{term_values, ANGLE_TERMS, DISTANCE_TERMS};
use crate::control::trace::{FiredRuleMsg, MembershipsMsg};
use crate::fuzzy::anfis::{Tsk, TskInference};

/// The ANFIS planner.
#[derive(Debug, Clone, PartialEq)]
pub struct AnfisController {
    pub net: Tsk,
}

impl AnfisController {
    /// Plans for an observation and converts the trace to recorded messages.
    pub fn plan(&self, obs: &Observation) -> PlannerOutput {
        let inf = self.net.infer([obs.distance_m, obs.angle_deg]);
        self.to_output(&inf)
    }

    /// Converts an inference into the recorded trace.
    pub fn to_output(&self, inf: &TskInference) -> PlannerOutput {
        let names =
            |i: usize, j: usize| [DISTANCE_TERMS[i].to_string(), ANGLE_TERMS[j].to_string()];
        PlannerOutput {
            outputs: inf.outputs.map(|o| (o[0], o[1])),
            memberships: Some(MembershipsMsg {
                distance: term_values(&self.net.inputs[0], &inf.memberships[0]),
                angle: term_values(&self.net.inputs[1], &inf.memberships[1]),
            }),
            fired_rules: inf
                .fired
                .iter()
                .map(|f| {
                    let ante = names(f.antecedents[0], f.antecedents[1]);
                    FiredRuleMsg {
                        rule: f.antecedents[0] * 5 + f.antecedents[1],
                        label: format!("{}&{}", ante[0], ante[1]),
                        antecedents: ante,
                        strength: f.strength,
                        consequents: None,
                        deviation: None,
                        accel: None,
                        normalized: Some(f.normalized),
                        consequent_values: Some(f.values),
                    }
                })
                .collect(),
            potential: None,
            velocity_obstacle: None,
        }
    }
}
