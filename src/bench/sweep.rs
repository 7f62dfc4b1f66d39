//! `navrec bench`'s sweep figures: planning, status and report of 10,000 points, the
//! runner's overhead per point, and CPU/wall of a small sweep of trainings. The points are
//! parsed by the caller's [`JobSyntax`] (the CLI's).

use std::path::Path;
use std::time::Instant;

use super::{figure, Figure};
use crate::experiment::{Observer, Silent};
use crate::interrupt::Stop;
use crate::sweep::{self, JobSyntax, Manifest, Work};

/// Work that does nothing, to measure the sweep's own cost per point.
struct Idle;

impl Work for Idle {
    fn run(&self, _: &Path, _: bool, _: &dyn Observer, _: &Stop) -> anyhow::Result<()> {
        Ok(())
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
fn plan_big(out: &mut Vec<Figure>, syntax: &dyn JobSyntax) -> anyhow::Result<Manifest> {
    let big = format!(
        "job = \"experiment\"\n[base]\nobstacles = \"4\"\napproaches = \"default,flc\"\n[axes]\nseed = [{}]\ntest = [{}]\n",
        numbers(0..100),
        numbers(1..101)
    );
    let (plan_s, planned) = timed(|| sweep::plan(&big, syntax));
    out.push(figure(
        "sweep: plan 10,000 points",
        plan_s * 1e3,
        "ms",
        "an experiment sweep of 100 seeds x 100 test counts, every point's options parsed and checked".into(),
    ));
    Ok(planned?.manifest)
}

/// A sweep folder `dir` of the manifest `m` whose points are all done, each with a real
/// point's `report.json` (one small experiment run into `scratch`).
fn fill_done(
    dir: &Path,
    m: &Manifest,
    scratch: &Path,
    syntax: &dyn JobSyntax,
) -> anyhow::Result<()> {
    let one =
        "job = \"experiment\"\n[base]\nobstacles = \"4\"\ntest = 2\napproaches = \"default,flc\"\n";
    let small = sweep::plan(one, syntax)?;
    sweep::write_manifest(scratch, &small.manifest, false)?;
    sweep::run_points(
        scratch,
        &small.manifest,
        &small.all_jobs(),
        false,
        &Silent,
        &|_, _| {},
        &Stop::new(),
    )?;
    let id = &small.manifest.points[0].id;
    let report = std::fs::read(sweep::point_dir(scratch, id).join("report.json"))?;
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
    syntax: &dyn JobSyntax,
) -> anyhow::Result<()> {
    let (status_s, st) = timed(|| sweep::status(dir, m));
    out.push(figure(
        "sweep: status of 10,000 points",
        status_s * 1e3,
        "ms",
        format!("{} done, read from the markers", st.done.len()),
    ));
    let (report_s, r) = timed(|| sweep::report::write(dir, m, syntax, None));
    out.push(figure(
        "sweep: report of 10,000 points",
        report_s * 1e3,
        "ms",
        format!(
            "{} rows: sweep.md, .html, .csv, .json and the plots",
            r?.rows.len()
        ),
    ));
    let page = dir.join("report").join("sweep.html");
    let bytes = std::fs::metadata(&page)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", page.display()))?
        .len();
    out.push(figure(
        "sweep: size of the page sweep.html of 10,000 points",
        bytes as f64 / 1e6,
        "MB",
        "the same report: every point's axes, outcomes, comparison and command inline, its heatmap, parallel coordinates and points table (target: under 10 MB)".into(),
    ));
    Ok(())
}

/// The runner's own cost per point: 1,000 points of a job that does nothing.
fn runner_overhead(
    out: &mut Vec<Figure>,
    dir: &Path,
    syntax: &dyn JobSyntax,
) -> anyhow::Result<()> {
    let text = format!(
        "job = \"experiment\"\n[axes]\nseed = [{}]\n",
        numbers(0..1000)
    );
    let m = sweep::plan(&text, syntax)?.manifest;
    sweep::write_manifest(dir, &m, false)?;
    let all: Vec<(usize, &dyn Work)> = (0..m.points.len())
        .map(|i| (i, &Idle as &dyn Work))
        .collect();
    let (secs, ran) =
        timed(|| sweep::run_points(dir, &m, &all, false, &Silent, &|_, _| {}, &Stop::new()));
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
fn training_sweep(out: &mut Vec<Figure>, dir: &Path, syntax: &dyn JobSyntax) -> anyhow::Result<()> {
    let train = "job = \"train\"\n[base]\napproach = \"ga-flc\"\nobstacles = 4\ngenerations = 4\n[axes]\nseed = [1, 2, 3, 4]\n";
    let planned = sweep::plan(train, syntax)?;
    sweep::write_manifest(dir, &planned.manifest, false)?;
    let ran = sweep::run_points(
        dir,
        &planned.manifest,
        &planned.all_jobs(),
        false,
        &Silent,
        &|_, _| {},
        &Stop::new(),
    )?;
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

/// The sweep figures; `dir` holds the temporary folders, `syntax` parses the points.
pub fn figures(dir: &Path, syntax: &dyn JobSyntax) -> anyhow::Result<Vec<Figure>> {
    let mut out = Vec::new();
    let big = plan_big(&mut out, syntax)?;
    let big_dir = dir.join("big");
    fill_done(&big_dir, &big, &dir.join("one"), syntax)?;
    status_and_report(&mut out, &big_dir, &big, syntax)?;
    runner_overhead(&mut out, &dir.join("idle"), syntax)?;
    training_sweep(&mut out, &dir.join("train"), syntax)?;
    Ok(out)
}
