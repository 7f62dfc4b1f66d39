//! Building a ready-to-run [`RunSetup`] from an approach, a scenario and options: the one
//! place that knows which controller each approach uses.

use crate::control::{Approach, Controller, ManualFlc, PotentialField};
use crate::params::{ModelParams, RobotParams};
use crate::sim::RunSetup;
use crate::world::Scenario;

/// Why a setup could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error(
        "approach {approach} needs a trained knowledge base (--kb FILE); none is available yet"
    )]
    NeedsKnowledgeBase { approach: Approach },
}

/// The potential-field planner with the model's gains.
pub fn potential_field(robot: &RobotParams, model: &ModelParams) -> PotentialField {
    PotentialField {
        xi_att: model.pf_xi_att,
        xi_rep: model.pf_xi_rep,
        d0_m: model.extended_radius(robot),
        accel_gain: model.pf_accel_gain,
        accel_min: robot.accel_min_mps2,
        accel_max: robot.accel_max_mps2,
        max_deviation_deg: model.avoidance_max_deg,
    }
}

/// The controller of a non-learning approach.
pub fn builtin_controller(
    approach: Approach,
    robot: &RobotParams,
    model: &ModelParams,
) -> Result<Controller, SetupError> {
    Ok(match approach {
        Approach::Default => Controller::Default,
        Approach::Flc => Controller::Flc(Box::new(ManualFlc::manual())),
        Approach::PotentialField => Controller::PotentialField(potential_field(robot, model)),
        a => return Err(SetupError::NeedsKnowledgeBase { approach: a }),
    })
}

/// A setup for a non-learning approach with default parameters.
pub fn builtin_setup(
    approach: Approach,
    scenario: Scenario,
    model: ModelParams,
) -> Result<RunSetup, SetupError> {
    let robot = RobotParams::default();
    let controller = builtin_controller(approach, &robot, &model)?;
    let mut s = RunSetup::new(approach, controller, scenario);
    s.model = model;
    s.robot = robot;
    Ok(s)
}

/// A loaded knowledge base: its controller, id and digest, and the options it was trained
/// under.
pub struct LoadedKb {
    pub controller: Controller,
    pub id: String,
    pub digest: String,
    pub model: ModelParams,
    pub fitness: crate::train::FitnessKind,
}

/// The model options of a run that differ from those a knowledge base was trained under,
/// as `option: trained X, run Y`.
pub fn kb_mismatch(trained: &ModelParams, run: &ModelParams) -> Vec<String> {
    let mut v = Vec::new();
    let mut check = |name: &str, a: String, b: String| {
        if a != b {
            v.push(format!("{name}: trained {a}, run {b}"));
        }
    };
    check(
        "avoidance",
        trained.avoidance.to_string(),
        run.avoidance.to_string(),
    );
    check(
        "prediction",
        trained.prediction.to_string(),
        run.prediction.to_string(),
    );
    check(
        "contacts",
        trained.contacts.to_string(),
        run.contacts.to_string(),
    );
    v
}

/// Loads and validates the knowledge base of a learned approach from `path`, or the one
/// shipped for N in `recordings/kb/<approach>-n<N>.json` when `path` is None.
pub fn load_kb(
    approach: Approach,
    n: usize,
    path: Option<&std::path::Path>,
) -> anyhow::Result<LoadedKb> {
    if !approach.is_learned() {
        anyhow::bail!("approach {approach} does not use a knowledge base");
    }
    let path = match path {
        Some(p) => p.to_path_buf(),
        None => crate::train::kb::find_shipped(approach, n)?,
    };
    let loaded = crate::train::kb::load(&path, approach)?;
    Ok(LoadedKb {
        controller: loaded.controller,
        model: loaded.kb.training.model.clone(),
        fitness: loaded.kb.training.fitness,
        id: loaded.kb.id,
        digest: loaded.digest,
    })
}

/// A reusable template of one approach for a case N: its controller and knowledge-base
/// identity, so that a knowledge base is loaded once for many scenarios.
#[derive(Debug, Clone)]
pub struct ApproachTemplate {
    pub approach: Approach,
    pub controller: Controller,
    pub kb_id: Option<String>,
    pub kb_digest: Option<String>,
    /// The run's model options that differ from the knowledge base's training.
    pub kb_mismatch: Vec<String>,
    pub kb_fitness: Option<String>,
}

impl ApproachTemplate {
    /// Loads the template (the shipped or given knowledge base for a learned approach).
    pub fn load(
        approach: Approach,
        n: usize,
        kb: Option<&std::path::Path>,
        robot: &RobotParams,
        model: &ModelParams,
    ) -> anyhow::Result<Self> {
        if kb.is_some() && !approach.is_learned() {
            anyhow::bail!("--kb is only for the learned approaches (nn-flc, ga-flc, ga-anfis), not {approach}");
        }
        if approach.is_learned() {
            let l = load_kb(approach, n, kb)?;
            Ok(Self {
                approach,
                controller: l.controller,
                kb_id: Some(l.id),
                kb_digest: Some(l.digest),
                kb_mismatch: kb_mismatch(&l.model, model),
                kb_fitness: Some(l.fitness.to_string()),
            })
        } else {
            Ok(Self {
                approach,
                controller: builtin_controller(approach, robot, model)?,
                kb_id: None,
                kb_digest: None,
                kb_mismatch: Vec::new(),
                kb_fitness: None,
            })
        }
    }

    /// The warning to print when the run's options differ from the knowledge base's.
    pub fn mismatch_warning(&self) -> Option<String> {
        (!self.kb_mismatch.is_empty()).then(|| {
            format!(
                "warning: {} knowledge base {} was trained under other options than this run ({}); recorded in /run/config as kb_mismatch",
                self.approach,
                self.kb_id.as_deref().unwrap_or("?"),
                self.kb_mismatch.join("; ")
            )
        })
    }

    /// The setup of one run of this template.
    pub fn setup(&self, scenario: Scenario, robot: &RobotParams, model: &ModelParams) -> RunSetup {
        let mut s = RunSetup::new(self.approach, self.controller.clone(), scenario);
        s.robot = robot.clone();
        s.model = model.clone();
        s.kb_id = self.kb_id.clone();
        s.kb_digest = self.kb_digest.clone();
        s.kb_mismatch = self.kb_mismatch.clone();
        s.kb_fitness = self.kb_fitness.clone();
        s
    }
}
