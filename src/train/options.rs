//! What a training is asked to do: approach, case, seed, scenarios, the method's budget, the
//! model the training runs run under, the objective; validation, the knowledge base's id and
//! the recorded parameters.

use super::cmaes::{CmaesParams, SIGMA0};
use super::fitness::{
    CONFLICT_PENALTY, DEVIATION_SCALE_DEG, EARLY_END_PENALTY, FAILURE_PENALTY_S, INFEASIBLE_PENALTY,
};
use super::ga::GaParams;
use super::messages::{FitnessKind, Init, Method, TrainConfigMsg, TrainingParams};
use super::{anfis_genome, bp, flc_genome, TrainError};
use crate::control::Approach;
use crate::frame::FORMAT_VERSION;
use crate::params::{ModelParams, RobotParams};

/// What to train.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainOptions {
    pub approach: Approach,
    /// Number of obstacles N.
    pub case: usize,
    /// Seed of the GA (default: 1; back-propagation is deterministic and records it only).
    pub seed: u64,
    /// Training scenarios (default: 100, the paper's).
    pub scenarios: usize,
    pub bp: bp::BpParams,
    pub ga: GaParams,
    /// The model the training runs run under (default: revision 2's defaults; use the
    /// experiment's options so that training and testing agree).
    pub model: ModelParams,
    /// The GA's objective (default: eq20; nn-flc minimises its Eq. 18 error either way and
    /// uses it to pick the epoch only through the travel time, so it records it only).
    pub fitness: FitnessKind,
    /// Eq. 20's penalty per step not completed by a run that ends before G (default: 200,
    /// revision 2; 0 gives revision 1's literal Eq. 20).
    pub early_end_penalty: f64,
    /// Where the search starts (default: random, the paper's; nn-flc always starts at the
    /// manual FLC).
    pub init: Init,
    /// The optimiser of ga-flc and ga-anfis (default: the paper's GA).
    pub optimizer: Optimizer,
    /// CMA-ES's budget and parameters (with `Optimizer::Cmaes`; default: as many
    /// evaluations as the approach's paper GA budget, population x generations).
    pub cmaes: CmaesParams,
}

/// The optimiser of the GA-tuned approaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Optimizer {
    /// The paper's binary GA over the string.
    #[default]
    Ga,
    /// CMA-ES over the decoded real-valued parameters (the learning study's reference).
    Cmaes,
}

/// How the learned approaches search, beyond the paper's: where the search starts, the
/// optimiser of the GA-tuned approaches, and a multiple of the budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Search {
    pub init: Init,
    pub optimizer: Optimizer,
    /// Multiplies GA generations, back-propagation epochs and CMA-ES evaluations.
    pub budget: u32,
}

impl Default for Search {
    /// The paper's: a random start, the GA, the paper's budget.
    fn default() -> Self {
        Self {
            init: Init::Random,
            optimizer: Optimizer::Ga,
            budget: 1,
        }
    }
}

impl Search {
    /// Applies the search to a learned approach's options (the start and optimiser only to
    /// the GA-tuned approaches: nn-flc's back-propagation starts at the manual FLC).
    pub fn apply(&self, o: &mut TrainOptions) {
        let k = self.budget as usize;
        o.ga.generations *= k;
        o.bp.epochs *= k;
        o.cmaes.evaluations *= k;
        if o.approach != Approach::NnFlc {
            o.init = self.init;
            o.optimizer = self.optimizer;
        }
    }

    /// Whether the start or optimiser differ from the paper's.
    pub fn changes_the_search(&self) -> bool {
        self.init != Init::Random || self.optimizer != Optimizer::Ga
    }

    /// Whether this is the paper's search at the paper's budget.
    pub fn is_paper(&self) -> bool {
        !self.changes_the_search() && self.budget == 1
    }
}

