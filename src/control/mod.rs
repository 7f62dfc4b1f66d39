//! The motion planners of the six approaches of the paper and of Approach 7 (not in the
//! paper). The paper's planners see an [`Observation`] (the critical obstacle's distance and
//! angle, the goal); Approach 7 sees the whole sensed [`Scene`]. Each returns a
//! [`PlannerOutput`] carrying its own trace (memberships, fired rules, forces, candidates).

pub mod anfis;
pub mod flc;
pub mod potential;
pub mod trace;
pub mod velocity_obstacle;

use serde::{Deserialize, Serialize};

use crate::control::trace::{FiredRuleMsg, MembershipsMsg, PotentialMsg, VoTraceMsg};
use crate::math::Vec2;
use crate::params::RunMode;

pub use flc::{AccelAnchor, FlcParams, FlcShape, ManualFlc};
pub use potential::PotentialField;
pub use velocity_obstacle::{Scene, VelocityObstacle, VoParamsError};

/// The six approaches of the paper, and Approach 7 (not in the paper).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Approach {
    /// Approach 1: maximum acceleration, zero deviation, avoidance only.
    Default,
    /// Approach 2: the manually-constructed Mamdani FLC.
    Flc,
    /// Approach 3: the FLC with its widths tuned by back-propagation.
    NnFlc,
    /// Approach 4: the FLC with rules and widths tuned by a GA.
    GaFlc,
    /// Approach 5: a GA-tuned Takagi-Sugeno ANFIS.
    GaAnfis,
    /// Approach 6: the potential field method.
    PotentialField,
    /// Approach 7 (not in the paper): a velocity-obstacle planner.
    VelocityObstacle,
}

impl Approach {
    /// All approaches in order: the paper's six, then Approach 7.
    pub const ALL: [Approach; 7] = [
        Approach::Default,
        Approach::Flc,
        Approach::NnFlc,
        Approach::GaFlc,
        Approach::GaAnfis,
        Approach::PotentialField,
        Approach::VelocityObstacle,
    ];

    /// The paper's six approaches.
    pub const PAPER: [Approach; 6] = [
        Approach::Default,
        Approach::Flc,
        Approach::NnFlc,
        Approach::GaFlc,
        Approach::GaAnfis,
        Approach::PotentialField,
    ];

    /// Whether the paper has the approach (Approach 7 is ours).
    pub fn in_paper(self) -> bool {
        self != Approach::VelocityObstacle
    }

    /// Canonical name (`default`, `flc`, `nn-flc`, `ga-flc`, `ga-anfis`, `potential-field`,
    /// `velocity-obstacle`).
    pub fn name(self) -> &'static str {
        match self {
            Approach::Default => "default",
            Approach::Flc => "flc",
            Approach::NnFlc => "nn-flc",
            Approach::GaFlc => "ga-flc",
            Approach::GaAnfis => "ga-anfis",
            Approach::PotentialField => "potential-field",
            Approach::VelocityObstacle => "velocity-obstacle",
        }
    }

    /// The approach's number (1-6 the paper's, 7 ours).
    pub fn number(self) -> u8 {
        Self::ALL
            .iter()
            .position(|a| *a == self)
            .map(|i| i as u8 + 1)
            .unwrap_or(0)
    }

    /// Whether the approach needs a trained knowledge base.
    pub fn is_learned(self) -> bool {
        matches!(self, Approach::NnFlc | Approach::GaFlc | Approach::GaAnfis)
    }

    /// Parses a name or an alias (`a1`..`a7`, `1`..`7`).
    pub fn parse(s: &str) -> Option<Approach> {
        let s = s.trim().to_ascii_lowercase();
        let by_number = |n: usize| Self::ALL.get(n.wrapping_sub(1)).copied();
        if let Some(rest) = s.strip_prefix('a') {
            if let Ok(n) = rest.parse::<usize>() {
                return by_number(n);
            }
        }
        if let Ok(n) = s.parse::<usize>() {
            return by_number(n);
        }
        let s = s.replace('_', "-");
        Self::ALL
            .iter()
            .copied()
            .find(|a| a.name() == s)
            .or(match s.as_str() {
                "pf" | "potential" => Some(Approach::PotentialField),
                "anfis" => Some(Approach::GaAnfis),
                "manual-flc" | "mamdani" => Some(Approach::Flc),
                "vo" => Some(Approach::VelocityObstacle),
                _ => None,
            })
    }
}

impl std::fmt::Display for Approach {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Approach {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Approach::parse(s).ok_or_else(|| {
            format!(
                "unknown approach '{s}'; expected one of default, flc, nn-flc, ga-flc, ga-anfis, potential-field, velocity-obstacle (or a1..a7)"
            )
        })
    }
}

/// What a planner sees at a decision point with a critical obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Distance to the critical obstacle, m: the surface gap, or the centre distance under
    /// `ModelParams::distance_input`.
    pub distance_m: f64,
    /// Angle from the robot-goal line to the robot-obstacle line, deg (negative = left).
    pub angle_deg: f64,
    /// Robot position.
    pub robot: Vec2,
    /// Goal position.
    pub goal: Vec2,
    /// Critical obstacle centre.
    pub obstacle: Vec2,
    /// Critical obstacle radius.
    pub obstacle_radius: f64,
    /// Robot radius.
    pub robot_radius: f64,
}

