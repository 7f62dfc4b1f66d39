//! `navrec sweep run|slurm|task|status|report`: parameter studies (docs/SWEEP.md). A sweep
//! file's keys are the long options of `navrec experiment` or `navrec train`; a point's
//! options are parsed by the same clap types as the command line, in-process.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use clap::Args as _;

use super::{out, Status};
use crate::sweep::{self, Job, JobRunner, Manifest, OptValue, PointRun};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub command: SweepCommand,
}

#[derive(Debug, clap::Subcommand)]
pub enum SweepCommand {
    /// Run every point of a sweep file on all local cores (resumable: done points are skipped).
    Run(RunArgs),
    /// Write sbatch scripts for a sweep and submit them as Slurm job arrays plus a merge job.
    Slurm(SlurmArgs),
    /// Run one task of a sweep folder (what an array task runs; any engine that hands out an
    /// integer index can drive it).
    Task(TaskArgs),
    /// Done, failed and missing points of a sweep folder, from the markers alone.
    Status(StatusArgs),
    /// The merged report of a sweep folder (DIR/report/sweep.md, .csv, .json, plots).
    Report(ReportArgs),
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// The sweep folder.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Keep each point's per-run MCAP recordings (default: only its report and knowledge bases).
    #[arg(long)]
    pub keep_recordings: bool,
    /// Write into a folder that holds another sweep (points with the same options are kept).
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct SlurmArgs {
    /// The sweep file (TOML), or with --resume the sweep folder.
    pub file: PathBuf,
    /// The sweep folder (not with --resume).
    #[arg(long, short = 'o')]
    pub out: Option<PathBuf>,
    /// Submit only the tasks holding failed or missing points of the folder FILE.
    #[arg(long)]
    pub resume: bool,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task, as sbatch takes it (e.g. 2:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs of each task (the task's threads).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=4096))]
    pub cpus_per_task: u64,
    /// At most K tasks of an array at once (`%K`).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_parallel: Option<u64>,
    /// Pack points into tasks of about M minutes of estimated work.
    #[arg(long, conflicts_with = "points_per_task")]
    pub task_minutes: Option<f64>,
    /// Pack exactly K points into each task.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub points_per_task: Option<u64>,
    /// Write the scripts and print the sbatch commands without submitting.
    #[arg(long)]
    pub dry_run: bool,
    /// Keep each point's per-run MCAP recordings.
    #[arg(long)]
    pub keep_recordings: bool,
    /// Write into a folder that holds another sweep.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, clap::Args)]
pub struct TaskArgs {
    /// The sweep folder.
    pub dir: PathBuf,
    /// Task index within the array (default: $SLURM_ARRAY_TASK_ID).
    #[arg(long)]
    pub index: Option<usize>,
    /// Added to the index: the array's first task in the manifest.
    #[arg(long, default_value_t = 0)]
    pub offset: usize,
    /// Run this one point instead (by id), e.g. to rerun a failed point.
    #[arg(long, conflicts_with = "index")]
    pub point: Option<String>,
    /// Worker threads (default: $SLURM_CPUS_PER_TASK, else all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Keep each point's per-run MCAP recordings.
    #[arg(long)]
    pub keep_recordings: bool,
}

#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// The sweep folder.
    pub dir: PathBuf,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The sweep folder.
    pub dir: PathBuf,
    /// The column to plot (default: mean_with_failures_s, or objective for train sweeps).
    #[arg(long)]
    pub metric: Option<String>,
}

/// The experiment's arguments as a parser of their own.
#[derive(Debug, clap::Parser)]
#[command(name = "navrec experiment")]
struct ExperimentCli {
    #[command(flatten)]
    args: super::experiment::ExperimentArgs,
}

/// The train command's arguments as a parser of their own.
#[derive(Debug, clap::Parser)]
#[command(name = "navrec train")]
struct TrainCli {
    #[command(flatten)]
    args: super::train::Args,
}

/// The clap command of a job (its arguments only).
fn job_command(job: Job) -> clap::Command {
    let c = clap::Command::new(job.name());
    match job {
        Job::Experiment => super::experiment::ExperimentArgs::augment_args(c),
        Job::Train => super::train::Args::augment_args(c),
    }
}

/// The CLI's knowledge of the jobs.
pub struct CliRunner;

/// A job's long options and whether each is a flag (read from its clap command once).
fn option_kinds(job: Job) -> &'static BTreeMap<String, bool> {
    static KINDS: [std::sync::OnceLock<BTreeMap<String, bool>>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    KINDS[job as usize].get_or_init(|| {
        job_command(job)
            .get_arguments()
            .filter_map(|a| {
                let flag = matches!(a.get_action(), clap::ArgAction::SetTrue);
                a.get_long().map(|l| (l.to_string(), flag))
            })
            .collect()
    })
}

/// The command-line words of a point's options (`--key=value`, a flag as `--key`).
fn argv(job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<Vec<String>> {
    let kinds = option_kinds(job);
    let mut v = vec![format!("navrec {}", job.name())];
    for (k, val) in options {
        let flag = *kinds
            .get(k)
            .with_context(|| format!("unknown option `{k}` for {}", job.name()))?;
        match (val, flag) {
            (OptValue::Flag(true), true) => v.push(format!("--{k}")),
            (OptValue::Flag(false), true) => {}
            (OptValue::Text(t), false) => v.push(format!("--{k}={t}")),
            (OptValue::Flag(b), false) => {
                bail!("`{k}` takes a value, not {b}")
            }
            (OptValue::Text(t), true) => {
                bail!("`{k}` is a flag: give it true or false, not \"{t}\"")
            }
        }
    }
    Ok(v)
}

fn experiment_args(
    options: &BTreeMap<String, OptValue>,
) -> anyhow::Result<super::experiment::ExperimentArgs> {
    let words = argv(Job::Experiment, options)?;
    let cli =
        ExperimentCli::try_parse_from(&words).map_err(|e| anyhow::anyhow!("{}", first_line(&e)))?;
    Ok(cli.args)
}

fn train_args(options: &BTreeMap<String, OptValue>) -> anyhow::Result<super::train::Args> {
    let words = argv(Job::Train, options)?;
    let cli =
        TrainCli::try_parse_from(&words).map_err(|e| anyhow::anyhow!("{}", first_line(&e)))?;
    Ok(cli.args)
}

/// A clap error's message without its usage lines.
fn first_line(e: &clap::Error) -> String {
    e.to_string()
        .lines()
        .next()
        .unwrap_or("")
        .trim_start_matches("error: ")
        .to_string()
}

use clap::Parser as _;

impl JobRunner for CliRunner {
    fn options(&self, job: Job) -> Vec<String> {
        option_kinds(job).keys().cloned().collect()
    }

    fn check(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<()> {
        match job {
            Job::Experiment => {
                let a = experiment_args(options)?;
                let model = a.model.model();
                for &n in &a.obstacles {
                    model.world.check(n, model.field_m)?;
                }
                Ok(())
            }
            Job::Train => {
                let a = train_args(options)?;
                let o = super::train::options(&a)?;
                o.model.world.check(o.case, o.model.field_m)?;
                Ok(())
            }
        }
    }

    fn run(
        &self,
        job: Job,
        options: &BTreeMap<String, OptValue>,
        dir: &Path,
        keep_recordings: bool,
    ) -> anyhow::Result<()> {
        match job {
            Job::Experiment => {
                let mut a = experiment_args(options)?;
                a.out = dir.to_path_buf();
                a.force = true;
                let (_, interrupted) = super::experiment::run(
                    &a,
                    crate::experiment::Existing::Refuse,
                    super::experiment::Show::WarningsOnly,
                )?;
                if interrupted {
                    bail!("interrupted");
                }
                if !keep_recordings {
                    remove_run_recordings(dir)?;
                }
                Ok(())
            }
            Job::Train => {
                let mut a = train_args(options)?;
                a.output = Some(dir.join("kb.json"));
                a.quiet = true;
                super::train::train_quietly(&a)
            }
        }
    }

    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String {
        let mut words = argv(job, options).unwrap_or_default();
        match job {
            Job::Experiment => words.push(format!("-o {}", dir.display())),
            Job::Train => words.push(format!("-o {}", dir.join("kb.json").display())),
        }
        words.join(" ")
    }
}

/// Removes an experiment's per-run recordings (`*.mcap`, not the `*.train.mcap` of its
/// knowledge bases).
fn remove_run_recordings(dir: &Path) -> anyhow::Result<()> {
    for e in std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))? {
        let p = e?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        if name.ends_with(".mcap") && !name.ends_with(".train.mcap") {
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
    }
    Ok(())
}

fn read_sweep_file(path: &Path) -> anyhow::Result<Manifest> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read sweep file {}", path.display()))?;
    sweep::plan(&text, &CliRunner).with_context(|| format!("sweep file {}", path.display()))
}

fn pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        if t == 0 {
            bail!("--threads must be at least 1");
        }
        b = b.num_threads(t);
    }
    b.build().context("cannot start the worker threads")
}

fn ran_summary(ran: &sweep::Ran) -> String {
    let mut s = format!(
        "{} points run, {} already done, {} failed, {} not run; {:.1} s wall",
        ran.done,
        ran.skipped,
        ran.failed.len(),
        ran.not_run,
        ran.wall_s
    );
    if ran.busy > 0 {
        s += &format!(
            "; {} left to another process running them (rerun when it ends)",
            ran.busy
        );
    }
    if let Some(cpu) = ran.cpu_s {
        s += &format!(
            ", {cpu:.1} s CPU (CPU/wall {:.2})",
            cpu / ran.wall_s.max(1e-9)
        );
    }
    s
}

fn run_local(a: RunArgs) -> anyhow::Result<Status> {
    let m = read_sweep_file(&a.file)?;
    sweep::write_manifest(&a.out, &m, a.force)?;
    let bar = if a.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(m.points.len() as u64)
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "sweep [{bar:40}] {pos}/{len} points, {elapsed} elapsed, {eta} left {msg}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    let indices: Vec<usize> = (0..m.points.len()).collect();
    let ran = pool(a.threads)?.install(|| {
        sweep::run_points(
            &a.out,
            &m,
            &indices,
            &CliRunner,
            a.keep_recordings,
            &|p, r| {
                if let PointRun::Failed { error } = r {
                    bar.println(format!(
                        "point {} ({}) failed: {error}",
                        p.id,
                        sweep::axes_text(&p.axes)
                    ));
                }
                bar.inc(1);
            },
        )
    })?;
    bar.finish_and_clear();
    let r = sweep::report::write(&a.out, &m, &CliRunner, None)?;
    out(&format!(
        "{}\nreport: {} ({} of {} points done)\n",
        ran_summary(&ran),
        a.out.join("report").join("sweep.md").display(),
        r.done,
        r.points
    ))?;
    finish(&ran)
}

fn finish(ran: &sweep::Ran) -> anyhow::Result<Status> {
    if ran.not_run > 0 && crate::interrupt::draining() {
        return Ok(Status::Interrupted);
    }
    if !ran.failed.is_empty() {
        bail!(
            "{} point(s) failed (see `navrec sweep status`): {}",
            ran.failed.len(),
            ran.failed
                .iter()
                .map(|(id, e)| format!("{id}: {e}"))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    Ok(Status::Ok)
}

fn slurm(a: SlurmArgs) -> anyhow::Result<Status> {
    let packing = match (a.points_per_task, a.task_minutes) {
        (Some(k), _) => sweep::slurm::Packing::PointsPerTask(k as usize),
        (None, Some(m)) if m.is_finite() && m > 0.0 => sweep::slurm::Packing::TaskMinutes {
            minutes: m,
            cpus: a.cpus_per_task as usize,
        },
        (None, Some(m)) => bail!("--task-minutes {m} must be a number above 0"),
        (None, None) => sweep::slurm::Packing::TaskMinutes {
            minutes: 30.0,
            cpus: a.cpus_per_task as usize,
        },
    };
    let (dir, mut m, tasks) = if a.resume {
        if a.out.is_some() {
            bail!("--resume takes the sweep folder as its argument, not -o");
        }
        let dir = a.file.clone();
        let m = sweep::read_manifest(&dir)?;
        let st = sweep::status(&dir, &m);
        if st.tasks_to_rerun.is_empty() {
            out(&format!(
                "every point of {} is done: nothing to submit\n",
                dir.display()
            ))?;
            return Ok(Status::Ok);
        }
        (dir, m, st.tasks_to_rerun)
    } else {
        let Some(dir) = a.out.clone() else {
            bail!("navrec sweep slurm needs -o DIR (the sweep folder)");
        };
        let mut m = read_sweep_file(&a.file)?;
        m.tasks = sweep::slurm::pack(&m, packing);
        let tasks = (0..m.tasks.len()).collect();
        (dir, m, tasks)
    };
    let max = if a.dry_run {
        sweep::slurm::max_array_size().unwrap_or(1001)
    } else {
        sweep::slurm::max_array_size()?
    };
    if !a.resume {
        m.arrays = sweep::slurm::blocks(m.tasks.len(), max);
        sweep::write_manifest(&dir, &m, a.force)?;
    } else if m.arrays.iter().any(|b| b.tasks > max) {
        bail!(
            "the sweep's arrays were planned for a larger MaxArraySize than this cluster's {max}"
        );
    }
    let abs = |p: &Path| -> anyhow::Result<PathBuf> {
        Ok(if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir()?.join(p)
        })
    };
    let o = sweep::slurm::SubmitOptions {
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task as usize,
        max_parallel: a.max_parallel.map(|k| k as usize),
        dry_run: a.dry_run,
        navrec: std::env::current_exe().context("cannot find the navrec binary")?,
        chdir: std::env::current_dir()?,
        keep_recordings: a.keep_recordings,
    };
    let subs = sweep::slurm::submit(&abs(&dir)?, &m, &tasks, &o)?;
    let mut s = format!(
        "{} points in {} tasks, {} array(s) of at most {max} (MaxArraySize)\n",
        m.points.len(),
        m.tasks.len(),
        m.arrays.len()
    );
    for sub in &subs {
        let what = sub
            .array
            .as_ref()
            .map(|x| format!("--array={x}"))
            .unwrap_or_else(|| "merge".into());
        match &sub.job_id {
            Some(id) => s += &format!("submitted {} {what}: job {id}\n", sub.script),
            None => s += &format!("sbatch --parsable {} {}\n", sub.args.join(" "), sub.script),
        }
    }
    s += &format!(
        "logs: {}/logs/%A_%a.out; status: navrec sweep status {}\n",
        dir.display(),
        dir.display()
    );
    out(&s)?;
    Ok(Status::Ok)
}

fn task(a: TaskArgs) -> anyhow::Result<Status> {
    let m = sweep::read_manifest(&a.dir)?;
    let indices: Vec<usize> = match &a.point {
        Some(id) => vec![m
            .points
            .iter()
            .position(|p| &p.id == id)
            .with_context(|| format!("no point {id} in {}", a.dir.display()))?],
        None => {
            let index = match a.index {
                Some(i) => i,
                None => std::env::var("SLURM_ARRAY_TASK_ID")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .context("no task index: pass --index I or set SLURM_ARRAY_TASK_ID")?,
            };
            let t = index
                .checked_add(a.offset)
                .context("--index + --offset overflows")?;
            sweep::task_points(&m, t)?.to_vec()
        }
    };
    let threads = a.threads.or_else(|| {
        std::env::var("SLURM_CPUS_PER_TASK")
            .ok()
            .and_then(|v| v.parse().ok())
    });
    let ran = pool(threads)?.install(|| {
        sweep::run_points(
            &a.dir,
            &m,
            &indices,
            &CliRunner,
            a.keep_recordings,
            &|p, r| match r {
                PointRun::Done { wall_s } => eprintln!("point {} done in {wall_s:.1} s", p.id),
                PointRun::Failed { error } => eprintln!("point {} failed: {error}", p.id),
                PointRun::Skipped => eprintln!("point {} already done", p.id),
                PointRun::NotRun => eprintln!("point {} not run (interrupted)", p.id),
                PointRun::Busy => {
                    eprintln!("point {} is being run by another process: left to it", p.id)
                }
            },
        )
    })?;
    out(&(ran_summary(&ran) + "\n"))?;
    finish(&ran)
}

fn status(a: StatusArgs) -> anyhow::Result<Status> {
    let m = sweep::read_manifest(&a.dir)?;
    let st = sweep::status(&a.dir, &m);
    if a.json {
        out(&(serde_json::to_string_pretty(&st)? + "\n"))?;
        return Ok(Status::Ok);
    }
    let mut s = format!(
        "{}: {} points, {} done, {} failed, {} missing\n",
        a.dir.display(),
        st.points,
        st.done.len(),
        st.failed.len(),
        st.missing.len()
    );
    for (id, e) in &st.failed {
        s += &format!(
            "  failed {id}: {e}\n    rerun: navrec sweep task {} --point {id}\n",
            a.dir.display()
        );
    }
    for id in st.missing.iter().take(20) {
        s += &format!("  missing {id}\n");
    }
    if st.missing.len() > 20 {
        s += &format!("  ... and {} more missing\n", st.missing.len() - 20);
    }
    if !st.tasks_to_rerun.is_empty() {
        s += &format!(
            "  tasks to rerun: {} (navrec sweep run, or navrec sweep slurm {} --resume)\n",
            sweep::slurm::array_list(&st.tasks_to_rerun, None),
            a.dir.display()
        );
    }
    out(&s)?;
    Ok(Status::Ok)
}

fn report(a: ReportArgs) -> anyhow::Result<Status> {
    let m = sweep::read_manifest(&a.dir)?;
    let r = sweep::report::write(&a.dir, &m, &CliRunner, a.metric.as_deref())?;
    out(&format!(
        "wrote {}/report/sweep.md, sweep.csv, sweep.json ({} of {} points done, {} rows)\n",
        a.dir.display(),
        r.done,
        r.points,
        r.rows.len()
    ))?;
    Ok(Status::Ok)
}

pub fn run(a: Args) -> anyhow::Result<Status> {
    match a.command {
        SweepCommand::Run(a) => run_local(a),
        SweepCommand::Slurm(a) => slurm(a),
        SweepCommand::Task(a) => task(a),
        SweepCommand::Status(a) => status(a),
        SweepCommand::Report(a) => report(a),
    }
}

/// A runner that does no work, to measure the sweep's own cost per point.
struct Idle;

impl JobRunner for Idle {
    fn options(&self, job: Job) -> Vec<String> {
        CliRunner.options(job)
    }
    fn check(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<()> {
        CliRunner.check(job, options)
    }
    fn run(&self, _: Job, _: &BTreeMap<String, OptValue>, _: &Path, _: bool) -> anyhow::Result<()> {
        Ok(())
    }
    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String {
        CliRunner.command(job, options, dir)
    }
}

/// `navrec bench`'s sweep figures: planning, status and report of 10,000 points, the
/// runner's overhead per point, and CPU/wall of a small sweep of trainings. `dir` holds
/// the temporary folders.
pub fn bench(dir: &Path) -> anyhow::Result<Vec<crate::bench::Figure>> {
    let fig = |what: &str, value: f64, unit: &str, workload: String| crate::bench::Figure {
        what: what.into(),
        value,
        unit: unit.into(),
        workload,
    };
    let mut out = Vec::new();
    let seeds: Vec<String> = (0..100).map(|i| i.to_string()).collect();
    let tests: Vec<String> = (1..=100).map(|i| i.to_string()).collect();
    let big = format!(
        "job = \"experiment\"\n[base]\nobstacles = \"4\"\napproaches = \"default,flc\"\n[axes]\nseed = [{}]\ntest = [{}]\n",
        seeds.join(", "),
        tests.join(", ")
    );
    let t = Instant::now();
    let m = sweep::plan(&big, &CliRunner)?;
    let plan_s = t.elapsed().as_secs_f64();
    out.push(fig(
        "sweep: plan 10,000 points",
        plan_s * 1e3,
        "ms",
        "an experiment sweep of 100 seeds x 100 test counts, every point's options parsed and checked".into(),
    ));
    // 10,000 done points, each with a real point's report.json.
    let one =
        "job = \"experiment\"\n[base]\nobstacles = \"4\"\ntest = 2\napproaches = \"default,flc\"\n";
    let small = sweep::plan(one, &CliRunner)?;
    let sdir = dir.join("one");
    sweep::write_manifest(&sdir, &small, false)?;
    sweep::run_points(&sdir, &small, &[0], &CliRunner, false, &|_, _| {})?;
    let report = std::fs::read(sweep::point_dir(&sdir, &small.points[0].id).join("report.json"))?;
    let bdir = dir.join("big");
    sweep::write_manifest(&bdir, &m, false)?;
    for p in &m.points {
        let d = sweep::point_dir(&bdir, &p.id);
        std::fs::create_dir_all(&d)?;
        std::fs::write(d.join("report.json"), &report)?;
        std::fs::write(
            d.join(sweep::DONE),
            format!("{{\"id\":\"{}\",\"wall_s\":0.1}}", p.id),
        )?;
    }
    let t = Instant::now();
    let st = sweep::status(&bdir, &m);
    let status_s = t.elapsed().as_secs_f64();
    out.push(fig(
        "sweep: status of 10,000 points",
        status_s * 1e3,
        "ms",
        format!("{} done, read from the markers", st.done.len()),
    ));
    let t = Instant::now();
    let r = sweep::report::write(&bdir, &m, &CliRunner, None)?;
    let report_s = t.elapsed().as_secs_f64();
    out.push(fig(
        "sweep: report of 10,000 points",
        report_s * 1e3,
        "ms",
        format!("{} rows: sweep.md, .csv, .json and the plots", r.rows.len()),
    ));
    // The runner's own cost per point: 1,000 points of a job that does nothing.
    let idle_text = format!(
        "job = \"experiment\"\n[axes]\nseed = [{}]\n",
        (0..1000)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let im = sweep::plan(&idle_text, &Idle)?;
    let idir = dir.join("idle");
    sweep::write_manifest(&idir, &im, false)?;
    let all: Vec<usize> = (0..im.points.len()).collect();
    let t = Instant::now();
    sweep::run_points(&idir, &im, &all, &Idle, false, &|_, _| {})?;
    let per = t.elapsed().as_secs_f64() / im.points.len() as f64;
    out.push(fig(
        "sweep: runner overhead per point",
        per * 1e3,
        "ms",
        "1,000 points of a job that does nothing: folder, point.json and done marker, all cores"
            .into(),
    ));
    // CPU/wall of a sweep of trainings.
    let train = "job = \"train\"\n[base]\napproach = \"ga-flc\"\nobstacles = 4\ngenerations = 4\n[axes]\nseed = [1, 2, 3, 4]\n";
    let tm = sweep::plan(train, &CliRunner)?;
    let tdir = dir.join("train");
    sweep::write_manifest(&tdir, &tm, false)?;
    let all: Vec<usize> = (0..tm.points.len()).collect();
    let ran = sweep::run_points(&tdir, &tm, &all, &CliRunner, false, &|_, _| {})?;
    if let Some(cpu) = ran.cpu_s {
        out.push(fig(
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
    Ok(out)
}
