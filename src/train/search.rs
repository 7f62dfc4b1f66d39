//! The two searches of the GA-tuned approaches: the paper's binary GA over the string
//! (each distinct string simulated once) and CMA-ES over the decoded parameters on their
//! unit cube; both keep the best candidate as a knowledge base.

use std::collections::HashMap;

use super::fitness::{Aggregate, Evaluator, TrainingSet};
use super::ga::{self, Genome};
use super::kb::{KnowledgeBase, Memberships};
use super::{
    anfis_genome, cmaes, derive_seed, flc_genome, mamdani_memberships, population_progress,
    summary_of, tsk_memberships, Init, TrainError, TrainOptions, TrainProgressMsg, TrainingSummary,
};
use crate::control::{Approach, Controller, ManualFlc};

pub(super) fn train_ga(
    opts: &TrainOptions,
    set: &TrainingSet,
    bits: usize,
    initial: Vec<Genome>,
    keep_going: &mut dyn FnMut(&TrainProgressMsg) -> bool,
    decode: impl Fn(&Genome) -> (Controller, Memberships),
) -> Result<(KnowledgeBase, TrainingSummary), TrainError> {
    let mut memo = Memo::new(set);
    let counts = std::cell::Cell::new((0u64, 0u64));
    let result = ga::run_from(
        &opts.ga,
        bits,
        initial,
        |population| {
            let scored = memo.score(population, &decode);
            counts.set(memo.counts());
            scored
        },
        |gen| {
            keep_going(&population_progress(
                gen,
                decode(&gen.members[gen.best]).1,
                counts.get(),
            ))
        },
    )
    .ok_or(TrainError::ZeroBudget {
        what: "generations",
    })?;
    let best = result.best_evaluation;
    let summary = summary_of(
        &best,
        best.fitness,
        result.generations_run,
        result.best_generation,
        counts.get(),
    );
    let kb = ga_kb(opts, &result.best, &summary);
    Ok((kb, summary))
}

/// The knowledge base of the GA's best string.
fn ga_kb(opts: &TrainOptions, best: &Genome, summary: &TrainingSummary) -> KnowledgeBase {
    let searched = if opts.approach == Approach::GaAnfis {
        Searched::Tsk(Box::new(anfis_genome::decode(best)))
    } else {
        let (p, present) = flc_genome::decode(best, crate::control::FlcShape::of(&opts.model));
        Searched::Mamdani(p, present)
    };
    searched_kb(opts, searched, Some(best), summary)
}

/// A string's bits, 64 to a word (its length is the training's, the same for all).
fn packed(g: &Genome) -> Box<[u64]> {
    g.bits
        .chunks(64)
        .map(|c| {
            c.iter()
                .enumerate()
                .fold(0u64, |w, (k, &b)| w | (u64::from(b) << k))
        })
        .collect()
}

/// The GA's evaluations: each distinct string simulated once (exact duplicates, frequent
/// once the population converges, are not even re-walked), with the runs counted.
struct Memo<'a> {
    set: &'a TrainingSet,
    evaluator: Evaluator<'a>,
    /// Every string seen, packed ([`packed`]: 8 bits a byte where a `Genome` keeps one; a
    /// long training meets hundreds of thousands of strings).
    known: HashMap<Box<[u64]>, Aggregate>,
    /// Runs answered from `known`.
    reused: u64,
}

impl<'a> Memo<'a> {
    fn new(set: &'a TrainingSet) -> Self {
        Self {
            set,
            evaluator: Evaluator::new(set),
            known: HashMap::new(),
            reused: 0,
        }
    }

    /// The fitness and aggregate of every string of `population`, in order.
    fn score(
        &mut self,
        population: &[Genome],
        decode: &impl Fn(&Genome) -> (Controller, Memberships),
    ) -> Vec<(f64, Aggregate)> {
        // Each string packed once; the fresh ones (not known, first of their kind) in order.
        let keys: Vec<Box<[u64]>> = population.iter().map(packed).collect();
        let fresh: Vec<usize> = {
            let mut seen = std::collections::BTreeSet::new();
            (0..population.len())
                .filter(|&j| !self.known.contains_key(&keys[j]) && seen.insert(&keys[j]))
                .collect()
        };
        let controllers: Vec<Controller> =
            fresh.iter().map(|&j| decode(&population[j]).0).collect();
        let stats = self.evaluator.evaluate(&controllers);
        for (&j, s) in fresh.iter().zip(&stats) {
            self.known
                .insert(keys[j].clone(), Aggregate::of(self.set, s));
        }
        let duplicates = (population.len() - fresh.len()) * self.set.scenarios.len();
        self.reused += duplicates as u64;
        keys.iter()
            .map(|k| {
                let a = self.known[k];
                (a.fitness, a)
            })
            .collect()
    }