/// Changes to the paper's budgets of one training, each `None` keeping the paper's value: the
/// GA's for ga-flc and ga-anfis, back-propagation's for nn-flc.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Budgets {
    pub generations: Option<usize>,
    pub population: Option<usize>,
    pub crossover_prob: Option<f64>,
    pub mutation_prob: Option<f64>,
    pub epochs: Option<usize>,
    pub learning_rate: Option<f64>,
}

/// The method whose budgets `approach` does not have, in words: back-propagation's for the
/// GA approaches, the GA's for nn-flc.
pub fn other_method(approach: Approach) -> &'static str {
    if approach == Approach::NnFlc {
        "the GA approaches (ga-flc, ga-anfis)"
    } else {
        "nn-flc (back-propagation)"
    }
}

impl Budgets {
    /// The name of the first budget set that `approach`'s method does not have.
    fn foreign_to(&self, approach: Approach) -> Option<&'static str> {
        let ga = [
            ("generations", self.generations.is_some()),
            ("population", self.population.is_some()),
            ("crossover probability", self.crossover_prob.is_some()),
            ("mutation probability", self.mutation_prob.is_some()),
        ];
        let bp = [
            ("epochs", self.epochs.is_some()),
            ("learning rate", self.learning_rate.is_some()),
        ];
        let foreign = if approach == Approach::NnFlc {
            &ga[..]
        } else {
            &bp[..]
        };
        foreign.iter().find(|f| f.1).map(|f| f.0)
    }
}

/// A training as asked for (by `navrec train`, an experiment's retraining or a sweep's
/// point): the one place that turns a request into [`TrainOptions`], the paper's budgets
/// changed by the request and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainRequest {
    pub approach: Approach,
    /// Number of obstacles N.
    pub case: usize,
    pub seed: u64,
    pub scenarios: usize,
    pub model: ModelParams,
    pub fitness: FitnessKind,
    /// Eq. 20's penalty per step not completed by a run that ends before G.
    pub early_end_penalty: f64,
    pub budgets: Budgets,
    pub search: Search,
}

impl TrainRequest {
    /// The paper's training of `approach` at N = `case` with `seed`.
    pub fn paper(approach: Approach, case: usize, seed: u64) -> Self {
        Self {
            approach,
            case,
            seed,
            scenarios: crate::world::TRAINING_SCENARIOS as usize,
            model: ModelParams::default(),
            fitness: FitnessKind::Eq20,
            early_end_penalty: EARLY_END_PENALTY,
            budgets: Budgets::default(),
            search: Search::default(),
        }
    }

    /// The training's options: the paper's budgets, changed by the request's, CMA-ES given
    /// as many evaluations as the GA's population x generations, then the search applied
    /// (its start and optimiser only to the GA approaches, as [`Search::apply`] does), and
    /// every check made.
    pub fn options(&self) -> Result<TrainOptions, TrainError> {
        if !self.approach.is_learned() {
            return Err(TrainError::NotLearned {
                approach: self.approach,
            });
        }
        if let Some(what) = self.budgets.foreign_to(self.approach) {
            return Err(TrainError::ForeignBudget {
                what,
                approach: self.approach,
            });
        }
        if self.case > crate::world::MAX_OBSTACLES {
            return Err(crate::world::ScenarioError::TooManyObstacles { n: self.case }.into());
        }
        if !(self.early_end_penalty.is_finite() && self.early_end_penalty >= 0.0) {
            return Err(TrainError::BadPenalty {
                value: self.early_end_penalty,
            });
        }
        let mut o = TrainOptions::paper(self.approach, self.case, self.seed);
        o.scenarios = self.scenarios;
        o.model = self.model.clone();
        o.fitness = self.fitness;
        o.early_end_penalty = self.early_end_penalty;
        let b = &self.budgets;
        o.ga.generations = b.generations.unwrap_or(o.ga.generations);
        o.ga.population = b.population.unwrap_or(o.ga.population);
        o.ga.crossover_prob = b.crossover_prob.unwrap_or(o.ga.crossover_prob);
        o.ga.mutation_prob = b.mutation_prob.unwrap_or(o.ga.mutation_prob);
        o.bp.epochs = b.epochs.unwrap_or(o.bp.epochs);
        o.bp.learning_rate = b.learning_rate.unwrap_or(o.bp.learning_rate);
        o.cmaes.evaluations = o.ga.population * o.ga.generations;
        self.search.apply(&mut o);
        o.validate()?;
        Ok(o)
    }
}

