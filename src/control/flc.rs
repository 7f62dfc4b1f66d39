//! Approach 2 (and the base of 3 and 4): the Mamdani FLC of the paper's section 3.2, built
//! from four half base-widths and a rule-presence mask over Table 1 and an acceleration
//! table (docs/MODEL.md, The manual FLC).

use serde::{Deserialize, Serialize};

pub use crate::params::AccelAnchor;
use crate::params::AccelRules;

use super::{Observation, PlannerOutput};
use crate::control::trace::{AreaCentre, FiredRuleMsg, MembershipsMsg, TermValue};
use crate::fuzzy::{Inference, Mamdani, Rule, Variable};

/// Distance terms.
pub const DISTANCE_TERMS: [&str; 4] = ["VN", "NR", "FR", "VF"];
/// Angle terms.
pub const ANGLE_TERMS: [&str; 5] = ["LT", "AL", "AH", "AR", "RT"];
/// Deviation terms.
pub const DEVIATION_TERMS: [&str; 5] = ["LT", "AL", "AH", "AR", "RT"];
/// Acceleration terms.
pub const ACCEL_TERMS: [&str; 4] = ["VL", "L", "H", "VH"];

/// Table 1 (deviation), rows distance VN NR FR VF, columns angle LT AL AH AR RT, as indices
/// into [`DEVIATION_TERMS`].
pub const DEVIATION_TABLE: [[usize; 5]; 4] = [
    [2, 3, 0, 1, 2], // VN: AH AR LT AL AH
    [2, 3, 4, 1, 2], // NR: AH AR RT AL AH
    [2, 2, 3, 2, 2], // FR: AH AH AR AH AH
    [2, 2, 1, 2, 2], // VF: AH AH AL AH AH
];

/// The default acceleration table (docs/MODEL.md, The manual FLC: the paper's was lost),
/// indices into [`ACCEL_TERMS`]; `--accel-rules` chooses another ([`AccelRules`]).
pub const ACCEL_TABLE: [[usize; 5]; 4] = AccelRules::OURS.0;

/// The four tuned half base-widths (docs/TRAINING.md), the anchoring of the acceleration
/// terms and the acceleration rule table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FlcParams {
    /// Distance half base-width V1, m (default: 0.7).
    pub v1_distance_m: f64,
    /// Angle half base-width V2, deg (default: 35).
    pub v2_angle_deg: f64,
    /// Deviation half base-width W1, deg (default: 40).
    pub w1_deviation_deg: f64,
    /// Acceleration half base-width W2, m/s^2 (default: 0.015).
    pub w2_accel_mps2: f64,
    /// Anchoring of the acceleration terms (default: top).
    pub accel_anchor: AccelAnchor,
    /// The acceleration rule table (default: ours; left out when it is the default).
    #[serde(default, skip_serializing_if = "AccelRules::is_ours")]
    pub accel_rules: AccelRules,
}

/// What a tuned Mamdani FLC takes from the model whatever its widths: the anchoring of its
/// acceleration terms and its acceleration rule table.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlcShape {
    pub anchor: AccelAnchor,
    pub rules: AccelRules,
}

impl FlcShape {
    /// The shape a model gives a trained FLC.
    pub fn of(model: &crate::params::ModelParams) -> Self {
        Self {
            anchor: model.accel_anchor,
            rules: model.accel_rules,
        }
    }
}

impl Default for FlcParams {
    fn default() -> Self {
        Self {
            v1_distance_m: 0.7,
            v2_angle_deg: 35.0,
            w1_deviation_deg: 40.0,
            w2_accel_mps2: 0.015,
            accel_anchor: AccelAnchor::Top,
            accel_rules: AccelRules::OURS,
        }
    }
}

/// Start of the distance terms, m (anchored when widths change).
pub const DISTANCE_START_M: f64 = 0.1;
/// Centre of the lowest acceleration term under the bottom anchoring, and the lower clamp
/// of the output, m/s^2 (the paper's a_min).
pub const ACCEL_START_MPS2: f64 = 0.005;
/// Centre of VH under the top anchoring, and the upper clamp of the output, m/s^2 (the
/// paper's a_max).
pub const ACCEL_TOP_MPS2: f64 = 0.05;

/// A Mamdani FLC with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ManualFlc {
    pub params: FlcParams,
    /// Which of the 20 rules are present (index distance * 5 + angle).
    pub present: [bool; 20],
    pub engine: Mamdani,
}

impl ManualFlc {
    /// The paper's manual FLC (all 20 rules, nominal widths).
    pub fn manual() -> Self {
        Self::new(FlcParams::default(), [true; 20])
    }

    /// The manual FLC under an acceleration rule table (`--accel-rules`).
    pub fn manual_with(accel_rules: &AccelRules) -> Self {
        let params = FlcParams {
            accel_rules: *accel_rules,
            ..FlcParams::default()
        };
        Self::new(params, [true; 20])
    }

