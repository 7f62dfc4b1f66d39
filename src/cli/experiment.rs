//! `navrec experiment`, `navrec report` and `navrec demo`: the paper's comparison as
//! recordings plus a report computed from them.

use std::path::PathBuf;

use anyhow::{bail, Context};

use super::options::FitnessArg;
use super::options::{ModelArgs, SearchArgs};
use super::{out, Exit};
use crate::control::Approach;
use crate::experiment::{self, report, Existing, Knowledge, Retrain};
use crate::interrupt::Stop;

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
    /// Eq. 20's early-end penalty per step not completed, when retraining (0 = Eq. 20 as
    /// printed).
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

impl ExperimentArgs {
    /// The experiment these arguments ask for, writing into `--out` as `existing` allows
    /// (`--force` makes it `Overwrite`).
    pub fn spec(&self, existing: Existing) -> anyhow::Result<experiment::Spec> {
        let search = self.search.search();
        let knowledge = if self.retrain {
            let seed = match self.train_seed {
                Some(s) => s,
                None => Retrain::default_seed(self.seed).context("--seed")?,
            };
            Knowledge::Retrain(Retrain {
                scenarios: self.train,
                seed,
                fitness: self.fitness.into(),
                early_end_penalty: self.early_end_penalty,
                search,
            })
        } else if self.train_seed.is_some() || !search.is_paper() {
            bail!("--train-seed, --init, --optimizer and --budget change how the learned approaches are trained: they need --retrain");
        } else if let Some(d) = &self.kb_dir {
            Knowledge::Dir(d.clone())
        } else {
            Knowledge::Shipped
        };
        Ok(experiment::Spec {
            obstacles: self.obstacles.clone(),
            test: self.test,
            seed: self.seed,
            approaches: self
                .approaches
                .clone()
                .unwrap_or_else(|| Approach::ALL.to_vec()),
            model: self.model.model(),
            knowledge,
            out: self.out.clone(),
            existing: if self.force {
                Existing::Overwrite
            } else {
                existing
            },
        })
    }
}

/// The experiment's progress on stderr: a bar of the runs, the trainings and warnings.
struct Progress {
    bar: indicatif::ProgressBar,
}

impl Progress {
    fn new() -> Self {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg:>12} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Self { bar }
    }
}

impl experiment::Observer for Progress {
    fn training(&self, approach: Approach, n: usize, scenarios: u64) {
        eprintln!("training {approach} for N = {n} on {scenarios} scenarios ...");
    }
    fn warning(&self, message: &str) {
        eprintln!("{message}");
    }
    fn recording(&self, runs: usize) {
        // Set here, not at creation: a message draws the bar, which would sit among the
        // trainings' lines.
        self.bar.set_message("recording");
        self.bar.set_length(runs as u64);
        self.bar.reset_elapsed();
    }
    fn recorded(&self, _run: &experiment::PlannedRun) {
        self.bar.inc(1);
    }
}

/// Runs an experiment. Ctrl-C stops it cleanly: during a training (`--retrain`) before any
/// run is recorded with the cut-short knowledge base, during the runs after the runs in
/// progress (`recorded.interrupted`); the report covers what was recorded.
fn run(a: &ExperimentArgs, existing: Existing) -> anyhow::Result<experiment::Finished> {
    let spec = a.spec(existing)?;
    let progress = Progress::new();
    let done = experiment::run(&spec, &progress, &Stop::ctrl_c()).map_err(in_flags)?;
    progress.bar.finish_and_clear();
    eprintln!(
        "recorded {} of {} runs into {} in {:.2} s",
        done.recorded.written.len(),
        done.plan.runs.len(),
        a.out.display(),
        done.recording_s
    );
    if done.recorded.interrupted {
        eprintln!(
            "interrupted: the report below covers what was recorded and lists what is missing"
        );
    }
    Ok(done)
}

