//! Replay: recordings (never the simulator) turned into Rerun archetypes on the timelines
//! `step` (decision index) and `sim_time` (seconds), grouped by scenario and approach
//! (`/n16/s1031337/ga-flc`, the world of a scenario once under `/n16/s1031337/world`), sent
//! as columns (one chunk per entity and timeline set) to a viewer or saved as an .rrd
//! together with a blueprint.

mod blueprint;
mod columns;
mod markdown;
pub use crate::record::motion;
pub mod rrd;
mod scene;
mod series;
mod tree;
mod viewer;

use std::path::{Path, PathBuf};
use std::time::Duration;

use rayon::prelude::*;
use rerun::RecordingStream;

pub use blueprint::layout;
pub use markdown::decision_markdown;
pub use motion::{sample_path, segments, PoseSample, MAX_SAMPLE_SECS};
pub use series::{event_level, limit_ratio, plotted_checks, rule_entity, LOWER_BOUNDS};
pub use tree::{ScenarioGroup, Tree};
pub use viewer::{check_viewer, parse_version, viewer_on_path};

use crate::record::{Recording, RecordingError};
use crate::robot::Segment;

/// Sequence timeline: the decision step (the run's end is `last step + 1`).
pub const STEP: &str = "step";
/// Duration timeline: simulated time in seconds.
pub const SIM_TIME: &str = "sim_time";
/// Application id of every replay.
pub const APPLICATION_ID: &str = "navrec";
/// Version of the Rerun SDK this replay is built with (the viewer must share its minor).
pub const RERUN_VERSION: &str = "0.36.3";
/// How long delivery to a viewer may take before the replay fails (default 10 s).
pub const FLUSH_TIMEOUT: Duration = Duration::from_secs(10);

/// Errors of a replay.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("rerun: {0}")]
    Stream(#[from] rerun::RecordingStreamError),
    #[error("rerun: cannot convert to columns: {0}")]
    Columns(#[from] rerun::SerializationError),
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error("{path}: cannot write the .rrd file: {detail}")]
    Save { path: PathBuf, detail: String },
    #[error("no Rerun viewer ('rerun') on PATH. Install the viewer matching this navrec's Rerun SDK with\n    pip install rerun-sdk=={RERUN_VERSION}\nor write the replay to a file with --save OUT.rrd and open it later with `rerun OUT.rrd`")]
    NoViewer,
    #[error("{path} is Rerun {found}, but this navrec is built with the Rerun SDK {RERUN_VERSION}, and viewer and SDK must share the minor version. Install the matching viewer with\n    pip install rerun-sdk=={RERUN_VERSION}\nor write the replay to a file with --save OUT.rrd")]
    ViewerVersion { path: PathBuf, found: String },
    #[error("{path} does not run as a Rerun viewer (`{path} --version`: {detail}). Install the viewer with\n    pip install rerun-sdk=={RERUN_VERSION}\nor write the replay to a file with --save OUT.rrd")]
    ViewerUnusable { path: PathBuf, detail: String },
    #[error("could not deliver the replay to {target} (waited at most {secs} s): {detail} (is a Rerun {RERUN_VERSION} viewer listening there? start one with `rerun --bind 127.0.0.1`)")]
    Delivery {
        target: String,
        secs: u64,
        detail: String,
    },
    #[error("no recordings to replay")]
    Empty,
}

/// Where a replay goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Spawn a viewer from PATH (bound to 127.0.0.1) and stream to it.
    Spawn,
    /// Stream to a running viewer, e.g. `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
    /// Write an .rrd file.
    Save(PathBuf),
}

/// What a replay sent.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReplayStats {
    /// Recordings (files) replayed.
    pub files: usize,
    /// Distinct scenarios among them (each drawn once).
    pub scenarios: usize,
    /// Distinct approaches among them.
    pub approaches: usize,
    /// Recorded messages read from the MCAP files.
    pub messages: usize,
    /// Rows logged to Rerun (one archetype at one time each, static ones included).
    pub rows: usize,
    /// Roots of the runs, in the order given (e.g. `/n16/s1031337/flc`).
    pub roots: Vec<String>,
}

