//! Approach 5's 610-bit string (paper section 3.5; docs/TRAINING.md): 5 bits each for the
//! input half base-widths V1 and V2, then 40 groups of 15 bits, one per rule (distance *
//! 5 + angle) and output (deviation, then acceleration), holding 5 bits each for the
//! linear consequent y = a d + b angle + c.
//!
//! Ranges (our choice; the paper gives none). A 5-bit field v = 0..31 decodes linearly onto
//! its range, all zeros to the low end and all ones to the high end:
//!
//! | parameter | deviation output (deg)  | acceleration output (m/s^2)        |
//! |-----------|-------------------------|------------------------------------|
//! | a (per m of distance)   | [-30, 30] deg/m  | [-0.02, 0.02] (m/s^2)/m      |
//! | b (per deg of angle)    | [-2, 2] deg/deg  | [-0.0006, 0.0006] (m/s^2)/deg |
//! | c                        | [-90, 90] deg   | [0.005, 0.05] m/s^2          |
//!
//! V1 and V2 decode onto [0.5, 1.5] x nominal (0.7 m, 35 deg) like Approach 4's widths.
//! The outputs are clamped to [-90, 90] deg and [0.005, 0.05] m/s^2. The slopes are wide
//! enough for a rule to swing its output over the whole range across the distance terms'
//! support (about 3 m) or the angle cone (+-60 deg).

use super::ga::Genome;
use crate::control::anfis::AnfisController;
use crate::control::flc::{ACCEL_START_MPS2, ANGLE_TERMS, DISTANCE_START_M, DISTANCE_TERMS};
use crate::control::{Controller, FlcParams};
use crate::fuzzy::anfis::{Linear, Tsk, TskRule};
use crate::fuzzy::Variable;

/// Bits per input width.
pub const WIDTH_BITS: usize = 5;
/// Bits per consequent coefficient.
pub const COEFF_BITS: usize = 5;
/// Number of rules.
pub const RULES: usize = 20;
/// Length of the string: 2 x 5 + 20 x 2 x 15.
pub const ANFIS_BITS: usize = 2 * WIDTH_BITS + RULES * 2 * 3 * COEFF_BITS;
/// Range of V1 and V2 as a multiple of the nominal value.
pub const WIDTH_RANGE: (f64, f64) = (0.5, 1.5);
/// Ranges of (a, b, c) per output: deviation, acceleration.
pub const COEFF_RANGES: [[(f64, f64); 3]; 2] = [
    [(-30.0, 30.0), (-2.0, 2.0), (-90.0, 90.0)],
    [(-0.02, 0.02), (-0.0006, 0.0006), (ACCEL_START_MPS2, 0.05)],
];
/// Output clamps: deviation deg, acceleration m/s^2.
pub const CLAMPS: [(f64, f64); 2] = [(-90.0, 90.0), (ACCEL_START_MPS2, 0.05)];

/// The network for input widths `v1`, `v2` and the consequents `[rule][output]`.
pub fn network(v1_m: f64, v2_deg: f64, consequents: &[[Linear; 2]; RULES]) -> Tsk {
    let distance = Variable::input("distance", &DISTANCE_TERMS, DISTANCE_START_M, v1_m);
    let angle = Variable::input("angle", &ANGLE_TERMS, -2.0 * v2_deg, v2_deg);
    let rules = (0..RULES)
        .map(|r| TskRule {
            antecedents: [r / 5, r % 5],
            consequents: consequents[r],
        })
        .collect();
    Tsk {
        inputs: [distance, angle],
        rules,
        clamps: CLAMPS,
    }
}

/// Real-valued parameters of the network: V1, V2, then (a, b, c) per rule and output in
/// genome order (the CMA-ES reference optimiser's search space, on the unit cube).
pub const REAL_PARAMS: usize = 2 + RULES * 2 * 3;

/// The range of real parameter `k` (genome order) and, for the widths, the nominal value it
/// multiplies (1 for a coefficient).
fn range_of(k: usize) -> ((f64, f64), f64) {
    let nominal = FlcParams::default();
    match k {
        0 => (WIDTH_RANGE, nominal.v1_distance_m),
        1 => (WIDTH_RANGE, nominal.v2_angle_deg),
        _ => {
            let j = k - 2;
            (COEFF_RANGES[(j / 3) % 2][j % 3], 1.0)
        }
    }
}

