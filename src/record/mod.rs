//! MCAP recordings: the pinned writer (chunked, indexed, zstd, JSON messages with JSON
//! Schemas), written to a temporary file and renamed into place, with the Foxglove view of
//! every run next to navrec's topics, and the reader that turns a recording back into typed,
//! checked messages with clear errors for foreign or broken files.

pub mod foxglove;
pub mod motion;
mod reader;
pub mod recover;
pub mod scan;
pub mod validate;
mod writer;

pub use reader::{mcap_messages_of, read_mcap_messages, RawMcap, RawMessage, Recording};
pub use validate::Problem;
pub use writer::{without_descriptions, McapSink, McapWriter, TopicSpec};

use std::path::PathBuf;

/// MCAP profile string of every navrec file.
pub const PROFILE: &str = "navrec";

/// The MCAP log time of simulated time `t_secs`: ns from the start of the run.
pub fn log_time_ns(t_secs: f64) -> u64 {
    (t_secs.max(0.0) * 1e9).round() as u64
}

/// Errors of reading or writing recordings.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap { path: PathBuf },
    #[error("{path}: truncated or unfinished MCAP file ({detail}); the recording was cut off before it was closed")]
    Truncated { path: PathBuf, detail: String },
    #[error("{path}: corrupt MCAP file: {detail}")]
    Corrupt { path: PathBuf, detail: String },
    #[error("{path}: MCAP file from another program (profile '{profile}', library '{library}'), not a navrec {kind} recording")]
    Foreign {
        path: PathBuf,
        profile: String,
        library: String,
        kind: &'static str,
    },
    #[error("{path}: recording format version {found} is newer than this navrec supports ({supported}); upgrade navrec")]
    NewerFormat {
        path: PathBuf,
        found: u32,
        supported: u32,
    },
    #[error("{path}: {topic} message {index} does not parse: {detail}")]
    BadMessage {
        path: PathBuf,
        topic: String,
        /// Index among the messages of the topic (0-based).
        index: usize,
        detail: String,
    },
    #[error("{path}: {problem}")]
    Invalid { path: PathBuf, problem: Problem },
    #[error("{path}: recording has no {topic} message")]
    MissingTopic { path: PathBuf, topic: String },
    #[error("MCAP writer: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("JSON encoding: {0}")]
    Json(#[from] serde_json::Error),
    #[error("unknown topic {0} (no channel was declared for it)")]
    UnknownTopic(String),
}

/// Simulates a run and records it to `path` (temp file, fsync, rename); the summary.
pub fn record_run(
    setup: &crate::sim::RunSetup,
    path: &std::path::Path,
) -> Result<crate::frame::SummaryMsg, RecordingError> {
    let mut sink = McapSink::create(path)?;
    let result = crate::sim::run(setup, None, &mut sink, crate::sim::RunMode::Recorded)?;
    sink.finish()?;
    Ok(result.summary)
}
