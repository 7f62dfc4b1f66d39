//! The plan of an experiment: every recording it makes, in a fixed order (written into the
//! output folder as its manifest, [`super::MANIFEST`]).

use serde::{Deserialize, Serialize};

use crate::control::Approach;
use crate::params::ModelParams;
use crate::world::checked_test_seed;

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

/// `<approach>-n<N>-s<seed>.mcap`, like `navrec record`'s default.
pub fn run_file_name(a: Approach, n: usize, seed: u64) -> String {
    format!("{}-n{n}-s{seed}.mcap", a.name())
}