impl TrainOptions {
    /// The paper's budgets for an approach (docs/TRAINING.md, What each method does).
    pub fn paper(approach: Approach, case: usize, seed: u64) -> Self {
        let ga = match approach {
            Approach::GaAnfis => GaParams {
                population: 180,
                generations: 190,
                crossover_prob: 0.76,
                mutation_prob: 0.001,
                seed,
            },
            _ => GaParams {
                seed,
                ..GaParams::default()
            },
        };
        Self {
            approach,
            case,
            seed,
            scenarios: crate::world::TRAINING_SCENARIOS as usize,
            bp: bp::BpParams::default(),
            ga,
            model: ModelParams::default(),
            fitness: FitnessKind::Eq20,
            early_end_penalty: EARLY_END_PENALTY,
            init: Init::Random,
            optimizer: Optimizer::Ga,
            cmaes: CmaesParams {
                evaluations: ga.population * ga.generations,
                population: 0,
                sigma0: SIGMA0,
                seed,
            },
        }
    }

    /// The number of real-valued parameters CMA-ES searches (0 for nn-flc).
    pub fn cmaes_dimensions(&self) -> usize {
        match self.approach {
            Approach::GaAnfis => anfis_genome::REAL_PARAMS,
            Approach::GaFlc => flc_genome::REAL_PARAMS,
            _ => 0,
        }
    }

    /// Checks the budgets and probabilities.
    pub fn validate(&self) -> Result<(), TrainError> {
        match self.approach {
            Approach::NnFlc => {
                if self.bp.epochs == 0 {
                    return Err(TrainError::ZeroBudget { what: "epochs" });
                }
                let lr = self.bp.learning_rate;
                if !(lr.is_finite() && lr > 0.0) {
                    return Err(TrainError::BadLearningRate { value: lr });
                }
            }
            Approach::GaFlc | Approach::GaAnfis => {
                if self.ga.population == 0 {
                    return Err(TrainError::ZeroBudget { what: "population" });
                }
                if self.ga.generations == 0 {
                    return Err(TrainError::ZeroBudget {
                        what: "generations",
                    });
                }
                for (what, value) in [
                    ("crossover probability", self.ga.crossover_prob),
                    ("mutation probability", self.ga.mutation_prob),
                ] {
                    if !(0.0..=1.0).contains(&value) {
                        return Err(TrainError::BadProbability { what, value });
                    }
                }
            }
            a => return Err(TrainError::NotLearned { approach: a }),
        }
        if self.approach == Approach::NnFlc {
            if self.init != Init::Random {
                return Err(TrainError::NotForBackPropagation {
                    what: "a start other than random",
                });
            }
            if self.optimizer != Optimizer::Ga {
                return Err(TrainError::NotForBackPropagation {
                    what: "an optimiser other than the GA",
                });
            }
        }
        if self.optimizer == Optimizer::Cmaes {
            if self.cmaes.evaluations == 0 {
                return Err(TrainError::ZeroBudget {
                    what: "CMA-ES evaluations",
                });
            }
            let s = self.cmaes.sigma0;
            if !(s.is_finite() && s > 0.0 && s <= 1.0) {
                return Err(TrainError::BadSigma { value: s });
            }
        }
        // The TSK start is built from the default table's consequents.
        if self.approach == Approach::GaAnfis
            && self.init == Init::Manual
            && !self.model.accel_rules.is_ours()
        {
            return Err(TrainError::ManualTskStartNeedsDefaultRules);
        }
        if self.scenarios == 0 {
            return Err(TrainError::ZeroBudget {
                what: "training scenarios",
            });
        }
        if self.scenarios > crate::world::MAX_TRAINING_SCENARIOS as usize {
            return Err(TrainError::BadScenarioCount {
                count: self.scenarios,
                max: crate::world::MAX_TRAINING_SCENARIOS as usize,
            });
        }
        Ok(())
    }