/// An experiment's error in the command line's words: a spec error names its flag.
fn in_flags(e: anyhow::Error) -> anyhow::Error {
    use experiment::SpecError as E;
    let Some(s) = e.downcast_ref::<E>() else {
        return e;
    };
    anyhow::anyhow!(match s {
        E::Cases { max } => format!("--obstacles must list cases between 0 and {max}"),
        E::NoTests => "--test must be at least 1".into(),
        E::NoTrainingScenarios => "--train must be at least 1".into(),
        E::NoApproaches => "--approaches must name at least one approach".into(),
        E::StandardOutput => {
            "an experiment writes a folder of files: -o - (standard output) cannot hold them".into()
        }
        E::NotEmpty { dir } => format!(
            "output directory {} is not empty; use --force to write into it anyway",
            dir.display()
        ),
    })
}

pub fn experiment(a: ExperimentArgs) -> anyhow::Result<Exit> {
    let done = run(&a, Existing::Refuse)?;
    out(&format!(
        "report: {} (and {})\n",
        a.out.join("report.md").display(),
        a.out.join("report.html").display()
    ))?;
    summarise(&done.report)?;
    Ok(if done.recorded.interrupted {
        Exit::Interrupted
    } else {
        Exit::Ok
    })
}

fn summarise(r: &report::Report) -> anyhow::Result<()> {
    let mut s = format!(
        "{:>3}  {:<21} {:>7}  {:>7}  {:>16}  {:>7}  {:>6}  {:>9}  {:>13}\n",
        "N",
        "approach",
        "reached",
        "mean(s)",
        "mean w/ failures",
        "paper",
        "stalls",
        "deadlocks",
        "CPU median us"
    );
    for c in &r.table {
        // Approach's Display writes its name without padding: pad the text.
        let approach = format!("A{} {}", c.approach_number, c.approach);
        s += &format!(
            "{:>3}  {approach:<21} {:>7}  {:>7}  {:>16.1}  {:>7}  {:>6}  {:>9}  {:>13.1}\n",
            c.obstacles,
            format!("{}/{}", c.reached, c.runs),
            c.mean_s
                .map(|m| format!("{m:.1}"))
                .unwrap_or_else(|| "-".into()),
            c.mean_with_failures_s,
            c.paper_mean_s
                .map(|m| format!("{m:.1}"))
                .unwrap_or_else(|| "-".into()),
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

pub fn report(a: ReportArgs) -> anyhow::Result<Exit> {
    let r = experiment::write_report(&a.dir)?;
    super::print_left_out(&r.skipped);
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        out(&(serde_json::to_string_pretty(&r)? + "\n"))?;
    } else {
        out(&format!(
            "wrote {}/report.md, report.html, report.json, table2.csv, runs.csv and plots\n",
            a.dir.display()
        ))?;
        summarise(&r)?;
    }
    Ok(Exit::Ok)
}

pub fn demo(a: DemoArgs) -> anyhow::Result<Exit> {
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
    let done = run(&args, Existing::ReplaceOwn)?;
    summarise(&done.report)?;
    if done.recorded.interrupted {
        return Ok(Exit::Interrupted);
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
    guide += &format!("  *.mcap         one recording per run ({} runs): open them in Foxglove or `navrec inspect`\n", done.report.runs.len());
    guide += "  report.html    the report as one page for a browser: Table 2 beside the paper's, the comparisons, the paths, every run\n";
    guide += "  report.md      the paper's Table 2 for these runs, next to the paper's numbers, and runs worth a look\n";
    guide += "  report.json, table2.csv, runs.csv, *.png, *.svg   the same as data and plots\n";
    guide += &format!(
        "  {}   scenario {seed} under all seven approaches (A7 is not in the paper), for the Rerun viewer (`rerun {}`)\n",
        rrd.display(),
        rrd.display()
    );
    guide += "\nWhat to run next:\n";
    guide += &format!("  open {d}/report.html in a browser              (it needs no network)\n");
    guide += &format!("  navrec inspect {d}/flc-n{n}-s{seed}.mcap\n");
    guide += &format!("  navrec explain {d}/default-n{n}-s{seed}.mcap\n");
    guide += &format!("  navrec diff {d}/default-n{n}-s{seed}.mcap {d}/ga-flc-n{n}-s{seed}.mcap\n");
    guide += &format!("  navrec replay {d}/*-n{n}-s{seed}.mcap        (needs the Rerun viewer: pip install rerun-sdk==0.36.3)\n");
    guide += "  navrec experiment                             (the full comparison: 4 cases x 7 approaches x 20 scenarios)\n";
    out(&guide)?;
    Ok(Exit::Ok)
}
