//! The paper's own explanation of Approach 1's slowness, measured (section 5: "since the
//! robot moves with the maximum possible acceleration, it will reach its hypothetical
//! boundary in every time step ... the robot might have to face a number of critical
//! obstacles in a particular time step ... may not be able to find collision-free path in a
//! number of consecutive time steps and will be stopped at that position"): per run and per
//! approach and N, the planned step length, how many obstacles' predicted paths conflict with
//! the planned step, the share of steps with a conflict by step length, the waits and the
//! longest run of consecutive waits, and paired intervals of the waits between approaches.

use std::collections::BTreeMap;

use serde::Serialize;

use super::stats::{interval_seed, paired_bootstrap, Interval, RESAMPLES};
use crate::control::Approach;
use crate::frame::StepKind;
use crate::record::Recording;

/// Upper edges of the step-length bins, m (the last bin is open): a step at a_max from
/// cruise covers 3.2 m.
pub const LENGTH_BINS_M: [f64; 3] = [1.0, 2.0, 3.0];

/// The pairs compared on their waits (first minus second, by approach number): the default
/// behaviour against the manual FLC and the potential field.
pub const WAIT_PAIRS: [(u8, u8); 2] = [(1, 2), (1, 6)];

/// One run's share of the mechanism.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMechanism {
    pub obstacles: usize,
    pub approach: Approach,
    pub approach_number: u8,
    pub seed: Option<u64>,
    /// Decisions (time steps) of the run.
    pub decisions: usize,
    /// Steps the robot stood still (stalls of either kind).
    pub waits: u32,
    /// The longest run of consecutive waits, steps.
    pub longest_wait_run: u32,
    /// Decisions whose planned step was recorded (recordings before that field: none).
    pub planned_recorded: usize,
    /// Sum over those decisions of the planned step's length, m, and of the number of
    /// obstacles in conflict with it.
    pub planned_length_sum_m: f64,
    pub planned_conflicts_sum: usize,
    /// Per step-length bin: (decisions, decisions with at least one conflict).
    pub by_length: [(usize, usize); 4],
}

/// The bin of a planned step length.
pub fn length_bin(length_m: f64) -> usize {
    LENGTH_BINS_M
        .iter()
        .position(|&edge| length_m < edge)
        .unwrap_or(LENGTH_BINS_M.len())
}

/// The longest run of `true` in `waits`.
pub fn longest_run(waits: impl IntoIterator<Item = bool>) -> u32 {
    let (mut best, mut cur) = (0, 0);
    for w in waits {
        cur = if w { cur + 1 } else { 0 };
        best = best.max(cur);
    }
    best
}

/// Whether a decision's step is a wait.
fn is_wait(kind: StepKind) -> bool {
    matches!(
        kind,
        StepKind::StallNoFreeDirection | StepKind::StallInfeasible
    )
}

/// One recording's mechanism.
pub fn run_mechanism(r: &Recording) -> RunMechanism {
    let mut m = RunMechanism {
        obstacles: r.config.obstacles,
        approach: r.approach,
        approach_number: r.approach.number(),
        seed: r.config.seed,
        decisions: r.decisions.len(),
        waits: r.decisions.iter().filter(|d| is_wait(d.kind)).count() as u32,
        longest_wait_run: longest_run(r.decisions.iter().map(|d| is_wait(d.kind))),
        planned_recorded: 0,
        planned_length_sum_m: 0.0,
        planned_conflicts_sum: 0,
        by_length: [(0, 0); 4],
    };
    for p in r
        .decisions
        .iter()
        .filter_map(|d| d.avoidance.planned.as_ref())
    {
        m.planned_recorded += 1;
        m.planned_length_sum_m += p.length_m;
        m.planned_conflicts_sum += p.conflicts.len();
        let bin = &mut m.by_length[length_bin(p.length_m)];
        bin.0 += 1;
        bin.1 += usize::from(!p.conflicts.is_empty());
    }
    m
}

/// One step-length bin of a cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LengthBin {
    /// The bin's edges, m (`to_m` None: open).
    pub from_m: f64,
    pub to_m: Option<f64>,
    pub decisions: usize,
    /// Share of those decisions whose planned step conflicts with at least one obstacle
    /// (None without decisions).
    pub conflict_share: Option<f64>,
}

