//! Parameter studies (`navrec sweep`, docs/SWEEP.md): a sweep file's points, each identified
//! by a hash of its canonical options and run into its own folder `DIR/points/<id>/`, on all
//! local cores or as the tasks of Slurm job arrays (or any engine that hands out an integer
//! index), with atomic `done` and `failed` markers, a manifest `DIR/sweep.json` mapping
//! points, tasks and arrays to each other, and one merged report.
//!
//! The sweep knows nothing of the jobs' command lines: a [`JobRunner`] (the CLI's) lists a
//! job's options, checks a point's options and runs a point.

pub mod file;
pub mod report;
pub mod slurm;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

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

/// Runs the jobs of a sweep's points: the CLI's knowledge of each job's options.
pub trait JobRunner: Sync {
    /// The long option names of `job` (the keys a sweep file may use).
    fn options(&self, job: Job) -> Vec<String>;
    /// Checks the options of a point without running it.
    fn check(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<()>;
    /// Runs a point into the empty folder `dir`; `keep_recordings` keeps its per-run MCAP
    /// recordings.
    fn run(
        &self,
        job: Job,
        options: &BTreeMap<String, OptValue>,
        dir: &Path,
        keep_recordings: bool,
    ) -> anyhow::Result<()>;
    /// The command line that reproduces a point's job outside the sweep.
    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String;
}

/// The options the sweep sets itself, which a sweep file may not.
pub const RESERVED: [&str; 6] = ["out", "output", "force", "quiet", "threads", "help"];

/// The id of a point: the first 16 hex digits of SHA-256 over the job and its options in
/// key order (flags that are off are left out, as on a command line), so a point keeps its
/// id (and folder) when the grid around it grows or is reordered.
pub fn point_id(job: Job, options: &BTreeMap<String, OptValue>) -> String {
    let mut h = Sha256::new();
    h.update(b"navrec-sweep-point/1\n");
    h.update(job.name().as_bytes());
    h.update(b"\n");
    for (k, v) in options {
        if *v == OptValue::Flag(false) {
            continue;
        }
        h.update(format!("{k}={v}\n").as_bytes());
    }
    hex(&h.finalize())[..16].to_string()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The hash of a sweep's content (job, name, base, axes).
pub fn spec_hash(spec: &SweepSpec) -> String {
    let text = serde_json::to_string(spec).unwrap_or_default();
    hex(&Sha256::digest(text.as_bytes()))[..16].to_string()
}

/// Every point of a spec: the full product of its axes (the first axis slowest).
pub fn points(spec: &SweepSpec) -> Result<Vec<Point>, SweepError> {
    let mut points = vec![(spec.base.clone(), BTreeMap::new())];
    for axis in &spec.axes {
        let mut next = Vec::with_capacity(points.len() * axis.values.len());
        for (opts, labels) in &points {
            for (i, values) in axis.values.iter().enumerate() {
                let mut o = opts.clone();
                for (k, v) in axis.keys.iter().zip(values) {
                    o.insert(k.clone(), v.clone());
                }
                let mut l: BTreeMap<String, String> = labels.clone();
                l.insert(axis.name.clone(), axis.label(i));
                next.push((o, l));
            }
        }
        points = next;
    }
    let mut seen = std::collections::BTreeSet::new();
    points
        .into_iter()
        .map(|(options, axes)| {
            let id = point_id(spec.job, &options);
            if !seen.insert(id.clone()) {
                return Err(SweepError::Duplicate {
                    axes: axes_text(&axes),
                });
            }
            Ok(Point { id, options, axes })
        })
        .collect()
}

/// `axis=value, ...` of a point.
pub fn axes_text(axes: &BTreeMap<String, String>) -> String {
    if axes.is_empty() {
        return "no axes".into();
    }
    axes.iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Reads and plans a sweep file: its points, each checked by the runner before anything
/// runs, one task per point and arrays of at most `max_array` tasks.
pub fn plan(text: &str, runner: &dyn JobRunner) -> anyhow::Result<Manifest> {
    let spec = file::parse(text, &|j| runner.options(j), &RESERVED)?;
    let points = points(&spec)?;
    // Checking is parsing each point's options (cheap); in parallel for large grids.
    points.par_iter().try_for_each(|p| {
        runner
            .check(spec.job, &p.options)
            .map_err(|e| SweepError::Point {
                id: p.id.clone(),
                axes: axes_text(&p.axes),
                message: format!("{e:#}"),
            })
    })?;
    let tasks = (0..points.len()).map(|i| vec![i]).collect();
    let mut m = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: MANIFEST_VERSION,
        hash: spec_hash(&spec),
        navrec_version: env!("CARGO_PKG_VERSION").into(),
        spec,
        points,
        tasks,
        arrays: Vec::new(),
    };
    m.arrays = slurm::blocks(m.tasks.len(), usize::MAX);
    Ok(m)
}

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

/// What happened to one point in a run of the runner.
#[derive(Debug, Clone, PartialEq)]
pub enum PointRun {
    /// Already done before (skipped).
    Skipped,
    Done {
        wall_s: f64,
    },
    Failed {
        error: String,
    },
    /// Not started (or stopped) because of Ctrl-C.
    NotRun,
    /// Being run by another live process (its lock is held).
    Busy,
}

/// A point being run by this process: `DIR/points/<id>.lock` (beside the point's folder,
/// which is emptied) holds its pid, created exclusively, so that two runners of one folder
/// (two `sweep run`s, or a `sweep run` beside Slurm tasks) never run the same point at once.
/// The lock holds `host pid`; a lock of this host whose process is gone (Linux's /proc) is
/// stale and taken over; one of another host is left alone (remove it by hand if its node
/// died). Removed on drop.
struct PointLock(PathBuf);

/// This machine's name (Linux's /proc; `localhost` where it cannot be read).
fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty() && !h.contains(char::is_whitespace))
        .unwrap_or_else(|| "localhost".into())
}

