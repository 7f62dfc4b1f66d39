//! An approach ready to run on many scenarios of a case N: its controller (built in, or
//! from a knowledge base, loaded once) and the knowledge base's identity, fitness and the
//! model options it was trained under (a run under other options is flagged: docs/MODEL.md,
//! Revision 2). What `record`, `golden` and the experiment run; a training builds its own
//! candidates.

use std::path::Path;

use crate::control::{Approach, BuiltinError, Controller};
use crate::frame::KbIdentity;
use crate::params::{ModelParams, RobotParams};
use crate::sim::RunSetup;
use crate::world::Scenario;

use crate::train::kb::KbError;

/// Why an approach template could not be built.
#[derive(Debug, thiserror::Error)]
pub enum TemplateError {
    #[error("a knowledge base is only for the learned approaches (nn-flc, ga-flc, ga-anfis), not {approach}")]
    KbForBuiltin { approach: Approach },
    #[error(transparent)]
    Builtin(#[from] BuiltinError),
    #[error(transparent)]
    Kb(#[from] KbError),
}

/// The setup of one run of `approach` on `scenario` under `model` (the shipped knowledge base
/// for N, or `kb`), with the warning to show when the knowledge base was trained under other
/// options (robot parameters at their defaults).
pub fn run_setup(
    approach: Approach,
    scenario: Scenario,
    model: ModelParams,
    kb: Option<&Path>,
) -> Result<(RunSetup, Option<String>), TemplateError> {
    let robot = RobotParams::default();
    let t = ApproachTemplate::load(approach, scenario.case, kb, &robot, &model)?;
    Ok((t.setup(scenario, &robot, &model), t.mismatch_warning()))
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
    use crate::params::WorldParams;
    type Show = fn(&ModelParams) -> String;
    let options: [(&str, Show); 10] = [
        ("avoidance", |m| m.avoidance.to_string()),
        ("conflict", |m| m.conflict.to_string()),
        ("same-point-tolerance", |m| {
            m.same_point_tolerance_s.to_string()
        }),
        ("distance-input", |m| m.distance_input.to_string()),
        ("prediction", |m| m.prediction.to_string()),
        ("contacts", |m| m.contacts.to_string()),
        ("obstacle-radius", |m| {
            WorldParams::range_text(m.world.obstacle_radius_m)
        }),
        ("obstacle-speed", |m| {
            WorldParams::range_text(m.world.obstacle_speed_mps)
        }),
        ("obstacle-gap", |m| m.world.obstacle_gap_m.to_string()),
        ("endpoint-clearance", |m| {
            m.world.endpoint_clearance_m.to_string()
        }),
    ];
    options
        .iter()
        .filter_map(|(name, show)| {
            let (a, b) = (show(trained), show(run));
            (a != b).then(|| format!("{name}: trained {a}, run {b}"))
        })
        .collect()
}

/// Loads and validates the knowledge base of a learned approach from `path`, or the one
/// shipped for N (`recordings/kb/<approach>-n<N>.json`, compiled into the binary) when `path`
/// is None.
pub fn load_kb(
    approach: Approach,
    n: usize,
    path: Option<&Path>,
) -> Result<LoadedKb, TemplateError> {
    if !approach.is_learned() {
        return Err(TemplateError::KbForBuiltin { approach });
    }
    let loaded = match path {
        Some(p) => crate::train::kb::load(p, approach)?,
        None => crate::train::kb::load_shipped(approach, n)?,
    };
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
    /// The knowledge base of a learned approach.
    pub kb: Option<KbIdentity>,
}

impl ApproachTemplate {
    /// Loads the template (the shipped or given knowledge base for a learned approach).
    pub fn load(
        approach: Approach,
        n: usize,
        kb: Option<&Path>,
        robot: &RobotParams,
        model: &ModelParams,
    ) -> Result<Self, TemplateError> {
        if kb.is_some() && !approach.is_learned() {
            return Err(TemplateError::KbForBuiltin { approach });
        }
        if approach.is_learned() {
            let l = load_kb(approach, n, kb)?;
            Ok(Self {
                approach,
                controller: l.controller,
                kb: Some(KbIdentity {
                    id: l.id,
                    digest: l.digest,
                    fitness: l.fitness.to_string(),
                    mismatch: kb_mismatch(&l.model, model),
                }),
            })
        } else {
            Ok(Self {
                approach,
                controller: Controller::builtin(approach, robot, model)?,
                kb: None,
            })
        }
    }

    /// The warning to print when the run's options differ from the knowledge base's.
    pub fn mismatch_warning(&self) -> Option<String> {
        let kb = self.kb.as_ref().filter(|k| !k.mismatch.is_empty())?;
        Some(format!(
            "warning: {} knowledge base {} was trained under other options than this run ({}); recorded in /run/config as kb_mismatch",
            self.approach,
            kb.id,
            kb.mismatch.join("; ")
        ))
    }

    /// The setup of one run of this template.
    pub fn setup(&self, scenario: Scenario, robot: &RobotParams, model: &ModelParams) -> RunSetup {
        let mut s = RunSetup::new(self.approach, self.controller.clone(), scenario);
        s.robot = robot.clone();
        s.model = model.clone();
        s.kb = self.kb.clone();
        s
    }
}
