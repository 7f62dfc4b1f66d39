//! Approach 5's 610-bit string (paper section 3.5, SPEC 10): 5 bits each for the input
//! half base-widths V1 and V2, then 40 groups of 15 bits, one per rule (distance * 5 +
//! angle) and output (deviation, then acceleration), holding 5 bits each for the linear
//! consequent y = a d + b angle + c.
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

/// Decodes a 610-bit string: (V1 m, V2 deg, consequents).
pub fn decode(g: &Genome) -> (f64, f64, [[Linear; 2]; RULES]) {
    debug_assert_eq!(g.len(), ANFIS_BITS);
    let nominal = FlcParams::default();
    let v1 = nominal.v1_distance_m * g.decode(0, WIDTH_BITS, WIDTH_RANGE.0, WIDTH_RANGE.1);
    let v2 = nominal.v2_angle_deg * g.decode(WIDTH_BITS, WIDTH_BITS, WIDTH_RANGE.0, WIDTH_RANGE.1);
    let zero = Linear {
        a: 0.0,
        b: 0.0,
        c: 0.0,
    };
    let mut cons = [[zero; 2]; RULES];
    let mut at = 2 * WIDTH_BITS;
    for rule in cons.iter_mut() {
        for (k, out) in rule.iter_mut().enumerate() {
            let mut v = [0.0; 3];
            for (j, x) in v.iter_mut().enumerate() {
                let (lo, hi) = COEFF_RANGES[k][j];
                *x = g.decode(at, COEFF_BITS, lo, hi);
                at += COEFF_BITS;
            }
            *out = Linear {
                a: v[0],
                b: v[1],
                c: v[2],
            };
        }
    }
    (v1, v2, cons)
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
