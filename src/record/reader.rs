//! Reading recordings back: validation of the container (magic, footer, summary, CRCs) with
//! every size bounded by the file, the producer (profile) and the format version, then typed
//! messages and their semantic checks.

use crate::control::Approach;
use std::path::{Path, PathBuf};

use super::validate::{Parts, Problem};
use super::{RecordingError, PROFILE};
use crate::frame::*;

/// A raw message of a navrec MCAP file.
#[derive(Debug, Clone)]
pub struct RawMessage {
    pub topic: String,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// A validated MCAP file: its messages in file order and its attachments.
#[derive(Debug, Clone)]
pub struct RawMcap {
    pub path: PathBuf,
    pub profile: String,
    pub library: String,
    pub messages: Vec<RawMessage>,
    pub attachments: Vec<(String, String, Vec<u8>)>,
}

/// Reads and validates any navrec MCAP file (`kind` names what the caller expects).
/// Every size the reader reserves is bounded by what the file can hold.
pub fn read_mcap_messages(path: &Path, kind: &'static str) -> Result<RawMcap, RecordingError> {
    read_messages_keeping(path, kind, &|_| true)
}

/// [`read_mcap_messages`], keeping the messages of the topics `keep` accepts.
fn read_messages_keeping(
    path: &Path,
    kind: &'static str,
    keep: &dyn Fn(&str) -> bool,
) -> Result<RawMcap, RecordingError> {
    let bytes = std::fs::read(path).map_err(|source| RecordingError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_messages_keeping(&bytes, path, kind, keep)
}

/// Validates the navrec MCAP file held in `bytes` (one compiled into the binary), as
/// [`read_mcap_messages`] does a file; `path` names it in errors and in the result.
pub fn mcap_messages_of(
    bytes: &[u8],
    path: &Path,
    kind: &'static str,
) -> Result<RawMcap, RecordingError> {
    parse_messages_keeping(bytes, path, kind, &|_| true)
}

fn parse_messages_keeping(
    bytes: &[u8],
    path: &Path,
    kind: &'static str,
    keep: &dyn Fn(&str) -> bool,
) -> Result<RawMcap, RecordingError> {
    let p = || path.to_path_buf();
    if bytes.len() < mcap::MAGIC.len() || !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordingError::NotMcap { path: p() });
    }
    if bytes.len() < 2 * mcap::MAGIC.len() || !bytes.ends_with(mcap::MAGIC) {
        return Err(RecordingError::Truncated {
            path: p(),
            detail: format!(
                "{} bytes, no closing magic; `navrec recover` keeps its complete chunks",
                bytes.len()
            ),
        });
    }
    // One linear pass reads the data and the summary section (every record checked before
    // the mcap crate parses it), through footer and closing magic.
    let scan = super::scan::scan_keeping(bytes, super::scan::FileEnd::Closed, keep);
    if scan.profile != PROFILE {
        // A reader error before the header is a broken file, not a foreign one.
        if let (Some((e, _)), true) = (&scan.error, scan.profile.is_empty()) {
            return Err(RecordingError::Corrupt {
                path: p(),
                detail: e.to_string(),
            });
        }
        return Err(RecordingError::Foreign {
            path: p(),
            profile: scan.profile,
            library: scan.library,
            kind,
        });
    }
    if let Some((e, at)) = scan.error {
        return Err(RecordingError::Corrupt {
            path: p(),
            detail: format!(
                "{e} (within the first {at} bytes; {} messages before it are intact, `navrec recover` keeps them)",
                scan.messages.len()
            ),
        });
    }
    let messages = scan
        .messages
        .into_iter()
        .map(|m| RawMessage {
            topic: m.topic,
            log_time: m.log_time,
            data: m.data,
        })
        .collect();
    Ok(RawMcap {
        path: p(),
        profile: scan.profile,
        library: scan.library,
        messages,
        attachments: scan.attachments,
    })
}

