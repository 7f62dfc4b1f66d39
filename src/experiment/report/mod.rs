//! The report: the paper's Table 2 for our runs, computed only from the recordings in a
//! directory, next to the paper's published numbers, with the most interesting runs. This
//! module is the report's model (its rows and cells); `build` computes it from the
//! recordings, `stats` holds its statistics and `super::render` its renderings (Markdown,
//! CSV, plots), which depend on the model and never the reverse.

mod build;
pub mod mechanism;
pub mod paper;
mod read;
pub mod stats;

use std::path::PathBuf;

use serde::Serialize;

use crate::control::Approach;
use crate::frame::Outcome;
use crate::train::files::TrainingRecording;

pub use build::{all_contacts_view, build, run_row};
pub use paper::{PAPER_A1_FAILURES, PAPER_TABLE2};
pub use read::{read_readable, recordings_in};

/// How a run failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// The time limit passed before G was reached.
    Timeout,
    /// The robot, moving, ran into an obstacle (frontal).
    Collision,
    /// An obstacle hit the robot from behind or while it stood still (the paper neglects
    /// these).
    CollisionFromBehind,
}

impl Failure {
    /// The name in `runs.csv` and `report.json`.
    pub fn name(self) -> &'static str {
        match self {
            Failure::Timeout => "timeout",
            Failure::Collision => "collision",
            Failure::CollisionFromBehind => "collision_from_behind",
        }
    }

    /// The name of an optional failure: empty when the run reached G.
    pub fn name_of(f: Option<Failure>) -> &'static str {
        f.map_or("", Failure::name)
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

fn failure_name<S: serde::Serializer>(f: &Option<Failure>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(Failure::name_of(*f))
}

/// One recording, reduced to what the report needs.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    pub file: String,
    pub approach: Approach,
    pub approach_number: u8,
    pub obstacles: usize,
    pub seed: Option<u64>,
    pub outcome: Outcome,
    pub travel_time_s: f64,
    /// Travel time counting a failure at the time limit (the paper's view).
    pub time_with_failures_s: f64,
    /// How the run failed; none when it reached G (recorded as an empty string).
    #[serde(serialize_with = "failure_name")]
    pub failure: Option<Failure>,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub ignored_contacts: u32,
    pub path_length_m: f64,
    /// The run under the `all` contact policy, derived exactly from a `paper` recording (the
    /// same run cut at its first contact, docs/MODEL.md, Contacts): its outcome and failure kind.
    pub all_outcome: Outcome,
    #[serde(serialize_with = "failure_name")]
    pub all_failure: Option<Failure>,
    pub all_time_with_failures_s: f64,
    /// The collision followed a bounce the avoidance did not foresee.
    pub unforeseen_bounce: bool,
    /// The knowledge base's fitness (learned approaches).
    pub kb_fitness: Option<String>,
    #[serde(skip)]
    pub cpu_ns: Vec<u64>,
}

/// One cell of Table 2.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub obstacles: usize,
    pub approach: Approach,
    pub approach_number: u8,
    pub runs: usize,
    pub reached: usize,
    pub mean_s: Option<f64>,
    pub std_s: Option<f64>,
    pub mean_with_failures_s: f64,
    pub std_with_failures_s: f64,
    pub timeouts: usize,
    pub collisions: usize,
    pub collisions_from_behind: usize,
    pub stalls: u32,
    pub deadlocks: u32,
    pub cpu_median_us: f64,
    pub cpu_p99_us: f64,
    /// The `all` contact view (derived from `paper` recordings): reached, mean with
    /// failures, collisions of any kind.
    pub all_reached: usize,
    pub all_mean_with_failures_s: f64,
    pub all_collisions: usize,
    /// Collisions that followed a bounce the avoidance did not foresee.
    pub unforeseen_bounce_collisions: usize,
    /// The fitness of the knowledge bases (learned approaches).
    pub kb_fitness: Option<String>,
    pub paper_mean_s: Option<f64>,
    pub paper_std_s: Option<f64>,
    /// Our mean counting failures minus the paper's mean.
    pub diff_mean_s: Option<f64>,
}

/// A run worth a look, with the commands that explain and show it.
#[derive(Debug, Clone, Serialize)]
pub struct Interesting {
    pub why: String,
    pub explain: String,
    pub replay: String,
}

/// A recording of the directory that the report leaves out, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    pub file: String,
    pub reason: String,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub dir: PathBuf,
    pub format_version: u32,
    pub time_limit_s: f64,
    pub runs: Vec<RunRow>,
    pub table: Vec<Cell>,
    pub missing: Vec<String>,
    /// Recordings left out: unreadable, or a second copy of a run.
    pub skipped: Vec<Skipped>,
    /// Warnings of the recordings read (`file: problem`).
    pub warnings: Vec<String>,
    pub interesting: Vec<Interesting>,
    /// Paired differences between approaches over the same test scenarios, with 95 %
    /// bootstrap intervals (`experiment::stats`).
    pub comparisons: Vec<stats::Comparison>,
    /// The paper's explanation of Approach 1's slowness, measured: step lengths,
    /// conflicting obstacles per step and consecutive waits (`mechanism`).
    pub mechanism: mechanism::Mechanism,
    /// "Did training help?" on the training scenarios themselves.
    pub training: Vec<TrainingRow>,
    /// The training recordings found for these runs (read once; the plots' training curves
    /// come from them too).
    #[serde(skip)]
    pub trainings: Vec<TrainingRecording>,
}

/// A learned approach on its own training scenarios, next to the manual FLC on the same
/// scenarios, from the training recordings (`*.train.mcap` whose `/train/result` digest is
/// the `kb_digest` of the runs): mean effective training travel times (a failed run counts
/// as the 20-step time plus the failure penalty, 424 s).
#[derive(Debug, Clone, Serialize)]
pub struct TrainingRow {
    pub obstacles: usize,
    pub approach: Approach,
    pub fitness: Option<String>,
    pub kb_id: String,
    pub training_recording: String,
    pub mean_training_time_s: f64,
    pub training_failures: u32,
    /// The manual FLC on the same scenarios and model: the first epoch (nominal widths,
    /// every rule) of the nn-flc training of the same set, if found.
    pub manual_flc_mean_training_time_s: Option<f64>,
    pub manual_flc_training_failures: Option<u32>,
}