    /// An FLC with the given widths, acceleration table and rule mask.
    pub fn new(params: FlcParams, present: [bool; 20]) -> Self {
        let accel_rules = params.accel_rules;
        let distance = Variable::input(
            "distance",
            &DISTANCE_TERMS,
            DISTANCE_START_M,
            params.v1_distance_m,
        );
        let angle = Variable::input(
            "angle",
            &ANGLE_TERMS,
            -2.0 * params.v2_angle_deg,
            params.v2_angle_deg,
        );
        let deviation = Variable::output(
            "deviation",
            &DEVIATION_TERMS,
            -2.0 * params.w1_deviation_deg,
            params.w1_deviation_deg,
        );
        let accel = match params.accel_anchor {
            AccelAnchor::Top => Variable::output_from_top(
                "acceleration",
                &ACCEL_TERMS,
                ACCEL_TOP_MPS2,
                params.w2_accel_mps2,
            ),
            AccelAnchor::Bottom => Variable::output(
                "acceleration",
                &ACCEL_TERMS,
                ACCEL_START_MPS2,
                params.w2_accel_mps2,
            ),
        };
        let mut rules = Vec::with_capacity(20);
        for d in 0..4 {
            for a in 0..5 {
                if present[d * 5 + a] {
                    rules.push(Rule {
                        antecedents: [d, a],
                        consequents: [DEVIATION_TABLE[d][a], accel_rules.term(d, a)],
                    });
                }
            }
        }
        Self {
            params,
            present,
            engine: Mamdani {
                inputs: [distance, angle],
                outputs: [deviation, accel],
                rules,
            },
        }
    }

    /// Pure inference on (distance m, angle deg). Under the top anchoring the acceleration
    /// is clamped to [a_min, a_max] (terms below a_min can pull it under); the bottom
    /// anchoring keeps revision 1's unclamped output.
    pub fn infer(&self, distance_m: f64, angle_deg: f64) -> Inference {
        let mut inf = self.engine.infer([distance_m, angle_deg]);
        if self.params.accel_anchor == AccelAnchor::Top {
            if let Some(o) = inf.outputs.as_mut() {
                o[1] = o[1].clamp(ACCEL_START_MPS2, ACCEL_TOP_MPS2);
            }
        }
        inf
    }

    /// Plans for an observation and converts the trace to recorded messages.
    pub fn plan(&self, obs: &Observation) -> PlannerOutput {
        let inf = self.infer(obs.distance_m, obs.angle_deg);
        self.to_output(&inf)
    }

    /// Converts an inference into the recorded trace.
    pub fn to_output(&self, inf: &Inference) -> PlannerOutput {
        let e = &self.engine;
        let memberships = MembershipsMsg {
            distance: term_values(&e.inputs[0], &inf.memberships[0]),
            angle: term_values(&e.inputs[1], &inf.memberships[1]),
        };
        let fired_rules = inf
            .fired
            .iter()
            .map(|f| {
                let ante = [
                    e.inputs[0].term_names[f.antecedents[0]].clone(),
                    e.inputs[1].term_names[f.antecedents[1]].clone(),
                ];
                let cons = [
                    e.outputs[0].term_names[f.consequents[0]].clone(),
                    e.outputs[1].term_names[f.consequents[1]].clone(),
                ];
                FiredRuleMsg {
                    rule: f.antecedents[0] * 5 + f.antecedents[1],
                    label: format!("{}&{}->{},{}", ante[0], ante[1], cons[0], cons[1]),
                    antecedents: ante,
                    strength: f.strength,
                    consequents: Some(cons),
                    deviation: Some(AreaCentre {
                        area: f.contributions[0].area,
                        centre: f.contributions[0].centre,
                    }),
                    accel: Some(AreaCentre {
                        area: f.contributions[1].area,
                        centre: f.contributions[1].centre,
                    }),
                    normalized: None,
                    consequent_values: None,
                }
            })
            .collect();
        PlannerOutput {
            outputs: inf.outputs.map(|o| (o[0], o[1])),
            memberships: Some(memberships),
            fired_rules,
            potential: None,
            velocity_obstacle: None,
        }
    }
}

