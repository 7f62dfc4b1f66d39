//! `navrec experiment`, `navrec report` and `navrec demo`: the paper's comparison as
//! recordings plus a report computed from them.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use super::options::FitnessArg;
use super::options::{ModelArgs, SearchArgs};
use super::{out, Status};
use crate::control::Approach;
use crate::experiment::{self, report, Plan};
use crate::params::RobotParams;
use crate::train::template::ApproachTemplate;

#[derive(Debug, clap::Args)]
pub struct ExperimentArgs {
    /// Cases N, comma-separated.
    #[arg(long, short = 'n', value_delimiter = ',', default_value = "4,8,12,16")]
    pub obstacles: Vec<usize>,
    /// Training scenarios per case (used with --retrain).
    #[arg(long, default_value_t = 100)]
    pub train: u64,
    /// Test scenarios per case.
    #[arg(long, default_value_t = 20)]
    pub test: u64,
    /// Seed offset: test scenario i of a case uses seed 1000000 + seed + i.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Retrain the learned approaches instead of using the shipped knowledge bases.
    #[arg(long)]
    pub retrain: bool,
    /// Approaches to run, comma-separated (default: all seven, the paper's six and A7).
    #[arg(long, value_delimiter = ',')]
    pub approaches: Option<Vec<Approach>>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Fitness of the GA-tuned approaches when retraining (see `navrec train --help`).
    #[arg(long, value_enum, default_value_t = FitnessArg::Eq20)]
    pub fitness: FitnessArg,
    /// Directory of the knowledge bases to use (`<approach>-n<N>.json`; default: the shipped
    /// ones in recordings/kb/).
    #[arg(long)]
    pub kb_dir: Option<PathBuf>,
    /// Eq. 20's early-end penalty when retraining (0 = revision 1's literal Eq. 20).
    #[arg(long, default_value_t = 200.0)]
    pub early_end_penalty: f64,
    /// Seed of the trainings when retraining (default: --seed + 1).
    #[arg(long)]
    pub train_seed: Option<u64>,
    /// How the GA-tuned approaches search when retraining.
    #[command(flatten)]
    pub search: SearchArgs,
    /// Output directory.
    #[arg(long, short = 'o', default_value = "out/experiment")]
    pub out: PathBuf,
    /// Write into a non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Directory of recordings (as written by `navrec experiment`).
    pub dir: PathBuf,
    /// Print the report as JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output directory (replaced if it holds an earlier navrec output).
    #[arg(long, short = 'o', default_value = "out/demo")]
    pub out: PathBuf,
    /// Number of obstacles.
    #[arg(long, short = 'n', default_value_t = 8)]
    pub obstacles: usize,
    /// Test scenarios.
    #[arg(long, default_value_t = 5)]
    pub test: u64,
}