/// A run recording, decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub path: PathBuf,
    /// The approach, parsed once from `config.approach` (a recording of an unknown
    /// approach is not read).
    pub approach: Approach,
    pub config: RunConfig,
    pub obstacles: Vec<ObstaclesMsg>,
    pub states: Vec<RobotStateMsg>,
    pub decisions: Vec<DecisionMsg>,
    pub constraints: Vec<ConstraintsMsg>,
    pub events: Vec<EventMsg>,
    pub summary: SummaryMsg,
    /// Every message as a frame, in file order (log time order).
    pub frames: Vec<Frame>,
    /// Log times in ns, parallel to `frames`.
    pub log_times: Vec<u64>,
    pub attachments: Vec<(String, String, Vec<u8>)>,
    /// Inconsistencies found when reading that leave the rest usable.
    pub warnings: Vec<Problem>,
}

impl Recording {
    /// Reads a run recording: the container (see [`read_mcap_messages`]), then every message
    /// of navrec's topics checked by [`super::validate`]; the Foxglove topics, a view of the
    /// others for Foxglove, are passed over (their records checked, their messages not
    /// kept). Warnings (inconsistencies the analyses survive) are kept in `warnings`.
    pub fn read(path: &Path) -> Result<Self, RecordingError> {
        let raw = read_messages_keeping(path, "run", &|t| !super::foxglove::is_foxglove_topic(t))?;
        check_run_topics(path, &raw)?;
        let (frames, log_times) = decode_frames(path, &raw.messages)?;
        Self::from_frames(path, frames, log_times, raw.attachments)
    }

    /// The recording of decoded `frames`: their messages sorted by topic, then checked.
    fn from_frames(
        path: &Path,
        frames: Vec<Frame>,
        log_times: Vec<u64>,
        attachments: Vec<(String, String, Vec<u8>)>,
    ) -> Result<Self, RecordingError> {
        let p = || path.to_path_buf();
        let mut config = None;
        let mut summary = None;
        let (mut obstacles, mut states, mut decisions, mut constraints, mut events) =
            (vec![], vec![], vec![], vec![], vec![]);
        for f in &frames {
            match f {
                Frame::Config(c) => config = Some(c.as_ref().clone()),
                Frame::Obstacles(m) => obstacles.push(m.clone()),
                Frame::RobotState(m) => states.push(m.clone()),
                Frame::Decision(m) => decisions.push(m.as_ref().clone()),
                Frame::Constraints(m) => constraints.push(m.clone()),
                Frame::Event(m) => events.push(m.clone()),
                Frame::Summary(m) => summary = Some(m.clone()),
            }
        }
        let config = config.ok_or_else(|| RecordingError::MissingTopic {
            path: p(),
            topic: topics::CONFIG.into(),
        })?;
        let summary = summary.ok_or_else(|| RecordingError::MissingTopic {
            path: p(),
            topic: topics::SUMMARY.into(),
        })?;
        let (approach, warnings) = super::validate::check(&Parts {
            config: &config,
            obstacles: &obstacles,
            states: &states,
            decisions: &decisions,
            constraints: &constraints,
            events: &events,
            summary: &summary,
        })
        .map_err(|problem| RecordingError::Invalid { path: p(), problem })?;
        Ok(Self {
            path: p(),
            approach,
            config,
            obstacles,
            states,
            decisions,
            constraints,
            events,
            summary,
            frames,
            log_times,
            attachments,
            warnings,
        })
    }
}

