//! Running a sweep's points: each into its own emptied folder under its lock, then its
//! marker; many at once on the current rayon pool.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;

use super::lock::PointLock;
use super::{
    point_dir, state, DoneMarker, FailedMarker, FailedPoint, Manifest, Point, PointState, Work,
    DONE, FAILED,
};
use crate::experiment::Observer;
use crate::interrupt::Stop;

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
    /// Not started, or stopped, at a request to stop: neither done nor failed, so that it
    /// runs again next time.
    Stopped,
    /// Being run by another live process (its lock is held).
    Busy,
}

/// Runs point `index` of the manifest, whose job is `job` (its [`PointJob`](super::PointJob)): its folder emptied, the job run
/// into it, then the `done` marker (or the `failed` one with the error) written atomically.
/// A point already done is skipped; a point another live process is running is left to it
/// (not run here). `stop` draining: the point does not start; stopped: it stops.
pub fn run_point(
    dir: &Path,
    m: &Manifest,
    index: usize,
    job: &dyn Work,
    keep_recordings: bool,
    observer: &dyn Observer,
    stop: &Stop,
) -> anyhow::Result<PointRun> {
    let p = &m.points[index];
    if matches!(state(dir, &p.id), PointState::Done(_)) {
        return Ok(PointRun::Skipped);
    }
    if stop.draining() {
        return Ok(PointRun::Stopped);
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
    let result = job.run(&d, keep_recordings, observer, stop);
    let wall_s = started.elapsed().as_secs_f64();
    if stop.requested() {
        // Neither done nor failed, so it runs again next time.
        return Ok(PointRun::Stopped);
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
    pub failed: Vec<FailedPoint>,
    pub stopped: usize,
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

/// Runs the points `jobs` (each a point's index in the manifest and its job) on the current
/// rayon pool (all of them at once as the pool allows; each point's own work shares the
/// pool), calling `progress` after each. `stop` (a drain of it: Ctrl-C) draining: no new
/// point starts; stopped (a second Ctrl-C): the running ones stop.
pub fn run_points(
    dir: &Path,
    m: &Manifest,
    jobs: &[(usize, &dyn Work)],
    keep_recordings: bool,
    observer: &dyn Observer,
    progress: &(dyn Fn(&Point, &PointRun) + Sync),
    stop: &Stop,
) -> anyhow::Result<Ran> {
    let _drain = stop.drain();
    let started = Instant::now();
    let cpu0 = process_cpu_s();
    let results: Vec<anyhow::Result<PointRun>> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(i, job)| {
            let r = run_point(dir, m, i, job, keep_recordings, observer, stop);
            if let Ok(pr) = &r {
                progress(&m.points[i], pr);
            }
            r
        })
        .collect();
    let mut ran = Ran::default();
    for (r, &(i, _)) in results.into_iter().zip(jobs) {
        match r? {
            PointRun::Skipped => ran.skipped += 1,
            PointRun::Done { .. } => ran.done += 1,
            PointRun::Failed { error } => ran.failed.push(FailedPoint {
                id: m.points[i].id.clone(),
                error,
            }),
            PointRun::Stopped => ran.stopped += 1,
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

/// Removes an experiment's per-run recordings (`*.mcap`, not the `*.train.mcap` of its
/// knowledge bases) from a point's folder `dir`.
pub fn remove_run_recordings(dir: &Path) -> anyhow::Result<()> {
    for e in std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))? {
        let p = e?.path();
        if crate::train::files::is_run_recording(&p) {
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
    }
    Ok(())
}
