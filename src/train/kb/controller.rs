//! A knowledge base checked and turned into a ready-to-run controller: its header, every
//! width and coefficient against its range, the rule list, and the genome (when stored)
//! against the decoded values.

use std::path::Path;

use super::{mamdani_label, KbError, KnowledgeBase, MamdaniRuleKb, PlannerKb, TskRuleKb};
use super::{KB_FORMAT, KB_VERSION};
use crate::control::anfis::AnfisController;
use crate::control::{AccelAnchor, Approach, Controller, FlcParams, ManualFlc};
use crate::fuzzy::anfis::Linear;
use crate::train::anfis_genome::{self, ANFIS_BITS, COEFF_RANGES};
use crate::train::flc_genome::{self, nominal_widths, FLC_BITS, WIDTH_RANGE};
use crate::train::ga::Genome;

impl KnowledgeBase {
    /// Checks the knowledge base (read from `path`) for `expected` and builds its planner:
    /// every field that the controller depends on is checked first.
    pub fn controller(&self, expected: Approach, path: &Path) -> Result<Controller, KbError> {
        let c = Checker { path };
        c.header(self, expected)?;
        let m = &self.memberships;
        let v1 = c.width("distance_width_m", Some(m.distance_width_m), 0)?;
        let v2 = c.width("angle_width_deg", Some(m.angle_width_deg), 1)?;
        let genome = match &self.genome {
            None => None,
            Some(s) => Some(
                Genome::parse(s)
                    .ok_or_else(|| c.invalid("genome must contain only '0' and '1'".into()))?,
            ),
        };
        match (&self.planner, expected) {
            (PlannerKb::Mamdani { rules }, Approach::NnFlc | Approach::GaFlc) => {
                c.mamdani(self, rules, (v1, v2), genome.as_ref(), expected)
            }
            (PlannerKb::TakagiSugeno { rules }, Approach::GaAnfis) => {
                c.takagi_sugeno(self, rules, (v1, v2), genome.as_ref())
            }
            (PlannerKb::Mamdani { .. }, _) => {
                Err(c.invalid(format!("a Mamdani rule base cannot drive {expected}")))
            }
            (PlannerKb::TakagiSugeno { .. }, _) => {
                Err(c.invalid(format!("a Takagi-Sugeno rule base cannot drive {expected}")))
            }
        }
    }
}

/// The checks of one knowledge-base file, each error naming the file.
struct Checker<'a> {
    path: &'a Path,
}

