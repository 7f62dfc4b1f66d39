//! Paired comparisons between approaches (docs/MODEL.md, Revision 3): the mean of the paired
//! differences of travel time over the same test scenarios (a failure counted at the time
//! limit, the paper's view) with a 95 % percentile bootstrap interval over scenarios (seeded, 10,000
//! resamples). "X is faster than Y" holds only where the interval excludes 0.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Resamples of the bootstrap.
pub const RESAMPLES: usize = 10_000;
/// Seed of the bootstrap's stream (mixed with N and the pair, so every interval has its own:
/// [`interval_seed`]).
pub const BOOTSTRAP_SEED: u64 = 0x6e61_7672_6563_0016;

/// The seed of the bootstrap interval of comparison `pair` at N = `n`: [`BOOTSTRAP_SEED`] with
/// N in bits 40-47 and the pair in bits 32-39 (xor), distinct for every N and pair below 256
/// (the report's pairs are 0-9 of [`PAIRS`]; the mechanism's are 64 and up).
pub fn interval_seed(n: usize, pair: u64) -> u64 {
    BOOTSTRAP_SEED ^ ((n as u64) << 40) ^ (pair << 32)
}

/// The pairs a report compares, by the paper's approach numbers (first minus second): the
/// default behaviour against the manual FLC and the potential field, the manual FLC against
/// each tuned one and the potential field, the two GA approaches, and the potential field
/// against the learned ones (the paper's claims: A1 the slowest, A2 slower than A3-A5, A4
/// and A5 the best, A5 slightly better than A4, A6 in between).
pub const PAIRS: [(u8, u8); 10] = [
    (1, 2),
    (1, 6),
    (2, 3),
    (2, 4),
    (2, 5),
    (2, 6),
    (4, 5),
    (6, 3),
    (6, 4),
    (6, 5),
];

/// What a paired interval says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The first approach is faster (the interval lies below 0).
    FirstFaster,
    /// The second approach is faster (the interval lies above 0).
    SecondFaster,
    /// The interval contains 0: the data cannot tell.
    CannotTell,
}

impl Verdict {
    /// Of an interval `[lo, hi]` of first minus second.
    pub fn of(lo: f64, hi: f64) -> Self {
        if hi < 0.0 {
            Verdict::FirstFaster
        } else if lo > 0.0 {
            Verdict::SecondFaster
        } else {
            Verdict::CannotTell
        }
    }
}

/// A paired difference and its interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Scenarios paired.
    pub n: usize,
    /// Mean of first minus second, s.
    pub mean_s: f64,
    /// The 2.5 % and 97.5 % percentiles of the bootstrap means, s.
    pub lo_s: f64,
    pub hi_s: f64,
    pub verdict: Verdict,
}

/// The mean of `diffs` and its 95 % percentile bootstrap interval with `resamples`
/// resamples of the scenarios drawn from `seed`'s stream (None for no differences).
pub fn paired_bootstrap(diffs: &[f64], resamples: usize, seed: u64) -> Option<Interval> {
    let n = diffs.len();
    if n == 0 {
        return None;
    }
    let mean = diffs.iter().sum::<f64>() / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..resamples.max(1))
        .map(|_| (0..n).map(|_| diffs[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let (lo, hi) = (nearest_rank(&means, 0.025), nearest_rank(&means, 0.975));
    Some(Interval {
        n,
        mean_s: mean,
        lo_s: lo,
        hi_s: hi,
        verdict: Verdict::of(lo, hi),
    })
}

/// The `q` quantile (0 < q <= 1) of non-empty sorted values by the nearest-rank rule: the value of
/// rank ceil(q n), counting from 1.
pub fn nearest_rank(sorted: &[f64], q: f64) -> f64 {
    let k = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[k]
}

/// One comparison of a report.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Comparison {
    pub obstacles: usize,
    pub first: String,
    pub first_number: u8,
    pub second: String,
    pub second_number: u8,
    pub interval: Interval,
}

/// One run's contribution: (N, approach number, approach name, scenario seed, travel time
/// with failures).
pub type Paired<'a> = (usize, u8, &'a str, Option<u64>, f64);

