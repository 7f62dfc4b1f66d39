//! The binary-coded genetic algorithm shared by Approaches 4 and 5 (paper sections 3.4-3.5):
//! random initial population, tournament selection of two, single-point crossover, bit-wise
//! mutation, and elitism in the form of the best string ever seen, carried into every new
//! population. Minimises. Randomness comes from per-generation ChaCha8 streams derived from
//! the seed, so a run is reproducible and independent of how fitness is evaluated.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::derive_seed;
use super::generation::{Generation, SearchResult};

/// A binary string, one `bool` per bit, most significant bit of each field first.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Genome {
    pub bits: Vec<bool>,
}

impl Genome {
    /// A random string of `len` bits (each bit 1 with probability 1/2).
    pub fn random(len: usize, rng: &mut impl Rng) -> Self {
        Self {
            bits: (0..len).map(|_| rng.random_bool(0.5)).collect(),
        }
    }

    /// Parses a string of '0' and '1'.
    pub fn parse(s: &str) -> Option<Self> {
        s.chars()
            .map(|c| match c {
                '0' => Some(false),
                '1' => Some(true),
                _ => None,
            })
            .collect::<Option<Vec<bool>>>()
            .map(|bits| Self { bits })
    }

    /// Number of bits.
    pub fn len(&self) -> usize {
        self.bits.len()
    }

    /// Whether the string is empty.
    pub fn is_empty(&self) -> bool {
        self.bits.is_empty()
    }

    /// The unsigned integer of bits `start..start + width` (most significant first).
    pub fn field(&self, start: usize, width: usize) -> u32 {
        self.bits[start..start + width]
            .iter()
            .fold(0u32, |acc, &b| (acc << 1) | u32::from(b))
    }

    /// Bits `start..start + width` decoded linearly onto `[lo, hi]` (all zeros -> lo, all
    /// ones -> hi).
    pub fn decode(&self, start: usize, width: usize, lo: f64, hi: f64) -> f64 {
        let max = ((1u64 << width) - 1) as f64;
        lo + (hi - lo) * f64::from(self.field(start, width)) / max
    }
}

impl std::fmt::Display for Genome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for &b in &self.bits {
            f.write_str(if b { "1" } else { "0" })?;
        }
        Ok(())
    }
}

/// GA parameters (defaults of Approach 4: the paper's best, section 4.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaParams {
    /// Population size (default: 60).
    pub population: usize,
    /// Generations, counting the initial population as the first (default: 90).
    pub generations: usize,
    /// Probability that a mating pair is crossed (default: 0.74).
    pub crossover_prob: f64,
    /// Probability that each bit is flipped (default: 0.008).
    pub mutation_prob: f64,
    /// Seed of the GA's random streams (default: 1).
    pub seed: u64,
}

impl Default for GaParams {
    fn default() -> Self {
        Self {
            population: 60,
            generations: 90,
            crossover_prob: 0.74,
            mutation_prob: 0.008,
            seed: 1,
        }
    }
}

/// Tournament of two: draws two members uniformly (with replacement) and returns the index
/// of the one with the smaller fitness (the first on a tie).
pub fn tournament(fitness: &[f64], rng: &mut impl Rng) -> usize {
    let a = rng.random_range(0..fitness.len());
    let b = rng.random_range(0..fitness.len());
    better_of(fitness, a, b)
}

/// The index of the fitter (smaller fitness) of `a` and `b`; `a` on a tie.
pub fn better_of(fitness: &[f64], a: usize, b: usize) -> usize {
    if fitness[b] < fitness[a] {
        b
    } else {
        a
    }
}

/// Single-point crossover after bit `point` (1..len): the children exchange their tails.
pub fn crossover(a: &Genome, b: &Genome, point: usize) -> (Genome, Genome) {
    let mut c = a.clone();
    let mut d = b.clone();
    c.bits[point..].copy_from_slice(&b.bits[point..]);
    d.bits[point..].copy_from_slice(&a.bits[point..]);
    (c, d)
}

/// Bit-wise mutation: flips each bit independently with probability `p`.
pub fn mutate(g: &mut Genome, p: f64, rng: &mut impl Rng) {
    if p <= 0.0 {
        return;
    }
    for b in &mut g.bits {
        if rng.random_bool(p) {
            *b = !*b;
        }
    }
}

