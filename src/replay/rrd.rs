//! Reading a replay back with Rerun's own decoder (`re_log_encoding`, compiled in with the
//! `sdk` feature): the chunks of the recording store, rows per entity and timeline, and typed
//! component values. Used by the tests and the benchmark to check what a replay sent.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::{Component, ComponentIdentifier};

/// Errors of reading an .rrd file.
#[derive(Debug, thiserror::Error)]
pub enum RrdError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a readable .rrd file: {detail}")]
    Decode { path: PathBuf, detail: String },
    #[error("chunk cannot be decoded: {0}")]
    Chunk(String),
}

/// Every message of an .rrd file, in file order.
pub fn read_messages(path: &Path) -> Result<Vec<LogMsg>, RrdError> {
    let file = std::fs::File::open(path).map_err(|source| RrdError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let decode = |e: &dyn std::fmt::Display| RrdError::Decode {
        path: path.to_path_buf(),
        detail: e.to_string(),
    };
    DecoderApp::decode_eager(std::io::BufReader::new(file))
        .map_err(|e| decode(&e))?
        .map(|m| m.map_err(|e| decode(&e)))
        .collect()
}

/// The data chunks of the recording store (blueprint chunks excluded).
pub fn recording_chunks(msgs: &[LogMsg]) -> Result<Vec<Chunk>, RrdError> {
    msgs.iter()
        .filter_map(|m| match m {
            LogMsg::ArrowMsg(store, arrow) if store.is_recording() => {
                Some(Chunk::from_arrow_msg(arrow).map_err(|e| RrdError::Chunk(e.to_string())))
            }
            _ => None,
        })
        .collect()
}

/// Whether any message belongs to a blueprint store.
pub fn has_blueprint(msgs: &[LogMsg]) -> bool {
    msgs.iter().any(|m| m.store_id().is_blueprint())
}

/// Rows of one entity: static, and per timeline.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct EntityRows {
    pub static_rows: usize,
    pub timelines: BTreeMap<String, usize>,
}

/// Rows per entity path (e.g. `/flc/scene/robot`).
pub fn entity_rows(chunks: &[Chunk]) -> BTreeMap<String, EntityRows> {
    let mut out: BTreeMap<String, EntityRows> = BTreeMap::new();
    for c in chunks {
        let e = out.entry(c.entity_path().to_string()).or_default();
        if c.is_static() {
            e.static_rows += c.num_rows();
        }
        for name in c.timelines().keys() {
            *e.timelines.entry(name.to_string()).or_default() += c.num_rows();
        }
    }
    out
}

/// Values of component `component` of `entity` on the rows that carry `timeline`, as
/// `(time, values)` sorted by time (sequence number, or nanoseconds for a duration).
pub fn component_rows<C: Component + Clone>(
    chunks: &[Chunk],
    entity: &str,
    component: ComponentIdentifier,
    timeline: &str,
) -> Vec<(i64, Vec<C>)> {
    let mut out = Vec::new();
    for c in chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == entity)
    {
        let Some(times) = c
            .timelines()
            .iter()
            .find(|(n, _)| n.as_str() == timeline)
            .map(|(_, col)| col.times_raw().to_vec())
        else {
            continue;
        };
        let values: Vec<Vec<C>> = c
            .iter_component::<C>(component)
            .map(|v| v.to_vec())
            .collect();
        // Rows without the component (e.g. a Clear) are skipped by the iterator; keep
        // only chunks where every row has it, so times and values line up.
        if values.len() == times.len() {
            out.extend(times.into_iter().zip(values));
        }
    }
    out.sort_by_key(|(t, _)| *t);
    out
}