/// Checks that `dir` can be written, refusing a non-empty one unless `force` (or, for the
/// demo, unless it holds an earlier experiment).
fn prepare_dir(dir: &Path, force: bool, replace_own: bool) -> anyhow::Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            bail!("{} exists and is not a directory", dir.display());
        }
        let entries: Vec<_> = std::fs::read_dir(dir)
            .with_context(|| format!("cannot read {}", dir.display()))?
            .filter_map(|e| e.ok())
            .collect();
        let own = dir.join(experiment::MANIFEST).exists();
        let allowed = entries.is_empty() || force || (replace_own && own);
        if !allowed {
            bail!(
                "output directory {} is not empty; use --force to write into it anyway",
                dir.display()
            );
        }
        if own && (force || replace_own) {
            for e in entries {
                let p = e.path();
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                let ours = [".mcap", ".png", ".svg", ".csv", ".rrd"]
                    .iter()
                    .any(|x| name.ends_with(x))
                    || name.starts_with("report.")
                    || name == experiment::MANIFEST;
                if ours && p.is_file() {
                    std::fs::remove_file(&p)
                        .with_context(|| format!("cannot remove {}", p.display()))?;
                }
            }
        }
    } else {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    }
    let probe = dir.join(".navrec-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Runs an experiment; returns (report, interrupted). Ctrl-C stops it cleanly: during a
/// training (`--retrain`) before any run is recorded with the cut-short knowledge base,
/// during the runs after the runs in progress; the report covers what was recorded.
pub fn run_experiment(
    a: &ExperimentArgs,
    replace_own: bool,
) -> anyhow::Result<(report::Report, bool)> {
    run_experiment_with(a, replace_own, false)
}

/// [`run_experiment`], with no progress bar and no messages on stderr but warnings when
/// `quiet` (a sweep's points).
pub fn run_experiment_with(
    a: &ExperimentArgs,
    replace_own: bool,
    quiet: bool,
) -> anyhow::Result<(report::Report, bool)> {
    if a.obstacles.is_empty() || a.obstacles.iter().any(|&n| n > crate::world::MAX_OBSTACLES) {
        bail!(
            "--obstacles must list cases between 0 and {}",
            crate::world::MAX_OBSTACLES
        );
    }
    if a.test == 0 {
        bail!("--test must be at least 1");
    }
    if a.retrain && a.train == 0 {
        bail!("--train must be at least 1");
    }
    if !a.retrain
        && (a.train_seed.is_some() || a.search.changes_the_search() || a.search.budget != 1)
    {
        bail!("--train-seed, --init, --optimizer and --budget change how the learned approaches are trained: they need --retrain");
    }
    prepare_dir(&a.out, a.force, replace_own)?;
    let model = a.model.model();
    let robot = RobotParams::default();
    let approaches = a
        .approaches
        .clone()
        .unwrap_or_else(|| Approach::ALL.to_vec());
    // One scope for the whole experiment: a Ctrl-C during a training also stops the runs.
    let _scope = crate::interrupt::Scope::begin();
    let mut templates = Vec::new();
    let mut trained = Vec::new();
    for &n in &a.obstacles {
        for &ap in &approaches {
            let t = if a.retrain && ap.is_learned() {
                // Train with the paper's budgets into the output directory, then load it.
                let kb = a.out.join(format!("{}-n{n}.json", ap.name()));
                let seed = match a.train_seed {
                    Some(s) => s,
                    None => a.seed.checked_add(1).with_context(|| {
                        format!(
                            "--seed {} is too large (the training seed is seed + 1)",
                            a.seed
                        )
                    })?,
                };
                let mut opts = crate::train::TrainOptions::paper(ap, n, seed);
                opts.scenarios = a.train as usize;
                opts.model = model.clone();
                opts.fitness = a.fitness.into();
                opts.early_end_penalty = a.early_end_penalty;
                a.search.apply(&mut opts);
                opts.validate()?;
                if !quiet {
                    eprintln!("training {ap} for N = {n} on {} scenarios ...", a.train);
                }
                let files = crate::experiment::training::train_to_files(&opts, &kb, None, |_| {})?;
                if files.trained.summary.interrupted || crate::interrupt::requested() {
                    return Err(super::Interrupted(format!(
                        "interrupted during the training of {ap} for N = {n}: no run was recorded (a knowledge base whose training was cut short is never used). Finished trainings: {}. The cut-short knowledge base {} is marked interrupted.",
                        if trained.is_empty() { "none".to_string() } else { trained.join(", ") },
                        kb.display()
                    ))
                    .into());
                }
                trained.push(format!("{ap} N={n}"));
                ApproachTemplate::load(ap, n, Some(&kb), &robot, &model)?
            } else {
                let kb = a
                    .kb_dir
                    .as_ref()
                    .filter(|_| ap.is_learned())
                    .map(|d| d.join(format!("{}-n{n}.json", ap.name())));
                ApproachTemplate::load(ap, n, kb.as_deref(), &robot, &model)?
            };
            if let Some(w) = t.mismatch_warning() {
                eprintln!("{w}");
            }
            templates.push((ap, n, t));
        }
    }
    let plan = Plan::new(a.obstacles.clone(), a.test, a.seed, approaches, model)?;
    let stop = crate::interrupt::flag();
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(plan.runs.len() as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>12} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("recording");
    let started = std::time::Instant::now();
    let done = experiment::execute(&plan, &a.out, &templates, stop, &|_| bar.inc(1))?;
    bar.finish_and_clear();
    if !quiet {
        eprintln!(
            "recorded {} of {} runs into {} in {:.2} s",
            done.written.len(),
            plan.runs.len(),
            a.out.display(),
            started.elapsed().as_secs_f64()
        );
    }
    if done.interrupted && !quiet {
        eprintln!(
            "interrupted: the report below covers what was recorded and lists what is missing"
        );
    }
    let r = crate::experiment::output::write(&a.out)?;
    Ok((r, done.interrupted))
}

pub fn experiment(a: ExperimentArgs) -> anyhow::Result<Status> {
    let (r, interrupted) = run_experiment(&a, false)?;
    out(&format!("report: {}\n", a.out.join("report.md").display()))?;
    summarise(&r)?;
    Ok(if interrupted {
        Status::Interrupted
    } else {
        Status::Ok
    })
}

fn summarise(r: &report::Report) -> anyhow::Result<()> {
    let mut s = String::from("  N  approach             reached  mean(s)  mean w/ failures  paper   stalls  deadlocks  CPU median us\n");
    for c in &r.table {
        s += &format!(
            "{:>3}  A{} {:<18} {:>2}/{:<2}   {:>7}  {:>8.1}          {:>7}  {:>5}  {:>9}  {:>8.1}\n",
            c.obstacles,
            c.approach_number,
            c.approach,
            c.reached,
            c.runs,
            c.mean_s.map(|m| format!("{m:.1}")).unwrap_or_else(|| "-".into()),
            c.mean_with_failures_s,
            c.paper_mean_s.map(|m| format!("{m:.1}")).unwrap_or_else(|| "-".into()),
            c.stalls,
            c.deadlocks,
            c.cpu_median_us
        );
    }
    if !r.missing.is_empty() {
        s += &format!("missing {} planned recordings\n", r.missing.len());
    }
    out(&s)
}

pub fn report(a: ReportArgs) -> anyhow::Result<Status> {
    let r = crate::experiment::output::write(&a.dir)?;
    super::print_left_out(&r.skipped);
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        out(&(serde_json::to_string_pretty(&r)? + "\n"))?;
    } else {
        out(&format!(
            "wrote {}/report.md, report.json, table2.csv, runs.csv and plots\n",
            a.dir.display()
        ))?;
        summarise(&r)?;
    }
    Ok(Status::Ok)
}