/// Runs the GA. `evaluate` receives a whole population and returns, per member in order,
/// its fitness and any extra data; `observe` sees every generation and returns `false` to
/// stop (e.g. on Ctrl-C). Panics only if `evaluate` returns the wrong number of results.
pub fn run<T: Clone>(
    params: &GaParams,
    bits: usize,
    evaluate: impl FnMut(&[Genome]) -> Vec<(f64, T)>,
    observe: impl FnMut(&Generation<'_, Genome, T>) -> bool,
) -> Option<SearchResult<Genome, T>> {
    run_from(params, bits, Vec::new(), evaluate, observe)
}

/// [`run`] from a given initial population (`initial`, which must hold `population` strings
/// of `bits` bits; empty: the random one of [`run`]).
pub fn run_from<T: Clone>(
    params: &GaParams,
    bits: usize,
    initial: Vec<Genome>,
    mut evaluate: impl FnMut(&[Genome]) -> Vec<(f64, T)>,
    mut observe: impl FnMut(&Generation<'_, Genome, T>) -> bool,
) -> Option<SearchResult<Genome, T>> {
    if params.population == 0 || params.generations == 0 || bits == 0 {
        return None;
    }
    let mut population: Vec<Genome> = if initial.is_empty() {
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(params.seed, 0x6761_0000));
        (0..params.population)
            .map(|_| Genome::random(bits, &mut rng))
            .collect()
    } else {
        debug_assert!(
            initial.len() == params.population && initial.iter().all(|g| g.len() == bits)
        );
        initial
    };
    let mut best: Option<SearchResult<Genome, T>> = None;
    let mut last_fitness: Vec<f64> = Vec::new();
    let mut evaluated = 0usize;
    for number in 1..=params.generations {
        if number > 1 {
            let mut rng =
                ChaCha8Rng::seed_from_u64(derive_seed(params.seed, 0x6761_0000 + number as u64));
            population = next_generation(&population, &last_fitness, params, &mut rng);
            if let Some(b) = &best {
                population[0] = b.best.clone();
            }
        }
        let results = evaluate(&population);
        assert_eq!(results.len(), population.len(), "one result per member");
        evaluated += population.len();
        let fitness: Vec<f64> = results.iter().map(|r| r.0).collect();
        let evaluations: Vec<T> = results.into_iter().map(|r| r.1).collect();
        let gen_best = (0..fitness.len())
            .reduce(|a, b| better_of(&fitness, a, b))
            .unwrap_or(0);
        if best
            .as_ref()
            .is_none_or(|b| fitness[gen_best] < b.best_fitness)
        {
            best = Some(SearchResult {
                best: population[gen_best].clone(),
                best_fitness: fitness[gen_best],
                best_evaluation: evaluations[gen_best].clone(),
                best_generation: number,
                generations_run: number,
                evaluated,
            });
        }
        let b = best.as_mut()?;
        b.generations_run = number;
        b.evaluated = evaluated;
        let go_on = observe(&Generation {
            number,
            members: &population,
            fitness: &fitness,
            evaluations: &evaluations,
            best: gen_best,
            best_ever: (&b.best, b.best_fitness),
            evaluated,
        });
        last_fitness = fitness;
        if !go_on {
            break;
        }
    }
    best
}

/// A population of `size` started from `seed_string`: the string itself, then mutants of it,
/// each bit flipped with probability `p` (streams derived from `seed`).
pub fn population_around(seed_string: &Genome, size: usize, p: f64, seed: u64) -> Vec<Genome> {
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 0x6d75_7400));
    (0..size)
        .map(|k| {
            let mut g = seed_string.clone();
            if k > 0 {
                mutate(&mut g, p, &mut rng);
            }
            g
        })
        .collect()
}

