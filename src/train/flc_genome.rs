//! Approach 4's 60-bit string (paper section 3.4; docs/TRAINING.md): 20 rule-presence bits
//! (rule index distance * 5 + angle, 1 = present), then 10 bits each for V1, V2, W1, W2
//! decoded linearly onto [0.5, 1.5] x their nominal values.

use super::ga::Genome;
use crate::control::{Controller, FlcParams, FlcShape, ManualFlc};

/// Rule-presence bits.
pub const RULE_BITS: usize = 20;
/// Bits per width.
pub const WIDTH_BITS: usize = 10;
/// Length of the string.
pub const FLC_BITS: usize = RULE_BITS + 4 * WIDTH_BITS;
/// Range of every tuned width as a multiple of its nominal value (our choice).
pub const WIDTH_RANGE: (f64, f64) = (0.5, 1.5);

/// The nominal widths in genome order V1, V2, W1, W2.
pub fn nominal_widths() -> [f64; 4] {
    let p = FlcParams::default();
    [
        p.v1_distance_m,
        p.v2_angle_deg,
        p.w1_deviation_deg,
        p.w2_accel_mps2,
    ]
}

/// Widths from genome order, with the acceleration terms' anchoring and rule table.
pub fn params_from(w: [f64; 4], shape: FlcShape) -> FlcParams {
    FlcParams {
        v1_distance_m: w[0],
        v2_angle_deg: w[1],
        w1_deviation_deg: w[2],
        w2_accel_mps2: w[3],
        accel_anchor: shape.anchor,
        accel_rules: shape.rules,
    }
}

/// Widths in genome order.
pub fn widths_of(p: &FlcParams) -> [f64; 4] {
    [
        p.v1_distance_m,
        p.v2_angle_deg,
        p.w1_deviation_deg,
        p.w2_accel_mps2,
    ]
}

/// Decodes a 60-bit string into widths and the rule mask.
pub fn decode(g: &Genome, shape: FlcShape) -> (FlcParams, [bool; 20]) {
    debug_assert_eq!(g.len(), FLC_BITS);
    let mut present = [false; 20];
    present.copy_from_slice(&g.bits[..RULE_BITS]);
    let nominal = nominal_widths();
    let mut w = [0.0; 4];
    for (k, wk) in w.iter_mut().enumerate() {
        *wk = nominal[k]
            * g.decode(
                RULE_BITS + k * WIDTH_BITS,
                WIDTH_BITS,
                WIDTH_RANGE.0,
                WIDTH_RANGE.1,
            );
    }
    (params_from(w, shape), present)
}

/// The string of the manual FLC: every rule present, each width at the code nearest its
/// nominal value (512 of 1023, 1.0005 x nominal: 0.5 x nominal is not a 10-bit code).
pub fn manual_genome() -> Genome {
    let mut bits = vec![true; RULE_BITS];
    let code = (0.5 * ((1u32 << WIDTH_BITS) - 1) as f64).round() as u32;
    for _ in 0..4 {
        bits.extend((0..WIDTH_BITS).map(|i| (code >> (WIDTH_BITS - 1 - i)) & 1 == 1));
    }
    Genome { bits }
}

/// Real-valued parameters of the reference optimiser: the four widths (every rule present).
pub const REAL_PARAMS: usize = 4;

/// Widths from a point of the unit cube (0 = 0.5 x nominal, 1 = 1.5 x nominal).
pub fn decode_unit(x: &[f64], shape: FlcShape) -> FlcParams {
    let nominal = nominal_widths();
    let mut w = [0.0; 4];
    for (k, wk) in w.iter_mut().enumerate() {
        let u = x[k].clamp(0.0, 1.0);
        *wk = nominal[k] * (WIDTH_RANGE.0 + (WIDTH_RANGE.1 - WIDTH_RANGE.0) * u);
    }
    params_from(w, shape)
}

/// The manual FLC on the unit cube: nominal widths.
pub fn manual_unit() -> Vec<f64> {
    vec![0.5; REAL_PARAMS]
}

/// The FLC a string stands for.
pub fn controller(g: &Genome, shape: FlcShape) -> Controller {
    let (p, present) = decode(g, shape);
    Controller::Flc(Box::new(ManualFlc::new(p, present)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_ranges_and_rule_bits() {
        let zeros = Genome {
            bits: vec![false; FLC_BITS],
        };
        let (p, present) = decode(&zeros, crate::control::FlcShape::default());
        assert_eq!(present, [false; 20]);
        assert_eq!(widths_of(&p), nominal_widths().map(|w| 0.5 * w));
        let ones = Genome {
            bits: vec![true; FLC_BITS],
        };
        let (p, present) = decode(&ones, crate::control::FlcShape::default());
        assert_eq!(present, [true; 20]);
        assert_eq!(widths_of(&p), nominal_widths().map(|w| 1.5 * w));
        // Rule 7 only; V2 field = 1000000000b = 512 -> 0.5 + 512/1023.
        let mut bits = vec![false; FLC_BITS];
        bits[7] = true;
        bits[RULE_BITS + WIDTH_BITS] = true;
        let (p, present) = decode(&Genome { bits }, crate::control::FlcShape::default());
        assert!(present[7] && present.iter().filter(|b| **b).count() == 1);
        assert!((p.v2_angle_deg - 35.0 * (0.5 + 512.0 / 1023.0)).abs() < 1e-12);
        assert_eq!(p.v1_distance_m, 0.35);
    }

    #[test]
    fn the_manual_string_is_every_rule_at_nominal_widths() {
        let (p, present) = decode(&manual_genome(), crate::control::FlcShape::default());
        assert_eq!(present, [true; 20]);
        for (w, n) in widths_of(&p).iter().zip(nominal_widths()) {
            let rel = w / n;
            assert!((rel - (0.5 + 512.0 / 1023.0)).abs() < 1e-12, "{rel}");
        }
        let p = decode_unit(&manual_unit(), crate::control::FlcShape::default());
        assert_eq!(widths_of(&p), nominal_widths());
        let p = decode_unit(&[0.0, 1.0, 0.25, 2.0], crate::control::FlcShape::default());
        let n = nominal_widths();
        assert_eq!(
            widths_of(&p),
            [0.5 * n[0], 1.5 * n[1], 0.75 * n[2], 1.5 * n[3]]
        );
    }
}