impl ReplayStats {
    /// One line for the user: `replayed 120 files (20 scenarios x 6 approaches, 6607
    /// messages, 98000 rows) to out.rrd`.
    pub fn summary(&self, to: &str) -> String {
        let plural =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        format!(
            "replayed {} ({}, {}; {} messages, {} rows) to {to}",
            plural(self.files, "file", "files"),
            plural(self.scenarios, "scenario", "scenarios"),
            plural(self.approaches, "approach", "approaches"),
            self.messages,
            self.rows
        )
    }
}

/// One recording being replayed under its root.
pub struct Run<'a> {
    pub rec: &'a Recording,
    /// Entity root, e.g. `/n16/s1031337/flc`.
    pub root: String,
    /// Short name of the run in the scene (the last part of the root, e.g. `flc`).
    pub label: String,
    /// Name of the run in plot legends (the root without its first slash).
    pub series: String,
    /// Position among the replayed recordings (picks its colors).
    pub index: usize,
    pub segments: Vec<Segment>,
    pub samples: Vec<PoseSample>,
}

impl<'a> Run<'a> {
    pub fn new(rec: &'a Recording, root: String, index: usize) -> Self {
        let segments = segments(&rec.states, rec.summary.travel_time_s);
        let samples = sample_path(&segments, MAX_SAMPLE_SECS);
        Self {
            rec,
            label: root.rsplit('/').next().unwrap_or_default().to_string(),
            series: root.trim_start_matches('/').to_string(),
            root,
            index,
            segments,
            samples,
        }
    }

    /// Entity path `root/rest`.
    pub fn ent(&self, rest: &str) -> String {
        format!("{}/{rest}", self.root)
    }

    /// The step of the run's end: one after its last decision.
    pub fn end_step(&self) -> u32 {
        self.rec.decisions.last().map_or(0, |d| d.step + 1)
    }
}

/// Colors per recording.
pub struct Palette;

impl Palette {
    const ROBOT: [u32; 7] = [
        0x1F77B4FF, 0xD62728FF, 0x9467BDFF, 0x17BECFFF, 0x8C564BFF, 0xE377C2FF, 0xFF7F0EFF,
    ];
    const SECOND: [u32; 7] = [
        0xAEC7E8FF, 0xFF9896FF, 0xC5B0D5FF, 0x9EDAE5FF, 0xC49C94FF, 0xF7B6D2FF, 0xFFBB78FF,
    ];
    pub fn robot(i: usize) -> u32 {
        Self::ROBOT[i % Self::ROBOT.len()]
    }
    pub fn second(i: usize) -> u32 {
        Self::SECOND[i % Self::SECOND.len()]
    }
    /// Color of the `i`-th rule series of a run.
    pub fn rule(i: usize) -> u32 {
        const RULES: [u32; 10] = [
            0x1F77B4FF, 0xFF7F0EFF, 0x2CA02CFF, 0xD62728FF, 0x9467BDFF, 0x8C564BFF, 0xE377C2FF,
            0x7F7F7FFF, 0xBCBD22FF, 0x17BECFFF,
        ];
        RULES[i % RULES.len()]
    }
}

/// Roots of the recordings (e.g. `/n16/s1031337/flc`): see [`Tree::of`].
pub fn roots(recs: &[Recording]) -> Vec<String> {
    Tree::of(recs).roots
}

