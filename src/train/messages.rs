//! What a training records and stores: the training parameters and summary of a knowledge
//! base, the objective, and the messages of the training recording (`/train/config`,
//! `/train/progress`, `/train/result`) with their schemas.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::kb::{KnowledgeBase, Memberships};
use super::topics;
use crate::params::{ModelParams, RobotParams};

/// How a knowledge base was trained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Method {
    /// Batch gradient descent on relative widths (Approach 3).
    BackPropagation { epochs: usize, learning_rate: f64 },
    /// Binary GA: tournament of two, single-point crossover, bit-wise mutation, best string
    /// ever kept (Approaches 4 and 5).
    GeneticAlgorithm {
        population: usize,
        generations: usize,
        crossover_prob: f64,
        mutation_prob: f64,
        genome_bits: usize,
        /// The initial population (missing in older knowledge bases, and left out when random).
        #[serde(default, skip_serializing_if = "Init::is_random")]
        init: Init,
    },
    /// CMA-ES on the decoded real-valued parameters, on their unit cube (the learning
    /// study's reference optimiser; ga-flc: the four widths, every rule present; ga-anfis:
    /// the two widths and 120 coefficients, unquantised).
    Cmaes {
        evaluations: usize,
        population: usize,
        sigma0: f64,
        dimensions: usize,
        init: Init,
    },
}

/// Where a search starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// The paper's: a uniformly random population (GA) or mean (CMA-ES).
    #[default]
    Random,
    /// The manual FLC: ga-flc every rule at nominal widths, ga-anfis the TSK rules of the
    /// manual FLC's tables (a = b = 0, c at the centre of the rule's consequent term); the
    /// GA's population is that string and mutants of it, CMA-ES's mean that point.
    Manual,
}

impl Init {
    /// Whether this is the default (so that older knowledge bases keep their bytes).
    pub fn is_random(&self) -> bool {
        *self == Init::Random
    }
}

/// The training parameters, as stored in the knowledge base and `/train/config`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrainingParams {
    pub method: Method,
    /// Number of training scenarios (seeds `world::training_seed(0..scenarios)`).
    pub scenarios: usize,
    /// Eq. 20 penalty per step conflicting with the critical obstacle.
    pub conflict_penalty: f64,
    /// Eq. 20 penalty per infeasible step.
    pub infeasible_penalty: f64,
    /// Seconds added to the time limit for a failed run in mean travel times.
    pub failure_penalty_s: f64,
    /// Normaliser of the deviation error, deg.
    pub deviation_scale_deg: f64,
    /// The objective (missing in version-1 knowledge bases: eq20).
    #[serde(default)]
    pub fitness: FitnessKind,
    /// Penalty per step not completed by a run that ends before G (revision 2; missing in
    /// version-1 knowledge bases, which had none: 0).
    #[serde(default)]
    pub early_end_penalty: f64,
    /// The model the training runs ran under (missing in version-1 knowledge bases, which
    /// ran revision 1's model). Written without Approach 7's options, which no learned
    /// approach uses, and without the world when it is the default one, so that a retrain
    /// reproduces a knowledge base written before those options existed byte for byte.
    #[serde(
        default = "ModelParams::revision1",
        serialize_with = "crate::params::LearnedModel::serialize_model"
    )]
    pub model: ModelParams,
}

/// The GA's objective (docs/TRAINING.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default, Hash)]
#[serde(rename_all = "kebab-case")]
pub enum FitnessKind {
    /// Eq. 20 (default): mean absolute normalised errors plus the conflict, infeasibility
    /// and early-end penalties.
    #[default]
    Eq20,
    /// The mean travel time over the training scenarios, a failed run counted at the
    /// 20-step time (the paper's stated objective, section 2.3.2).
    TravelTime,
}

impl FitnessKind {
    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            FitnessKind::Eq20 => "eq20",
            FitnessKind::TravelTime => "travel-time",
        }
    }
}

