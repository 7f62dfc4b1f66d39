//! A first-order Takagi-Sugeno ANFIS with two inputs and two outputs (paper section 3.5,
//! Eq. 21-24): product firing strengths, normalisation, linear consequents.

use serde::{Deserialize, Serialize};

use smallvec::SmallVec;

use super::{Memberships, Variable, FIRED_INLINE};

/// Linear consequent y = a d + b angle + c.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Linear {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Linear {
    pub fn eval(&self, x: [f64; 2]) -> f64 {
        self.a * x[0] + self.b * x[1] + self.c
    }
}

/// One ANFIS rule: antecedent terms and a linear consequent per output.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TskRule {
    pub antecedents: [usize; 2],
    pub consequents: [Linear; 2],
}

/// The network: input variables and rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tsk {
    pub inputs: [Variable; 2],
    pub rules: Vec<TskRule>,
    /// Output clamps (min, max) per output.
    pub clamps: [(f64, f64); 2],
}

/// A fired ANFIS rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TskFired {
    pub rule: usize,
    pub antecedents: [usize; 2],
    /// Product firing strength (Eq. 21).
    pub strength: f64,
    /// Normalised strength (Eq. 22).
    pub normalized: f64,
    /// Consequent values per output (Eq. 23 before weighting).
    pub values: [f64; 2],
}

/// Trace of one ANFIS evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct TskInference {
    pub memberships: [Memberships; 2],
    pub fired: SmallVec<[TskFired; FIRED_INLINE]>,
    /// Clamped outputs, or None if no rule fired.
    pub outputs: Option<[f64; 2]>,
}