/// Logs every recording into `rec`: the world of each scenario once, each run under its
/// root (no blueprint, no flush).
pub fn log_recordings(
    rec: &RecordingStream,
    recs: &[Recording],
) -> Result<ReplayStats, ReplayError> {
    if recs.is_empty() {
        return Err(ReplayError::Empty);
    }
    // Only our two timelines: no wall-clock `log_time`, no `log_tick`.
    rec.set_log_time_enabled(false);
    rec.set_log_tick_enabled(false);
    let tree = Tree::of(recs);
    let mut stats = ReplayStats {
        files: recs.len(),
        scenarios: tree.scenarios.len(),
        approaches: Tree::approaches(recs),
        messages: recs.iter().map(|r| r.frames.len()).sum(),
        roots: tree.roots.clone(),
        ..Default::default()
    };
    for g in &tree.scenarios {
        let runs: Vec<&Recording> = g.runs.iter().map(|&i| &recs[i]).collect();
        stats.rows += scene::log_world(rec, &g.path, &runs)?;
        let first = runs
            .iter()
            .filter_map(|r| r.decisions.first().map(|d| (d.step, d.t)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let last = runs
            .iter()
            .map(|r| {
                let end = r.decisions.last().map_or(0, |d| d.step + 1);
                (end, r.summary.travel_time_s)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some(first), Some(last)) = (first, last) {
            stats.rows +=
                series::log_limit_line(rec, &blueprint::limit_entity(&g.path), first, last)?;
        }
    }
    // Runs are independent: convert them in parallel (each sends its own chunks; their
    // order in the stream does not matter to the viewer).
    let rows: Vec<usize> = recs
        .par_iter()
        .zip(&tree.roots)
        .enumerate()
        .map(|(i, (r, root))| log_run(rec, &Run::new(r, root.clone(), i)))
        .collect::<Result<_, _>>()?;
    stats.rows += rows.iter().sum::<usize>();
    Ok(stats)
}

fn log_run(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let poses = scene::Poses::of(run);
    let (stepped, timed) = poses.speeds();
    let rows = [
        scene::log_robot(rec, run, &poses)?,
        scene::log_search(rec, run, &poses)?,
        scene::log_events(rec, run)?,
        series::log_speed(rec, run, &poses.stepped, stepped)?,
        series::log_speed(rec, run, &poses.timed, timed)?,
        series::log_decisions(rec, run)?,
        series::log_constraints(rec, run)?,
        series::log_events(rec, run)?,
    ];
    Ok(rows.iter().sum())
}

/// Replays `recs` to `target`: builds the stream with the blueprint, logs everything and
/// waits (at most [`FLUSH_TIMEOUT`] for a viewer) until it is delivered.
pub fn replay(recs: &[Recording], target: &Target) -> Result<ReplayStats, ReplayError> {
    if recs.is_empty() {
        return Err(ReplayError::Empty);
    }
    let tree = Tree::of(recs);
    let name = recording_name(recs);
    let builder = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_name(name)
        .with_blueprint(layout(&tree));
    let (rec, where_to) = match target {
        Target::Save(p) => {
            let rec = builder.save(p).map_err(|e| ReplayError::Save {
                path: p.clone(),
                detail: e.to_string(),
            })?;
            (rec, p.display().to_string())
        }
        Target::Connect(url) => (builder.connect_grpc_opts(url.clone())?, url.clone()),
        Target::Spawn => {
            let exe = check_viewer()?;
            let opts = rerun::SpawnOptions {
                executable_path: Some(exe.display().to_string()),
                extra_args: vec!["--bind".into(), "127.0.0.1".into()],
                ..Default::default()
            };
            let addr = opts.connect_addr();
            (
                builder.spawn_opts(&opts)?,
                format!("the spawned viewer at {addr}"),
            )
        }
    };
    let stats = log_recordings(&rec, recs)?;
    let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
    if let Err(e) = flushed {
        // Dropping a stream whose sink never connected can block; the process ends anyway.
        std::mem::forget(rec);
        return Err(ReplayError::Delivery {
            target: where_to,
            secs: FLUSH_TIMEOUT.as_secs(),
            detail: e.to_string(),
        });
    }
    // A file sink writes its footer when the stream is dropped.
    drop(rec);
    Ok(stats)
}

/// Replays recordings into an .rrd at `path`, written to a temporary file in its folder and
/// renamed once the stream is flushed and closed (never a half-written .rrd).
pub fn save(recs: &[Recording], path: &std::path::Path) -> anyhow::Result<ReplayStats> {
    crate::atomic::write_with(path, |tmp| replay(recs, &Target::Save(tmp.to_path_buf())))
}

/// Reads the recordings at `files` (in parallel) and replays them into the .rrd file `out`:
/// the library entry point of benchmarks.
pub fn replay_files(files: &[PathBuf], out: &Path) -> Result<ReplayStats, ReplayError> {
    let recs = read_all(files)?;
    replay(&recs, &Target::Save(out.to_path_buf()))
}

/// Reads recordings in parallel, in the order given; the first failure (in that order) wins.
pub fn read_all(files: &[PathBuf]) -> Result<Vec<Recording>, ReplayError> {
    let recs: Vec<Result<Recording, RecordingError>> =
        files.par_iter().map(|f| Recording::read(f)).collect();
    Ok(recs.into_iter().collect::<Result<Vec<_>, _>>()?)
}

/// `a.mcap + b.mcap`, or `120 recordings` when there are many.
fn recording_name(recs: &[Recording]) -> String {
    if recs.len() > 4 {
        return format!("{} recordings", recs.len());
    }
    recs.iter()
        .map(|r| {
            r.path
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

#[cfg(test)]
mod tests;
