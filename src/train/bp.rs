//! Approach 3 (paper section 3.3; docs/TRAINING.md): the manual FLC's four half base-widths
//! V1, V2, W1, W2 tuned by batch gradient descent on the error of Eq. 13-18, with exact
//! gradients by the chain rule through centre-of-sums defuzzification, min, and the
//! membership functions (whose peaks move with their width around fixed anchors).
//!
//! Each epoch re-simulates every training scenario with the current widths, collects the
//! observations at which the planner answered, and takes one gradient step. The error of an
//! epoch is that of the observations its own runs produced (the gradient treats them as
//! fixed, as the paper's back-propagation does). The result is the epoch with the lowest
//! mean training travel time (a failed run counts as the time limit plus
//! [`super::fitness::FAILURE_PENALTY_S`]), not the one of lowest error (section 4.1).
//!
//! The step is taken on relative widths s = width / nominal so that one learning rate fits
//! all four (their units differ by four orders of magnitude): s <- s - eta dE/ds, then s is
//! clamped to the GA's range [0.5, 1.5], W2 further to at most (a_max - 0.005) / 3 (the
//! nominal 0.015 m/s^2) so that the top acceleration term stays feasible.

use crate::interrupt::Stop;

use super::fitness::{Aggregate, RunStats, TrainingSet, DEVIATION_SCALE_DEG};
use super::flc_genome::{nominal_widths, params_from, widths_of, WIDTH_RANGE};
use crate::control::flc::{ACCEL_START_MPS2, ACCEL_TOP_MPS2};
use crate::control::{AccelAnchor, Controller, FlcParams, ManualFlc};
use crate::sim::RunResult;

/// Back-propagation parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BpParams {
    /// Epochs (default: 50, the span of the paper's Figs. 16-18).
    pub epochs: usize,
    /// Learning rate eta on relative widths (default: 1.0, our choice: the first steps then
    /// move the widths by a few percent of their nominal values).
    pub learning_rate: f64,
}

impl Default for BpParams {
    fn default() -> Self {
        Self {
            epochs: 50,
            learning_rate: 1.0,
        }
    }
}

/// Crisp outputs and their derivatives with respect to (V1, V2, W1, W2), `[output][width]`,
/// of the FLC at one input; None if no rule fires.
pub fn outputs_and_gradient(
    flc: &ManualFlc,
    distance_m: f64,
    angle_deg: f64,
) -> Option<([f64; 2], [[f64; 4]; 2])> {
    let top = flc.params.accel_anchor == AccelAnchor::Top;
    let Sums {
        num,
        den,
        dnum,
        dden,
    } = weighted_sums(flc, [distance_m, angle_deg], top)?;
    let mut out = [num[0] / den[0], num[1] / den[1]];
    let mut grad = [[0.0; 4]; 2];
    for k in 0..2 {
        for p in 0..4 {
            grad[k][p] = (dnum[k][p] - out[k] * dden[k][p]) / den[k];
        }
    }
    // The top anchoring clamps the acceleration to [a_min, a_max] (ManualFlc::infer); a
    // clamped output does not move with the widths.
    if top {
        let clamped = out[1].clamp(ACCEL_START_MPS2, ACCEL_TOP_MPS2);
        if clamped != out[1] {
            out[1] = clamped;
            grad[1] = [0.0; 4];
        }
    }
    Some((out, grad))
}

/// The centroid's numerators and denominators per output, and their derivatives with
/// respect to the widths (V1, V2, W1, W2).
struct Sums {
    num: [f64; 2],
    den: [f64; 2],
    dnum: [[f64; 4]; 2],
    dden: [[f64; 4]; 2],
}

/// An input peak's multiple of its width: peak = anchor + k * width, distance k = i (anchor
/// 0.1 m), angle k = j - 2 (anchor 0).
fn input_factor(input: usize, term: usize) -> f64 {
    if input == 0 {
        term as f64
    } else {
        term as f64 - 2.0
    }
}

