//! The generic fuzzy engine: membership terms (Eq. 9-11), linguistic variables, a 2-input
//! rule table and Mamdani inference with centre-of-sums defuzzification (Eq. 12) that returns
//! its full trace. It imports nothing else from the crate.

pub mod anfis;

use serde::{Deserialize, Serialize};
use smallvec::SmallVec;

/// Memberships of one input in each of its terms (inline up to 8 terms: the paper's
/// variables have 4 and 5, so an inference does not allocate).
pub type Memberships = SmallVec<[f64; 8]>;

/// Fired rules kept inline by an inference: with the terms of each input overlapping
/// pairwise, at most 2 x 2 rules fire at once (more spill to the heap).
pub const FIRED_INLINE: usize = 4;

/// One membership function, in the paper's parametrisation (Fig. 11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Term {
    /// Left shoulder (Eq. 9): 1 up to `peak`, falling to 0 at `peak + width`.
    LeftShoulder { peak: f64, width: f64 },
    /// Symmetric triangle (Eq. 11): 0 at `peak - width` and `peak + width`, 1 at `peak`.
    Triangle { peak: f64, width: f64 },
    /// Right shoulder (Eq. 10): 0 up to `peak - width`, rising to 1 at `peak`.
    RightShoulder { peak: f64, width: f64 },
}

impl Term {
    /// Membership value of `x`.
    pub fn membership(&self, x: f64) -> f64 {
        match *self {
            Term::LeftShoulder { peak, width } => {
                if x <= peak {
                    1.0
                } else {
                    (1.0 - (x - peak) / width).max(0.0)
                }
            }
            Term::Triangle { peak, width } => (1.0 - (x - peak).abs() / width).max(0.0),
            Term::RightShoulder { peak, width } => {
                if x >= peak {
                    1.0
                } else {
                    (1.0 - (peak - x) / width).max(0.0)
                }
            }
        }
    }

    /// Derivative of the membership value with respect to the term's width, holding `x`
    /// and the variable's anchor fixed, when the peak moves as `peak = anchor + index * width`
    /// (`peak_per_width` = index). Used for exact back-propagation gradients.
    pub fn d_membership_d_width(&self, x: f64, peak_per_width: f64) -> f64 {
        // mu = 1 - |x - p| / w with p = anchor + k w, on the sloped part.
        let (peak, width) = match *self {
            Term::LeftShoulder { peak, width }
            | Term::Triangle { peak, width }
            | Term::RightShoulder { peak, width } => (peak, width),
        };
        let mu = self.membership(x);
        if mu <= 0.0 || mu >= 1.0 {
            return 0.0;
        }
        let u = x - peak;
        // d/dw of |u|/w where u = x - anchor - k w: (sign(u) * (-k) * w - |u|) / w^2
        let d_abs_over_w = (u.signum() * (-peak_per_width) * width - u.abs()) / (width * width);
        -d_abs_over_w
    }

    /// The term's peak (centre).
    pub fn peak(&self) -> f64 {
        match *self {
            Term::LeftShoulder { peak, .. }
            | Term::Triangle { peak, .. }
            | Term::RightShoulder { peak, .. } => peak,
        }
    }

    /// The term's half base-width.
    pub fn width(&self) -> f64 {
        match *self {
            Term::LeftShoulder { width, .. }
            | Term::Triangle { width, .. }
            | Term::RightShoulder { width, .. } => width,
        }
    }
}

/// A linguistic variable: named terms over one axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    pub name: String,
    pub term_names: Vec<String>,
    pub terms: Vec<Term>,
}

impl Variable {
    /// An input variable in the paper's pattern (Eq. 9-11): first term a left shoulder at
    /// `start`, then triangles every `width`, last a right shoulder (peaks `start + i width`).
    pub fn input(name: &str, term_names: &[&str], start: f64, width: f64) -> Self {
        let n = term_names.len();
        let terms = (0..n)
            .map(|i| {
                let peak = start + i as f64 * width;
                if i == 0 {
                    Term::LeftShoulder { peak, width }
                } else if i + 1 == n {
                    Term::RightShoulder { peak, width }
                } else {
                    Term::Triangle { peak, width }
                }
            })
            .collect();
        Self {
            name: name.to_string(),
            term_names: term_names.iter().map(|s| s.to_string()).collect(),
            terms,
        }
    }

