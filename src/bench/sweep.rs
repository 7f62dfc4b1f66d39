//! `navrec bench`'s sweep figures: planning, status and report of 10,000 points, the
//! runner's overhead per point, and CPU/wall of a small sweep of trainings. The jobs are run
//! by the caller's [`JobRunner`] (the CLI's).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use super::{figure, Figure};
use crate::sweep::{self, Job, JobRunner, Manifest, OptValue};

/// A runner that does no work, to measure the sweep's own cost per point; it checks and
/// describes points as the runner it wraps does.
struct Idle<'a>(&'a dyn JobRunner);

impl JobRunner for Idle<'_> {
    fn options(&self, job: Job) -> Vec<String> {
        self.0.options(job)
    }
    fn check(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<()> {
        self.0.check(job, options)
    }
    fn run(&self, _: Job, _: &BTreeMap<String, OptValue>, _: &Path, _: bool) -> anyhow::Result<()> {
        Ok(())
    }
    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String {
        self.0.command(job, options, dir)
    }
}

/// A comma-separated list of the numbers `range`.
fn numbers(range: std::ops::Range<usize>) -> String {
    range.map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
}

/// Seconds that `f` takes, and what it returned.
fn timed<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t = Instant::now();
    let r = f();
    (t.elapsed().as_secs_f64(), r)
}

/// Plans an experiment sweep of 100 seeds x 100 test counts.
fn plan_big(out: &mut Vec<Figure>, runner: &dyn JobRunner) -> anyhow::Result<Manifest> {
    let big = format!(
        "job = \"experiment\"\n[base]\nobstacles = \"4\"\napproaches = \"default,flc\"\n[axes]\nseed = [{}]\ntest = [{}]\n",
        numbers(0..100),
        numbers(1..101)
    );
    let (plan_s, m) = timed(|| sweep::plan(&big, runner));
    out.push(figure(
        "sweep: plan 10,000 points",
        plan_s * 1e3,
        "ms",
        "an experiment sweep of 100 seeds x 100 test counts, every point's options parsed and checked".into(),
    ));
    m
}

/// A sweep folder `dir` of the manifest `m` whose points are all done, each with a real
/// point's `report.json` (one small experiment run into `scratch`).
fn fill_done(
    dir: &Path,
    m: &Manifest,
    scratch: &Path,
    runner: &dyn JobRunner,
) -> anyhow::Result<()> {
    let one =
        "job = \"experiment\"\n[base]\nobstacles = \"4\"\ntest = 2\napproaches = \"default,flc\"\n";
    let small = sweep::plan(one, runner)?;
    sweep::write_manifest(scratch, &small, false)?;
    sweep::run_points(scratch, &small, &[0], runner, false, &|_, _| {})?;
    let report = std::fs::read(sweep::point_dir(scratch, &small.points[0].id).join("report.json"))?;
    sweep::write_manifest(dir, m, false)?;
    for p in &m.points {
        let d = sweep::point_dir(dir, &p.id);
        std::fs::create_dir_all(&d)?;
        std::fs::write(d.join("report.json"), &report)?;
        std::fs::write(
            d.join(sweep::DONE),
            format!("{{\"id\":\"{}\",\"wall_s\":0.1}}", p.id),
        )?;
    }
    Ok(())
}

/// The status and the merged report of the done sweep folder `dir`.
fn status_and_report(
    out: &mut Vec<Figure>,
    dir: &Path,
    m: &Manifest,
    runner: &dyn JobRunner,
) -> anyhow::Result<()> {
    let (status_s, st) = timed(|| sweep::status(dir, m));
    out.push(figure(
        "sweep: status of 10,000 points",
        status_s * 1e3,
        "ms",
        format!("{} done, read from the markers", st.done.len()),
    ));
    let (report_s, r) = timed(|| sweep::report::write(dir, m, runner, None));
    out.push(figure(
        "sweep: report of 10,000 points",
        report_s * 1e3,
        "ms",
        format!(
            "{} rows: sweep.md, .csv, .json and the plots",
            r?.rows.len()
        ),
    ));
    Ok(())
}

/// The runner's own cost per point: 1,000 points of a job that does nothing.
fn runner_overhead(
    out: &mut Vec<Figure>,
    dir: &Path,
    runner: &dyn JobRunner,
) -> anyhow::Result<()> {
    let idle = Idle(runner);
    let text = format!(
        "job = \"experiment\"\n[axes]\nseed = [{}]\n",
        numbers(0..1000)
    );
    let m = sweep::plan(&text, &idle)?;
    sweep::write_manifest(dir, &m, false)?;
    let all: Vec<usize> = (0..m.points.len()).collect();
    let (secs, ran) = timed(|| sweep::run_points(dir, &m, &all, &idle, false, &|_, _| {}));
    ran?;
    out.push(figure(
        "sweep: runner overhead per point",
        secs / m.points.len() as f64 * 1e3,
        "ms",
        "1,000 points of a job that does nothing: folder, point.json and done marker, all cores"
            .into(),
    ));
    Ok(())
}

/// CPU/wall of a sweep of four small trainings.
fn training_sweep(out: &mut Vec<Figure>, dir: &Path, runner: &dyn JobRunner) -> anyhow::Result<()> {
    let train = "job = \"train\"\n[base]\napproach = \"ga-flc\"\nobstacles = 4\ngenerations = 4\n[axes]\nseed = [1, 2, 3, 4]\n";
    let m = sweep::plan(train, runner)?;
    sweep::write_manifest(dir, &m, false)?;
    let all: Vec<usize> = (0..m.points.len()).collect();
    let ran = sweep::run_points(dir, &m, &all, runner, false, &|_, _| {})?;
    if let Some(cpu) = ran.cpu_s {
        out.push(figure(
            "sweep: CPU/wall of a sweep of trainings",
            cpu / ran.wall_s.max(1e-9),
            "ratio",
            format!(
                "4 ga-flc trainings (N = 4, 4 generations) on {} threads: {cpu:.2} s CPU in {:.2} s",
                rayon::current_num_threads(),
                ran.wall_s
            ),
        ));
    }
    Ok(())
}

/// The sweep figures; `dir` holds the temporary folders, `runner` runs the jobs.
pub fn figures(dir: &Path, runner: &dyn JobRunner) -> anyhow::Result<Vec<Figure>> {
    let mut out = Vec::new();
    let big = plan_big(&mut out, runner)?;
    let big_dir = dir.join("big");
    fill_done(&big_dir, &big, &dir.join("one"), runner)?;
    status_and_report(&mut out, &big_dir, &big, runner)?;
    runner_overhead(&mut out, &dir.join("idle"), runner)?;
    training_sweep(&mut out, &dir.join("train"), runner)?;
    Ok(out)
}
