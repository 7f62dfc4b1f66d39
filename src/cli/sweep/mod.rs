//! `navrec sweep run|slurm|task|status|report`: parameter studies (docs/SWEEP.md). A sweep
//! file's keys are the long options of `navrec experiment` or `navrec train`; a point's
//! options are parsed by the same clap types as the command line, in-process.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use super::{out, Exit};
use crate::interrupt::Stop;
use crate::sweep::slurm::{self, Packing, SubmitOptions};
use crate::sweep::{self, PointRun};

mod runner;

pub use runner::CliSyntax;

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
    /// The merged report of a sweep folder (DIR/report/sweep.md, sweep.html, .csv, .json, plots).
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
        ran.stopped,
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

fn run_local(a: RunArgs) -> anyhow::Result<Exit> {
    let planned = sweep::plan_file(&a.file, &CliSyntax)?;
    let m = &planned.manifest;
    sweep::write_manifest(&a.out, m, a.force)?;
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
    let ran = pool(a.threads)?.install(|| {
        sweep::run_points(
            &a.out,
            m,
            &planned.all_jobs(),
            a.keep_recordings,
            &Warnings,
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
            &Stop::ctrl_c(),
        )
    })?;
    bar.finish_and_clear();
    let r = sweep::report::write(&a.out, m, &CliSyntax, None)?;
    out(&format!(
        "{}\nreport: {} ({} of {} points done)\n",
        ran_summary(&ran),
        a.out.join("report").join("sweep.md").display(),
        r.done,
        r.points
    ))?;
    finish(&ran)
}

/// What a sweep's points show while they run: warnings only (the sweep shows its own
/// progress).
struct Warnings;

impl crate::experiment::Observer for Warnings {
    fn warning(&self, message: &str) {
        eprintln!("{message}");
    }
}