/// Selection, crossover and mutation of a whole population.
pub fn next_generation(
    population: &[Genome],
    fitness: &[f64],
    params: &GaParams,
    rng: &mut impl Rng,
) -> Vec<Genome> {
    let n = population.len();
    let bits = population.first().map(Genome::len).unwrap_or(0);
    let mut next = Vec::with_capacity(n + 1);
    while next.len() < n {
        let a = &population[tournament(fitness, rng)];
        let b = &population[tournament(fitness, rng)];
        let (mut c, mut d) = if bits > 1 && rng.random_bool(params.crossover_prob) {
            crossover(a, b, rng.random_range(1..bits))
        } else {
            (a.clone(), b.clone())
        };
        mutate(&mut c, params.mutation_prob, rng);
        mutate(&mut d, params.mutation_prob, rng);
        next.push(c);
        next.push(d);
    }
    next.truncate(n);
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(s: &str) -> Genome {
        Genome::parse(s).unwrap()
    }

    #[test]
    fn a_population_around_a_string_starts_with_it_and_mutates_the_rest() {
        let base = Genome {
            bits: vec![false; 600],
        };
        let pop = population_around(&base, 20, 0.05, 3);
        assert_eq!(pop.len(), 20);
        assert_eq!(pop[0], base);
        for g in &pop[1..] {
            let flipped = g.bits.iter().filter(|b| **b).count();
            // 600 bits at 5 %: 30 expected, outside 8..60 with negligible probability.
            assert!((8..60).contains(&flipped), "{flipped}");
        }
        assert_eq!(pop, population_around(&base, 20, 0.05, 3));
        assert_ne!(pop, population_around(&base, 20, 0.05, 4));
    }

    #[test]
    fn crossover_swaps_tails_at_the_point() {
        let (c, d) = crossover(&g("000000"), &g("111111"), 2);
        assert_eq!(c.to_string(), "001111");
        assert_eq!(d.to_string(), "110000");
        let (c, d) = crossover(&g("010101"), &g("101010"), 5);
        assert_eq!(c.to_string(), "010100");
        assert_eq!(d.to_string(), "101011");
    }

    #[test]
    fn mutation_rate_is_p_per_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let p = 0.008;
        let n = 200_000usize;
        let mut x = Genome {
            bits: vec![false; n],
        };
        mutate(&mut x, p, &mut rng);
        let flips = x.bits.iter().filter(|b| **b).count() as f64;
        // Binomial(n, p): mean 1600, sd 39.8; accept +-5 sd.
        let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
        assert!((flips - mean).abs() < 5.0 * sd, "{flips} flips");
        let mut y = Genome {
            bits: vec![true; 1000],
        };
        mutate(&mut y, 0.0, &mut rng);
        assert!(y.bits.iter().all(|b| *b));
    }

    #[test]
    fn tournament_picks_the_better_of_two() {
        assert_eq!(better_of(&[3.0, 1.0], 0, 1), 1);
        assert_eq!(better_of(&[1.0, 3.0], 0, 1), 0);
        assert_eq!(better_of(&[2.0, 2.0], 1, 0), 1);
        // Statistically: the best of 10 wins ~ 19% of tournaments, the worst never.
        let fitness: Vec<f64> = (0..10).map(f64::from).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut wins = [0usize; 10];
        for _ in 0..20_000 {
            wins[tournament(&fitness, &mut rng)] += 1;
        }
        // P(win of i) = P(both >= i) - P(both > i) = ((10-i)^2 - (9-i)^2) / 100.
        assert!(wins[9] <= 400, "worst won {} times", wins[9]);
        assert!(
            (wins[0] as f64 / 20_000.0 - 0.19).abs() < 0.02,
            "{:?}",
            wins
        );
        assert!(wins[0] > wins[5] && wins[5] > wins[9]);
    }

    #[test]
    fn decode_maps_all_zeros_and_all_ones_to_the_ends() {
        let x = g("0000011111");
        assert_eq!(x.field(0, 5), 0);
        assert_eq!(x.field(5, 5), 31);
        assert_eq!(x.decode(0, 5, 0.5, 1.5), 0.5);
        assert_eq!(x.decode(5, 5, 0.5, 1.5), 1.5);
        assert_eq!(g("10").field(0, 2), 2);
    }

    #[test]
    fn ga_minimises_a_onemax_and_keeps_the_best_ever() {
        // Fitness = number of ones; the optimum is all zeros.
        let params = GaParams {
            population: 30,
            generations: 40,
            crossover_prob: 0.8,
            mutation_prob: 0.02,
            seed: 5,
        };
        let mut history = Vec::new();
        let r = run(
            &params,
            24,
            |pop| {
                pop.iter()
                    .map(|g| (g.bits.iter().filter(|b| **b).count() as f64, ()))
                    .collect()
            },
            |gen| {
                history.push(gen.best_ever.1);
                assert_eq!(
                    gen.evaluated,
                    30 * gen.number,
                    "the whole population, each time"
                );
                true
            },
        )
        .unwrap();
        assert_eq!(history.len(), 40);
        assert_eq!((r.generations_run, r.evaluated), (40, 1200));
        assert!(history.windows(2).all(|w| w[1] <= w[0]), "{history:?}");
        assert!(r.best_fitness <= 1.0, "{}", r.best_fitness);
        assert!(history[0] > r.best_fitness);
    }

    #[test]
    fn ga_stops_when_told() {
        let params = GaParams {
            population: 4,
            generations: 10,
            ..GaParams::default()
        };
        let mut seen = 0;
        let r = run(
            &params,
            8,
            |pop| pop.iter().map(|_| (1.0, ())).collect(),
            |_| {
                seen += 1;
                seen < 3
            },
        )
        .unwrap();
        assert_eq!(r.generations_run, 3);
    }
}