/// The network's parameters from `value(k, lo, hi)`, the value of real parameter `k` on its
/// range: (V1 m, V2 deg, consequents).
fn decode_with(mut value: impl FnMut(usize, f64, f64) -> f64) -> (f64, f64, [[Linear; 2]; RULES]) {
    let mut real = |k: usize| {
        let ((lo, hi), scale) = range_of(k);
        scale * value(k, lo, hi)
    };
    let (v1, v2) = (real(0), real(1));
    let zero = Linear {
        a: 0.0,
        b: 0.0,
        c: 0.0,
    };
    let mut cons = [[zero; 2]; RULES];
    let mut k = 2;
    for rule in cons.iter_mut() {
        for out in rule.iter_mut() {
            *out = Linear {
                a: real(k),
                b: real(k + 1),
                c: real(k + 2),
            };
            k += 3;
        }
    }
    (v1, v2, cons)
}

/// First bit and width of real parameter `k`'s field in the string.
fn field_of(k: usize) -> (usize, usize) {
    if k < 2 {
        (k * WIDTH_BITS, WIDTH_BITS)
    } else {
        (2 * WIDTH_BITS + (k - 2) * COEFF_BITS, COEFF_BITS)
    }
}

/// Decodes a 610-bit string: (V1 m, V2 deg, consequents).
pub fn decode(g: &Genome) -> (f64, f64, [[Linear; 2]; RULES]) {
    debug_assert_eq!(g.len(), ANFIS_BITS);
    decode_with(|k, lo, hi| {
        let (at, width) = field_of(k);
        g.decode(at, width, lo, hi)
    })
}

/// Decodes a point of the unit cube (`REAL_PARAMS` coordinates, each 0 = low end of its
/// range, 1 = high end): (V1 m, V2 deg, consequents).
pub fn decode_unit(x: &[f64]) -> (f64, f64, [[Linear; 2]; RULES]) {
    debug_assert_eq!(x.len(), REAL_PARAMS);
    decode_with(|k, lo, hi| lo + (hi - lo) * x[k].clamp(0.0, 1.0))
}

/// The TSK network equivalent to the manual FLC, on the unit cube: nominal widths, and for
/// each rule a = b = 0 with c at the centre of the rule's consequent term in the manual
/// FLC's tables (nominal output widths, the top anchoring of revision 2).
pub fn manual_unit() -> Vec<f64> {
    use crate::control::flc::{ACCEL_TABLE, DEVIATION_TABLE};
    let flc = crate::control::ManualFlc::manual();
    let mut x = vec![0.0; REAL_PARAMS];
    for (k, xk) in x.iter_mut().enumerate() {
        let ((lo, hi), scale) = range_of(k);
        let target = if k < 2 {
            scale // the nominal width
        } else {
            let j = k - 2;
            let (rule, out, coeff) = (j / 6, (j / 3) % 2, j % 3);
            match coeff {
                2 => {
                    let (d, a) = (rule / 5, rule % 5);
                    let term = [DEVIATION_TABLE[d][a], ACCEL_TABLE[d][a]][out];
                    flc.engine.outputs[out].terms[term].peak()
                }
                _ => 0.0,
            }
        };
        *xk = ((target / scale - lo) / (hi - lo)).clamp(0.0, 1.0);
    }
    x
}

/// The string nearest to a point of the unit cube: each field the code nearest to its
/// coordinate (5 bits: 0.5 of a range's midpoint rounds up, so a = b = 0 becomes the
/// smallest positive code, e.g. a = +0.97 deg/m).
pub fn encode_unit(x: &[f64]) -> Genome {
    let mut bits = vec![false; ANFIS_BITS];
    for (k, xk) in x.iter().enumerate().take(REAL_PARAMS) {
        let (at, width) = field_of(k);
        let max = (1u32 << width) - 1;
        let code = (xk.clamp(0.0, 1.0) * f64::from(max)).round() as u32;
        for (i, b) in bits[at..at + width].iter_mut().enumerate() {
            *b = (code >> (width - 1 - i)) & 1 == 1;
        }
    }
    Genome { bits }
}

/// The network of real-valued parameters (the reference optimiser's).
pub fn controller_unit(x: &[f64]) -> Controller {
    let (v1, v2, cons) = decode_unit(x);
    Controller::Anfis(Box::new(AnfisController {
        net: network(v1, v2, &cons),
    }))
}