/// An output centre's multiple of its width: deviation centres (m - 2) W1; acceleration
/// centres 0.005 + m W2 (bottom anchoring) or a_max - (3 - m) W2 (top anchoring).
fn output_factor(output: usize, term: usize, top: bool) -> f64 {
    if output == 0 {
        term as f64 - 2.0
    } else if top {
        term as f64 - 3.0
    } else {
        term as f64
    }
}

/// The centroid sums of every fired rule at `x` (distance, angle); none when no rule fires
/// or an output has no area.
// `p` indexes dh and both derivative sums together.
#[allow(clippy::needless_range_loop)]
fn weighted_sums(flc: &ManualFlc, x: [f64; 2], top: bool) -> Option<Sums> {
    let e = &flc.engine;
    let mu = [e.inputs[0].memberships(x[0]), e.inputs[1].memberships(x[1])];
    let dmu: [Vec<f64>; 2] = [0, 1].map(|v| {
        e.inputs[v]
            .terms
            .iter()
            .enumerate()
            .map(|(t, term)| term.d_membership_d_width(x[v], input_factor(v, t)))
            .collect()
    });
    let mut s = Sums {
        num: [0.0; 2],
        den: [0.0; 2],
        dnum: [[0.0; 4]; 2],
        dden: [[0.0; 4]; 2],
    };
    let mut fired = false;
    for rule in &e.rules {
        let [i, j] = rule.antecedents;
        let h = mu[0][i].min(mu[1][j]);
        if h <= 0.0 {
            continue;
        }
        fired = true;
        let mut dh = [0.0; 4];
        if mu[0][i] <= mu[1][j] {
            dh[0] = dmu[0][i];
        } else {
            dh[1] = dmu[1][j];
        }
        for k in 0..2 {
            let term = e.outputs[k].terms[rule.consequents[k]];
            let (w, m) = (term.width(), term.peak());
            let area = w * h * (2.0 - h);
            s.num[k] += area * m;
            s.den[k] += area;
            for p in 0..4 {
                // dA = dW h (2 - h) + W (2 - 2h) dh; dM = k_out dW (own width only).
                let own = p == 2 + k;
                let d_area = w * (2.0 - 2.0 * h) * dh[p] + if own { h * (2.0 - h) } else { 0.0 };
                let d_centre = if own {
                    output_factor(k, rule.consequents[k], top)
                } else {
                    0.0
                };
                s.dnum[k][p] += d_area * m + area * d_centre;
                s.dden[k][p] += d_area;
            }
        }
    }
    if !fired || s.den[0] <= 0.0 || s.den[1] <= 0.0 {
        return None;
    }
    Some(s)
}

/// The error of Eq. 18 at fixed observations and its gradient with respect to the widths.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorGradient {
    /// E = (E_dev + E_acc) / 2.
    pub error: f64,
    /// Eq. 14 per output: mean over scenarios of (1 / 2J) sum of squared normalised errors.
    pub deviation_error: f64,
    pub accel_error: f64,
    /// dE / d(V1, V2, W1, W2).
    pub gradient: [f64; 4],
    /// Scenarios with at least one planned step (C of Eq. 14).
    pub scenarios: usize,
}

/// Eq. 13-18 over `runs` (each a list of (distance m, angle deg) at which the planner was
/// consulted), evaluated for `flc`. Scenarios without planned steps are left out of C.
pub fn error_gradient(flc: &ManualFlc, runs: &[Vec<(f64, f64)>], accel_max: f64) -> ErrorGradient {
    let scale = [DEVIATION_SCALE_DEG, accel_max];
    let target = [0.0, accel_max];
    let mut g = ErrorGradient::default();
    let mut e_k = [0.0; 2];
    for obs in runs {
        let mut sum = [0.0; 2];
        let mut dsum = [[0.0; 4]; 2];
        let mut j = 0usize;
        for &(d, a) in obs {
            let Some((out, grad)) = outputs_and_gradient(flc, d, a) else {
                continue;
            };
            j += 1;
            for k in 0..2 {
                let err = (target[k] - out[k]) / scale[k];
                sum[k] += 0.5 * err * err;
                for p in 0..4 {
                    dsum[k][p] += -err * grad[k][p] / scale[k];
                }
            }
        }
        if j == 0 {
            continue;
        }
        g.scenarios += 1;
        for k in 0..2 {
            e_k[k] += sum[k] / j as f64;
            for (g_p, d) in g.gradient.iter_mut().zip(&dsum[k]) {
                *g_p += 0.5 * d / j as f64;
            }
        }
    }
    let c = g.scenarios.max(1) as f64;
    g.deviation_error = e_k[0] / c;
    g.accel_error = e_k[1] / c;
    g.error = 0.5 * (g.deviation_error + g.accel_error);
    for p in &mut g.gradient {
        *p /= c;
    }
    g
}