fn finish(ran: &sweep::Ran) -> anyhow::Result<Exit> {
    // A point stops only at a request to stop (Ctrl-C).
    if ran.stopped > 0 {
        return Ok(Exit::Interrupted);
    }
    if !ran.failed.is_empty() {
        bail!(
            "{} point(s) failed (see `navrec sweep status`): {}",
            ran.failed.len(),
            ran.failed
                .iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    Ok(Exit::Ok)
}

/// The packing of `--points-per-task` or `--task-minutes` (default: 30 minutes).
fn packing(a: &SlurmArgs) -> anyhow::Result<Packing> {
    let cpus = a.cpus_per_task as usize;
    Ok(match (a.points_per_task, a.task_minutes) {
        (Some(k), _) => Packing::PointsPerTask(k as usize),
        (None, Some(m)) if m.is_finite() && m > 0.0 => Packing::TaskMinutes { minutes: m, cpus },
        (None, Some(m)) => bail!("--task-minutes {m} must be a number above 0"),
        (None, None) => Packing::TaskMinutes {
            minutes: 30.0,
            cpus,
        },
    })
}

fn slurm(a: SlurmArgs) -> anyhow::Result<Exit> {
    let packing = packing(&a)?;
    let o = SubmitOptions {
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task as usize,
        max_parallel: a.max_parallel.map(|k| k as usize),
        dry_run: a.dry_run,
        navrec: std::env::current_exe().context("cannot find the navrec binary")?,
        chdir: std::env::current_dir()?,
        keep_recordings: a.keep_recordings,
    };
    let (dir, submitted) = if a.resume {
        if a.out.is_some() {
            bail!("--resume takes the sweep folder as its argument, not -o");
        }
        let Some(submitted) = slurm::resubmit(&a.file, &o)? else {
            out(&format!(
                "every point of {} is done: nothing to submit\n",
                a.file.display()
            ))?;
            return Ok(Exit::Ok);
        };
        (&a.file, submitted)
    } else {
        let Some(dir) = &a.out else {
            bail!("navrec sweep slurm needs -o DIR (the sweep folder)");
        };
        let submitted = slurm::submit_file(&a.file, dir, &CliSyntax, packing, a.force, &o)?;
        (dir, submitted)
    };
    out(&submitted_text(dir, &submitted))?;
    Ok(Exit::Ok)
}

/// What `sweep slurm` submitted (or would submit), and where to look next.
fn submitted_text(dir: &Path, submitted: &slurm::Submitted) -> String {
    let m = &submitted.manifest;
    let mut s = format!(
        "{} points in {} tasks, {} array(s) of at most {} (MaxArraySize)\n",
        m.points.len(),
        m.tasks.len(),
        m.arrays.len(),
        submitted.max_array
    );
    for sub in &submitted.submissions {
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
    s
}

/// The global task number of `--index` (default: $SLURM_ARRAY_TASK_ID) plus `--offset`.
fn task_number(a: &TaskArgs) -> anyhow::Result<usize> {
    let index = match a.index {
        Some(i) => i,
        None => std::env::var("SLURM_ARRAY_TASK_ID")
            .ok()
            .and_then(|v| v.parse().ok())
            .context("no task index: pass --index I or set SLURM_ARRAY_TASK_ID")?,
    };
    index
        .checked_add(a.offset)
        .context("--index + --offset overflows")
}

fn task(a: TaskArgs) -> anyhow::Result<Exit> {
    let m = sweep::read_manifest(&a.dir)?;
    let indices = match &a.point {
        Some(id) => vec![sweep::point_index(&m, &a.dir, id)?],
        None => sweep::task_points(&m, task_number(&a)?)?.to_vec(),
    };
    let threads = a.threads.or_else(|| {
        std::env::var("SLURM_CPUS_PER_TASK")
            .ok()
            .and_then(|v| v.parse().ok())
    });
    let jobs = sweep::jobs_of(&m, &indices, &CliSyntax)?;
    let jobs = sweep::indexed(&indices, &jobs);
    let ran = pool(threads)?.install(|| {
        sweep::run_points(
            &a.dir,
            &m,
            &jobs,
            a.keep_recordings,
            &Warnings,
            &|p, r| match r {
                PointRun::Done { wall_s } => eprintln!("point {} done in {wall_s:.1} s", p.id),
                PointRun::Failed { error } => eprintln!("point {} failed: {error}", p.id),
                PointRun::Skipped => eprintln!("point {} already done", p.id),
                PointRun::Stopped => eprintln!("point {} not run (interrupted)", p.id),
                PointRun::Busy => {
                    eprintln!("point {} is being run by another process: left to it", p.id)
                }
            },
            &Stop::ctrl_c(),
        )
    })?;
    out(&(ran_summary(&ran) + "\n"))?;
    finish(&ran)
}

fn status(a: StatusArgs) -> anyhow::Result<Exit> {
    let m = sweep::read_manifest(&a.dir)?;
    let st = sweep::status(&a.dir, &m);
    if a.json {
        out(&(serde_json::to_string_pretty(&st)? + "\n"))?;
        return Ok(Exit::Ok);
    }
    let mut s = format!(
        "{}: {} points, {} done, {} failed, {} missing\n",
        a.dir.display(),
        st.points,
        st.done.len(),
        st.failed.len(),
        st.missing.len()
    );
    for f in &st.failed {
        s += &format!(
            "  failed {f}\n    rerun: navrec sweep task {} --point {}\n",
            a.dir.display(),
            f.id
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
            slurm::array_list(&st.tasks_to_rerun, None),
            a.dir.display()
        );
    }
    out(&s)?;
    Ok(Exit::Ok)
}

fn report(a: ReportArgs) -> anyhow::Result<Exit> {
    let m = sweep::read_manifest(&a.dir)?;
    let r = sweep::report::write(&a.dir, &m, &CliSyntax, a.metric.as_deref())?;
    out(&format!(
        "wrote {}/report/sweep.md, sweep.html, sweep.csv, sweep.json ({} of {} points done, {} rows)\n",
        a.dir.display(),
        r.done,
        r.points,
        r.rows.len()
    ))?;
    Ok(Exit::Ok)
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    match a.command {
        SweepCommand::Run(a) => run_local(a),
        SweepCommand::Slurm(a) => slurm(a),
        SweepCommand::Task(a) => task(a),
        SweepCommand::Status(a) => status(a),
        SweepCommand::Report(a) => report(a),
    }
}
