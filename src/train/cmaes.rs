//! CMA-ES, the reference optimiser of the learning study (docs/LEARNING.md): the (mu/mu_w, lambda)
//! evolution strategy with covariance matrix adaptation as published in N. Hansen, "The CMA
//! Evolution Strategy: A Tutorial" (arXiv:1604.00772, 2016), with that tutorial's default
//! parameters (its Table 1), cumulative step-size adaptation, rank-one and rank-mu updates
//! and the h_sigma stall of the rank-one path. Minimises.
//!
//! The search runs on the unit cube of the decoded parameters: every coordinate of a sample
//! is folded into [0, 1] by reflection at the faces (`reflect`, a periodic triangle wave)
//! before it is evaluated, so the objective seen by the strategy is defined everywhere and
//! needs no penalty; the strategy's own mean may lie outside the cube, its reflection is
//! the point reported. Randomness comes from per-generation ChaCha8 streams derived from the
//! seed (normal deviates by Box-Muller), so a run is reproducible whatever evaluates it.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::derive_seed;
use super::generation::{Generation, SearchResult};

/// CMA-ES parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaesParams {
    /// Objective evaluations (whole generations of `population` are run, the last one may
    /// go past this by less than one generation).
    pub evaluations: usize,
    /// Offspring per generation lambda (0 = the default 4 + floor(3 ln n)).
    pub population: usize,
    /// Initial step size on the unit cube (default: 0.3, a third of each range).
    pub sigma0: f64,
    /// Seed of the random streams.
    pub seed: u64,
}

/// The default initial step size.
pub const SIGMA0: f64 = 0.3;

impl CmaesParams {
    /// lambda for `n` dimensions.
    pub fn lambda(&self, n: usize) -> usize {
        if self.population > 0 {
            self.population
        } else {
            default_lambda(n)
        }
    }
}

/// The tutorial's default population 4 + floor(3 ln n).
pub fn default_lambda(n: usize) -> usize {
    4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize
}

/// Folds a real number into [0, 1] by reflection at 0 and 1 (period 2).
pub fn reflect(x: f64) -> f64 {
    if (0.0..=1.0).contains(&x) {
        return x;
    }
    let m = x.rem_euclid(2.0);
    if m <= 1.0 {
        m
    } else {
        2.0 - m
    }
}

/// Runs CMA-ES from the mean `start` (on the unit cube). `evaluate` receives a generation's
/// points and returns, per point in order, its fitness and any extra data; `observe` sees
/// every generation and returns `false` to stop. `None` for an empty start or a zero budget.
pub fn run<T: Clone>(
    params: &CmaesParams,
    start: &[f64],
    mut evaluate: impl FnMut(&[Vec<f64>]) -> Vec<(f64, T)>,
    mut observe: impl FnMut(&Generation<'_, Vec<f64>, T>) -> bool,
) -> Option<SearchResult<Vec<f64>, T>> {
    let n = start.len();
    if n == 0 || params.evaluations == 0 || !(params.sigma0 > 0.0 && params.sigma0.is_finite()) {
        return None;
    }
    let strategy = Strategy::new(n, params.lambda(n).max(2));
    let lambda = strategy.lambda;
    let mut state = State::new(start, params.sigma0);
    let mut best: Option<SearchResult<Vec<f64>, T>> = None;
    let mut evaluated = 0usize;
    let mut number = 0usize;
    while evaluated < params.evaluations {
        number += 1;
        let mut rng =
            ChaCha8Rng::seed_from_u64(derive_seed(params.seed, 0x636d_6100_0000 + number as u64));
        let ys = state.sample(lambda, &mut rng);
        let points = state.points(&ys);
        let results = evaluate(&points);
        assert_eq!(results.len(), lambda, "one result per point");
        evaluated += lambda;
        let fitness: Vec<f64> = results.iter().map(|r| r.0).collect();
        let evaluations: Vec<T> = results.into_iter().map(|r| r.1).collect();
        let mut order: Vec<usize> = (0..lambda).collect();
        // NaN sorts last; ties keep sampling order.
        order.sort_by(|&i, &j| fitness[i].total_cmp(&fitness[j]));
        let g_best = order[0];
        if best
            .as_ref()
            .is_none_or(|bst| fitness[g_best] < bst.best_fitness)
        {
            best = Some(SearchResult {
                best: points[g_best].clone(),
                best_fitness: fitness[g_best],
                best_evaluation: evaluations[g_best].clone(),
                best_generation: number,
                generations_run: number,
                evaluated,
            });
        }
        state.update(&strategy, &ys, &order, number);
        let bst = best.as_mut()?;
        bst.generations_run = number;
        bst.evaluated = evaluated;
        let go_on = observe(&Generation {
            number,
            members: &points,
            fitness: &fitness,
            evaluations: &evaluations,
            best: g_best,
            best_ever: (&bst.best, bst.best_fitness),
            evaluated,
        });
        if !go_on || !state.sigma.is_finite() {
            break;
        }
    }
    best
}

/// The strategy's constants for dimension n and population lambda (the tutorial's
/// defaults).
struct Strategy {
    nf: f64,
    lambda: usize,
    mu: usize,
    /// Recombination weights of the mu best.
    w: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    /// E||N(0, I)||.
    chi_n: f64,
    /// Eigendecomposition every `eigen_every` generations (the tutorial's lazy update).
    eigen_every: usize,
}

impl Strategy {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let w: Vec<f64> = raw.iter().map(|x| x / sum).collect();
        let mu_eff = 1.0 / w.iter().map(|x| x * x).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let eigen_every = ((lambda as f64 / ((c_1 + c_mu) * nf * 10.0)).floor() as usize).max(1);
        Self {
            nf,
            lambda,
            mu,
            w,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            eigen_every,
        }
    }
}