/// The comparisons of [`PAIRS`] at every N where both approaches ran, paired by scenario
/// seed (runs without a seed, or whose seed only one approach ran, are left out).
pub fn comparisons(runs: &[Paired]) -> Vec<Comparison> {
    let mut ns: Vec<usize> = runs.iter().map(|r| r.0).collect();
    ns.sort_unstable();
    ns.dedup();
    let mut out = Vec::new();
    for n in ns {
        for (k, &(a, b)) in PAIRS.iter().enumerate() {
            let of = |num: u8| -> std::collections::BTreeMap<u64, (f64, &str)> {
                runs.iter()
                    .filter(|r| r.0 == n && r.1 == num)
                    .filter_map(|r| r.3.map(|s| (s, (r.4, r.2))))
                    .collect()
            };
            let (ra, rb) = (of(a), of(b));
            let diffs: Vec<f64> = ra
                .iter()
                .filter_map(|(s, (ta, _))| rb.get(s).map(|(tb, _)| ta - tb))
                .collect();
            let Some(interval) = paired_bootstrap(&diffs, RESAMPLES, interval_seed(n, k as u64))
            else {
                continue;
            };
            // Both maps hold the pairs' runs (there are differences): never empty here.
            let name = |m: &std::collections::BTreeMap<u64, (f64, &str)>| {
                m.values()
                    .next()
                    .map(|v| v.1.to_string())
                    .unwrap_or_default()
            };
            out.push(Comparison {
                obstacles: n,
                first: name(&ra),
                first_number: a,
                second: name(&rb),
                second_number: b,
                interval,
            });
        }
    }
    out
}

pub fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (m, s)
}

