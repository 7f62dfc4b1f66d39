//! A sweep folder on disk: its manifest `DIR/sweep.json`, each point's folder and its
//! `done` and `failed` markers, and the status read from the markers alone.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Manifest, SweepError, DONE, FAILED, MANIFEST, MANIFEST_FORMAT, MANIFEST_VERSION};

/// The folder of a point.
pub fn point_dir(dir: &Path, id: &str) -> PathBuf {
    dir.join("points").join(id)
}

/// Reads a sweep folder's manifest.
pub fn read_manifest(dir: &Path) -> anyhow::Result<Manifest> {
    let path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        SweepError::Folder(format!(
            "{} is not a sweep folder: cannot read {}: {e}",
            dir.display(),
            path.display()
        ))
    })?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| {
        SweepError::Folder(format!(
            "{} is not a valid sweep manifest: {e}",
            path.display()
        ))
    })?;
    if m.format != MANIFEST_FORMAT || m.version > MANIFEST_VERSION {
        return Err(SweepError::Folder(format!(
            "{}: format {} version {} is not a sweep manifest this navrec reads ({MANIFEST_FORMAT} up to {MANIFEST_VERSION})",
            path.display(),
            m.format,
            m.version
        ))
        .into());
    }
    for t in &m.tasks {
        if t.iter().any(|&i| i >= m.points.len()) {
            return Err(SweepError::Folder(format!(
                "{}: a task names a point that does not exist",
                path.display()
            ))
            .into());
        }
    }
    Ok(m)
}

/// Writes the manifest into `dir` (created if needed), refusing a folder that holds another
/// sweep's manifest unless `force`, or a non-empty folder that is not a sweep folder.
pub fn write_manifest(dir: &Path, m: &Manifest, force: bool) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::Folder(format!("{} is not a folder", dir.display())).into());
    }
    if dir.join(MANIFEST).exists() {
        let old = read_manifest(dir)?;
        if old.hash != m.hash && !force {
            return Err(SweepError::Folder(format!(
                "{} holds another sweep (manifest hash {}, this sweep file {}); use --force to write this sweep into it (points with the same options are kept)",
                dir.display(),
                old.hash,
                m.hash
            ))
            .into());
        }
    } else if dir.is_dir() && std::fs::read_dir(dir)?.next().is_some() && !force {
        return Err(SweepError::Folder(format!(
            "{} is not empty and not a sweep folder; use --force to write into it",
            dir.display()
        ))
        .into());
    }
    std::fs::create_dir_all(dir.join("points"))?;
    crate::atomic::write(
        &dir.join(MANIFEST),
        (serde_json::to_string_pretty(m)? + "\n").as_bytes(),
    )?;
    Ok(())
}

/// A point's `done` marker: what it cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DoneMarker {
    pub id: String,
    pub wall_s: f64,
}

/// A point's `failed` marker: its error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedMarker {
    pub id: String,
    pub error: String,
    pub wall_s: f64,
}

/// Where a point stands, from its markers alone.
#[derive(Debug, Clone, PartialEq)]
pub enum PointState {
    Done(DoneMarker),
    Failed(FailedMarker),
    Missing,
}

/// The state of a point from its markers (an unreadable marker counts as missing).
pub fn state(dir: &Path, id: &str) -> PointState {
    let d = point_dir(dir, id);
    let read = |name: &str| std::fs::read_to_string(d.join(name)).ok();
    if let Some(m) = read(DONE).and_then(|t| serde_json::from_str(&t).ok()) {
        return PointState::Done(m);
    }
    if let Some(m) = read(FAILED).and_then(|t| serde_json::from_str(&t).ok()) {
        return PointState::Failed(m);
    }
    PointState::Missing
}

/// The index of point `id` in the manifest of the sweep folder `dir`.
pub fn point_index(m: &Manifest, dir: &Path, id: &str) -> anyhow::Result<usize> {
    m.points
        .iter()
        .position(|p| p.id == id)
        .ok_or_else(|| SweepError::Folder(format!("no point {id} in {}", dir.display())).into())
}

/// The points of task `task` (a global task number: an array's offset plus its index).
pub fn task_points(m: &Manifest, task: usize) -> anyhow::Result<&[usize]> {
    m.tasks.get(task).map(Vec::as_slice).ok_or_else(|| {
        SweepError::Folder(format!(
            "task {task} does not exist: this sweep has {} tasks (0 to {})",
            m.tasks.len(),
            m.tasks.len().saturating_sub(1)
        ))
        .into()
    })
}

/// A point that failed, and its error. Written as the pair `[id, error]`.
#[derive(Debug, Clone, PartialEq)]
pub struct FailedPoint {
    pub id: String,
    pub error: String,
}

impl Serialize for FailedPoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (&self.id, &self.error).serialize(s)
    }
}

impl std::fmt::Display for FailedPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.id, self.error)
    }
}

/// The status of every point of a sweep folder, from the markers alone.
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    pub points: usize,
    pub done: Vec<String>,
    pub failed: Vec<FailedPoint>,
    pub missing: Vec<String>,
    /// Tasks that hold a failed or missing point (what `--resume` submits).
    pub tasks_to_rerun: Vec<usize>,
}

/// Reads every point's markers.
pub fn status(dir: &Path, m: &Manifest) -> Status {
    let states: Vec<PointState> = m.points.par_iter().map(|p| state(dir, &p.id)).collect();
    let mut s = Status {
        points: m.points.len(),
        done: Vec::new(),
        failed: Vec::new(),
        missing: Vec::new(),
        tasks_to_rerun: Vec::new(),
    };
    for (p, st) in m.points.iter().zip(&states) {
        match st {
            PointState::Done(_) => s.done.push(p.id.clone()),
            PointState::Failed(f) => s.failed.push(FailedPoint {
                id: p.id.clone(),
                error: f.error.clone(),
            }),
            PointState::Missing => s.missing.push(p.id.clone()),
        }
    }
    for (t, pts) in m.tasks.iter().enumerate() {
        if pts
            .iter()
            .any(|&i| !matches!(states[i], PointState::Done(_)))
        {
            s.tasks_to_rerun.push(t);
        }
    }
    s
}
