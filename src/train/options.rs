//! What a training is asked to do: approach, case, seed, scenarios, the method's budget, the
//! model the training runs run under, the objective; validation, the knowledge base's id and
//! the recorded parameters.

use super::fitness::{
    CONFLICT_PENALTY, DEVIATION_SCALE_DEG, EARLY_END_PENALTY, FAILURE_PENALTY_S, INFEASIBLE_PENALTY,
};
use super::ga::GaParams;
use super::messages::{FitnessKind, Method, TrainConfigMsg, TrainingParams};
use super::{anfis, bp, flc, TrainError};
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
}

impl TrainOptions {
    /// The paper's budgets for an approach (SPEC 8-10).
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
        if self.scenarios == 0 {
            return Err(TrainError::ZeroBudget {
                what: "training scenarios",
            });
        }
        if self.scenarios > crate::world::TRAINING_SCENARIOS as usize {
            return Err(TrainError::BadScenarioCount {
                count: self.scenarios,
                max: crate::world::TRAINING_SCENARIOS as usize,
            });
        }
        Ok(())
    }

    /// The knowledge base's id, e.g. `ga-anfis-n16-s1-p180g190`.
    pub fn kb_id(&self) -> String {
        let budget = match self.approach {
            Approach::NnFlc => format!("e{}", self.bp.epochs),
            _ => format!("p{}g{}", self.ga.population, self.ga.generations),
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
            "{}-n{}-s{}-{budget}{scen}{fit}",
            self.approach, self.case, self.seed
        )
    }

    /// The training parameters as recorded.
    pub fn params(&self) -> TrainingParams {
        let method = match self.approach {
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
                    anfis::ANFIS_BITS
                } else {
                    flc::FLC_BITS
                },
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
        match self.approach {
            Approach::NnFlc => self.bp.epochs,
            _ => self.ga.generations,
        }
    }
}