/// The ANFIS planner a string stands for.
pub fn controller(g: &Genome) -> Controller {
    let (v1, v2, cons) = decode(g);
    Controller::Anfis(Box::new(AnfisController {
        net: network(v1, v2, &cons),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn string_is_610_bits_and_decodes_onto_the_ranges() {
        assert_eq!(ANFIS_BITS, 610);
        let (v1, v2, cons) = decode(&Genome {
            bits: vec![false; ANFIS_BITS],
        });
        assert_eq!((v1, v2), (0.35, 17.5));
        assert_eq!(cons[0][0].a, -30.0);
        assert_eq!(cons[19][1].c, ACCEL_START_MPS2);
        let (v1, v2, cons) = decode(&Genome {
            bits: vec![true; ANFIS_BITS],
        });
        assert!((v1 - 1.05).abs() < 1e-12 && (v2 - 52.5).abs() < 1e-12);
        assert_eq!(cons[7][0].b, 2.0);
        assert_eq!(cons[7][1].c, 0.05);
        // The last group (rule 19, acceleration): bits 595..610, c = bits 605..610.
        let mut bits = vec![false; ANFIS_BITS];
        for b in &mut bits[605..610] {
            *b = true;
        }
        let (_, _, cons) = decode(&Genome { bits });
        assert_eq!(cons[19][1].c, 0.05);
        assert_eq!(cons[19][1].b, -0.0006);
        assert_eq!(cons[18][1].c, ACCEL_START_MPS2);
    }

    #[test]
    fn genome_and_unit_decoding_agree() {
        // Every field at code 9 of 31 (5 bits 01001) and every coordinate at 9/31.
        let field = [false, true, false, false, true];
        let bits = (0..ANFIS_BITS).map(|i| field[i % 5]).collect();
        let g = Genome { bits };
        let (v1, v2, cons) = decode(&g);
        let (u1, u2, ucons) = decode_unit(&vec![9.0 / 31.0; REAL_PARAMS]);
        assert!((v1 - u1).abs() < 1e-12 && (v2 - u2).abs() < 1e-12);
        for (r, (c, u)) in cons.iter().zip(&ucons).enumerate() {
            for k in 0..2 {
                for (x, y) in [(c[k].a, u[k].a), (c[k].b, u[k].b), (c[k].c, u[k].c)] {
                    assert!((x - y).abs() < 1e-12, "rule {r} output {k}: {x} vs {y}");
                }
            }
        }
        assert_eq!(encode_unit(&vec![9.0 / 31.0; REAL_PARAMS]), g);
    }

    #[test]
    fn the_manual_equivalent_network_has_the_manual_tables_centres() {
        let (v1, v2, cons) = decode_unit(&manual_unit());
        assert!((v1 - 0.7).abs() < 1e-12 && (v2 - 35.0).abs() < 1e-12);
        // VN & AL -> AR (+40 deg), H (0.035 m/s^2); VF & AH -> AL (-40 deg), VH (0.05);
        // NR & AH -> RT (+80 deg), VL (0.005); FR & AH -> AR (+40 deg), L (0.02).
        let expect = [
            (1, 40.0, 0.035),
            (17, -40.0, 0.05),
            (7, 80.0, 0.005),
            (12, 40.0, 0.02),
        ];
        for (r, dev, acc) in expect {
            assert!(
                (cons[r][0].c - dev).abs() < 1e-12,
                "rule {r}: {}",
                cons[r][0].c
            );
            assert!(
                (cons[r][1].c - acc).abs() < 1e-12,
                "rule {r}: {}",
                cons[r][1].c
            );
            for out in &cons[r] {
                assert!(out.a.abs() < 1e-12 && out.b.abs() < 1e-12);
            }
        }
        // Its nearest string: the coefficients at the code nearest 0 (16 of 31), so
        // a = -30 + 60 * 16 / 31.
        let (_, _, q) = decode(&encode_unit(&manual_unit()));
        assert!((q[0][0].a - (-30.0 + 60.0 * 16.0 / 31.0)).abs() < 1e-12);
        assert!((q[17][1].c - 0.05).abs() < 1e-12);
    }

    #[test]
    fn decoded_network_fires_and_clamps() {
        let g = Genome {
            bits: (0..ANFIS_BITS).map(|i| i % 3 == 0).collect(),
        };
        let Controller::Anfis(a) = controller(&g) else {
            panic!("not an ANFIS");
        };
        let inf = a.net.infer([0.5, -20.0]);
        let [dev, acc] = inf.outputs.unwrap();
        assert!((-90.0..=90.0).contains(&dev));
        assert!((ACCEL_START_MPS2..=0.05).contains(&acc));
        let s: f64 = inf.fired.iter().map(|f| f.normalized).sum();
        assert!((s - 1.0).abs() < 1e-12);
    }
}