/// Memberships as (term, value) pairs.
pub fn term_values(var: &Variable, values: &[f64]) -> Vec<TermValue> {
    var.term_names
        .iter()
        .zip(values)
        .map(|(t, v)| TermValue {
            term: t.clone(),
            value: *v,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_worked_example_deviation() {
        let flc = ManualFlc::manual();
        let inf = flc.infer(0.05, -40.0);
        assert_eq!(inf.fired.len(), 2);
        let labels: Vec<String> = inf
            .fired
            .iter()
            .map(|f| flc.engine.rule_label(&flc.engine.rules[f.rule]))
            .collect();
        assert_eq!(labels, vec!["VN&LT->AH,H", "VN&AL->AR,H"]);
        assert!((inf.fired[0].strength - 1.0 / 7.0).abs() < 1e-12);
        assert!((inf.fired[1].strength - 6.0 / 7.0).abs() < 1e-12);
        assert!((inf.fired[0].contributions[0].area - 520.0 / 49.0).abs() < 1e-9);
        assert!((inf.fired[1].contributions[0].area - 1920.0 / 49.0).abs() < 1e-9);
        let [dev, acc] = inf.outputs.unwrap();
        // 1920*40 / 2440 = 31.4754...
        assert!((dev - 31.475).abs() < 5e-4, "{dev}");
        assert!((acc - 0.035).abs() < 1e-12);
    }

    #[test]
    fn nominal_peaks_match_spec() {
        let flc = ManualFlc::manual();
        let peaks = |v: &Variable| v.terms.iter().map(|t| t.peak()).collect::<Vec<_>>();
        let close = |a: Vec<f64>, b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(close(peaks(&flc.engine.inputs[0]), &[0.1, 0.8, 1.5, 2.2]));
        assert!(close(
            peaks(&flc.engine.inputs[1]),
            &[-70.0, -35.0, 0.0, 35.0, 70.0]
        ));
        assert!(close(
            peaks(&flc.engine.outputs[0]),
            &[-80.0, -40.0, 0.0, 40.0, 80.0]
        ));
        assert!(close(
            peaks(&flc.engine.outputs[1]),
            &[0.005, 0.020, 0.035, 0.050]
        ));
    }

    #[test]
    fn top_anchoring_keeps_vf_at_a_max_for_any_w2() {
        for scale in [0.5, 1.0, 1.5] {
            let flc = ManualFlc::new(
                FlcParams {
                    w2_accel_mps2: 0.015 * scale,
                    ..FlcParams::default()
                },
                [true; 20],
            );
            let top = flc.engine.outputs[1].terms[3].peak();
            assert_eq!(top, ACCEL_TOP_MPS2, "VH centre at W2 x {scale}");
            // Very far, any angle: every fired rule says VH, so the output is a_max.
            for angle in [-80.0, -35.0, 0.0, 20.0, 70.0] {
                let [_, acc] = flc.infer(3.0, angle).outputs.expect("fires");
                assert!((acc - ACCEL_TOP_MPS2).abs() < 1e-12, "W2 x {scale}: {acc}");
            }
            // Never outside [a_min, a_max].
            for d in [0.0, 0.5, 1.0, 1.5, 2.0] {
                for angle in [-70.0, -20.0, 0.0, 35.0] {
                    if let Some([_, acc]) = flc.infer(d, angle).outputs {
                        assert!((ACCEL_START_MPS2..=ACCEL_TOP_MPS2).contains(&acc), "{acc}");
                    }
                }
            }
        }
        // The bottom anchoring (revision 1) moves VH past a_max when W2 grows.
        let old = ManualFlc::new(
            FlcParams {
                w2_accel_mps2: 0.0225,
                accel_anchor: AccelAnchor::Bottom,
                ..FlcParams::default()
            },
            [true; 20],
        );
        let [_, acc] = old.infer(3.0, 0.0).outputs.expect("fires");
        assert!(acc > ACCEL_TOP_MPS2 + 0.01, "{acc}");
    }

    #[test]
    fn the_acceleration_table_is_the_models() {
        use crate::params::AccelRules;
        // `max`: every fired rule says VH, so the output is a_max wherever a rule fires,
        // where the default table slows down with an obstacle near and ahead.
        let max = ManualFlc::manual_with(&AccelRules::preset("max").unwrap());
        let ours = ManualFlc::manual_with(&AccelRules::OURS);
        assert_eq!(ours, ManualFlc::manual());
        for (d, angle) in [(0.0, 0.0), (0.9, 0.0), (1.5, 10.0), (0.3, -50.0)] {
            let [dev_max, acc_max] = max.infer(d, angle).outputs.expect("fires");
            let [dev_ours, _] = ours.infer(d, angle).outputs.expect("fires");
            assert!(
                (acc_max - ACCEL_TOP_MPS2).abs() < 1e-12,
                "{d} {angle}: {acc_max}"
            );
            assert_eq!(
                dev_max, dev_ours,
                "the deviation rules are Table 1's either way"
            );
        }
        let [_, slow] = ours.infer(0.8, 0.0).outputs.unwrap();
        assert!(slow < 0.01, "NR & AH -> VL: {slow}");
        // The labels name the table's consequents.
        let out = max.plan(&crate::control::Observation {
            distance_m: 0.8,
            angle_deg: 0.0,
            robot: crate::math::Vec2::new(5.0, 5.0),
            goal: crate::math::Vec2::new(19.0, 19.0),
            obstacle: crate::math::Vec2::new(5.6, 5.6),
            obstacle_radius: 0.1,
            robot_radius: 0.05,
        });
        assert!(
            out.fired_rules.iter().all(|f| f.label.ends_with(",VH")),
            "{:?}",
            out.fired_rules
        );
    }

    #[test]
    fn removed_rules_can_leave_nothing_fired() {
        let mut present = [true; 20];
        present[0] = false;
        let flc = ManualFlc::new(FlcParams::default(), present);
        let inf = flc.infer(0.0, -80.0); // only VN&LT would fire
        assert!(inf.fired.is_empty());
        assert!(inf.outputs.is_none());
    }
}