    /// An output variable of symmetric triangles, half base `width`, peaks `start + i width`.
    pub fn output(name: &str, term_names: &[&str], start: f64, width: f64) -> Self {
        let terms = (0..term_names.len())
            .map(|i| Term::Triangle {
                peak: start + i as f64 * width,
                width,
            })
            .collect();
        Self {
            name: name.to_string(),
            term_names: term_names.iter().map(|s| s.to_string()).collect(),
            terms,
        }
    }

    /// Symmetric triangular output terms anchored at the top: the last peak is `top`
    /// exactly, the others `top - m width` below it.
    pub fn output_from_top(name: &str, term_names: &[&str], top: f64, width: f64) -> Self {
        let n = term_names.len();
        let terms = (0..n)
            .map(|i| Term::Triangle {
                peak: top - (n - 1 - i) as f64 * width,
                width,
            })
            .collect();
        Self {
            name: name.to_string(),
            term_names: term_names.iter().map(|s| s.to_string()).collect(),
            terms,
        }
    }

    /// Membership of `x` in every term, in term order.
    pub fn memberships(&self, x: f64) -> Memberships {
        self.terms.iter().map(|t| t.membership(x)).collect()
    }
}

/// One Mamdani rule: IF in0 is `antecedents[0]` AND in1 is `antecedents[1]` THEN
/// out0 is `consequents[0]`, out1 is `consequents[1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rule {
    pub antecedents: [usize; 2],
    pub consequents: [usize; 2],
}

/// Contribution of a fired rule to one output under centre of sums.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contribution {
    /// Area of the output triangle clipped at the rule strength, A = W h (2 - h).
    pub area: f64,
    /// Centre of that area (the triangle's peak).
    pub centre: f64,
}

/// One fired rule with its trace.
#[derive(Debug, Clone, PartialEq)]
pub struct FiredRule {
    /// Index of the rule in the rule base.
    pub rule: usize,
    pub antecedents: [usize; 2],
    pub consequents: [usize; 2],
    /// Firing strength (min of the antecedent memberships).
    pub strength: f64,
    /// Per output, its area and centre.
    pub contributions: [Contribution; 2],
}

/// Everything a Mamdani inference computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Inference {
    /// Memberships of both inputs in every term.
    pub memberships: [Memberships; 2],
    pub fired: SmallVec<[FiredRule; FIRED_INLINE]>,
    /// Crisp outputs, or `None` if no rule fired.
    pub outputs: Option<[f64; 2]>,
}

/// A two-input, two-output Mamdani fuzzy logic controller (definition only; `infer` is pure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mamdani {
    pub inputs: [Variable; 2],
    pub outputs: [Variable; 2],
    pub rules: Vec<Rule>,
}

/// Area of a symmetric triangle of half base `w` clipped at height `h`: W h (2 - h).
pub fn clipped_area(w: f64, h: f64) -> f64 {
    w * h * (2.0 - h)
}

impl Mamdani {
    /// Evaluates the controller (AND = min, centre of sums) and returns the trace.
    pub fn infer(&self, x: [f64; 2]) -> Inference {
        let memberships = [
            self.inputs[0].memberships(x[0]),
            self.inputs[1].memberships(x[1]),
        ];
        let mut fired = SmallVec::new();
        let mut num = [0.0; 2];
        let mut den = [0.0; 2];
        for (idx, rule) in self.rules.iter().enumerate() {
            let h = memberships[0][rule.antecedents[0]].min(memberships[1][rule.antecedents[1]]);
            if h <= 0.0 {
                continue;
            }
            let mut contributions = [Contribution {
                area: 0.0,
                centre: 0.0,
            }; 2];
            for k in 0..2 {
                let term = self.outputs[k].terms[rule.consequents[k]];
                let area = clipped_area(term.width(), h);
                let centre = term.peak();
                num[k] += area * centre;
                den[k] += area;
                contributions[k] = Contribution { area, centre };
            }
            fired.push(FiredRule {
                rule: idx,
                antecedents: rule.antecedents,
                consequents: rule.consequents,
                strength: h,
                contributions,
            });
        }
        // No rule fired (both sums are 0), or an output's fired terms have no area (a width of
        // 0): no outputs rather than 0 / 0.
        let outputs = if den[0] > 0.0 && den[1] > 0.0 {
            Some([num[0] / den[0], num[1] / den[1]])
        } else {
            None
        };
        Inference {
            memberships,
            fired,
            outputs,
        }
    }