/// What makes a file a run recording that this navrec reads: a `/run/config` (a training
/// recording is named as such), of a format version it knows, and at most one config and
/// one summary.
fn check_run_topics(path: &Path, raw: &RawMcap) -> Result<(), RecordingError> {
    let p = || path.to_path_buf();
    let count = |topic: &str| raw.messages.iter().filter(|m| m.topic == topic).count();
    if count(topics::CONFIG) == 0 {
        if raw.messages.iter().any(|m| m.topic.starts_with("/train/")) {
            return Err(RecordingError::Foreign {
                path: p(),
                profile: raw.profile.clone(),
                library: raw.library.clone(),
                kind: "run (this is a training recording)",
            });
        }
        return Err(RecordingError::MissingTopic {
            path: p(),
            topic: topics::CONFIG.into(),
        });
    }
    // Check the version before parsing the rest, so a newer file gets a clear message.
    if let Some(m) = raw.messages.iter().find(|m| m.topic == topics::CONFIG) {
        check_format_version(path, m)?;
    }
    for topic in [topics::CONFIG, topics::SUMMARY] {
        let n = count(topic);
        if n > 1 {
            return Err(RecordingError::Invalid {
                path: p(),
                problem: Problem {
                    topic,
                    index: 1,
                    field: "(whole message)".into(),
                    detail: format!(
                        "{n} {topic} messages; a recording has exactly one, so which one holds is unknown"
                    ),
                },
            });
        }
    }
    Ok(())
}

/// A `/run/config` message whose format version is not newer than [`FORMAT_VERSION`].
fn check_format_version(path: &Path, config: &RawMessage) -> Result<(), RecordingError> {
    let v: serde_json::Value =
        serde_json::from_slice(&config.data).map_err(|e| RecordingError::BadMessage {
            path: path.to_path_buf(),
            topic: config.topic.clone(),
            index: 0,
            detail: e.to_string(),
        })?;
    let found = v
        .get("format_version")
        .and_then(|x| x.as_u64())
        .unwrap_or(0);
    if found > u64::from(FORMAT_VERSION) {
        return Err(RecordingError::NewerFormat {
            path: path.to_path_buf(),
            found: u32::try_from(found).unwrap_or(u32::MAX),
            supported: FORMAT_VERSION,
        });
    }
    Ok(())
}

/// Every message of a known topic as a frame, with its log time; unknown topics are
/// skipped (forward compatible), as the Foxglove ones are.
fn decode_frames(
    path: &Path,
    messages: &[RawMessage],
) -> Result<(Vec<Frame>, Vec<u64>), RecordingError> {
    let mut frames = Vec::with_capacity(messages.len());
    let mut log_times = Vec::with_capacity(messages.len());
    let mut per_topic: std::collections::BTreeMap<&str, usize> = Default::default();
    for m in messages {
        let index = {
            let n = per_topic.entry(m.topic.as_str()).or_default();
            *n += 1;
            *n - 1
        };
        if let Some(frame) = decode_frame(path, m, index)? {
            frames.push(frame);
            log_times.push(m.log_time);
        }
    }
    Ok((frames, log_times))
}

/// Message `index` of its topic as a frame (None for an unknown topic), every number in it
/// within [`super::validate::MAX_MAGNITUDE`].
fn decode_frame(
    path: &Path,
    m: &RawMessage,
    index: usize,
) -> Result<Option<Frame>, RecordingError> {
    let bad = |detail: String| RecordingError::BadMessage {
        path: path.to_path_buf(),
        topic: m.topic.clone(),
        index,
        detail,
    };
    let frame = match Frame::from_json(&m.topic, &m.data) {
        Some(Ok(f)) => f,
        Some(Err(e)) => return Err(bad(e.to_string())),
        None => return Ok(None),
    };
    let oversized = if super::validate::may_hold_oversized(&m.data) {
        let value: serde_json::Value =
            serde_json::from_slice(&m.data).map_err(|e| bad(e.to_string()))?;
        super::validate::oversized_number(&value)
    } else {
        None
    };
    if let Some((field, x)) = oversized {
        return Err(RecordingError::Invalid {
            path: path.to_path_buf(),
            problem: Problem {
                topic: frame.topic(),
                index,
                field,
                detail: format!(
                    "{x} is out of range (magnitude above {:e})",
                    super::validate::MAX_MAGNITUDE
                ),
            },
        });
    }
    Ok(Some(frame))
}