/// The mechanism of one approach at one N.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MechanismCell {
    pub obstacles: usize,
    pub approach: Approach,
    pub approach_number: u8,
    pub runs: usize,
    /// Mean planned step length, m, and mean number of obstacles in conflict with the
    /// planned step, per decision (None when no planned step was recorded).
    pub mean_planned_length_m: Option<f64>,
    pub mean_planned_conflicts: Option<f64>,
    pub by_length: Vec<LengthBin>,
    pub mean_waits: f64,
    pub mean_longest_wait_run: f64,
    pub max_longest_wait_run: u32,
    /// Runs with three or more consecutive waits (the paper's stories have 5 to 11).
    pub runs_with_3_consecutive_waits: usize,
}

/// The per-run metrics compared between approaches, by name: waits, the longest run of
/// consecutive waits (steps), the mean planned step length (m) and the mean number of
/// obstacles in conflict with the planned step (None for a run without planned steps).
pub const METRICS: [&str; 4] = ["waits", "longest_wait_run", "step_m", "conflicts_per_step"];

impl RunMechanism {
    /// The value of metric `k` of [`METRICS`].
    pub fn metric(&self, k: usize) -> Option<f64> {
        let per_decision =
            |sum: f64| (self.planned_recorded > 0).then(|| sum / self.planned_recorded as f64);
        match k {
            0 => Some(f64::from(self.waits)),
            1 => Some(f64::from(self.longest_wait_run)),
            2 => per_decision(self.planned_length_sum_m),
            _ => per_decision(self.planned_conflicts_sum as f64),
        }
    }
}

/// A paired interval of a per-run metric between two approaches at one N.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaitComparison {
    pub obstacles: usize,
    pub first_number: u8,
    pub second_number: u8,
    /// One of [`METRICS`].
    pub metric: &'static str,
    /// The interval of first minus second, in the metric's unit (its `_s` fields are in
    /// steps, m or obstacles here).
    pub interval: Interval,
}

/// The whole mechanism section of a report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mechanism {
    pub cells: Vec<MechanismCell>,
    pub comparisons: Vec<WaitComparison>,
}

/// The cells (per N and approach, in that order) and the paired wait comparisons.
pub fn mechanism(runs: &[RunMechanism]) -> Mechanism {
    let mut groups: BTreeMap<(usize, u8), Vec<&RunMechanism>> = BTreeMap::new();
    for r in runs {
        groups
            .entry((r.obstacles, r.approach_number))
            .or_default()
            .push(r);
    }
    let cells = groups.values().map(|rows| cell(rows)).collect();
    let mut comparisons = Vec::new();
    let ns: std::collections::BTreeSet<usize> = runs.iter().map(|r| r.obstacles).collect();
    for n in ns {
        for (k, &(a, b)) in WAIT_PAIRS.iter().enumerate() {
            for (j, metric) in METRICS.into_iter().enumerate() {
                let of = |num: u8| -> BTreeMap<u64, f64> {
                    runs.iter()
                        .filter(|r| r.obstacles == n && r.approach_number == num)
                        .filter_map(|r| Some((r.seed?, r.metric(j)?)))
                        .collect()
                };
                let (ra, rb) = (of(a), of(b));
                let diffs: Vec<f64> = ra
                    .iter()
                    .filter_map(|(s, x)| rb.get(s).map(|y| x - y))
                    .collect();
                let pair = (k * METRICS.len() + j) as u64;
                let seed = interval_seed(n, pair + 64);
                if let Some(interval) = paired_bootstrap(&diffs, RESAMPLES, seed) {
                    comparisons.push(WaitComparison {
                        obstacles: n,
                        first_number: a,
                        second_number: b,
                        metric,
                        interval,
                    });
                }
            }
        }
    }
    Mechanism { cells, comparisons }
}

