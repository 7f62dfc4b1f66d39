//! Training the three learning approaches on the 100 training scenarios of a case (paper
//! sections 3.3-3.5 and 4; docs/TRAINING.md): back-propagation of the FLC's widths
//! (Approach 3), the 60-bit GA over the FLC's rules and widths (Approach 4) and the 610-bit
//! GA over the ANFIS (Approach 5); the messages of the training recording; the
//! knowledge-base file.
//!
//! Training is deterministic for a seed whatever the number of threads: randomness comes
//! only from ChaCha8 streams derived from the seed, fitness evaluation is parallel over
//! scenarios with results collected in order, and every reduction runs in a fixed order.

pub mod anfis_genome;
pub mod bp;
pub mod cmaes;
pub mod files;
pub mod fitness;
pub mod flc_genome;
pub mod ga;
pub mod generation;
pub mod kb;
pub mod messages;
pub mod options;
mod search;

pub use messages::*;
pub use options::{other_method, Budgets, Optimizer, Search, TrainOptions, TrainRequest};

use crate::interrupt::Stop;

use crate::control::{Approach, ManualFlc};
use fitness::{Aggregate, TrainingSet};
use ga::Genome;
use kb::{KnowledgeBase, Memberships};
use search::{train_cmaes, train_ga};

/// Topics of a training recording.
pub mod topics {
    pub const CONFIG: &str = "/train/config";
    pub const PROGRESS: &str = "/train/progress";
    pub const RESULT: &str = "/train/result";
}

/// Why training cannot start.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("approach {approach} is not trained (only nn-flc, ga-flc and ga-anfis are)")]
    NotLearned { approach: Approach },
    #[error("{what} must be at least 1 (a zero training budget trains nothing)")]
    ZeroBudget { what: &'static str },
    #[error("{count} training scenarios requested; between 1 and {max} are available")]
    BadScenarioCount { count: usize, max: usize },
    #[error("{what} = {value} must be a probability in [0, 1]")]
    BadProbability { what: &'static str, value: f64 },
    #[error("{what} is only for ga-flc and ga-anfis: nn-flc's back-propagation starts at the manual FLC")]
    NotForBackPropagation { what: &'static str },
    #[error(
        "ga-anfis --init manual starts at the TSK equivalent of the default acceleration rule \
         table; it cannot start from another one (--accel-rules)"
    )]
    ManualTskStartNeedsDefaultRules,
    #[error("the {what} is a budget of {}, not of {approach}", options::other_method(*approach))]
    ForeignBudget {
        what: &'static str,
        approach: Approach,
    },
    #[error("Eq. 20's early-end penalty {value} must be a finite number >= 0")]
    BadPenalty { value: f64 },
    #[error("CMA-ES's initial step size {value} must be in (0, 1] (a fraction of each range)")]
    BadSigma { value: f64 },
    #[error("learning rate {value} must be a positive finite number")]
    BadLearningRate { value: f64 },
    #[error("cannot build the training scenarios: {0}")]
    Scenario(#[from] crate::world::ScenarioError),
}

/// A sub-seed: SplitMix64 of the seed mixed with a tag (per purpose, per generation).
pub fn derive_seed(seed: u64, tag: u64) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    mix(seed ^ mix(tag))
}

/// A finished (or interrupted) training run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trained {
    pub kb: KnowledgeBase,
    pub summary: TrainingSummary,
}

