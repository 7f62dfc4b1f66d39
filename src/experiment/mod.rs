//! The paper's experiment (section 4): all six approaches, and Approach 7 (not in the paper),
//! on the same test scenarios for each N, one recording per run, then a report computed only
//! from the recordings.
//!
//! An experiment runs in named stages with typed hand-offs, as a run does in `sim::stages`:
//!
//! 1. [`prepare`]: the [`Spec`] checked and the output folder made ready -> [`Prepared`];
//! 2. [`knowledge`]: the learned approaches' knowledge bases trained or loaded, and every
//!    approach's controller built -> [`Controllers`];
//! 3. [`execute`]: every planned run recorded, in parallel -> [`Recorded`];
//! 4. [`report`]: the report computed from the recordings in the folder -> [`Report`];
//! 5. [`render`]: the report written as Markdown, JSON, CSV and plots.
//!
//! [`run`] chains them; `navrec report` runs the last two on a folder ([`write_report`]).

pub mod execute;
pub mod knowledge;
pub mod plan;
pub mod prepare;
pub mod render;
pub mod report;

pub use execute::{execute, Recorded};
pub use knowledge::Controllers;
pub use plan::{run_file_name, Plan, PlannedRun};
pub use prepare::{prepare, Existing, Prepared, SpecError};
pub use report::{stats, Report};

use crate::interrupt::Stop;
use std::path::{Path, PathBuf};

use crate::control::Approach;
use crate::params::ModelParams;
use crate::train::FitnessKind;
use crate::train::Search;

/// File name of the experiment manifest in the output directory.
pub const MANIFEST: &str = "experiment.json";

/// What an experiment is asked to do.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The cases N.
    pub obstacles: Vec<usize>,
    /// Test scenarios per case.
    pub test: u64,
    /// Offset of the test seeds: scenario i uses `test_seed(seed + i)`.
    pub seed: u64,
    pub approaches: Vec<Approach>,
    pub model: ModelParams,
    /// Where the learned approaches' knowledge bases come from.
    pub knowledge: Knowledge,
    /// The output folder.
    pub out: PathBuf,
    /// What to do when the output folder is not empty.
    pub existing: Existing,
}

/// Where the learned approaches' knowledge bases come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Knowledge {
    /// The shipped ones (`recordings/kb/`).
    Shipped,
    /// `<approach>-n<N>.json` in a folder.
    Dir(PathBuf),
    /// Trained for this experiment into the output folder.
    Retrain(Retrain),
}

/// How the learned approaches are retrained: the paper's budgets, with these changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Retrain {
    /// Training scenarios per case.
    pub scenarios: u64,
    /// Seed of the trainings.
    pub seed: u64,
    /// Fitness of the GA-tuned approaches.
    pub fitness: FitnessKind,
    /// Eq. 20's early-end penalty.
    pub early_end_penalty: f64,
    pub search: Search,
}

impl Retrain {
    /// The trainings' seed when none is given: the test seeds' offset + 1 (so that the
    /// trainings and the test scenarios never share a stream).
    pub fn default_seed(test_seed: u64) -> anyhow::Result<u64> {
        test_seed.checked_add(1).ok_or_else(|| {
            anyhow::anyhow!("seed {test_seed} is too large (the training seed is seed + 1)")
        })
    }
}

/// What an experiment tells whoever runs it, as it goes. Every method has a default that
/// does nothing, so a caller implements only what it shows.
pub trait Observer: Sync {
    /// A training starts (`--retrain`).
    fn training(&self, _approach: Approach, _n: usize, _scenarios: u64) {}
    /// Something the user should know (a knowledge base trained under other options).
    fn warning(&self, _message: &str) {}
    /// The runs start: `runs` are planned.
    fn recording(&self, _runs: usize) {}
    /// A run was recorded.
    fn recorded(&self, _run: &PlannedRun) {}
}

/// An observer that shows nothing.
pub struct Silent;

impl Observer for Silent {}

/// What an experiment did.
pub struct Finished {
    pub plan: Plan,
    pub recorded: Recorded,
    pub report: Report,
    /// Seconds spent recording the runs.
    pub recording_s: f64,
}

/// Runs an experiment through its stages. `stop` ends it cleanly: during a training
/// (`Knowledge::Retrain`) with an [`crate::interrupt::Interrupted`] error before any run is
/// recorded with the cut-short knowledge base, during the runs after the runs in progress
/// (`recorded.interrupted`); the report covers what was recorded.
pub fn run(spec: &Spec, observer: &dyn Observer, stop: &Stop) -> anyhow::Result<Finished> {
    let prepared = prepare(spec)?;
    // One scope for the whole experiment: a Ctrl-C during a training also stops the runs.
    let _scope = stop.scope();
    let controllers = knowledge::build(&prepared, observer, stop)?;
    observer.recording(prepared.plan.runs.len());
    let started = std::time::Instant::now();
    let recorded = execute(&prepared.plan, &spec.out, &controllers, stop, &|r| {
        observer.recorded(r)
    })?;
    let recording_s = started.elapsed().as_secs_f64();
    let report = write_report(&spec.out)?;
    Ok(Finished {
        plan: prepared.plan,
        recorded,
        report,
        recording_s,
    })
}

/// The report and render stages: computes the report from the recordings in `dir` and
/// writes `report.md`, `report.json`, `table2.csv`, `runs.csv` and the plots into it.
pub fn write_report(dir: &Path) -> anyhow::Result<Report> {
    let (report, recs) = report::build(dir)?;
    render::write(dir, &report, &recs)?;
    Ok(report)
}
