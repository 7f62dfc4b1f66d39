//! Reading the recordings of a directory for the report (and `navrec export`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use rayon::prelude::*;

use super::Skipped;
use crate::control::Approach;
use crate::record::Recording;

pub(super) fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Reads every run recording of `files` (in parallel on the current rayon pool), each
/// readable one handed to `keep` as soon as it is read so that only what `keep` returns is
/// held; results in the order of `files`. The recordings that cannot be read are returned
/// with the reason (`file` as `name` gives it), as `report` and `export` list them.
pub fn read_readable<T: Send>(
    files: &[PathBuf],
    name: impl Fn(&Path) -> String + Sync,
    keep: impl Fn(Recording) -> T + Sync,
) -> (Vec<T>, Vec<Skipped>) {
    let read: Vec<Result<T, Skipped>> = files
        .par_iter()
        .map(|f| {
            Recording::read(f).map(&keep).map_err(|e| Skipped {
                file: name(f),
                reason: e.to_string(),
            })
        })
        .collect();
    let mut kept = Vec::with_capacity(read.len());
    let mut skipped = Vec::new();
    for r in read {
        match r {
            Ok(t) => kept.push(t),
            Err(s) => skipped.push(s),
        }
    }
    (kept, skipped)
}

/// Reads every recording; those that cannot be read, and second copies of a run, are
/// returned with the reason. Readable recordings of different configurations are an error.
pub(super) fn read_all(files: &[PathBuf]) -> anyhow::Result<(Vec<Recording>, Vec<Skipped>)> {
    let (read, mut skipped) = read_readable(files, file_name, |r| r);
    let mut recs: Vec<Recording> = Vec::with_capacity(read.len());
    let mut seen: BTreeMap<(Approach, String), String> = BTreeMap::new();
    for r in read {
        let f = &r.path;
        let skip = |reason: String| Skipped {
            file: file_name(f),
            reason,
        };
        // Same format version and the same robot and model parameters everywhere: a table
        // over mixed configurations would compare unlike runs, so that is an error.
        if let Some(first) = recs.first() {
            if r.config.format_version != first.config.format_version {
                bail!(
                    "recordings from different format versions: {} is v{}, {} is v{}",
                    first.path.display(),
                    first.config.format_version,
                    r.path.display(),
                    r.config.format_version
                );
            }
            if r.config.model != first.config.model || r.config.robot != first.config.robot {
                let what = config_difference(&first.config, &r.config);
                bail!(
                    "recordings with different configurations: {} and {} differ in {what}",
                    first.path.display(),
                    r.path.display()
                );
            }
        }
        // One run counts once, whatever its file is called. A scenario is plain data with
        // string keys: writing it as JSON cannot fail.
        let key = (
            r.approach,
            serde_json::to_string(&r.config.scenario).unwrap_or_default(),
        );
        if let Some(other) = seen.get(&key) {
            skipped.push(skip(format!(
                "the same run ({} on the same scenario) as {other}",
                r.approach
            )));
            continue;
        }
        seen.insert(key, file_name(f));
        recs.push(r);
    }
    // In file order (the files are sorted), unreadable and second copies together.
    skipped.sort_by(|a, b| a.file.cmp(&b.file));
    Ok((recs, skipped))
}

/// Run recordings in a directory (not training recordings), sorted by name.
pub fn recordings_in(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| crate::train::files::is_run_recording(p))
        .collect();
    v.sort();
    Ok(v)
}

/// Names the first top-level section of the configuration that differs.
fn config_difference(a: &crate::frame::RunConfig, b: &crate::frame::RunConfig) -> String {
    let (Ok(va), Ok(vb)) = (
        serde_json::to_value(&a.model),
        serde_json::to_value(&b.model),
    ) else {
        return "the model (one cannot be written as JSON)".into();
    };
    if let (Some(ma), Some(mb)) = (va.as_object(), vb.as_object()) {
        for (k, x) in ma {
            if mb.get(k) != Some(x) {
                return format!(
                    "model.{k} ({x} vs {})",
                    mb.get(k).map_or("absent".to_string(), |y| y.to_string())
                );
            }
        }
    }
    "robot parameters".into()
}