/// Whether process `pid` is alive (None where that cannot be told: no /proc).
fn pid_alive(pid: u32) -> Option<bool> {
    let proc_ = Path::new("/proc");
    proc_.is_dir().then(|| proc_.join(pid.to_string()).exists())
}

impl PointLock {
    /// Takes the lock of point `id`, or None when a live process holds it.
    fn take(dir: &Path, id: &str) -> anyhow::Result<Option<Self>> {
        let path = dir.join("points").join(format!("{id}.lock"));
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    write!(f, "{} {}", host(), std::process::id())?;
                    return Ok(Some(PointLock(path)));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut words = text.split_whitespace();
                    let (h, pid) = (words.next(), words.next().and_then(|p| p.parse().ok()));
                    let here = h == Some(host().as_str());
                    match pid.filter(|_| here).and_then(pid_alive) {
                        Some(false) => {
                            // Stale: its process is gone.
                            let _ = std::fs::remove_file(&path);
                        }
                        _ => return Ok(None),
                    }
                }
                Err(e) => return Err(anyhow::anyhow!("cannot create {}: {e}", path.display())),
            }
        }
        Ok(None)
    }
}

impl Drop for PointLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Runs one point: its folder emptied, the job run into it, then the `done` marker (or the
/// `failed` one with the error) written atomically. A point already done is skipped; a
/// point another live process is running is left to it (not run here).
pub fn run_point(
    dir: &Path,
    m: &Manifest,
    index: usize,
    runner: &dyn JobRunner,
    keep_recordings: bool,
) -> anyhow::Result<PointRun> {
    let p = &m.points[index];
    if matches!(state(dir, &p.id), PointState::Done(_)) {
        return Ok(PointRun::Skipped);
    }
    if crate::interrupt::draining() {
        return Ok(PointRun::NotRun);
    }
    std::fs::create_dir_all(dir.join("points"))?;
    let Some(_lock) = PointLock::take(dir, &p.id)? else {
        return Ok(PointRun::Busy);
    };
    // Done by the other runner between the check above and the lock.
    if matches!(state(dir, &p.id), PointState::Done(_)) {
        return Ok(PointRun::Skipped);
    }
    let d = point_dir(dir, &p.id);
    if d.exists() {
        std::fs::remove_dir_all(&d)
            .map_err(|e| anyhow::anyhow!("cannot empty {}: {e}", d.display()))?;
    }
    std::fs::create_dir_all(&d)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", d.display()))?;
    crate::atomic::write(
        &d.join("point.json"),
        (serde_json::to_string_pretty(p)? + "\n").as_bytes(),
    )?;
    let started = Instant::now();
    let result = runner.run(m.spec.job, &p.options, &d, keep_recordings);
    let wall_s = started.elapsed().as_secs_f64();
    if crate::interrupt::requested() {
        // Stopped by a second Ctrl-C: neither done nor failed, so it runs again next time.
        return Ok(PointRun::NotRun);
    }
    match result {
        Ok(()) => {
            let marker = DoneMarker {
                id: p.id.clone(),
                wall_s,
            };
            crate::atomic::write(&d.join(DONE), serde_json::to_string(&marker)?.as_bytes())?;
            Ok(PointRun::Done { wall_s })
        }
        Err(e) => {
            let error = format!("{e:#}");
            let marker = FailedMarker {
                id: p.id.clone(),
                error: error.clone(),
                wall_s,
            };
            crate::atomic::write(&d.join(FAILED), serde_json::to_string(&marker)?.as_bytes())?;
            Ok(PointRun::Failed { error })
        }
    }
}

/// The outcome of running a set of points.
#[derive(Debug, Clone, Default)]
pub struct Ran {
    pub done: usize,
    pub skipped: usize,
    pub failed: Vec<(String, String)>,
    pub not_run: usize,
    /// Points another live process was running.
    pub busy: usize,
    pub wall_s: f64,
    /// Process CPU seconds over the run (Linux; None elsewhere).
    pub cpu_s: Option<f64>,
}

/// CPU seconds (user + system) this process has used so far (Linux's /proc; None elsewhere).
pub fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command's closing parenthesis; utime and stime are the 14th and 15th.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Runs the points `indices` of the manifest on the current rayon pool (all of them at once
/// as the pool allows; each point's own work shares the pool), calling `progress` after
/// each. Ctrl-C: no new point starts; a second Ctrl-C stops the running ones.
pub fn run_points(
    dir: &Path,
    m: &Manifest,
    indices: &[usize],
    runner: &dyn JobRunner,
    keep_recordings: bool,
    progress: &(dyn Fn(&Point, &PointRun) + Sync),
) -> anyhow::Result<Ran> {
    let _drain = crate::interrupt::Drain::begin();
    let started = Instant::now();
    let cpu0 = process_cpu_s();
    let results: Vec<anyhow::Result<PointRun>> = indices
        .par_iter()
        .with_max_len(1)
        .map(|&i| {
            let r = run_point(dir, m, i, runner, keep_recordings);
            if let Ok(pr) = &r {
                progress(&m.points[i], pr);
            }
            r
        })
        .collect();
    let mut ran = Ran::default();
    for (r, &i) in results.into_iter().zip(indices) {
        match r? {
            PointRun::Skipped => ran.skipped += 1,
            PointRun::Done { .. } => ran.done += 1,
            PointRun::Failed { error } => ran.failed.push((m.points[i].id.clone(), error)),
            PointRun::NotRun => ran.not_run += 1,
            PointRun::Busy => ran.busy += 1,
        }
    }
    ran.wall_s = started.elapsed().as_secs_f64();
    ran.cpu_s = match (cpu0, process_cpu_s()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    Ok(ran)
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

/// The status of every point of a sweep folder, from the markers alone.
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    pub points: usize,
    pub done: Vec<String>,
    pub failed: Vec<(String, String)>,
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
            PointState::Failed(f) => s.failed.push((p.id.clone(), f.error.clone())),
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

#[cfg(test)]
mod tests;