    /// (runs simulated, runs answered from the decision trees or the memo).
    fn counts(&self) -> (u64, u64) {
        (
            self.evaluator.simulated,
            self.evaluator.reused + self.reused,
        )
    }
}

/// What a search (GA or CMA-ES) kept, decoded. One value per training, made once: the size
/// of its larger variant costs nothing worth a box.
#[allow(clippy::large_enum_variant)]
enum Searched {
    /// ga-anfis: V1 m, V2 deg and the consequents.
    Tsk(
        Box<(
            f64,
            f64,
            [[crate::fuzzy::anfis::Linear; 2]; anfis_genome::RULES],
        )>,
    ),
    /// ga-flc: widths and rule mask.
    Mamdani(crate::control::FlcParams, [bool; 20]),
}

/// The knowledge base of a search's kept candidate, with the string it came from if any.
fn searched_kb(
    opts: &TrainOptions,
    kept: Searched,
    genome: Option<&Genome>,
    summary: &TrainingSummary,
) -> KnowledgeBase {
    match kept {
        Searched::Tsk(net) => KnowledgeBase::takagi_sugeno(
            opts.case,
            opts.kb_id(),
            *net,
            genome,
            opts.seed,
            opts.params(),
            summary.clone(),
        ),
        Searched::Mamdani(p, present) => KnowledgeBase::mamdani(
            Approach::GaFlc,
            opts.case,
            opts.kb_id(),
            &ManualFlc::new(p, present),
            genome,
            opts.seed,
            opts.params(),
            summary.clone(),
        ),
    }
}

/// CMA-ES on the unit cube of the decoded parameters (the learning study's reference
/// optimiser): ga-flc's four widths with every rule present, ga-anfis's two widths and 120
/// coefficients, unquantised.
pub(super) fn train_cmaes(
    opts: &TrainOptions,
    set: &TrainingSet,
    keep_going: &mut dyn FnMut(&TrainProgressMsg) -> bool,
) -> Result<(KnowledgeBase, TrainingSummary), TrainError> {
    let shape = crate::control::FlcShape::of(&opts.model);
    let anfis_net = opts.approach == Approach::GaAnfis;
    let decode = |x: &[f64]| -> (Controller, Memberships) {
        if anfis_net {
            let (v1, v2, _) = anfis_genome::decode_unit(x);
            (anfis_genome::controller_unit(x), tsk_memberships(v1, v2))
        } else {
            let p = flc_genome::decode_unit(x, shape);
            (
                Controller::Flc(Box::new(ManualFlc::new(p, [true; 20]))),
                mamdani_memberships(&p),
            )
        }
    };
    let start = cmaes_start(opts);
    let mut evaluator = Evaluator::new(set);
    let counts = std::cell::Cell::new((0u64, 0u64));
    let result = cmaes::run(
        &opts.cmaes,
        &start,
        |points| {
            let controllers: Vec<Controller> = points.iter().map(|x| decode(x).0).collect();
            let stats = evaluator.evaluate(&controllers);
            counts.set((evaluator.simulated, evaluator.reused));
            stats
                .iter()
                .map(|s| {
                    let a = Aggregate::of(set, s);
                    (a.fitness, a)
                })
                .collect()
        },
        |gen| {
            keep_going(&population_progress(
                gen,
                decode(&gen.members[gen.best]).1,
                counts.get(),
            ))
        },
    )
    .ok_or(TrainError::ZeroBudget {
        what: "CMA-ES evaluations",
    })?;
    let best = result.best_evaluation;
    let summary = summary_of(
        &best,
        best.fitness,
        result.generations_run,
        result.best_generation,
        counts.get(),
    );
    let searched = if anfis_net {
        Searched::Tsk(Box::new(anfis_genome::decode_unit(&result.best)))
    } else {
        Searched::Mamdani(flc_genome::decode_unit(&result.best, shape), [true; 20])
    };
    Ok((searched_kb(opts, searched, None, &summary), summary))
}

/// Where CMA-ES starts on the unit cube: the manual FLC's point, or a seeded uniform one.
fn cmaes_start(opts: &TrainOptions) -> Vec<f64> {
    match opts.init {
        Init::Manual if opts.approach == Approach::GaAnfis => anfis_genome::manual_unit(),
        Init::Manual => flc_genome::manual_unit(),
        Init::Random => {
            use rand::{Rng, SeedableRng};
            let mut rng =
                rand_chacha::ChaCha8Rng::seed_from_u64(derive_seed(opts.cmaes.seed, 0x636d_6169));
            (0..opts.cmaes_dimensions())
                .map(|_| rng.random::<f64>())
                .collect()
        }
    }
}