/// What one epoch produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Epoch {
    /// 1-based epoch number.
    pub number: usize,
    /// Widths the epoch ran with.
    pub params: FlcParams,
    pub error: ErrorGradient,
    /// Eq. 20 statistics of the epoch's runs (travel time, failures, penalties).
    pub aggregate: Aggregate,
}

/// The result of a back-propagation run.
#[derive(Debug, Clone, PartialEq)]
pub struct BpResult {
    /// The epoch of lowest mean training travel time (the first on a tie).
    pub best: Epoch,
    pub epochs_run: usize,
}

/// The consulted observations of each run.
fn observations(runs: &[RunResult]) -> Vec<Vec<(f64, f64)>> {
    runs.iter()
        .map(|r| {
            r.steps
                .iter()
                .filter_map(|s| s.observation.map(|o| (o.distance_m, o.angle_deg)))
                .collect()
        })
        .collect()
}

/// Runs back-propagation; `observe` sees every epoch and returns false to stop; `stop` is
/// checked between epochs. None if `params.epochs` is 0.
pub fn train(
    set: &TrainingSet,
    params: &BpParams,
    stop: &Stop,
    mut observe: impl FnMut(&Epoch) -> bool,
) -> Option<BpResult> {
    let nominal = nominal_widths();
    let mut rel = [1.0f64; 4];
    // Under the bottom anchoring (revision 1), W2 may not push the top acceleration centre
    // 0.005 + 3 W2 past a_max: such outputs are infeasible plans (the robot stops), which
    // the error's gradient cannot see. The top anchoring keeps VH at a_max: no cap.
    let anchor = set.model.accel_anchor;
    let w2_upper = match anchor {
        AccelAnchor::Bottom => {
            let w2_max = (set.robot.accel_max_mps2 - ACCEL_START_MPS2) / 3.0;
            (w2_max / nominal[3]).min(WIDTH_RANGE.1)
        }
        AccelAnchor::Top => WIDTH_RANGE.1,
    };
    let upper = [WIDTH_RANGE.1, WIDTH_RANGE.1, WIDTH_RANGE.1, w2_upper];
    let mut best: Option<Epoch> = None;
    let mut epochs_run = 0;
    for number in 1..=params.epochs {
        if stop.requested() {
            break;
        }
        // Widths with 12 significant digits survive the knowledge base's decimal JSON
        // exactly, so the stored FLC is the one that was evaluated.
        let widths: [f64; 4] = std::array::from_fn(|p| round_sig(rel[p] * nominal[p], 12));
        let shape = crate::control::FlcShape {
            anchor,
            rules: set.model.accel_rules,
        };
        let flc = ManualFlc::new(params_from(widths, shape), [true; 20]);
        let runs = set.run_all(&Controller::Flc(Box::new(flc.clone())));
        let stats: Vec<RunStats> = runs.iter().map(|r| RunStats::of(r, &set.robot)).collect();
        let aggregate = Aggregate::of(set, &stats);
        let error = error_gradient(&flc, &observations(&runs), set.robot.accel_max_mps2);
        let epoch = Epoch {
            number,
            params: flc.params,
            error,
            aggregate,
        };
        epochs_run = number;
        if best.as_ref().is_none_or(|b| {
            aggregate.stats.mean_travel_time_s < b.aggregate.stats.mean_travel_time_s
        }) {
            best = Some(epoch.clone());
        }
        if !observe(&epoch) {
            break;
        }
        for p in 0..4 {
            let d_rel = error.gradient[p] * nominal[p];
            rel[p] = (rel[p] - params.learning_rate * d_rel).clamp(WIDTH_RANGE.0, upper[p]);
        }
    }
    best.map(|best| BpResult { best, epochs_run })
}

