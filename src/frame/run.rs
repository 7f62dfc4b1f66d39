//! The run's messages: `/run/config` (everything needed to re-run it) and `/run/summary`
//! (how it ended), with the collision that ended it.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::params::{AvoidanceMode, ModelParams, RobotParams};
use crate::world::Scenario;

/// The knowledge base a learned approach's controller comes from: what `/run/config`
/// records of it (as its four `kb_*` fields, the recorded format).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KbIdentity {
    /// The knowledge base's id, e.g. `ga-flc-n8-s1-p60g90`.
    pub id: String,
    /// SHA-256 of the knowledge-base file.
    pub digest: String,
    /// The fitness it was trained on (`eq20`, `travel-time`).
    pub fitness: String,
    /// The run's model options that differ from its training's (empty when they agree).
    pub mismatch: Vec<String>,
}

/// `/run/config`: everything needed to re-run the recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub format_version: u32,
    pub navrec_version: String,
    /// Approach name, e.g. `flc` (see `navrec record --help`).
    pub approach: String,
    /// Number of the approach: 1-6 the paper's, 7 the velocity-obstacle planner.
    pub approach_number: u8,
    /// Knowledge-base id (learned approaches) or null.
    pub kb_id: Option<String>,
    /// SHA-256 of the knowledge-base file, or null.
    pub kb_digest: Option<String>,
    /// The knowledge base's training options this run differs from, e.g. `avoidance:
    /// trained single, run all` (empty when they agree; missing in format 1).
    #[serde(default)]
    pub kb_mismatch: Vec<String>,
    /// The knowledge base's fitness (`eq20`, `travel-time`), null for the approaches without
    /// one (missing in format 1).
    #[serde(default)]
    pub kb_fitness: Option<String>,
    /// Scenario seed (null for a hand-made scenario).
    pub seed: Option<u64>,
    /// Number of obstacles N.
    pub obstacles: usize,
    pub avoidance: AvoidanceMode,
    /// How the avoidance predicted obstacles (missing in format 1: straight).
    #[serde(default = "crate::params::Prediction::revision1")]
    pub prediction: crate::params::Prediction,
    /// Which contacts end the run.
    pub contacts: crate::params::ContactPolicy,
    /// Whether decision CPU times were measured (false: recorded as 0 for identical files).
    pub cpu_timing: bool,
    pub robot: RobotParams,
    pub model: ModelParams,
    pub scenario: Scenario,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Reached,
    Collision,
    Timeout,
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Outcome::Reached => "reached",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
        })
    }
}

/// Details of a collision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CollisionMsg {
    pub obstacle: u32,
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub robot_moving: bool,
    /// Angle of the obstacle from the robot's heading at contact, deg (negative = left).
    pub contact_angle_deg: f64,
    /// Hit from behind (contact more than 90 deg off the heading).
    pub from_behind: bool,
    /// The obstacle was not where the avoidance predicted it at contact: it had bounced
    /// (off another obstacle, or off a wall the prediction ignored) after the decision.
    /// Missing in format 1 (not determined there).
    #[serde(default)]
    pub unforeseen_bounce: bool,
}

/// `/run/summary`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SummaryMsg {
    pub outcome: Outcome,
    /// Travel time, s (for failures: the time at which the run ended).
    pub travel_time_s: f64,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub collisions: u32,
    /// Contacts the contact policy ignored (paper policy only).
    pub ignored_contacts: u32,
    pub collision: Option<CollisionMsg>,
    pub path_length_m: f64,
    pub final_x: f64,
    pub final_y: f64,
    pub distance_to_goal_m: f64,
    pub cpu_time_ns_mean: f64,
    pub cpu_time_ns_max: u64,
}