impl Checker<'_> {
    fn invalid(&self, detail: String) -> KbError {
        KbError::Invalid {
            path: self.path.to_path_buf(),
            detail,
        }
    }

    /// Format, version and approach.
    fn header(&self, kb: &KnowledgeBase, expected: Approach) -> Result<(), KbError> {
        let path = self.path.to_path_buf();
        if kb.format != KB_FORMAT {
            return Err(KbError::Format {
                path,
                found: kb.format.clone(),
            });
        }
        if kb.version == 0 || kb.version > KB_VERSION {
            return Err(KbError::Version {
                path,
                found: kb.version,
            });
        }
        if kb.approach != expected {
            return Err(KbError::WrongApproach {
                path,
                found: kb.approach,
                expected,
            });
        }
        Ok(())
    }

    /// `value` of `field`, finite and within [lo, hi] (up to rounding).
    fn value(&self, field: &str, value: f64, lo: f64, hi: f64) -> Result<f64, KbError> {
        if !value.is_finite() {
            return Err(KbError::NonFinite {
                path: self.path.to_path_buf(),
                field: field.into(),
            });
        }
        let slack = 1e-9 * (hi - lo).abs().max(1.0);
        if value < lo - slack || value > hi + slack {
            return Err(KbError::OutOfRange {
                path: self.path.to_path_buf(),
                field: field.into(),
                value,
                lo,
                hi,
            });
        }
        Ok(value)
    }

    /// The membership width `memberships.<field>` (the k-th of V1, V2, W1, W2), present and
    /// within its tuning range.
    fn width(&self, field: &str, value: Option<f64>, k: usize) -> Result<f64, KbError> {
        let v = value.ok_or_else(|| self.invalid(format!("memberships.{field} is missing")))?;
        let nominal = nominal_widths();
        self.value(
            &format!("memberships.{field}"),
            v,
            WIDTH_RANGE.0 * nominal[k],
            WIDTH_RANGE.1 * nominal[k],
        )
    }

    /// The Mamdani FLC of Approaches 3 and 4: output widths, the rules' labels and presence,
    /// and the genome (ga-flc) decoding to them.
    fn mamdani(
        &self,
        kb: &KnowledgeBase,
        rules: &[MamdaniRuleKb],
        (v1, v2): (f64, f64),
        genome: Option<&Genome>,
        expected: Approach,
    ) -> Result<Controller, KbError> {
        let m = &kb.memberships;
        let w1 = self.width("deviation_width_deg", m.deviation_width_deg, 2)?;
        let w2 = self.width("accel_width_mps2", m.accel_width_mps2, 3)?;
        // The acceleration table is the training model's (the default when it has none).
        let accel_rules = kb.training.model.accel_rules;
        let present = self.mamdani_rules(rules, expected, &accel_rules)?;
        let anchor = m.accel_anchor.unwrap_or(AccelAnchor::revision1());
        let shape = crate::control::FlcShape {
            anchor,
            rules: accel_rules,
        };
        let params = FlcParams {
            v1_distance_m: v1,
            v2_angle_deg: v2,
            w1_deviation_deg: w1,
            w2_accel_mps2: w2,
            accel_anchor: anchor,
            accel_rules,
        };
        let Some(g) = genome else {
            return Ok(Controller::Flc(Box::new(ManualFlc::new(params, present))));
        };
        if g.len() != FLC_BITS {
            return Err(self.invalid(format!(
                "genome has {} bits; a ga-flc string has {FLC_BITS}",
                g.len()
            )));
        }
        let (gp, gpresent) = flc_genome::decode(g, shape);
        if !close4(&flc_genome::widths_of(&gp), &flc_genome::widths_of(&params))
            || gpresent != present
        {
            return Err(
                self.invalid("genome does not decode to the stored memberships and rules".into())
            );
        }
        // The genome is exact; decimal widths may be a bit off after parsing.
        Ok(flc_genome::controller(g, shape))
    }

    /// Which of the 20 rules are present: each listed once with the rule tables' label, all
    /// of them for nn-flc.
    fn mamdani_rules(
        &self,
        rules: &[MamdaniRuleKb],
        expected: Approach,
        accel_rules: &crate::params::AccelRules,
    ) -> Result<[bool; 20], KbError> {
        self.indexed(rules.iter().map(|r| r.rule))?;
        let mut present = [false; 20];
        for r in rules {
            let label = mamdani_label(r.rule, accel_rules);
            if r.label != label {
                return Err(self.invalid(format!(
                    "rule {} is labelled '{}' but the rule tables give '{label}' (only presence can be tuned)",
                    r.rule, r.label
                )));
            }
            present[r.rule] = r.present;
        }
        if expected == Approach::NnFlc && present.iter().any(|p| !p) {
            return Err(self.invalid(
                "back-propagation tunes widths only: every rule of nn-flc must be present".into(),
            ));
        }
        Ok(present)
    }

    /// The Takagi-Sugeno ANFIS of Approach 5: no output memberships, every consequent in
    /// its range, and the genome decoding to them.
    fn takagi_sugeno(
        &self,
        kb: &KnowledgeBase,
        rules: &[TskRuleKb],
        (v1, v2): (f64, f64),
        genome: Option<&Genome>,
    ) -> Result<Controller, KbError> {
        let m = &kb.memberships;
        if m.deviation_width_deg.is_some() || m.accel_width_mps2.is_some() {
            return Err(
                self.invalid("a Takagi-Sugeno knowledge base has no output memberships".into())
            );
        }
        let cons = self.consequents(rules)?;
        let Some(g) = genome else {
            return Ok(Controller::Anfis(Box::new(AnfisController {
                net: anfis_genome::network(v1, v2, &cons),
            })));
        };
        if g.len() != ANFIS_BITS {
            return Err(self.invalid(format!(
                "genome has {} bits; a ga-anfis string has {ANFIS_BITS}",
                g.len()
            )));
        }
        let (gv1, gv2, gcons) = anfis_genome::decode(g);
        let same = close4(&[gv1, gv2, 0.0, 0.0], &[v1, v2, 0.0, 0.0])
            && (0..20).all(|r| {
                (0..2).all(|k| {
                    let (x, y) = (gcons[r][k], cons[r][k]);
                    close4(&[x.a, x.b, x.c, 0.0], &[y.a, y.b, y.c, 0.0])
                })
            });
        if !same {
            return Err(self.invalid(
                "genome does not decode to the stored memberships and consequents".into(),
            ));
        }
        Ok(anfis_genome::controller(g))
    }

    /// The 20 rules' linear consequents (deviation, acceleration), each coefficient in its
    /// range.
    fn consequents(&self, rules: &[TskRuleKb]) -> Result<[[Linear; 2]; 20], KbError> {
        self.indexed(rules.iter().map(|r| r.rule))?;
        let zero = Linear {
            a: 0.0,
            b: 0.0,
            c: 0.0,
        };
        let mut cons = [[zero; 2]; 20];
        for r in rules {
            for (k, (name, l)) in [("deviation", r.deviation), ("acceleration", r.acceleration)]
                .into_iter()
                .enumerate()
            {
                let [ra, rb, rc] = COEFF_RANGES[k];
                let f = |c: &str| format!("planner.rules[{}].{name}.{c}", r.rule);
                cons[r.rule][k] = Linear {
                    a: self.value(&f("a"), l.a, ra.0, ra.1)?,
                    b: self.value(&f("b"), l.b, rb.0, rb.1)?,
                    c: self.value(&f("c"), l.c, rc.0, rc.1)?,
                };
            }
        }
        Ok(cons)
    }

    /// Checks that rule indices are exactly 0..20, each once.
    fn indexed(&self, rules: impl Iterator<Item = usize>) -> Result<(), KbError> {
        let mut seen = [false; 20];
        let mut count = 0;
        for r in rules {
            count += 1;
            if r >= 20 {
                return Err(self.invalid(format!("rule index {r} is outside 0-19")));
            }
            if std::mem::replace(&mut seen[r], true) {
                return Err(self.invalid(format!("rule {r} appears twice")));
            }
        }
        if count != 20 {
            return Err(self.invalid(format!("{count} rules listed; 20 are needed")));
        }
        Ok(())
    }
}

fn close4(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-12))
}