/// Percentile (nearest rank) of sorted values.
pub fn percentile(sorted: &[u64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[rank.min(sorted.len()) - 1] as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_rank_of_a_known_list() {
        // 1, 2, ..., 40: the 2.5 % point is rank 1, the 97.5 % point rank 39, the median
        // rank 20, the top rank 40.
        let v: Vec<f64> = (1..=40).map(f64::from).collect();
        assert_eq!(nearest_rank(&v, 0.025), 1.0);
        assert_eq!(nearest_rank(&v, 0.975), 39.0);
        assert_eq!(nearest_rank(&v, 0.5), 20.0);
        assert_eq!(nearest_rank(&v, 1.0), 40.0);
        assert_eq!(nearest_rank(&[7.0], 0.025), 7.0);
    }

    #[test]
    fn each_comparison_draws_its_own_resamples() {
        // The same differences at N = 4 and N = 8, and for the pairs (1, 2) and (1, 6): each
        // interval comes from its own stream (mixed from N and the pair), so none repeats.
        let mut runs = Vec::new();
        for n in [4, 8] {
            for seed in 0..20u64 {
                let t = 30.0 + (seed % 3) as f64;
                runs.push((
                    n,
                    1,
                    "default",
                    Some(seed),
                    30.0 + (seed as f64 * 1.37).sin() * 5.0,
                ));
                runs.push((n, 2, "flc", Some(seed), t));
                runs.push((n, 6, "potential-field", Some(seed), t));
            }
        }
        let c = comparisons(&runs);
        let find = |n: usize, b: u8| {
            c.iter()
                .find(|x| x.obstacles == n && x.first_number == 1 && x.second_number == b)
                .map(|x| (x.interval.lo_s, x.interval.hi_s))
                .unwrap()
        };
        assert_eq!(c.len(), 6, "(1,2), (1,6), (2,6) at two N");
        assert_ne!(find(4, 2), find(8, 2), "N is mixed into the seed");
        assert_ne!(find(4, 2), find(4, 6), "the pair is mixed into the seed");
        assert_eq!(c[0].first, "default");
        assert_eq!(c[0].second, "flc");
    }

    #[test]
    fn every_case_and_pair_has_its_own_seed() {
        let mut seen = std::collections::BTreeSet::new();
        for n in 0..=64 {
            for pair in 0..128 {
                assert!(
                    seen.insert(interval_seed(n, pair)),
                    "N = {n}, pair {pair} repeats a seed"
                );
            }
        }
        assert_eq!(interval_seed(0, 0), BOOTSTRAP_SEED);
    }

    #[test]
    fn one_value_has_no_spread() {
        assert_eq!(mean_std(&[5.0]), (5.0, 0.0));
        let (m, s) = mean_std(&[1.0, 3.0]);
        assert_eq!((m, s), (2.0, 2f64.sqrt()), "the sample (n - 1) deviation");
        assert!(mean_std(&[]).0.is_nan());
    }

    #[test]
    fn identical_runs_give_an_interval_of_zero_width() {
        let i = paired_bootstrap(&[0.0; 20], RESAMPLES, 1).unwrap();
        assert_eq!((i.mean_s, i.lo_s, i.hi_s), (0.0, 0.0, 0.0));
        assert_eq!(i.verdict, Verdict::CannotTell);
        // A constant difference: the interval is that constant.
        let i = paired_bootstrap(&[-3.5; 12], RESAMPLES, 2).unwrap();
        assert_eq!((i.lo_s, i.hi_s), (-3.5, -3.5));
        assert_eq!(i.verdict, Verdict::FirstFaster);
    }

    #[test]
    fn the_interval_covers_a_known_difference() {
        // Differences of a known mean 5 s with noise (sd 10 s), 40 scenarios: over many
        // independent data sets, the 95 % interval covers 5 in about 95 % of them.
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let (mut covered, sets) = (0, 200);
        for s in 0..sets {
            let diffs: Vec<f64> = (0..40)
                .map(|_| {
                    // Sum of 12 uniforms - 6: approximately standard normal.
                    let z: f64 = (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0;
                    5.0 + 10.0 * z
                })
                .collect();
            let i = paired_bootstrap(&diffs, 2_000, s).unwrap();
            assert!(i.lo_s <= i.mean_s && i.mean_s <= i.hi_s);
            covered += usize::from(i.lo_s <= 5.0 && 5.0 <= i.hi_s);
        }
        assert!(
            (178..=198).contains(&covered),
            "covered {covered} of {sets}"
        );
        // A large difference with little noise is decided.
        let i = paired_bootstrap(&[10.0, 11.0, 9.0, 10.5, 9.5, 10.2], RESAMPLES, 3).unwrap();
        assert_eq!(i.verdict, Verdict::SecondFaster);
        assert!(i.lo_s > 9.0 && i.hi_s < 11.0, "{i:?}");
    }

    #[test]
    fn the_bootstrap_is_seeded_and_the_same_every_time() {
        let d: Vec<f64> = (0..30)
            .map(|i| ((i * 37 % 23) as f64 - 11.0) * 1.7 + i as f64 * 0.013)
            .collect();
        let a = paired_bootstrap(&d, RESAMPLES, 7).unwrap();
        let b = paired_bootstrap(&d, RESAMPLES, 7).unwrap();
        assert_eq!(
            (a.lo_s.to_bits(), a.hi_s.to_bits()),
            (b.lo_s.to_bits(), b.hi_s.to_bits())
        );
        let c = paired_bootstrap(&d, RESAMPLES, 8).unwrap();
        assert_ne!(
            (a.lo_s, a.hi_s),
            (c.lo_s, c.hi_s),
            "another seed, another resampling"
        );
    }

    #[test]
    fn comparisons_pair_by_scenario() {
        // A1 is 10 s faster than A2 on every shared scenario; a scenario only A1 ran is left
        // out (it would move the mean by its own, unpaired time).
        let runs: Vec<Paired> = vec![
            (4, 1, "default", Some(1), 100.0),
            (4, 2, "flc", Some(1), 110.0),
            (4, 1, "default", Some(2), 200.0),
            (4, 2, "flc", Some(2), 210.0),
            (4, 1, "default", Some(3), 0.0),
        ];
        let c = comparisons(&runs);
        assert_eq!(c.len(), 1);
        assert_eq!(
            (c[0].first.as_str(), c[0].second.as_str()),
            ("default", "flc")
        );
        assert_eq!(c[0].interval.n, 2);
        assert_eq!(c[0].interval.mean_s, -10.0);
        assert_eq!(c[0].interval.verdict, Verdict::FirstFaster);
    }

    #[test]
    fn statistics() {
        let (m, s) = mean_std(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-12);
        assert!((s - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(percentile(&[1, 2, 3, 4, 5, 6, 7, 8, 9, 10], 50.0), 5.0);
        assert_eq!(percentile(&[1, 2, 3, 4, 5, 6, 7, 8, 9, 10], 99.0), 10.0);
    }
}