/// The search distribution: mean, step size, covariance C = B D^2 B^T and the evolution
/// paths.
struct State {
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
}

impl State {
    fn new(start: &[f64], sigma0: f64) -> Self {
        let n = start.len();
        Self {
            mean: DVector::from_column_slice(start),
            sigma: sigma0,
            c: DMatrix::<f64>::identity(n, n),
            b: DMatrix::<f64>::identity(n, n),
            d: DVector::<f64>::from_element(n, 1.0),
            p_sigma: DVector::<f64>::zeros(n),
            p_c: DVector::<f64>::zeros(n),
        }
    }

    /// `lambda` steps y_k = B D z_k.
    fn sample(&self, lambda: usize, rng: &mut ChaCha8Rng) -> Vec<DVector<f64>> {
        let n = self.mean.len();
        (0..lambda)
            .map(|_| {
                let z = DVector::from_iterator(n, (0..n).map(|_| normal(rng)));
                &self.b * z.component_mul(&self.d)
            })
            .collect()
    }

    /// The points x_k = m + sigma y_k, reflected into the unit cube.
    fn points(&self, ys: &[DVector<f64>]) -> Vec<Vec<f64>> {
        ys.iter()
            .map(|y| {
                (&self.mean + y * self.sigma)
                    .iter()
                    .map(|&x| reflect(x))
                    .collect()
            })
            .collect()
    }

    /// Selection and recombination, step-size control and covariance adaptation after
    /// generation `number`, whose steps `ys` rank as `order` (best first).
    fn update(&mut self, s: &Strategy, ys: &[DVector<f64>], order: &[usize], number: usize) {
        let n = self.mean.len();
        let mut y_w = DVector::<f64>::zeros(n);
        for (i, &k) in order.iter().take(s.mu).enumerate() {
            y_w += &ys[k] * s.w[i];
        }
        self.mean += &y_w * self.sigma;
        // Step-size control: C^{-1/2} y_w = B D^{-1} B^T y_w.
        let inv_sqrt_y = &self.b * (self.b.transpose() * &y_w).component_div(&self.d);
        self.p_sigma = &self.p_sigma * (1.0 - s.c_sigma)
            + inv_sqrt_y * (s.c_sigma * (2.0 - s.c_sigma) * s.mu_eff).sqrt();
        let norm_ps = self.p_sigma.norm();
        let h_sigma = norm_ps / (1.0 - (1.0 - s.c_sigma).powi(2 * number as i32)).sqrt()
            < (1.4 + 2.0 / (s.nf + 1.0)) * s.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        // Covariance matrix adaptation.
        self.p_c =
            &self.p_c * (1.0 - s.c_c) + &y_w * (h * (s.c_c * (2.0 - s.c_c) * s.mu_eff).sqrt());
        let delta_h = (1.0 - h) * s.c_c * (2.0 - s.c_c);
        let mut rank_mu = DMatrix::<f64>::zeros(n, n);
        for (i, &k) in order.iter().take(s.mu).enumerate() {
            rank_mu.ger(s.w[i], &ys[k], &ys[k], 1.0);
        }
        self.c = &self.c * (1.0 - s.c_1 - s.c_mu + s.c_1 * delta_h)
            + (&self.p_c * self.p_c.transpose()) * s.c_1
            + rank_mu * s.c_mu;
        self.sigma *= ((s.c_sigma / s.d_sigma) * (norm_ps / s.chi_n - 1.0)).exp();
        if number.is_multiple_of(s.eigen_every) {
            // Enforce symmetry against rounding, then C = B D^2 B^T.
            let sym = (&self.c + self.c.transpose()) * 0.5;
            self.c = sym.clone();
            let eig = SymmetricEigen::new(sym);
            self.b = eig.eigenvectors;
            self.d = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
        }
    }
}

