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

/// A loaded knowledge base: its controller, id and digest.
pub struct LoadedKb {
    pub controller: Controller,
    pub id: String,
    pub digest: String,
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
            })
        } else {
            Ok(Self {
                approach,
                controller: builtin_controller(approach, robot, model)?,
                kb_id: None,
                kb_digest: None,
            })
        }
    }

    /// The setup of one run of this template.
    pub fn setup(&self, scenario: Scenario, robot: &RobotParams, model: &ModelParams) -> RunSetup {
        let mut s = RunSetup::new(self.approach, self.controller.clone(), scenario);
        s.robot = robot.clone();
        s.model = model.clone();
        s.kb_id = self.kb_id.clone();
        s.kb_digest = self.kb_digest.clone();
        s
    }
}
