//! The paper's experiment (section 4): all six approaches, and Approach 7 (not in the paper), on the same test scenarios for
//! each N, one recording per run, then a report computed only from the recordings.

pub mod output;
pub mod plots;
pub mod report;
pub mod stats;
pub mod training;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::control::Approach;
use crate::params::{ModelParams, RobotParams};
use crate::record::McapSink;
use crate::sim::RunSetup;
use crate::train::template::ApproachTemplate;
use crate::world::{checked_test_seed, ObstacleTrajectory, Scenario};

/// File name of the experiment manifest in the output directory.
pub const MANIFEST: &str = "experiment.json";

/// What an experiment is asked to do.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    pub navrec_version: String,
    pub obstacles: Vec<usize>,
    pub test_scenarios: u64,
    /// Offset of the test seeds: scenario i uses `test_seed(seed + i)`.
    pub seed: u64,
    pub approaches: Vec<Approach>,
    pub model: ModelParams,
    pub runs: Vec<PlannedRun>,
}

/// One planned recording.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PlannedRun {
    pub file: String,
    pub approach: Approach,
    pub obstacles: usize,
    pub seed: u64,
}

impl Plan {
    /// The runs of an experiment, in a fixed order. Fails (rather than wrap into the
    /// training seeds) when `seed + i` overflows.
    pub fn new(
        obstacles: Vec<usize>,
        test_scenarios: u64,
        seed: u64,
        approaches: Vec<Approach>,
        model: ModelParams,
    ) -> anyhow::Result<Self> {
        let mut runs = Vec::new();
        for &n in &obstacles {
            for i in 0..test_scenarios {
                let s = checked_test_seed(seed, i).ok_or_else(|| {
                    anyhow::anyhow!(
                        "seed {seed} with {test_scenarios} test scenarios overflows the test seeds (1000000 + seed + i must fit in 64 bits); use a smaller --seed"
                    )
                })?;
                for &a in &approaches {
                    runs.push(PlannedRun {
                        file: run_file_name(a, n, s),
                        approach: a,
                        obstacles: n,
                        seed: s,
                    });
                }
            }
        }
        Ok(Self {
            navrec_version: env!("CARGO_PKG_VERSION").into(),
            obstacles,
            test_scenarios,
            seed,
            approaches,
            model,
            runs,
        })
    }
}

/// `A4 ga-flc`; Approach 7 marked as not in the paper.
pub(crate) fn approach_label(num: u8, name: &str) -> String {
    if Approach::parse(name).is_some_and(|a| !a.in_paper()) {
        format!("A{num} {name} (not in the paper)")
    } else {
        format!("A{num} {name}")
    }
}

/// `<approach>-n<N>-s<seed>.mcap`, like `navrec record`'s default.
pub fn run_file_name(a: Approach, n: usize, seed: u64) -> String {
    format!("{}-n{n}-s{seed}.mcap", a.name())
}

/// What a setup's obstacle trajectory depends on ([`RunSetup::trajectory`]'s inputs).
fn trajectory_key(s: &RunSetup) -> (Scenario, [u64; 3]) {
    let (field, substep, horizon) = s.trajectory_params();
    (
        s.scenario.clone(),
        [field, substep, horizon].map(f64::to_bits),
    )
}

/// Result of running a plan.
#[derive(Debug, Clone)]
pub struct Executed {
    pub written: Vec<PathBuf>,
    pub interrupted: bool,
}

/// Runs every planned recording into `dir` in parallel (each file is written atomically),
/// calling `progress` after each run. Stops early (keeping what was written) when `stop`
/// becomes true. Knowledge bases come from `templates` (one per approach and N).
pub fn execute(
    plan: &Plan,
    dir: &Path,
    templates: &[(Approach, usize, ApproachTemplate)],
    stop: &AtomicBool,
    progress: &(dyn Fn(&PlannedRun) + Sync),
) -> anyhow::Result<Executed> {
    let robot = RobotParams::default();
    crate::atomic::write(
        &dir.join(MANIFEST),
        (serde_json::to_string_pretty(plan)? + "\n").as_bytes(),
    )?;
    // The runs of one scenario (consecutive in the plan) share its obstacle trajectory: it
    // depends on the scenario and the model only, and computing it was a fifth of the time.
    let mut groups: Vec<&[PlannedRun]> = Vec::new();
    let mut rest = plan.runs.as_slice();
    while let Some(first) = rest.first() {
        let len = rest
            .iter()
            .take_while(|r| r.obstacles == first.obstacles && r.seed == first.seed)
            .count();
        let (group, tail) = rest.split_at(len);
        groups.push(group);
        rest = tail;
    }
    let results: Vec<anyhow::Result<Option<PathBuf>>> = groups
        .par_iter()
        .flat_map_iter(|group| {
            let mut shared: Option<((Scenario, [u64; 3]), ObstacleTrajectory)> = None;
            group
                .iter()
                .map(|r| {
                    if stop.load(Ordering::Relaxed) {
                        return Ok(None);
                    }
                    let t = templates
                        .iter()
                        .find(|(a, n, _)| *a == r.approach && *n == r.obstacles)
                        .map(|x| &x.2)
                        .ok_or_else(|| {
                            anyhow::anyhow!(
                                "no controller for {} at N = {}",
                                r.approach,
                                r.obstacles
                            )
                        })?;
                    let sc = Scenario::generate(r.obstacles, r.seed, &plan.model)?;
                    let setup = t.setup(sc, &robot, &plan.model);
                    let key = trajectory_key(&setup);
                    if !shared.as_ref().is_some_and(|(k, _)| *k == key) {
                        shared = Some((key, setup.trajectory()));
                    }
                    let traj = shared.as_ref().map(|(_, traj)| traj);
                    let path = dir.join(&r.file);
                    let mut sink = McapSink::create(&path)?;
                    crate::sim::run(&setup, traj, &mut sink, crate::sim::RunMode::Recorded)?;
                    sink.finish()?;
                    progress(r);
                    Ok(Some(path))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let mut written = Vec::new();
    for r in results {
        if let Some(p) = r? {
            written.push(p);
        }
    }
    Ok(Executed {
        interrupted: written.len() < plan.runs.len(),
        written,
    })
}