/// A standard normal deviate (Box-Muller).
fn normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn minimise(
        f: impl Fn(&[f64]) -> f64,
        start: &[f64],
        evaluations: usize,
        seed: u64,
    ) -> SearchResult<Vec<f64>, ()> {
        let p = CmaesParams {
            evaluations,
            population: 0,
            sigma0: SIGMA0,
            seed,
        };
        run(
            &p,
            start,
            |pts| pts.iter().map(|x| (f(x), ())).collect(),
            |_| true,
        )
        .unwrap()
    }

    #[test]
    fn reflection_folds_onto_the_unit_interval() {
        for (x, want) in [
            (0.3, 0.3),
            (1.2, 0.8),
            (-0.2, 0.2),
            (2.3, 0.3),
            (-1.3, 0.7),
            (3.9, 0.1),
        ] {
            assert!((reflect(x) - want).abs() < 1e-12, "{x}: {}", reflect(x));
        }
    }

    #[test]
    fn default_population_is_the_tutorials() {
        assert_eq!(default_lambda(10), 10);
        assert_eq!(default_lambda(122), 18);
        assert_eq!(default_lambda(4), 8);
    }

    #[test]
    fn finds_the_minimum_of_a_shifted_ellipsoid() {
        // An ill-conditioned ellipsoid (condition 1e4) centred inside the cube: plain random
        // search cannot get near 1e-10 with this budget; CMA-ES learns the scaling.
        let centre: Vec<f64> = (0..8).map(|i| 0.2 + 0.07 * i as f64).collect();
        let f = |x: &[f64]| -> f64 {
            x.iter()
                .zip(&centre)
                .enumerate()
                .map(|(i, (x, c))| 1e4f64.powf(i as f64 / 7.0) * (x - c).powi(2))
                .sum()
        };
        let r = minimise(f, &[0.5; 8], 6000, 3);
        assert!(r.best_fitness < 1e-10, "{}", r.best_fitness);
        for (x, c) in r.best.iter().zip(&centre) {
            assert!((x - c).abs() < 1e-4);
        }
    }

    #[test]
    fn solves_rosenbrock_in_ten_dimensions() {
        // Rosenbrock's valley on [0, 1]^10 mapped to [-1, 1.5]; minimum 0 at x = 1 (0.8 on
        // the cube).
        let f = |u: &[f64]| -> f64 {
            let x: Vec<f64> = u.iter().map(|u| -1.0 + 2.5 * u).collect();
            x.windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum()
        };
        let r = minimise(f, &[0.4; 10], 20_000, 1);
        assert!(r.best_fitness < 1e-8, "{}", r.best_fitness);
    }

    #[test]
    fn an_optimum_on_the_boundary_is_reached_through_reflection() {
        // Linear objective: the minimum is the cube's corner 0.
        let r = minimise(|x| x.iter().sum(), &[0.5; 5], 3000, 2);
        assert!(
            r.best.iter().all(|&x| (0.0..1e-6).contains(&x)),
            "{:?}",
            r.best
        );
    }

    #[test]
    fn a_run_is_reproducible_and_seeded() {
        let f = |x: &[f64]| x.iter().map(|x| (x - 0.3).powi(2)).sum::<f64>();
        let a = minimise(f, &[0.5; 6], 300, 7);
        let b = minimise(f, &[0.5; 6], 300, 7);
        let c = minimise(f, &[0.5; 6], 300, 8);
        assert_eq!(a, b);
        assert_ne!(a.best, c.best);
        // Whole generations: 300 / lambda 9 -> 34 generations, 306 evaluations.
        assert_eq!((a.generations_run, a.evaluated), (34, 306));
    }

    #[test]
    fn zero_budget_or_dimension_runs_nothing() {
        let p = CmaesParams {
            evaluations: 0,
            population: 0,
            sigma0: SIGMA0,
            seed: 1,
        };
        assert!(run(
            &p,
            &[0.5],
            |x| x.iter().map(|_| (0.0, ())).collect(),
            |_| true
        )
        .is_none());
        let p = CmaesParams {
            evaluations: 10,
            ..p
        };
        assert!(run(&p, &[], |x| x.iter().map(|_| (0.0, ())).collect(), |_| true).is_none());
    }
}