    /// The knowledge base's id, e.g. `ga-anfis-n16-s1-p180g190`.
    pub fn kb_id(&self) -> String {
        let budget = match (self.approach, self.optimizer) {
            (Approach::NnFlc, _) => format!("e{}", self.bp.epochs),
            (_, Optimizer::Ga) => format!("p{}g{}", self.ga.population, self.ga.generations),
            (_, Optimizer::Cmaes) => format!("cmaes{}", self.cmaes.evaluations),
        };
        let init = match self.init {
            Init::Random => "",
            Init::Manual => "-im",
        };
        let scen = if self.scenarios == crate::world::TRAINING_SCENARIOS as usize {
            String::new()
        } else {
            format!("-c{}", self.scenarios)
        };
        let fit = match self.fitness {
            FitnessKind::Eq20 => "",
            FitnessKind::TravelTime => "-tt",
        };
        format!(
            "{}-n{}-s{}-{budget}{init}{scen}{fit}",
            self.approach, self.case, self.seed
        )
    }

    /// The training parameters as recorded.
    pub fn params(&self) -> TrainingParams {
        let method = match self.approach {
            Approach::GaFlc | Approach::GaAnfis if self.optimizer == Optimizer::Cmaes => {
                Method::Cmaes {
                    evaluations: self.cmaes.evaluations,
                    population: self.cmaes.lambda(self.cmaes_dimensions()),
                    sigma0: self.cmaes.sigma0,
                    dimensions: self.cmaes_dimensions(),
                    init: self.init,
                }
            }
            Approach::NnFlc => Method::BackPropagation {
                epochs: self.bp.epochs,
                learning_rate: self.bp.learning_rate,
            },
            a => Method::GeneticAlgorithm {
                population: self.ga.population,
                generations: self.ga.generations,
                crossover_prob: self.ga.crossover_prob,
                mutation_prob: self.ga.mutation_prob,
                genome_bits: if a == Approach::GaAnfis {
                    anfis_genome::ANFIS_BITS
                } else {
                    flc_genome::FLC_BITS
                },
                init: self.init,
            },
        };
        TrainingParams {
            method,
            scenarios: self.scenarios,
            conflict_penalty: CONFLICT_PENALTY,
            infeasible_penalty: INFEASIBLE_PENALTY,
            failure_penalty_s: FAILURE_PENALTY_S,
            deviation_scale_deg: DEVIATION_SCALE_DEG,
            fitness: self.fitness,
            early_end_penalty: self.early_end_penalty,
            model: self.model.clone(),
        }
    }

    /// The `/train/config` message.
    pub fn config(&self) -> TrainConfigMsg {
        TrainConfigMsg {
            format_version: FORMAT_VERSION,
            navrec_version: env!("CARGO_PKG_VERSION").into(),
            approach: self.approach.name().into(),
            approach_number: self.approach.number(),
            case: self.case,
            seed: self.seed,
            kb_id: self.kb_id(),
            training: self.params(),
            robot: RobotParams::default(),
            model: self.model.clone(),
        }
    }

    /// Iterations the run will take (for progress bars).
    pub fn iterations(&self) -> usize {
        match (self.approach, self.optimizer) {
            (Approach::NnFlc, _) => self.bp.epochs,
            (_, Optimizer::Ga) => self.ga.generations,
            (_, Optimizer::Cmaes) => {
                let lambda = self.cmaes.lambda(self.cmaes_dimensions()).max(2);
                self.cmaes.evaluations.div_ceil(lambda)
            }
        }
    }
}