/// Trains an approach. `on_progress` sees every epoch or generation and returns false to
/// stop; `stop` (set by Ctrl-C) is checked between iterations. Either way the best
/// knowledge base so far is returned, marked interrupted.
pub fn train(
    opts: &TrainOptions,
    stop: &Stop,
    mut on_progress: impl FnMut(&TrainProgressMsg) -> bool,
) -> Result<Trained, TrainError> {
    opts.validate()?;
    let set = TrainingSet::new(
        opts.approach,
        opts.case,
        opts.scenarios,
        opts.model.clone(),
        opts.fitness,
    )?;
    let mut set = set;
    set.early_end_penalty = opts.early_end_penalty;
    let shape = crate::control::FlcShape::of(&opts.model);
    let mut interrupted = false;
    let mut keep_going = |msg: &TrainProgressMsg| {
        let go = on_progress(msg) && !stop.requested();
        interrupted |= !go;
        go
    };
    let (kb, summary) = match (opts.approach, opts.optimizer) {
        (Approach::NnFlc, _) => train_bp(opts, &set, stop, &mut keep_going)?,
        (_, Optimizer::Cmaes) => train_cmaes(opts, &set, &mut keep_going)?,
        (Approach::GaFlc, _) => {
            let initial = initial_population(opts, flc_genome::manual_genome);
            train_ga(
                opts,
                &set,
                flc_genome::FLC_BITS,
                initial,
                &mut keep_going,
                |g| {
                    let (p, _) = flc_genome::decode(g, shape);
                    (flc_genome::controller(g, shape), mamdani_memberships(&p))
                },
            )?
        }
        _ => {
            let initial = initial_population(opts, || {
                anfis_genome::encode_unit(&anfis_genome::manual_unit())
            });
            train_ga(
                opts,
                &set,
                anfis_genome::ANFIS_BITS,
                initial,
                &mut keep_going,
                |g| {
                    let (v1, v2, _) = anfis_genome::decode(g);
                    (anfis_genome::controller(g), tsk_memberships(v1, v2))
                },
            )?
        }
    };
    let mut summary = summary;
    summary.interrupted = interrupted || summary.iterations_run < opts.iterations();
    let mut kb = kb;
    kb.result = summary.clone();
    Ok(Trained { kb, summary })
}

/// Per-bit flip probability of the mutants in a manually initialised GA population (a few
/// bits of ga-flc's 60, about 30 of ga-anfis's 610).
pub const INIT_MUTATION: f64 = 0.05;

/// The GA's initial population: empty (random) or the manual string and its mutants.
fn initial_population(opts: &TrainOptions, manual: impl Fn() -> Genome) -> Vec<Genome> {
    match opts.init {
        Init::Random => Vec::new(),
        Init::Manual => {
            ga::population_around(&manual(), opts.ga.population, INIT_MUTATION, opts.ga.seed)
        }
    }
}

fn tsk_memberships(v1: f64, v2: f64) -> Memberships {
    Memberships {
        distance_width_m: v1,
        angle_width_deg: v2,
        deviation_width_deg: None,
        accel_width_mps2: None,
        accel_anchor: None,
    }
}

fn mamdani_memberships(p: &crate::control::FlcParams) -> Memberships {
    Memberships {
        distance_width_m: p.v1_distance_m,
        angle_width_deg: p.v2_angle_deg,
        deviation_width_deg: Some(p.w1_deviation_deg),
        accel_width_mps2: Some(p.w2_accel_mps2),
        accel_anchor: Some(p.accel_anchor),
    }
}

/// The progress message of a search's generation (GA or CMA-ES): `memberships` are those of
/// its best member, `runs` the runs simulated and reused so far.
fn population_progress<M>(
    gen: &generation::Generation<'_, M, Aggregate>,
    memberships: Memberships,
    (simulated_runs, reused_runs): (u64, u64),
) -> TrainProgressMsg {
    let fitness = gen.fitness;
    TrainProgressMsg {
        iteration: gen.number,
        best_fitness: fitness[gen.best],
        mean_fitness: fitness.iter().sum::<f64>() / fitness.len() as f64,
        worst_fitness: fitness.iter().copied().fold(f64::MIN, f64::max),
        best_ever_fitness: gen.best_ever.1,
        stats: gen.evaluations[gen.best].stats,
        memberships,
        simulated_runs,
        reused_runs,
    }
}

fn summary_of(
    a: &Aggregate,
    objective: f64,
    iterations_run: usize,
    best_iteration: usize,
    runs: (u64, u64),
) -> TrainingSummary {
    TrainingSummary {
        iterations_run,
        interrupted: false,
        best_iteration,
        objective,
        fitness: a.fitness,
        stats: a.stats,
        simulated_runs: runs.0,
        reused_runs: runs.1,
    }
}