impl std::fmt::Display for FitnessKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A candidate's statistics over the training scenarios: Eq. 20's parts, the travel time and
/// the counts of failures, conflicts and infeasible steps. One type for the GA's
/// [`super::fitness::Aggregate`], the kept knowledge base's [`TrainingSummary`] and each
/// iteration's [`TrainProgressMsg`] (flattened into both messages: the recorded fields keep
/// their names and order).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct TrainingStats {
    /// Mean deviation / acceleration error (GA: Eq. 20's mean absolute errors per completed
    /// step; nn-flc's progress: Eq. 14's mean halved squared errors).
    pub deviation_error: f64,
    pub accel_error: f64,
    /// Mean effective training travel time, s.
    pub mean_travel_time_s: f64,
    /// Training runs that did not reach G.
    pub failures: u32,
    /// Steps conflicting with the critical obstacle / infeasible, over all runs.
    pub conflicts: u32,
    pub infeasible: u32,
}

/// What the kept knowledge base reached on the training scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrainingSummary {
    /// Epochs or generations run.
    pub iterations_run: usize,
    /// Stopped early by Ctrl-C.
    pub interrupted: bool,
    /// The epoch or generation (1-based) the kept knowledge base comes from.
    pub best_iteration: usize,
    /// The method's objective: Eq. 18 error (nn-flc) or Eq. 20 fitness (GA).
    pub objective: f64,
    /// Eq. 20 fitness of the kept knowledge base.
    pub fitness: f64,
    #[serde(flatten)]
    pub stats: TrainingStats,
    /// Training runs simulated, and answered from the decision trees.
    pub simulated_runs: u64,
    pub reused_runs: u64,
}

/// `/train/config`: what the training run was asked to do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrainConfigMsg {
    pub format_version: u32,
    pub navrec_version: String,
    pub approach: String,
    pub approach_number: u8,
    /// Number of obstacles N.
    pub case: usize,
    pub seed: u64,
    pub kb_id: String,
    pub training: TrainingParams,
    pub robot: RobotParams,
    pub model: ModelParams,
}

/// `/train/progress`: one epoch or generation (the quantities of the paper's Figs. 16-18).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrainProgressMsg {
    /// Epoch or generation, 1-based.
    pub iteration: usize,
    /// Best, mean and worst objective of the iteration (equal for back-propagation, which
    /// has one candidate: its Eq. 18 error).
    pub best_fitness: f64,
    pub mean_fitness: f64,
    pub worst_fitness: f64,
    /// Best objective so far (GA) or of the epoch kept so far (back-propagation).
    pub best_ever_fitness: f64,
    /// Of the iteration's best candidate.
    #[serde(flatten)]
    pub stats: TrainingStats,
    /// Memberships of the iteration's best candidate.
    pub memberships: Memberships,
    /// Cumulative runs simulated and answered from the decision trees.
    pub simulated_runs: u64,
    pub reused_runs: u64,
}

/// `/train/result`: the kept knowledge base.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrainResultMsg {
    pub kb_id: String,
    /// SHA-256 of the knowledge-base file.
    pub kb_digest: String,
    pub summary: TrainingSummary,
}

/// JSON Schemas of the training topics and the knowledge base, `(file name, schema)`.
pub fn schemas() -> Vec<(&'static str, &'static str, serde_json::Value)> {
    let v = schemars::Schema::to_value;
    vec![
        (
            topics::CONFIG,
            "navrec.TrainConfig",
            v(schemars::schema_for!(TrainConfigMsg)),
        ),
        (
            topics::PROGRESS,
            "navrec.TrainProgress",
            v(schemars::schema_for!(TrainProgressMsg)),
        ),
        (
            topics::RESULT,
            "navrec.TrainResult",
            v(schemars::schema_for!(TrainResultMsg)),
        ),
    ]
}

/// The knowledge base's JSON Schema.
pub fn kb_schema() -> serde_json::Value {
    schemars::schema_for!(KnowledgeBase).to_value()
}