/// A planner's answer with its trace.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlannerOutput {
    /// Deviation from the robot-goal line, deg (negative = left); None if no rule fired.
    pub outputs: Option<(f64, f64)>,
    pub memberships: Option<MembershipsMsg>,
    pub fired_rules: Vec<FiredRuleMsg>,
    pub potential: Option<PotentialMsg>,
    /// Approach 7's candidates (when recording).
    pub velocity_obstacle: Option<VoTraceMsg>,
}

/// A ready-to-run planner for one approach.
#[derive(Debug, Clone)]
pub enum Controller {
    Default,
    Flc(Box<ManualFlc>),
    Anfis(Box<anfis::AnfisController>),
    PotentialField(PotentialField),
    VelocityObstacle(Box<VelocityObstacle>),
}

/// Why an approach has no built-in controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuiltinError {
    #[error(
        "approach {approach} needs a trained knowledge base (--kb FILE); none is available yet"
    )]
    NeedsKnowledgeBase { approach: Approach },
    #[error(transparent)]
    VelocityObstacle(#[from] VoParamsError),
}

impl Controller {
    /// The controller of a non-learning approach (default, flc, potential-field,
    /// velocity-obstacle) under the given robot and model parameters.
    pub fn builtin(
        approach: Approach,
        robot: &crate::params::RobotParams,
        model: &crate::params::ModelParams,
    ) -> Result<Controller, BuiltinError> {
        Ok(match approach {
            Approach::Default => Controller::Default,
            Approach::Flc => Controller::Flc(Box::new(ManualFlc::manual_with(&model.accel_rules))),
            Approach::PotentialField => {
                Controller::PotentialField(PotentialField::from_model(robot, model))
            }
            Approach::VelocityObstacle => {
                Controller::VelocityObstacle(Box::new(VelocityObstacle::from_model(robot, model)?))
            }
            a => return Err(BuiltinError::NeedsKnowledgeBase { approach: a }),
        })
    }

    /// Whether the planner is consulted at every decision point with the whole [`Scene`]
    /// (Approach 7) rather than only with a critical obstacle's [`Observation`].
    pub fn sees_scene(&self) -> bool {
        matches!(self, Controller::VelocityObstacle(_))
    }

    /// Plans deviation (deg) and acceleration at a decision point: a scene planner from
    /// the scene, the others from the observation (none without a critical obstacle, where
    /// the default rule applies). A recorded run builds the trace; the outputs are the same
    /// either way.
    pub fn decide(
        &self,
        obs: Option<&Observation>,
        scene: &Scene,
        accel_max: f64,
        mode: RunMode,
    ) -> PlannerOutput {
        match (self, obs) {
            (Controller::VelocityObstacle(vo), _) => vo.plan(scene, mode),
            (_, None) => PlannerOutput::default(),
            (c, Some(obs)) if mode.is_recorded() => c.plan(obs, accel_max),
            (c, Some(obs)) => PlannerOutput {
                outputs: c.outputs(obs, accel_max),
                ..Default::default()
            },
        }
    }

    /// Plans deviation (deg) and acceleration for an observation with a critical obstacle.
    /// `accel_max` is the default rule's acceleration. A scene planner (Approach 7) has no
    /// answer from an observation alone (use [`Controller::decide`]).
    pub fn plan(&self, obs: &Observation, accel_max: f64) -> PlannerOutput {
        match self {
            Controller::Default => PlannerOutput {
                outputs: Some((0.0, accel_max)),
                ..Default::default()
            },
            Controller::Flc(flc) => flc.plan(obs),
            Controller::Anfis(anfis) => anfis.plan(obs),
            Controller::PotentialField(pf) => pf.plan(obs),
            Controller::VelocityObstacle(_) => PlannerOutput::default(),
        }
    }

    /// The crisp outputs of [`Controller::plan`] without building the trace (training).
    pub fn outputs(&self, obs: &Observation, accel_max: f64) -> Option<(f64, f64)> {
        let pair = |o: [f64; 2]| (o[0], o[1]);
        match self {
            Controller::Default => Some((0.0, accel_max)),
            Controller::Flc(flc) => flc.infer(obs.distance_m, obs.angle_deg).outputs.map(pair),
            Controller::Anfis(anfis) => anfis
                .net
                .infer([obs.distance_m, obs.angle_deg])
                .outputs
                .map(pair),
            Controller::PotentialField(pf) => pf.plan(obs).outputs,
            Controller::VelocityObstacle(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aliases_parse() {
        assert_eq!(Approach::parse("a1"), Some(Approach::Default));
        assert_eq!(Approach::parse("A2"), Some(Approach::Flc));
        assert_eq!(Approach::parse("a6"), Some(Approach::PotentialField));
        assert_eq!(Approach::parse("ga_anfis"), Some(Approach::GaAnfis));
        assert_eq!(Approach::parse("a7"), Some(Approach::VelocityObstacle));
        assert_eq!(Approach::parse("vo"), Some(Approach::VelocityObstacle));
        assert_eq!(Approach::parse("a8"), None);
        assert_eq!(Approach::parse("a0"), None);
        assert_eq!(Approach::parse("banana"), None);
        for a in Approach::ALL {
            assert_eq!(Approach::parse(a.name()), Some(a));
            assert_eq!(Approach::parse(&format!("a{}", a.number())), Some(a));
        }
    }
}