/// `x` rounded to `digits` significant decimal digits (the nearest double to that decimal).
pub fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = digits - 1 - x.abs().log10().floor() as i32;
    if e >= 0 {
        let s = 10f64.powi(e);
        (x * s).round() / s
    } else {
        let s = 10f64.powi(-e);
        (x / s).round() * s
    }
}

/// Widths of an FLC relative to nominal (for reports).
pub fn relative_widths(p: &FlcParams) -> [f64; 4] {
    let n = nominal_widths();
    let w = widths_of(p);
    std::array::from_fn(|k| w[k] / n[k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn flc_at(w: [f64; 4]) -> ManualFlc {
        ManualFlc::new(
            params_from(w, crate::control::FlcShape::default()),
            [true; 20],
        )
    }

    #[test]
    fn outputs_match_the_engine() {
        let flc = flc_at([0.8, 30.0, 45.0, 0.012]);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..500 {
            let d = rng.random_range(-0.1..3.3);
            let a = rng.random_range(-100.0..100.0);
            let engine = flc.infer(d, a).outputs;
            let ours = outputs_and_gradient(&flc, d, a).map(|o| o.0);
            match (engine, ours) {
                (Some(e), Some(o)) => {
                    assert!((e[0] - o[0]).abs() < 1e-9 && (e[1] - o[1]).abs() < 1e-12)
                }
                (None, None) => {}
                other => panic!("mismatch at ({d}, {a}): {other:?}"),
            }
        }
    }

    /// The analytic gradient of the training error against central finite differences.
    #[test]
    fn gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let runs: Vec<Vec<(f64, f64)>> = (0..12)
            .map(|_| {
                (0..rng.random_range(1..8))
                    .map(|_| (rng.random_range(0.0..3.2), rng.random_range(-90.0..90.0)))
                    .collect()
            })
            .collect();
        for w in [
            [0.7, 35.0, 40.0, 0.015],
            [0.55, 41.0, 31.0, 0.019],
            [0.93, 22.0, 57.0, 0.009],
        ] {
            let g = error_gradient(&flc_at(w), &runs, 0.05);
            for p in 0..4 {
                let h = w[p] * 1e-6;
                let (mut up, mut down) = (w, w);
                up[p] += h;
                down[p] -= h;
                let fd = (error_gradient(&flc_at(up), &runs, 0.05).error
                    - error_gradient(&flc_at(down), &runs, 0.05).error)
                    / (2.0 * h);
                let an = g.gradient[p];
                let tol = 1e-6 * (1.0 + an.abs()) + 1e-4 * an.abs();
                assert!(
                    (fd - an).abs() <= tol,
                    "width {p} at {w:?}: finite difference {fd}, analytic {an}"
                );
            }
            assert!(g.gradient.iter().any(|x| x.abs() > 1e-6), "{g:?}");
        }
    }

    #[test]
    fn deviation_output_scales_with_w1() {
        // O_dev is proportional to W1, so dO/dW1 = O / W1 exactly.
        let flc = flc_at([0.7, 35.0, 40.0, 0.015]);
        let (out, grad) = outputs_and_gradient(&flc, 0.05, -40.0).unwrap();
        assert!((out[0] - 31.475).abs() < 5e-4);
        assert!((grad[0][2] - out[0] / 40.0).abs() < 1e-12);
        // Top anchoring: the acceleration centres are a_max - (3 - m) W2, so the output is
        // a_max - c W2 and dO/dW2 = (O - a_max) / W2.
        assert!((grad[1][3] - (out[1] - 0.05) / 0.015).abs() < 1e-12);
    }
}