fn train_bp(
    opts: &TrainOptions,
    set: &TrainingSet,
    stop: &Stop,
    keep_going: &mut dyn FnMut(&TrainProgressMsg) -> bool,
) -> Result<(KnowledgeBase, TrainingSummary), TrainError> {
    let mut best_time = f64::INFINITY;
    let mut best_error = f64::INFINITY;
    let result = bp::train(set, &opts.bp, stop, |e| {
        if e.aggregate.stats.mean_travel_time_s < best_time {
            best_time = e.aggregate.stats.mean_travel_time_s;
            best_error = e.error.error;
        }
        let runs = (e.number * set.scenarios.len()) as u64;
        keep_going(&TrainProgressMsg {
            iteration: e.number,
            best_fitness: e.error.error,
            mean_fitness: e.error.error,
            worst_fitness: e.error.error,
            best_ever_fitness: best_error,
            // nn-flc's errors are Eq. 14's; the rest of the statistics are its runs'.
            stats: TrainingStats {
                deviation_error: e.error.deviation_error,
                accel_error: e.error.accel_error,
                ..e.aggregate.stats
            },
            memberships: mamdani_memberships(&e.params),
            simulated_runs: runs,
            reused_runs: 0,
        })
    })
    .ok_or(TrainError::ZeroBudget { what: "epochs" })?;
    let best = &result.best;
    let runs = (result.epochs_run * set.scenarios.len()) as u64;
    let summary = summary_of(
        &best.aggregate,
        best.error.error,
        result.epochs_run,
        best.number,
        (runs, 0),
    );
    let flc = ManualFlc::new(best.params, [true; 20]);
    let kb = KnowledgeBase::mamdani(
        Approach::NnFlc,
        opts.case,
        opts.kb_id(),
        &flc,
        None,
        opts.seed,
        opts.params(),
        summary.clone(),
    );
    Ok((kb, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ModelParams;

    fn tiny(approach: Approach) -> TrainOptions {
        let mut o = TrainOptions::paper(approach, 12, 3);
        o.scenarios = 4;
        o.ga.population = 8;
        o.ga.generations = 4;
        o.bp.epochs = 3;
        o
    }

    fn train_in_pool(opts: &TrainOptions, threads: usize) -> (Trained, Vec<TrainProgressMsg>) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut progress = Vec::new();
        let stop = Stop::new();
        let t = pool
            .install(|| {
                train(opts, &stop, |m| {
                    progress.push(m.clone());
                    true
                })
            })
            .unwrap();
        (t, progress)
    }

    #[test]
    fn training_is_identical_on_one_and_two_threads() {
        for approach in [Approach::GaFlc, Approach::GaAnfis, Approach::NnFlc] {
            let opts = tiny(approach);
            let (a, pa) = train_in_pool(&opts, 1);
            let (b, pb) = train_in_pool(&opts, 2);
            assert_eq!(
                a.kb.to_json().unwrap(),
                b.kb.to_json().unwrap(),
                "{approach}"
            );
            assert_eq!(pa, pb, "{approach}");
            assert_eq!(pa.len(), opts.iterations());
        }
    }

    #[test]
    fn a_different_seed_gives_a_different_ga_run() {
        let a = train_in_pool(&tiny(Approach::GaFlc), 2).0;
        let mut o = tiny(Approach::GaFlc);
        o.seed = 4;
        o.ga.seed = 4;
        let b = train_in_pool(&o, 2).0;
        assert_ne!(a.kb.genome, b.kb.genome);
    }

    #[test]
    fn knowledge_base_round_trips_through_json() {
        for approach in [Approach::GaFlc, Approach::GaAnfis, Approach::NnFlc] {
            let (t, _) = train_in_pool(&tiny(approach), 2);
            let text = t.kb.to_json().unwrap();
            let back: KnowledgeBase = serde_json::from_str(&text).unwrap();
            assert_eq!(back, t.kb);
            let path = std::path::Path::new("kb.json");
            let c1 = t.kb.controller(approach, path).unwrap();
            let c2 = back.controller(approach, path).unwrap();
            let obs = crate::control::Observation {
                distance_m: 0.9,
                angle_deg: -12.0,
                robot: crate::math::Vec2::new(1.0, 1.0),
                goal: crate::math::Vec2::new(19.0, 19.0),
                obstacle: crate::math::Vec2::new(2.0, 2.0),
                obstacle_radius: 0.3,
                robot_radius: 0.05,
            };
            assert_eq!(c1.outputs(&obs, 0.05), c2.outputs(&obs, 0.05));
            // The knowledge base's controller is the one that was trained and evaluated.
            let set = TrainingSet::new(approach, 12, 4, ModelParams::default(), FitnessKind::Eq20)
                .unwrap();
            let stats: Vec<_> = (0..4)
                .map(|i| fitness::RunStats::of(&set.run(i, &c2), &set.robot))
                .collect();
            let agg = Aggregate::of(&set, &stats);
            assert!(
                (agg.stats.mean_travel_time_s - t.summary.stats.mean_travel_time_s).abs() < 1e-9
            );
            assert!((agg.fitness - t.summary.fitness).abs() < 1e-9);
        }
    }

    #[test]
    fn non_finite_and_out_of_range_values_are_refused() {
        let (t, _) = train_in_pool(&tiny(Approach::GaAnfis), 2);
        let path = std::path::Path::new("kb.json");
        let mut kb = t.kb.clone();
        kb.genome = None;
        if let kb::PlannerKb::TakagiSugeno { rules } = &mut kb.planner {
            rules[3].acceleration.b = f64::NAN;
        }
        let e = kb
            .controller(Approach::GaAnfis, path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("planner.rules[3].acceleration.b is not a finite number"),
            "{e}"
        );
        let mut kb = t.kb.clone();
        kb.genome = None;
        if let kb::PlannerKb::TakagiSugeno { rules } = &mut kb.planner {
            rules[0].deviation.c = 500.0;
        }
        let e = kb
            .controller(Approach::GaAnfis, path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("deviation.c = 500 is outside its range"), "{e}");
        let mut kb = t.kb.clone();
        kb.memberships.angle_width_deg = f64::INFINITY;
        let e = kb
            .controller(Approach::GaAnfis, path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a finite number"), "{e}");
    }

    /// The kept knowledge base's controller, re-run on the training scenarios, gives the
    /// recorded summary.
    fn assert_summary_reproduces(t: &Trained, approach: Approach, scenarios: usize) {
        let c =
            t.kb.controller(approach, std::path::Path::new("kb.json"))
                .unwrap();
        let set = TrainingSet::new(
            approach,
            12,
            scenarios,
            ModelParams::default(),
            FitnessKind::Eq20,
        )
        .unwrap();
        let stats: Vec<_> = (0..scenarios)
            .map(|i| fitness::RunStats::of(&set.run(i, &c), &set.robot))
            .collect();
        let agg = Aggregate::of(&set, &stats);
        assert!((agg.fitness - t.summary.fitness).abs() < 1e-9);
        assert!((agg.stats.mean_travel_time_s - t.summary.stats.mean_travel_time_s).abs() < 1e-9);
    }

    #[test]
    fn manual_initialisation_starts_at_the_manual_string() {
        for approach in [Approach::GaFlc, Approach::GaAnfis] {
            let mut o = tiny(approach);
            o.init = Init::Manual;
            let (t, progress) = train_in_pool(&o, 2);
            assert!(t.kb.id.contains("-im"), "{}", t.kb.id);
            assert!(matches!(
                t.kb.training.method,
                Method::GeneticAlgorithm {
                    init: Init::Manual,
                    ..
                }
            ));
            // The manual string is in the first population, so the first generation's best
            // is at least as fit as it.
            let manual = if approach == Approach::GaFlc {
                flc_genome::controller(
                    &flc_genome::manual_genome(),
                    crate::control::FlcShape::of(&o.model),
                )
            } else {
                anfis_genome::controller(&anfis_genome::encode_unit(&anfis_genome::manual_unit()))
            };
            let set = TrainingSet::new(approach, 12, 4, ModelParams::default(), FitnessKind::Eq20)
                .unwrap();
            let stats: Vec<_> = (0..4)
                .map(|i| fitness::RunStats::of(&set.run(i, &manual), &set.robot))
                .collect();
            let manual_fitness = Aggregate::of(&set, &stats).fitness;
            assert!(progress[0].best_fitness <= manual_fitness + 1e-12);
            // ... and the population is not all random: a random start differs.
            let (r, _) = train_in_pool(&tiny(approach), 2);
            assert_ne!(r.kb.genome, t.kb.genome, "{approach}");
            assert_summary_reproduces(&t, approach, 4);
        }
        let mut o = tiny(Approach::NnFlc);
        o.init = Init::Manual;
        assert!(matches!(
            o.validate(),
            Err(TrainError::NotForBackPropagation { .. })
        ));
    }

    #[test]
    fn cmaes_training_is_reproducible_and_keeps_real_values() {
        for approach in [Approach::GaFlc, Approach::GaAnfis] {
            let mut o = tiny(approach);
            o.optimizer = Optimizer::Cmaes;
            o.cmaes.evaluations = 30;
            let (a, pa) = train_in_pool(&o, 1);
            let (b, pb) = train_in_pool(&o, 2);
            assert_eq!(a.kb.to_json().unwrap(), b.kb.to_json().unwrap());
            assert_eq!(pa, pb);
            let lambda = o.cmaes.lambda(o.cmaes_dimensions());
            assert_eq!(pa.len(), 30usize.div_ceil(lambda));
            assert_eq!(pa.len(), o.iterations());
            assert!(!a.summary.interrupted);
            assert!(
                a.kb.genome.is_none() && a.kb.id.contains("cmaes30"),
                "{}",
                a.kb.id
            );
            assert!(
                matches!(a.kb.training.method, Method::Cmaes { dimensions, .. }
                if dimensions == o.cmaes_dimensions())
            );
            // Best-ever never gets worse and ends at the kept fitness.
            for w in pa.windows(2) {
                assert!(w[1].best_ever_fitness <= w[0].best_ever_fitness);
            }
            assert_eq!(pa.last().unwrap().best_ever_fitness, a.summary.fitness);
            let text = a.kb.to_json().unwrap();
            let back: KnowledgeBase = serde_json::from_str(&text).unwrap();
            assert_eq!(back, a.kb);
            assert_summary_reproduces(&back_trained(back, &a), approach, 4);
        }
        let mut o = tiny(Approach::GaAnfis);
        o.optimizer = Optimizer::Cmaes;
        o.cmaes.sigma0 = 0.0;
        assert!(matches!(o.validate(), Err(TrainError::BadSigma { .. })));
    }

    fn back_trained(kb: KnowledgeBase, t: &Trained) -> Trained {
        Trained {
            kb,
            summary: t.summary.clone(),
        }
    }

    #[test]
    fn a_retrain_reproduces_the_shipped_knowledge_base_byte_for_byte() {
        // nn-flc N = 4 at the paper's budget (the cheapest shipped training): any drift in
        // what a knowledge base records (new model options, field order, number format)
        // shows here.
        let opts = TrainOptions::paper(Approach::NnFlc, 4, 1);
        let (t, _) = train_in_pool(&opts, 2);
        let shipped = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/kb/nn-flc-n4.json"),
        )
        .unwrap();
        assert_eq!(t.kb.to_json().unwrap(), shipped);
    }

    #[test]
    fn a_knowledge_base_records_the_world_only_when_it_is_not_the_default() {
        let mut opts = tiny(Approach::NnFlc);
        let text = serde_json::to_string(&opts.params()).unwrap();
        assert!(!text.contains("velocity_obstacle") && !text.contains("\"world\""));
        opts.model.world.obstacle_gap_m = 0.2;
        let params = opts.params();
        let text = serde_json::to_string(&params).unwrap();
        assert!(text.contains("\"world\"") && !text.contains("velocity_obstacle"));
        let back: TrainingParams = serde_json::from_str(&text).unwrap();
        assert_eq!(back, params);
    }

    #[test]
    fn a_mamdani_flc_trains_and_loads_under_another_acceleration_table() {
        let max = crate::params::AccelRules::preset("max").unwrap();
        for approach in [Approach::NnFlc, Approach::GaFlc] {
            let mut o = tiny(approach);
            o.model.accel_rules = max;
            let (t, _) = train_in_pool(&o, 1);
            let kb::PlannerKb::Mamdani { rules, .. } = &t.kb.planner else {
                panic!("a Mamdani knowledge base")
            };
            assert!(rules.iter().all(|r| r.label.ends_with(",VH")), "{approach}");
            assert_eq!(t.kb.training.model.accel_rules, max);
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("kb.json");
            std::fs::write(&path, t.kb.to_json().unwrap()).unwrap();
            let loaded = kb::load(&path, approach).unwrap();
            let crate::control::Controller::Flc(flc) = &loaded.controller else {
                panic!("an FLC")
            };
            assert_eq!(flc.params.accel_rules, max, "{approach}");
            // A label edited back to the default table's consequent is refused.
            let text =
                t.kb.to_json()
                    .unwrap()
                    .replacen("VN&LT->AH,VH", "VN&LT->AH,H", 1);
            std::fs::write(&path, text).unwrap();
            let Err(e) = kb::load(&path, approach) else {
                panic!("an edited label must be refused")
            };
            let e = e.to_string();
            assert!(e.contains("labelled 'VN&LT->AH,H'"), "{e}");
        }
        let mut o = tiny(Approach::GaAnfis);
        o.model.accel_rules = max;
        o.init = Init::Manual;
        assert!(matches!(
            o.validate(),
            Err(TrainError::ManualTskStartNeedsDefaultRules)
        ));
    }

    #[test]
    fn zero_budgets_are_rejected() {
        let mut o = tiny(Approach::GaFlc);
        o.ga.generations = 0;
        assert!(matches!(o.validate(), Err(TrainError::ZeroBudget { .. })));
        let mut o = tiny(Approach::NnFlc);
        o.bp.epochs = 0;
        let stop = Stop::new();
        assert!(matches!(
            train(&o, &stop, |_| true),
            Err(TrainError::ZeroBudget { what: "epochs" })
        ));
        let o = tiny(Approach::Flc);
        assert!(matches!(o.validate(), Err(TrainError::NotLearned { .. })));
    }

    #[test]
    fn a_request_changes_the_papers_budgets_and_refuses_those_of_another_method() {
        let paper = TrainRequest::paper(Approach::GaFlc, 4, 1)
            .options()
            .unwrap();
        assert_eq!(paper, TrainOptions::paper(Approach::GaFlc, 4, 1));
        let mut r = TrainRequest::paper(Approach::GaFlc, 4, 1);
        r.budgets.population = Some(10);
        r.budgets.generations = Some(3);
        r.budgets.mutation_prob = Some(0.5);
        let o = r.options().unwrap();
        assert_eq!((o.ga.population, o.ga.generations), (10, 3));
        assert_eq!(o.ga.mutation_prob, 0.5);
        assert_eq!(o.cmaes.evaluations, 30, "CMA-ES gets the GA's evaluations");
        r.search.budget = 2;
        let o = r.options().unwrap();
        assert_eq!((o.ga.generations, o.cmaes.evaluations), (6, 60));
        let mut bp = TrainRequest::paper(Approach::NnFlc, 4, 1);
        bp.budgets.generations = Some(3);
        assert!(matches!(
            bp.options(),
            Err(TrainError::ForeignBudget {
                what: "generations",
                ..
            })
        ));
        let mut ga = TrainRequest::paper(Approach::GaAnfis, 4, 1);
        ga.budgets.epochs = Some(3);
        assert!(matches!(
            ga.options(),
            Err(TrainError::ForeignBudget { what: "epochs", .. })
        ));
        let mut pen = TrainRequest::paper(Approach::GaFlc, 4, 1);
        pen.early_end_penalty = f64::NAN;
        assert!(matches!(pen.options(), Err(TrainError::BadPenalty { .. })));
        pen.early_end_penalty = -1.0;
        assert!(matches!(pen.options(), Err(TrainError::BadPenalty { .. })));
        let far = TrainRequest::paper(Approach::GaFlc, crate::world::MAX_OBSTACLES + 1, 1);
        assert!(matches!(far.options(), Err(TrainError::Scenario(_))));
        let not = TrainRequest::paper(Approach::Flc, 4, 1);
        assert!(matches!(not.options(), Err(TrainError::NotLearned { .. })));
    }
}
