//! Replay: recordings (never the simulator) turned into Rerun archetypes on the timelines
//! `step` (decision index) and `sim_time` (seconds), one root per recording, sent to a
//! viewer or saved as an .rrd together with a blueprint.

mod blueprint;
pub mod path;
mod plots;
pub mod rrd;
mod scene;

use std::path::{Path, PathBuf};
use std::time::Duration;

use rerun::RecordingStream;

pub use blueprint::layout;
pub use path::{sample_path, segments, PoseSample, MAX_SAMPLE_SECS};
pub use plots::{decision_markdown, event_level, rule_entity};

use crate::record::Recording;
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
    #[error("{path}: cannot write the .rrd file: {detail}")]
    Save { path: PathBuf, detail: String },
    #[error("no Rerun viewer ('rerun') on PATH. Install the viewer matching this navrec's Rerun SDK with\n    pip install rerun-sdk=={RERUN_VERSION}\nor write the replay to a file with --save OUT.rrd and open it later with `rerun OUT.rrd`")]
    NoViewer,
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
    /// Recordings replayed.
    pub recordings: usize,
    /// Recorded messages read from the MCAP files.
    pub messages: usize,
    /// Rows logged to Rerun (one archetype at one time each).
    pub rows: usize,
    /// Roots, in order (e.g. `/flc`).
    pub roots: Vec<String>,
}

/// One recording being replayed under its root.
pub struct Run<'a> {
    pub rec: &'a Recording,
    /// Entity root, e.g. `/flc`.
    pub root: String,
    /// Short label of the run in the scene and legends (the root without its slash).
    pub label: String,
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
            label: root.trim_start_matches('/').to_string(),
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
}

/// Colors per recording.
pub struct Palette;

impl Palette {
    const ROBOT: [u32; 6] = [
        0x1F77B4FF, 0xD62728FF, 0x9467BDFF, 0x17BECFFF, 0x8C564BFF, 0xE377C2FF,
    ];
    const SECOND: [u32; 6] = [
        0xAEC7E8FF, 0xFF9896FF, 0xC5B0D5FF, 0x9EDAE5FF, 0xC49C94FF, 0xF7B6D2FF,
    ];
    pub fn robot(i: usize) -> u32 {
        Self::ROBOT[i % Self::ROBOT.len()]
    }
    pub fn second(i: usize) -> u32 {
        Self::SECOND[i % Self::SECOND.len()]
    }
}

pub(crate) fn at_step(rec: &RecordingStream, step: u32, t: f64) {
    rec.set_time_sequence(STEP, i64::from(step));
    rec.set_duration_secs(SIM_TIME, t);
}

pub(crate) fn at_sim_time(rec: &RecordingStream, t: f64) {
    rec.disable_timeline(STEP);
    rec.set_duration_secs(SIM_TIME, t);
}

fn entity_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Roots of the recordings: `/<approach>` when the approaches differ, else the file stems
/// (numbered when those repeat too).
pub fn roots(recs: &[Recording]) -> Vec<String> {
    let distinct = |names: &[String]| {
        let set: std::collections::BTreeSet<&String> = names.iter().collect();
        set.len() == names.len()
    };
    let approaches: Vec<String> = recs
        .iter()
        .map(|r| entity_name(&r.config.approach))
        .collect();
    let names = if distinct(&approaches) {
        approaches
    } else {
        let stems: Vec<String> = recs
            .iter()
            .map(|r| {
                entity_name(
                    &r.path
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| "recording".into()),
                )
            })
            .collect();
        if distinct(&stems) {
            stems
        } else {
            stems
                .iter()
                .enumerate()
                .map(|(i, s)| format!("{s}_{}", i + 1))
                .collect()
        }
    };
    names.into_iter().map(|n| format!("/{n}")).collect()
}

/// Logs every recording under its root into `rec` (no blueprint, no flush).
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
    let roots = roots(recs);
    let mut stats = ReplayStats {
        recordings: recs.len(),
        roots: roots.clone(),
        ..Default::default()
    };
    for (i, (r, root)) in recs.iter().zip(&roots).enumerate() {
        let run = Run::new(r, root.clone(), i);
        stats.messages += r.frames.len();
        stats.rows += log_run(rec, &run)?;
    }
    rec.reset_time();
    Ok(stats)
}

fn log_run(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let r = run.rec;
    let mut rows = scene::log_static(rec, run)? + plots::log_styles(rec, run)?;
    for o in &r.obstacles {
        let d = r.decisions.iter().find(|d| d.step == o.step);
        rows += scene::log_obstacles(rec, run, o, d)?;
    }
    for d in &r.decisions {
        let c = r.constraints.iter().find(|c| c.step == d.step);
        rows += scene::log_decision(rec, run, d)?;
        rows += plots::log_decision(rec, run, d, c)?;
    }
    for c in &r.constraints {
        rows += plots::log_constraints(rec, run, c)?;
    }
    rows += plots::log_events(rec, run, &r.events)?;
    rows += scene::log_event_markers(rec, run, &r.events)?;
    rows += scene::log_motion(rec, run)?;
    Ok(rows)
}

/// The `rerun` viewer executable on PATH, if any.
pub fn viewer_on_path() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(format!("rerun{}", std::env::consts::EXE_SUFFIX)))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata()
            .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
            .unwrap_or(false)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// Replays `recs` to `target`: builds the stream with the blueprint, logs everything and
/// waits (at most [`FLUSH_TIMEOUT`] for a viewer) until it is delivered.
pub fn replay(recs: &[Recording], target: &Target) -> Result<ReplayStats, ReplayError> {
    if recs.is_empty() {
        return Err(ReplayError::Empty);
    }
    let roots = roots(recs);
    let name = recs
        .iter()
        .map(|r| {
            r.path
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect::<Vec<_>>()
        .join(" + ");
    let builder = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_name(name)
        .with_blueprint(layout(&roots));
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
            if viewer_on_path().is_none() {
                return Err(ReplayError::NoViewer);
            }
            let opts = rerun::SpawnOptions {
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

#[cfg(test)]
mod tests;
