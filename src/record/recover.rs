//! Recovery of a recording that was cut off (like `mcap recover`): every complete chunk
//! (every message whose chunk was written out whole and passes its CRC) of a navrec MCAP
//! file, such as the `.partial` file of a killed run or training, written as a valid
//! recording, with what was kept and what was lost.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::scan::{scan, FileEnd, Scan};
use super::{McapWriter, RecordingError, PROFILE};

/// Why a recording could not be recovered.
#[derive(Debug, thiserror::Error)]
pub enum RecoverError {
    #[error("cannot read {}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not an MCAP file (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap { path: PathBuf },
    #[error("the output must be another file than the input")]
    SameFile,
    #[error("{}: not a navrec recording (profile '{}', library '{}')", path.display(), profile.escape_debug(), library.escape_debug())]
    NotNavrec {
        path: PathBuf,
        profile: String,
        library: String,
    },
    #[error("cannot create {}", path.display())]
    Create {
        path: PathBuf,
        source: RecordingError,
    },
    #[error(transparent)]
    Write(#[from] RecordingError),
}

/// What a recovery kept and lost.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// Messages kept, in all.
    pub messages: usize,
    /// Messages kept per topic.
    pub kept: BTreeMap<String, usize>,
    pub loss: Loss,
}

impl Recovery {
    /// Messages kept of `topic`.
    pub fn kept_of(&self, topic: &str) -> usize {
        self.kept.get(topic).copied().unwrap_or(0)
    }
}

/// What a recovery lost.
#[derive(Debug, Clone, PartialEq)]
pub enum Loss {
    /// Nothing: every record of the data section was intact (only the summary and the
    /// footer were rebuilt).
    Nothing,
    /// Nothing before the end of the file (which ends before the data-end record).
    NothingBeforeEnd,
    /// The file from byte `intact_bytes` of `file_bytes` on, where the reader met `error`.
    Tail {
        intact_bytes: usize,
        file_bytes: usize,
        error: String,
    },
}

/// Recovers the navrec recording `input` into `output` (another file).
pub fn recover(input: &Path, output: &Path) -> Result<Recovery, RecoverError> {
    let bytes = std::fs::read(input).map_err(|source| RecoverError::Read {
        path: input.to_path_buf(),
        source,
    })?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RecoverError::NotMcap {
            path: input.to_path_buf(),
        });
    }
    let same = match (input.canonicalize(), output.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    if same {
        return Err(RecoverError::SameFile);
    }
    let s = scan(&bytes, FileEnd::MaybeCutOff);
    if s.profile != PROFILE {
        return Err(RecoverError::NotNavrec {
            path: input.to_path_buf(),
            profile: s.profile,
            library: s.library,
        });
    }
    let kept = write_scanned(&s, output)?;
    let loss = match &s.error {
        None if s.data_end => Loss::Nothing,
        None => Loss::NothingBeforeEnd,
        Some((e, _)) => Loss::Tail {
            intact_bytes: s.intact_bytes,
            file_bytes: bytes.len(),
            error: e.clone(),
        },
    };
    Ok(Recovery {
        messages: s.messages.len(),
        kept,
        loss,
    })
}

/// Writes what scan `s` found to `output` as a valid recording; the messages per topic.
fn write_scanned(s: &Scan, output: &Path) -> Result<BTreeMap<String, usize>, RecoverError> {
    let mut w = McapWriter::create(output, &[]).map_err(|source| RecoverError::Create {
        path: output.to_path_buf(),
        source,
    })?;
    // Every topic with its schema as the file has it, byte for byte (Foxglove's schemas are
    // written as their vendored files).
    for c in s.channel_order.iter().filter_map(|id| s.channels.get(id)) {
        match s.schemas.get(&c.schema_id) {
            Some(x) => w.declare(&c.topic, &x.name, &x.data)?,
            None => w.declare(&c.topic, "", b"null")?,
        }
    }
    let mut kept: BTreeMap<String, usize> = BTreeMap::new();
    for m in &s.messages {
        w.write_at_ns(&m.topic, m.log_time, &m.data)?;
        *kept.entry(m.topic.clone()).or_default() += 1;
    }
    for (name, media_type, data) in &s.attachments {
        w.attach(name, media_type, data)?;
    }
    for (name, entries) in &s.metadata {
        w.metadata(name, entries.clone())?;
    }
    w.finish()?;
    Ok(kept)
}
