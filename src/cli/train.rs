//! `navrec train`: train a learned approach on the training scenarios of a case and write
//! its knowledge base (JSON) and training recording (`<KB>.train.mcap`).

use super::options::{FitnessArg, ModelArgs, SearchArgs};
use std::path::PathBuf;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::{out, Exit};
use crate::control::Approach;
use crate::interrupt::Stop;
use crate::train::{kb, Budgets, TrainError, TrainOptions, TrainRequest};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Approach to train: nn-flc, ga-flc or ga-anfis (or a3, a4, a5).
    #[arg(long, short = 'a')]
    pub approach: Approach,
    /// Number of obstacles N of the training scenarios.
    #[arg(long, short = 'n', default_value_t = 8)]
    pub obstacles: usize,
    /// Training seed (the GA's random streams derive from it).
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Knowledge-base file (default: recordings/kb/<approach>-n<N>.json); the training
    /// recording goes next to it as <name>.train.mcap.
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
    /// GA generations, counting the initial population (default: ga-flc 90, ga-anfis 190).
    #[arg(long)]
    pub generations: Option<usize>,
    /// GA population size (default: ga-flc 60, ga-anfis 180).
    #[arg(long)]
    pub population: Option<usize>,
    /// GA crossover probability (default: ga-flc 0.74, ga-anfis 0.76).
    #[arg(long)]
    pub crossover_prob: Option<f64>,
    /// GA bit-wise mutation probability (default: ga-flc 0.008, ga-anfis 0.001).
    #[arg(long)]
    pub mutation_prob: Option<f64>,
    /// Back-propagation epochs (default: 50).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Back-propagation learning rate on relative widths (default: 1.0).
    #[arg(long)]
    pub learning_rate: Option<f64>,
    /// Number of training scenarios, seeds 0.. (default: 100, the paper's; at most 10,000).
    #[arg(long, default_value_t = 100)]
    pub scenarios: usize,
    /// Worker threads for fitness evaluation (default: all cores); results do not depend
    /// on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// The model the training runs run under (use the experiment's options).
    #[command(flatten)]
    pub model: ModelArgs,
    /// The GA's objective: eq20 (the paper's Eq. 20 with the early-end penalty) or
    /// travel-time (the mean training travel time, failures at the 20-step time).
    #[arg(long, value_enum, default_value_t = FitnessArg::Eq20)]
    pub fitness: FitnessArg,
    /// Eq. 20's penalty per step not completed by a run that ends before G (0 = Eq. 20 as
    /// printed, for ablations).
    #[arg(long, default_value_t = 200.0)]
    pub early_end_penalty: f64,
    #[command(flatten)]
    pub search: SearchArgs,
}

pub use crate::train::files::recording_path;

/// The training the arguments ask for.
fn request(a: &Args) -> TrainRequest {
    TrainRequest {
        approach: a.approach,
        case: a.obstacles,
        seed: a.seed,
        scenarios: a.scenarios,
        model: a.model.model(),
        fitness: a.fitness.into(),
        early_end_penalty: a.early_end_penalty,
        budgets: Budgets {
            generations: a.generations,
            population: a.population,
            crossover_prob: a.crossover_prob,
            mutation_prob: a.mutation_prob,
            epochs: a.epochs,
            learning_rate: a.learning_rate,
        },
        search: a.search.search(),
    }
}

/// The flag of a training budget the library names in words.
fn budget_flag(what: &str) -> &str {
    match what {
        "crossover probability" => "crossover-prob",
        "mutation probability" => "mutation-prob",
        "learning rate" => "learning-rate",
        other => other,
    }
}

/// The training options of the arguments (the library's errors in the command line's words).
pub fn options(a: &Args) -> anyhow::Result<TrainOptions> {
    if a.output.as_deref() == Some(std::path::Path::new(crate::atomic::STDOUT)) {
        bail!("-o - is not possible for train: it writes two files, the knowledge base and its training recording <KB>.train.mcap next to it");
    }
    if a.approach == Approach::NnFlc && a.search.search().changes_the_search() {
        bail!("--init and --optimizer are only for the GA approaches (ga-flc, ga-anfis): nn-flc's back-propagation starts at the manual FLC");
    }
    request(a).options().map_err(|e| match e {
        TrainError::ForeignBudget { what, approach } => anyhow::anyhow!(
            "--{} is only for {}, not {approach}",
            budget_flag(what),
            crate::train::other_method(approach)
        ),
        TrainError::BadPenalty { value } => {
            anyhow::anyhow!("--early-end-penalty {value} must be a finite number >= 0")
        }
        e => e.into(),
    })
}

fn progress_bar(total: usize, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(total as u64),
        if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        },
    );
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:24}] {pos}/{len} {msg} (left {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let opts = options(&a)?;
    let kb_path = match &a.output {
        Some(p) => p.clone(),
        None => {
            let p = kb::shipped_path(opts.approach, opts.case);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d)
                    .with_context(|| format!("cannot create {}", d.display()))?;
            }
            p
        }
    };
    let unit = if opts.approach == Approach::NnFlc {
        "epoch"
    } else {
        "generation"
    };
    if opts.optimizer == crate::train::Optimizer::Cmaes && !a.quiet {
        eprintln!(
            "CMA-ES over {} parameters, {} evaluations in generations of {}",
            opts.cmaes_dimensions(),
            opts.cmaes.evaluations,
            opts.cmaes.lambda(opts.cmaes_dimensions())
        );
    }
    let bar = progress_bar(opts.iterations(), a.quiet);
    bar.set_prefix(format!("{} N={}", opts.approach, opts.case));
    let stop = Stop::ctrl_c();
    let show = |m: &crate::train::TrainProgressMsg| {
        bar.set_position(m.iteration as u64);
        bar.set_message(format!(
            "best {:.4} mean {:.4} | T {:.1} s, {} failures",
            m.best_fitness, m.mean_fitness, m.stats.mean_travel_time_s, m.stats.failures
        ));
    };
    let files = crate::train::files::train_to_files(&opts, &kb_path, a.threads, show, &stop);
    bar.finish_and_clear();
    let files = files?;
    let (trained, digest, rec_path) = (&files.trained, &files.digest, &files.recording_path);
    let s = &trained.summary;
    out(&format!(
        "{} N={} seed={}: {} {unit}s{}, kept {unit} {} (objective {:.6}, Eq. 20 fitness {:.6}), mean training travel time {:.3} s, {} failures of {} runs; {} runs simulated, {} reused -> {} ({}), {}\n",
        opts.approach,
        opts.case,
        opts.seed,
        s.iterations_run,
        if s.interrupted { " (interrupted)" } else { "" },
        s.best_iteration,
        s.objective,
        s.fitness,
        s.stats.mean_travel_time_s,
        s.stats.failures,
        opts.scenarios,
        s.simulated_runs,
        s.reused_runs,
        kb_path.display(),
        &digest[..12],
        rec_path.display()
    ))?;
    if s.interrupted && stop.requested() {
        eprintln!(
            "interrupted after {} of {} {unit}s: kept the best knowledge base found so far (marked interrupted)",
            s.iterations_run,
            opts.iterations()
        );
        return Ok(Exit::Interrupted);
    }
    Ok(Exit::Ok)
}
