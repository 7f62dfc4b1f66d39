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

/// Loads the knowledge base of a learned approach from `path` (or the shipped one for N
/// when `path` is None).
pub fn load_kb(
    approach: Approach,
    _n: usize,
    _path: Option<&std::path::Path>,
) -> anyhow::Result<LoadedKb> {
    anyhow::bail!("approach {approach} needs a trained knowledge base, and training is not implemented in this build yet")
}