fn cell(rows: &[&RunMechanism]) -> MechanismCell {
    let recorded: usize = rows.iter().map(|r| r.planned_recorded).sum();
    let per_decision = |sum: f64| (recorded > 0).then(|| sum / recorded as f64);
    let mut bins = [(0usize, 0usize); 4];
    for r in rows {
        for (b, (d, c)) in bins.iter_mut().zip(r.by_length) {
            b.0 += d;
            b.1 += c;
        }
    }
    let by_length = bins
        .iter()
        .enumerate()
        .map(|(i, &(d, c))| LengthBin {
            from_m: if i == 0 { 0.0 } else { LENGTH_BINS_M[i - 1] },
            to_m: LENGTH_BINS_M.get(i).copied(),
            decisions: d,
            conflict_share: (d > 0).then(|| c as f64 / d as f64),
        })
        .collect();
    let n = rows.len() as f64;
    MechanismCell {
        obstacles: rows[0].obstacles,
        approach: rows[0].approach,
        approach_number: rows[0].approach_number,
        runs: rows.len(),
        mean_planned_length_m: per_decision(rows.iter().map(|r| r.planned_length_sum_m).sum()),
        mean_planned_conflicts: per_decision(
            rows.iter().map(|r| r.planned_conflicts_sum).sum::<usize>() as f64,
        ),
        by_length,
        mean_waits: rows.iter().map(|r| f64::from(r.waits)).sum::<f64>() / n,
        mean_longest_wait_run: rows
            .iter()
            .map(|r| f64::from(r.longest_wait_run))
            .sum::<f64>()
            / n,
        max_longest_wait_run: rows.iter().map(|r| r.longest_wait_run).max().unwrap_or(0),
        runs_with_3_consecutive_waits: rows.iter().filter(|r| r.longest_wait_run >= 3).count(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_run_of_waits() {
        assert_eq!(longest_run([]), 0);
        assert_eq!(longest_run([false, false]), 0);
        assert_eq!(
            longest_run([true, false, true, true, true, false, true, true]),
            3
        );
        assert_eq!(longest_run([true; 11]), 11);
    }

    #[test]
    fn step_lengths_fall_in_their_bins() {
        assert_eq!(length_bin(0.0), 0);
        assert_eq!(length_bin(0.999), 0);
        assert_eq!(length_bin(1.0), 1);
        assert_eq!(length_bin(2.5), 2);
        assert_eq!(length_bin(3.0), 3);
        assert_eq!(length_bin(3.2), 3);
    }

    fn run(num: u8, seed: u64, waits: u32, longest: u32) -> RunMechanism {
        RunMechanism {
            obstacles: 8,
            approach: if num == 1 {
                Approach::Default
            } else {
                Approach::Flc
            },
            approach_number: num,
            seed: Some(seed),
            decisions: 10,
            waits,
            longest_wait_run: longest,
            planned_recorded: 10,
            planned_length_sum_m: 25.0,
            planned_conflicts_sum: 4,
            by_length: [(1, 1), (2, 0), (3, 1), (4, 2)],
        }
    }

    #[test]
    fn cells_and_paired_waits() {
        let runs: Vec<RunMechanism> = (0..10)
            .flat_map(|s| [run(1, s, 4, 3), run(2, s, 1, 1)])
            .collect();
        let m = mechanism(&runs);
        assert_eq!(m.cells.len(), 2);
        let a1 = &m.cells[0];
        assert_eq!(a1.approach_number, 1);
        assert_eq!(a1.mean_waits, 4.0);
        assert_eq!(a1.mean_longest_wait_run, 3.0);
        assert_eq!(a1.runs_with_3_consecutive_waits, 10);
        assert_eq!(a1.mean_planned_length_m, Some(2.5));
        assert_eq!(a1.mean_planned_conflicts, Some(0.4));
        let shares: Vec<Option<f64>> = a1.by_length.iter().map(|b| b.conflict_share).collect();
        assert_eq!(
            shares,
            vec![Some(1.0), Some(0.0), Some(1.0 / 3.0), Some(0.5)]
        );
        // A1 waits 3 more every run: the interval is that constant, above 0.
        let w = &m.comparisons[0];
        assert_eq!((w.first_number, w.second_number, w.metric), (1, 2, "waits"));
        assert_eq!((w.interval.lo_s, w.interval.hi_s), (3.0, 3.0));
        let l = &m.comparisons[1];
        assert_eq!(l.metric, "longest_wait_run");
        assert_eq!(l.interval.mean_s, 2.0);
        // Equal step lengths and conflicts: a zero difference.
        assert_eq!(m.comparisons[2].metric, "step_m");
        assert_eq!(m.comparisons[2].interval.mean_s, 0.0);
        assert_eq!(m.comparisons[3].metric, "conflicts_per_step");
        // No A6 runs: no A1 - A6 comparison.
        assert_eq!(m.comparisons.len(), 4);
    }
}