impl Tsk {
    /// Evaluates the network (pure).
    pub fn infer(&self, x: [f64; 2]) -> TskInference {
        let memberships = [
            self.inputs[0].memberships(x[0]),
            self.inputs[1].memberships(x[1]),
        ];
        let mut fired = SmallVec::new();
        let mut total = 0.0;
        for (i, r) in self.rules.iter().enumerate() {
            let w = memberships[0][r.antecedents[0]] * memberships[1][r.antecedents[1]];
            if w > 0.0 {
                total += w;
                fired.push(TskFired {
                    rule: i,
                    antecedents: r.antecedents,
                    strength: w,
                    normalized: 0.0,
                    values: [r.consequents[0].eval(x), r.consequents[1].eval(x)],
                });
            }
        }
        if total <= 0.0 {
            return TskInference {
                memberships,
                fired,
                outputs: None,
            };
        }
        let mut out = [0.0; 2];
        for f in &mut fired {
            f.normalized = f.strength / total;
            for (k, o) in out.iter_mut().enumerate() {
                *o += f.normalized * f.values[k];
            }
        }
        for (k, o) in out.iter_mut().enumerate() {
            *o = o.clamp(self.clamps[k].0, self.clamps[k].1);
        }
        TskInference {
            memberships,
            fired,
            outputs: Some(out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn net(c_dev: f64) -> Tsk {
        let d = Variable::input("distance", &["VN", "NR", "FR", "VF"], 0.1, 0.7);
        let a = Variable::input("angle", &["LT", "AL", "AH", "AR", "RT"], -70.0, 35.0);
        let mut rules = Vec::new();
        for i in 0..4 {
            for j in 0..5 {
                rules.push(TskRule {
                    antecedents: [i, j],
                    consequents: [
                        Linear {
                            a: 0.0,
                            b: 0.0,
                            c: c_dev + j as f64,
                        },
                        Linear {
                            a: 0.01,
                            b: 0.0,
                            c: 0.01,
                        },
                    ],
                });
            }
        }
        Tsk {
            inputs: [d, a],
            rules,
            clamps: [(-90.0, 90.0), (0.005, 0.05)],
        }
    }

    #[test]
    fn normalised_strengths_sum_to_one_and_weight_outputs() {
        let n = net(10.0);
        let inf = n.infer([0.7, -40.0]);
        let s: f64 = inf.fired.iter().map(|f| f.normalized).sum();
        assert!((s - 1.0).abs() < 1e-12);
        // VN/NR x LT/AL: products 1/7*1/7, 1/7*6/7, 6/7*1/7, 6/7*6/7, angle columns 0 and 1.
        let [dev, acc] = inf.outputs.unwrap();
        let expect = 10.0 + 6.0 / 7.0; // weight of column AL is 6/7
        assert!((dev - expect).abs() < 1e-9, "{dev}");
        assert!((acc - (0.01 * 0.7 + 0.01)).abs() < 1e-12);
    }

    #[test]
    fn outputs_are_clamped() {
        let inf = net(500.0).infer([1.0, 0.0]);
        assert_eq!(inf.outputs.unwrap()[0], 90.0);
    }

    #[test]
    fn strengths_are_products_and_consequents_linear_in_both_inputs_worked_by_hand() {
        let lin = |a: f64, b: f64, c: f64| Linear { a, b, c };
        // Two inputs of two shoulders on [0, 1]; rule (i, j) has its own plane.
        let v = |n: &str| Variable::input(n, &["L", "H"], 0.0, 1.0);
        let rules = (0..4)
            .map(|k| TskRule {
                antecedents: [k / 2, k % 2],
                consequents: [lin(1.0 + k as f64, 2.0, 3.0), lin(0.5, -0.25, k as f64)],
            })
            .collect();
        let n = Tsk {
            inputs: [v("a"), v("b")],
            rules,
            clamps: [(-100.0, 100.0), (-100.0, 100.0)],
        };
        // a = 0.25 (L 0.75, H 0.25), b = 0.5 (L 0.5, H 0.5): products 0.375, 0.375, 0.125,
        // 0.125, summing to 1.
        let x = [0.25, 0.5];
        let inf = n.infer(x);
        assert_eq!(inf.memberships[0].as_slice(), [0.75, 0.25]);
        assert_eq!(inf.memberships[1].as_slice(), [0.5, 0.5]);
        let strengths: Vec<f64> = inf.fired.iter().map(|f| f.strength).collect();
        assert_eq!(strengths, [0.375, 0.375, 0.125, 0.125]);
        let normalized: Vec<f64> = inf.fired.iter().map(|f| f.normalized).collect();
        assert_eq!(normalized, strengths);
        // Rule 1: (1 + 1) 0.25 + 2 x 0.5 + 3 = 4.5, and 0.5 x 0.25 - 0.25 x 0.5 + 1 = 1.
        assert_eq!(inf.fired[1].values, [4.5, 1.0]);
        assert_eq!(inf.fired[2].antecedents, [1, 0]);
        assert_eq!(inf.fired[2].rule, 2);
        // Weighted: 0.375 (4.25 + 4.5) + 0.125 (4.75 + 5) = 4.5; 0.375 (0 + 1) + 0.125 (2 + 3).
        let [o, p] = inf.outputs.unwrap();
        assert!((o - 4.5).abs() < 1e-12, "{o}");
        assert!((p - 1.0).abs() < 1e-12, "{p}");
        // b = 0 fires only the L column.
        let inf = n.infer([0.25, 0.0]);
        assert_eq!(inf.fired.len(), 2);
        let normalized: Vec<f64> = inf.fired.iter().map(|f| f.normalized).collect();
        assert_eq!(normalized, [0.75, 0.25]);
        // Strengths that do not sum to 1 are normalised: without rule 3 they sum to 0.875,
        // and the outputs are the weighted mean of the three planes.
        let three = Tsk {
            rules: n.rules[..3].to_vec(),
            ..n.clone()
        };
        let inf = three.infer(x);
        let normalized: Vec<f64> = inf.fired.iter().map(|f| f.normalized).collect();
        assert_eq!(normalized, [0.375 / 0.875, 0.375 / 0.875, 0.125 / 0.875]);
        let [o, p] = inf.outputs.unwrap();
        let want = (0.375 * 4.25 + 0.375 * 4.5 + 0.125 * 4.75) / 0.875;
        assert!((o - want).abs() < 1e-12, "{o} {want}");
        assert!((p - (0.375 + 0.125 * 2.0) / 0.875).abs() < 1e-12, "{p}");
        // Clamped from below too; a rule base that does not cover the input gives nothing.
        let low = Tsk {
            clamps: [(-100.0, 100.0), (2.0, 3.0)],
            ..n.clone()
        };
        assert_eq!(low.infer(x).outputs.unwrap()[1], 2.0);
        let none = Tsk {
            rules: n.rules[3..].to_vec(),
            ..n
        };
        let inf = none.infer([0.0, 0.0]);
        assert!(inf.fired.is_empty() && inf.outputs.is_none());
    }
}