pub fn demo(a: DemoArgs) -> anyhow::Result<Status> {
    let started = std::time::Instant::now();
    let args = ExperimentArgs {
        obstacles: vec![a.obstacles],
        train: 100,
        test: a.test,
        seed: 0,
        retrain: false,
        approaches: None,
        model: ModelArgs::default(),
        fitness: FitnessArg::Eq20,
        kb_dir: None,
        early_end_penalty: 200.0,
        train_seed: None,
        search: SearchArgs::default(),
        out: a.out.clone(),
        force: false,
    };
    let (r, interrupted) = run_experiment(&args, true)?;
    summarise(&r)?;
    if interrupted {
        return Ok(Status::Interrupted);
    }
    let d = a.out.display();
    let seed = crate::world::test_seed(0);
    let n = a.obstacles;
    // One scenario under all seven approaches, overlaid in one Rerun recording.
    let rrd = a.out.join(format!("demo-n{n}-s{seed}.rrd"));
    let recs: Vec<crate::record::Recording> = Approach::ALL
        .iter()
        .map(|ap| {
            crate::record::Recording::read(&a.out.join(experiment::run_file_name(*ap, n, seed)))
        })
        .collect::<Result<_, _>>()?;
    crate::replay::save(&recs, &rrd).context("writing the demo .rrd")?;
    let mut guide = format!(
        "\nnavrec demo finished in {:.1} s. What was written to {d}/:\n",
        started.elapsed().as_secs_f64()
    );
    guide += &format!("  *.mcap         one recording per run ({} runs): open them in Foxglove or `navrec inspect`\n", r.runs.len());
    guide += "  report.md      the paper's Table 2 for these runs, next to the paper's numbers, and runs worth a look\n";
    guide += "  report.json, table2.csv, runs.csv, *.png, *.svg   the same as data and plots\n";
    guide += &format!(
        "  {}   scenario {seed} under all seven approaches (A7 is not in the paper), for the Rerun viewer (`rerun {}`)\n",
        rrd.display(),
        rrd.display()
    );
    guide += "\nWhat to run next:\n";
    guide += &format!("  navrec inspect {d}/flc-n{n}-s{seed}.mcap\n");
    guide += &format!("  navrec explain {d}/default-n{n}-s{seed}.mcap\n");
    guide += &format!("  navrec diff {d}/default-n{n}-s{seed}.mcap {d}/ga-flc-n{n}-s{seed}.mcap\n");
    guide += &format!("  navrec replay {d}/*-n{n}-s{seed}.mcap        (needs the Rerun viewer: pip install rerun-sdk==0.36.3)\n");
    guide += "  navrec experiment                             (the full comparison: 4 cases x 7 approaches x 20 scenarios)\n";
    out(&guide)?;
    Ok(Status::Ok)
}
