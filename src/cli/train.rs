//! `navrec train`: train a learned approach on the training scenarios of a case and write
//! its knowledge base (JSON) and training recording (`<KB>.train.mcap`).

use super::options::{FitnessArg, ModelArgs, SearchArgs};
use std::path::PathBuf;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::{out, Status};
use crate::control::Approach;
use crate::train::{kb, TrainOptions};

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
    /// The GA's objective: eq20 (the paper's Eq. 20 with revision 2's early-end penalty) or
    /// travel-time (the mean training travel time, failures at the 20-step time).
    #[arg(long, value_enum, default_value_t = FitnessArg::Eq20)]
    pub fitness: FitnessArg,
    /// Eq. 20's penalty per step not completed by a run that ends before G (0 = revision 1's
    /// literal Eq. 20, for ablations).
    #[arg(long, default_value_t = 200.0)]
    pub early_end_penalty: f64,
    #[command(flatten)]
    pub search: SearchArgs,
}

pub use crate::train::files::recording_path;

/// The training options of the arguments.
pub fn options(a: &Args) -> anyhow::Result<TrainOptions> {
    if a.output.as_deref() == Some(std::path::Path::new(crate::atomic::STDOUT)) {
        bail!("-o - is not possible for train: it writes two files, the knowledge base and its training recording <KB>.train.mcap next to it");
    }
    if !a.approach.is_learned() {
        bail!(
            "approach {} is not trained; train nn-flc, ga-flc or ga-anfis",
            a.approach
        );
    }
    let ga_flags = [
        ("--generations", a.generations.is_some()),
        ("--population", a.population.is_some()),
        ("--crossover-prob", a.crossover_prob.is_some()),
        ("--mutation-prob", a.mutation_prob.is_some()),
    ];
    let bp_flags = [
        ("--epochs", a.epochs.is_some()),
        ("--learning-rate", a.learning_rate.is_some()),
    ];
    let (wrong, for_what) = if a.approach == Approach::NnFlc {
        (&ga_flags[..], "the GA approaches (ga-flc, ga-anfis)")
    } else {
        (&bp_flags[..], "nn-flc (back-propagation)")
    };
    if let Some((flag, _)) = wrong.iter().find(|f| f.1) {
        bail!("{flag} is only for {for_what}, not {}", a.approach);
    }
    if a.obstacles > crate::world::MAX_OBSTACLES {
        bail!(
            "{} obstacles requested; N must be between 0 and {}",
            a.obstacles,
            crate::world::MAX_OBSTACLES
        );
    }
    let mut o = TrainOptions::paper(a.approach, a.obstacles, a.seed);
    o.scenarios = a.scenarios;
    o.model = a.model.model();
    o.fitness = a.fitness.into();
    if !(a.early_end_penalty.is_finite() && a.early_end_penalty >= 0.0) {
        bail!(
            "--early-end-penalty {} must be a finite number >= 0",
            a.early_end_penalty
        );
    }
    o.early_end_penalty = a.early_end_penalty;
    if let Some(v) = a.generations {
        o.ga.generations = v;
    }
    if let Some(v) = a.population {
        o.ga.population = v;
    }
    if let Some(v) = a.crossover_prob {
        o.ga.crossover_prob = v;
    }
    if let Some(v) = a.mutation_prob {
        o.ga.mutation_prob = v;
    }
    if let Some(v) = a.epochs {
        o.bp.epochs = v;
    }
    if let Some(v) = a.learning_rate {
        o.bp.learning_rate = v;
    }
    o.cmaes.evaluations = o.ga.population * o.ga.generations;
    if a.approach == Approach::NnFlc && a.search.search().changes_the_search() {
        bail!("--init and --optimizer are only for the GA approaches (ga-flc, ga-anfis): nn-flc's back-propagation starts at the manual FLC");
    }
    a.search.search().apply(&mut o);
    o.validate()?;
    Ok(o)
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

pub fn run(a: Args) -> anyhow::Result<Status> {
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
    let files = crate::train::files::train_to_files(&opts, &kb_path, a.threads, |m| {
        bar.set_position(m.iteration as u64);
        bar.set_message(format!(
            "best {:.4} mean {:.4} | T {:.1} s, {} failures",
            m.best_fitness, m.mean_fitness, m.stats.mean_travel_time_s, m.stats.failures
        ));
    });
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
    if s.interrupted && crate::interrupt::requested() {
        eprintln!(
            "interrupted after {} of {} {unit}s: kept the best knowledge base found so far (marked interrupted)",
            s.iterations_run,
            opts.iterations()
        );
        return Ok(Status::Interrupted);
    }
    Ok(Status::Ok)
}
