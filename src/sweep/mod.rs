//! Parameter studies (`navrec sweep`, docs/SWEEP.md): a sweep file's points, each identified
//! by a hash of its canonical options and run into its own folder `DIR/points/<id>/`, on all
//! local cores or as the tasks of Slurm job arrays (or any engine that hands out an integer
//! index), with atomic `done` and `failed` markers, a manifest `DIR/sweep.json` mapping
//! points, tasks and arrays to each other, and one merged report.
//!
//! The sweep knows nothing of the jobs' command lines: a [`JobSyntax`] (the CLI's) lists a
//! job's options, parses a point's options once into the library's own job type
//! ([`PointJob`]: an [`experiment::Spec`](crate::experiment::Spec) or the
//! [`TrainOptions`](crate::train::TrainOptions) of a training) and writes the command that
//! reproduces a point; the sweep runs the typed jobs itself.

pub mod file;
mod folder;
mod job;
mod lock;
mod plan;
pub mod report;
mod run;
pub mod slurm;

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub use folder::{
    point_dir, point_index, read_manifest, state, status, task_points, write_manifest, DoneMarker,
    FailedMarker, FailedPoint, PointState, Status,
};
pub use job::{indexed, jobs_of, PointJob, Work, TRAINED_KB};
pub use plan::{axes_text, plan, plan_file, point_id, points, spec_hash, Planned};
pub use run::{process_cpu_s, remove_run_recordings, run_point, run_points, PointRun, Ran};

/// The manifest's file name in a sweep folder.
pub const MANIFEST: &str = "sweep.json";
/// The `format` of a manifest.
pub const MANIFEST_FORMAT: &str = "navrec-sweep";
/// Version of the manifest format.
pub const MANIFEST_VERSION: u32 = 1;
/// A point's marker of success.
pub const DONE: &str = "done";
/// A point's marker of failure (its error).
pub const FAILED: &str = "failed";

/// What each point of a sweep runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Job {
    /// `navrec experiment`: knowledge bases trained or loaded, the runs, the report.
    Experiment,
    /// `navrec train`: one knowledge base.
    Train,
}

impl Job {
    /// The subcommand's name.
    pub fn name(self) -> &'static str {
        match self {
            Job::Experiment => "experiment",
            Job::Train => "train",
        }
    }
}

/// One option's value: text as on the command line, or a flag.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OptValue {
    Flag(bool),
    Text(String),
}

impl std::fmt::Display for OptValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OptValue::Flag(b) => write!(f, "{b}"),
            OptValue::Text(t) => f.write_str(t),
        }
    }
}

/// An axis: one key of `[axes]`, or the keys of a `[zip.NAME]` table whose values go
/// together (`values[i]` holds one value per key).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub name: String,
    pub keys: Vec<String>,
    pub values: Vec<Vec<OptValue>>,
}

impl Axis {
    /// The label of value `i` (`0.5,1.25` or, for a zip, `k1=v1 k2=v2`).
    pub fn label(&self, i: usize) -> String {
        if self.keys.len() == 1 {
            return self.values[i][0].to_string();
        }
        self.keys
            .iter()
            .zip(&self.values[i])
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// A parsed sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    pub name: Option<String>,
    pub job: Job,
    pub base: BTreeMap<String, OptValue>,
    pub axes: Vec<Axis>,
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Hash of the job and its canonical options ([`point_id`]).
    pub id: String,
    /// Every option (base and axes), by option name.
    pub options: BTreeMap<String, OptValue>,
    /// The point's value of each axis, by axis name (its label).
    pub axes: BTreeMap<String, String>,
}

/// An array of Slurm tasks: task `offset + i` is array index `i`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArrayBlock {
    pub offset: usize,
    pub tasks: usize,
}

/// The manifest `DIR/sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    pub version: u32,
    /// Hash of the sweep's content (job, base, axes): a folder of another sweep is refused.
    pub hash: String,
    pub navrec_version: String,
    pub spec: SweepSpec,
    pub points: Vec<Point>,
    /// The points of each task (indices into `points`); a task is what one array index runs.
    pub tasks: Vec<Vec<usize>>,
    /// The arrays the tasks are submitted as (each numbered from 0, at most MaxArraySize).
    pub arrays: Vec<ArrayBlock>,
}

/// What is wrong with a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("line {line}: {message}")]
    File { line: usize, message: String },
    #[error("point {id} ({axes}): {message}")]
    Point {
        id: String,
        axes: String,
        message: String,
    },
    #[error("two points have the same options ({axes}): each point must differ")]
    Duplicate { axes: String },
    #[error("{0}")]
    Folder(String),
}

/// The text of a sweep's jobs: the options a sweep file may give each job, a point's options
/// parsed into its typed job, and the command a person would type to run a point (the CLI's
/// knowledge of the command lines).
pub trait JobSyntax: Sync {
    /// The long option names of `job` (the keys a sweep file may use).
    fn options(&self, job: Job) -> Vec<String>;
    /// The names the sweep gives values itself (the output, progress, threads), which a sweep
    /// file may not set.
    fn reserved(&self, job: Job) -> Vec<String>;
    /// Parses the options of a point into its job, with every check that needs no run.
    fn parse(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<PointJob>;
    /// The command line that reproduces a point's job outside the sweep.
    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String;
}

#[cfg(test)]
mod tests;
