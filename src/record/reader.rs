//! Reading recordings back: validation of the container (magic, footer, summary, CRCs),
//! the producer (profile) and the format version, then typed messages.

use std::path::{Path, PathBuf};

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
pub fn read_mcap_messages(path: &Path, kind: &'static str) -> Result<RawMcap, RecordingError> {
    let p = || path.to_path_buf();
    let bytes = std::fs::read(path).map_err(|source| RecordingError::Io { path: p(), source })?;
    if bytes.len() < mcap::MAGIC.len() || !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordingError::NotMcap { path: p() });
    }
    if bytes.len() < 2 * mcap::MAGIC.len() || !bytes.ends_with(mcap::MAGIC) {
        return Err(RecordingError::Truncated {
            path: p(),
            detail: format!("{} bytes, no closing magic", bytes.len()),
        });
    }
    let summary = mcap::Summary::read(&bytes).map_err(|e| RecordingError::Truncated {
        path: p(),
        detail: format!("summary section unreadable: {e}"),
    })?;
    let mut profile = String::new();
    let mut library = String::new();
    if let Ok(mut lr) = mcap::read::LinearReader::new(&bytes) {
        if let Some(Ok(mcap::records::Record::Header(h))) = lr.next() {
            profile = h.profile;
            library = h.library;
        }
    }
    if profile != PROFILE {
        return Err(RecordingError::Foreign {
            path: p(),
            profile,
            library,
            kind,
        });
    }
    let mut messages = Vec::new();
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| RecordingError::Corrupt {
        path: p(),
        detail: e.to_string(),
    })?;
    for m in stream {
        let m = m.map_err(|e| RecordingError::Corrupt {
            path: p(),
            detail: e.to_string(),
        })?;
        messages.push(RawMessage {
            topic: m.channel.topic.clone(),
            log_time: m.log_time,
            data: m.data.into_owned(),
        });
    }
    let mut attachments = Vec::new();
    if let Some(s) = summary {
        for idx in &s.attachment_indexes {
            let a = mcap::read::attachment(&bytes, idx).map_err(|e| RecordingError::Corrupt {
                path: p(),
                detail: e.to_string(),
            })?;
            attachments.push((a.name, a.media_type, a.data.into_owned()));
        }
    }
    Ok(RawMcap {
        path: p(),
        profile,
        library,
        messages,
        attachments,
    })
}

/// A run recording, decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub path: PathBuf,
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
}

impl Recording {
    /// Reads a run recording.
    pub fn read(path: &Path) -> Result<Self, RecordingError> {
        let raw = read_mcap_messages(path, "run")?;
        let p = || path.to_path_buf();
        if !raw.messages.iter().any(|m| m.topic == topics::CONFIG) {
            if raw.messages.iter().any(|m| m.topic.starts_with("/train/")) {
                return Err(RecordingError::Foreign {
                    path: p(),
                    profile: raw.profile,
                    library: raw.library,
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
            let v: serde_json::Value =
                serde_json::from_slice(&m.data).map_err(|e| RecordingError::BadMessage {
                    path: p(),
                    topic: m.topic.clone(),
                    detail: e.to_string(),
                })?;
            let found = v
                .get("format_version")
                .and_then(|x| x.as_u64())
                .unwrap_or(0) as u32;
            if found > FORMAT_VERSION {
                return Err(RecordingError::NewerFormat {
                    path: p(),
                    found,
                    supported: FORMAT_VERSION,
                });
            }
        }
        let mut frames = Vec::with_capacity(raw.messages.len());
        let mut log_times = Vec::with_capacity(raw.messages.len());
        for m in &raw.messages {
            match Frame::from_json(&m.topic, &m.data) {
                Some(Ok(f)) => {
                    frames.push(f);
                    log_times.push(m.log_time);
                }
                Some(Err(e)) => {
                    return Err(RecordingError::BadMessage {
                        path: p(),
                        topic: m.topic.clone(),
                        detail: e.to_string(),
                    })
                }
                None => {} // unknown topics are skipped (forward compatible)
            }
        }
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
        Ok(Self {
            path: p(),
            config,
            obstacles,
            states,
            decisions,
            constraints,
            events,
            summary,
            frames,
            log_times,
            attachments: raw.attachments,
        })
    }
}
