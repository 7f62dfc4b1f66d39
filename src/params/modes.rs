//! The model's closed choices, where the paper leaves a rule open (docs/MODEL.md): the
//! avoidance scheme, the conflict test, the prediction, the distance input of the planners,
//! the acceleration rule table and the anchoring of its terms, and the contact policy.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The collision-avoidance scheme (docs/MODEL.md, Critical obstacle and collision avoidance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AvoidanceMode {
    /// The paper's scheme (default, revision 2): one correction against the critical
    /// obstacle, then the result checked against every sensed obstacle; a remaining
    /// conflict (or an infeasible plan) stops the robot for the step.
    #[default]
    Single,
    /// The correction against the critical obstacle only, no check of the others.
    Critical,
    /// The smallest correction that clears every obstacle (the first model's scheme).
    All,
    /// The paper's one correction computed, not searched (docs/MODEL.md, Revision 3): the smallest
    /// rotation that makes the robot's path tangent to the critical obstacle's predicted
    /// circle (enlarged by the robot's radius and the margin) on the side behind the
    /// obstacle's motion, checked against every sensed obstacle; a conflict stops the robot.
    Tangent,
    /// No correction: the planned direction is kept, and a predicted conflict with any
    /// sensed obstacle (or an infeasible plan) makes the robot wait for the step.
    #[serde(rename = "none")]
    NoCorrection,
}

impl AvoidanceMode {
    /// Every value, in the order of the CLI's choices.
    pub const ALL: [AvoidanceMode; 5] = [
        AvoidanceMode::Single,
        AvoidanceMode::Critical,
        AvoidanceMode::All,
        AvoidanceMode::Tangent,
        AvoidanceMode::NoCorrection,
    ];

    /// Whether the chosen direction is then checked against every sensed obstacle, a
    /// remaining conflict stopping the robot for the step (the paper's schemes).
    pub fn verifies_everyone(self) -> bool {
        matches!(
            self,
            AvoidanceMode::Single | AvoidanceMode::Tangent | AvoidanceMode::NoCorrection
        )
    }

    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            AvoidanceMode::Single => "single",
            AvoidanceMode::Critical => "critical",
            AvoidanceMode::All => "all",
            AvoidanceMode::Tangent => "tangent",
            AvoidanceMode::NoCorrection => "none",
        }
    }
}

impl std::fmt::Display for AvoidanceMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the avoidance predicts an obstacle's motion over the step (docs/MODEL.md, Critical obstacle and
/// collision avoidance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Prediction {
    /// Straight at the sensed velocity, reflected off the field walls (default, revision 2).
    #[default]
    Walls,
    /// Straight at the sensed velocity, walls ignored.
    Straight,
}

impl Prediction {
    /// The prediction of recordings made before revision 2 (the field is missing).
    pub fn revision1() -> Self {
        Prediction::Straight
    }

    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            Prediction::Walls => "walls",
            Prediction::Straight => "straight",
        }
    }
}

impl std::fmt::Display for Prediction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where the acceleration terms are anchored when W2 changes (docs/MODEL.md, The manual FLC).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AccelAnchor {
    /// Revision 2 (default): VH at a_max, the others a_max - m W2 below it, so tuning W2
    /// never moves VH past a_max; outputs clamped to [a_min, a_max].
    #[default]
    Top,
    /// Revision 1: VL at a_min, the others a_min + m W2 above it (a W2 above nominal puts
    /// VH above a_max, an infeasible plan).
    Bottom,
}

impl AccelAnchor {
    /// The anchoring of knowledge bases written before revision 2 (the field is missing).
    pub fn revision1() -> Self {
        AccelAnchor::Bottom
    }
}

impl std::fmt::Display for AccelAnchor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AccelAnchor::Top => "top",
            AccelAnchor::Bottom => "bottom",
        })
    }
}

/// Which contacts between robot and obstacles end a run (docs/MODEL.md, Contacts).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ContactPolicy {
    /// The paper's view (default, revision 2): only the robot running into an obstacle
    /// counts; an obstacle hitting a stationary robot or hitting it from behind is
    /// recorded and ignored.
    #[default]
    Paper,
    /// Every contact is a collision and ends the run.
    All,
}

impl std::fmt::Display for ContactPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ContactPolicy::All => "all",
            ContactPolicy::Paper => "paper",
        })
    }
}

/// What the avoidance calls a conflict between the robot's planned step and an obstacle's
/// predicted motion (docs/MODEL.md, Critical obstacle and collision avoidance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ConflictTest {
    /// The two circles come closer than r_R + r_O + the avoidance margin at the same time,
    /// anywhere over the step (default).
    #[default]
    Clearance,
    /// The paper's words (2.3.2): the robot's and the obstacle's centre paths cross at a
    /// point C that both reach within `same_point_tolerance_s` of each other.
    SamePoint,
}

impl ConflictTest {
    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            ConflictTest::Clearance => "clearance",
            ConflictTest::SamePoint => "same-point",
        }
    }
}

impl std::fmt::Display for ConflictTest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The distance the planners get as their input (docs/MODEL.md, Critical obstacle and
/// collision avoidance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DistanceInput {
    /// The surface gap between the robot's circle and the obstacle's (default).
    #[default]
    Gap,
    /// The distance between the centres (the paper's "Euclidian distance between the robot
    /// and the most critical-obstacle", 3.2).
    Centre,
}

impl DistanceInput {
    /// The recorded name.
    pub fn name(self) -> &'static str {
        match self {
            DistanceInput::Gap => "gap",
            DistanceInput::Centre => "centre",
        }
    }
}

impl std::fmt::Display for DistanceInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Whether a run is recorded: its frames emitted, with the planner's trace and every value
/// exact (as a recording shows them), or only simulated (training), where the sink sees
/// nothing and values that are only ever recorded are not computed. The outcome and every
/// decision are the same either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunMode {
    /// Emit every frame, with the full trace.
    Recorded,
    /// Emit nothing (the decisions and the result are those of [`RunMode::Recorded`]).
    Unrecorded,
}

impl RunMode {
    /// Whether frames are emitted, with the trace and the values only a recording shows.
    pub fn is_recorded(self) -> bool {
        self == RunMode::Recorded
    }
}