    /// Human-readable label of a rule, e.g. `VN&AL->AR,H`.
    pub fn rule_label(&self, rule: &Rule) -> String {
        format!(
            "{}&{}->{},{}",
            self.inputs[0].term_names[rule.antecedents[0]],
            self.inputs[1].term_names[rule.antecedents[1]],
            self.outputs[0].term_names[rule.consequents[0]],
            self.outputs[1].term_names[rule.consequents[1]]
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance() -> Variable {
        Variable::input("distance", &["VN", "NR", "FR", "VF"], 0.1, 0.7)
    }

    #[test]
    fn paper_example_memberships_at_0_7() {
        let m = distance().memberships(0.7);
        assert!((m[0] - 1.0 / 7.0).abs() < 1e-12, "VN {}", m[0]);
        assert!((m[1] - 6.0 / 7.0).abs() < 1e-12, "NR {}", m[1]);
        assert_eq!(m[2], 0.0);
        assert_eq!(m[3], 0.0);
    }

    /// Eq. 9-11 written out literally, compared with the engine on a grid.
    #[test]
    fn shapes_follow_eq_9_to_11() {
        let (s, v) = (0.1, 0.7);
        let eq9 = |i: f64| {
            if i <= s {
                1.0
            } else if i <= s + v {
                (s - i) / v + 1.0
            } else {
                0.0
            }
        };
        let eq10 = |i: f64, g: f64| {
            if i <= s + g * v {
                0.0
            } else if i <= s + (g + 1.0) * v {
                (i - s) / v - g
            } else {
                1.0
            }
        };
        let eq11 = |i: f64, b: f64| {
            if i <= s + b * v || i >= s + (b + 2.0) * v {
                0.0
            } else if i <= s + (b + 1.0) * v {
                (i - s) / v - b
            } else {
                (s - i) / v + (b + 2.0)
            }
        };
        let var = distance();
        for k in 0..=300 {
            let x = -0.2 + k as f64 * 0.01;
            let m = var.memberships(x);
            assert!((m[0] - eq9(x)).abs() < 1e-9, "VN at {x}");
            assert!((m[1] - eq11(x, 0.0)).abs() < 1e-9, "NR at {x}");
            assert!((m[2] - eq11(x, 1.0)).abs() < 1e-9, "FR at {x}");
            assert!((m[3] - eq10(x, 2.0)).abs() < 1e-9, "VF at {x}");
        }
    }

    #[test]
    fn clipped_area_matches_paper() {
        assert!((clipped_area(40.0, 1.0 / 7.0) - 520.0 / 49.0).abs() < 1e-9);
        assert!((clipped_area(40.0, 6.0 / 7.0) - 1920.0 / 49.0).abs() < 1e-9);
    }

    #[test]
    fn width_derivative_matches_finite_difference() {
        // Peak = anchor + k w; check d mu / d w numerically for each pattern.
        let anchor = -70.0;
        for (k, make) in [(0.0, 0usize), (1.0, 1), (2.0, 1), (4.0, 2)] {
            for x in [-66.0, -50.0, -20.0, 10.0, 40.0, 60.0] {
                let w = 35.0;
                let term = |w: f64| {
                    let peak = anchor + k * w;
                    match make {
                        0 => Term::LeftShoulder { peak, width: w },
                        1 => Term::Triangle { peak, width: w },
                        _ => Term::RightShoulder { peak, width: w },
                    }
                };
                let h = 1e-6;
                let fd = (term(w + h).membership(x) - term(w - h).membership(x)) / (2.0 * h);
                let an = term(w).d_membership_d_width(x, k);
                assert!((fd - an).abs() < 1e-6, "k={k} x={x}: fd {fd} an {an}");
            }
        }
    }

    /// Two inputs of two shoulders each, a deviation of three triangles and a speed of two
    /// anchored at the top, and four rules.
    fn small_controller(rules: &[([usize; 2], [usize; 2])]) -> Mamdani {
        Mamdani {
            inputs: [
                Variable::input("a", &["L", "H"], 0.0, 1.0),
                Variable::input("b", &["L", "H"], 0.0, 1.0),
            ],
            outputs: [
                Variable::output("o", &["N", "Z", "P"], -10.0, 10.0),
                Variable::output_from_top("p", &["S", "F"], 1.0, 0.5),
            ],
            rules: rules
                .iter()
                .map(|&(antecedents, consequents)| Rule {
                    antecedents,
                    consequents,
                })
                .collect(),
        }
    }

    #[test]
    fn inference_is_min_and_then_centre_of_sums_worked_by_hand() {
        let c = small_controller(&[
            ([0, 0], [0, 0]),
            ([1, 0], [2, 1]),
            ([0, 1], [1, 1]),
            ([1, 1], [2, 0]),
        ]);
        // The terms: peaks at the start and every width, the speed's last peak at the top.
        let peaks = |v: &Variable| {
            v.terms
                .iter()
                .map(|t| (t.peak(), t.width()))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            peaks(&c.outputs[0]),
            [(-10.0, 10.0), (0.0, 10.0), (10.0, 10.0)]
        );
        assert_eq!(peaks(&c.outputs[1]), [(0.5, 0.5), (1.0, 0.5)]);
        assert!(matches!(c.inputs[0].terms[0], Term::LeftShoulder { .. }));
        assert!(matches!(c.inputs[0].terms[1], Term::RightShoulder { .. }));
        // a = 0.25: L 0.75, H 0.25; b = 0: L 1, H 0. Rule 0 fires at 0.75, rule 1 at 0.25.
        let inf = c.infer([0.25, 0.0]);
        assert_eq!(inf.memberships[0].as_slice(), [0.75, 0.25]);
        assert_eq!(inf.memberships[1].as_slice(), [1.0, 0.0]);
        let fired: Vec<(usize, f64)> = inf.fired.iter().map(|f| (f.rule, f.strength)).collect();
        assert_eq!(fired, [(0, 0.75), (1, 0.25)]);
        // Areas W h (2 - h): 10 * 0.75 * 1.25 = 9.375 at -10 and 10 * 0.25 * 1.75 = 4.375 at 10
        // for the deviation; 0.46875 at 0.5 and 0.21875 at 1 for the speed.
        let f = &inf.fired;
        assert_eq!(
            f[0].contributions[0],
            Contribution {
                area: 9.375,
                centre: -10.0
            }
        );
        assert_eq!(
            f[1].contributions[0],
            Contribution {
                area: 4.375,
                centre: 10.0
            }
        );
        assert_eq!(
            f[0].contributions[1],
            Contribution {
                area: 0.46875,
                centre: 0.5
            }
        );
        assert_eq!(
            f[1].contributions[1],
            Contribution {
                area: 0.21875,
                centre: 1.0
            }
        );
        assert_eq!((f[1].antecedents, f[1].consequents), ([1, 0], [2, 1]));
        let [o, p] = inf.outputs.expect("rules fired");
        assert!((o - (-50.0 / 13.75)).abs() < 1e-12, "{o}");
        assert!((p - (0.453125 / 0.6875)).abs() < 1e-12, "{p}");
        assert_eq!(c.rule_label(&c.rules[1]), "H&L->P,F");
        // No rule fires: no outputs, and no trace.
        let none = small_controller(&[([1, 1], [2, 0])]).infer([0.0, 0.0]);
        assert!(none.fired.is_empty() && none.outputs.is_none());
        // Rules fire, but one output's terms have no width, so no area: no outputs either, not
        // a value of 0 / 0 (the speed flat, then the deviation, the other as it was).
        for (k, no_width) in [
            (1, Variable::output_from_top("p", &["S", "F"], 1.0, 0.0)),
            (0, Variable::output("o", &["N", "Z", "P"], -10.0, 0.0)),
        ] {
            let mut flat = c.clone();
            flat.outputs[k] = no_width;
            let inf = flat.infer([0.25, 0.0]);
            assert_eq!(inf.fired.len(), 2);
            assert_eq!(inf.fired[0].contributions[k].area, 0.0);
            assert_eq!(inf.outputs, None, "output {k} of width 0");
        }
    }
}
