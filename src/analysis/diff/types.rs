//! The result types of `diff` (the JSON of `navrec diff --json`), its options, and the
//! aspects of a decision it compares.

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;

use crate::frame::Outcome;

/// One aspect of a decision step that a diff compares (serialised as its name, e.g.
/// `fired_rules`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Aspect {
    Time,
    Position,
    Candidates,
    Critical,
    Inputs,
    Memberships,
    FiredRules,
    Potential,
    VelocityObstacle,
    Outputs,
    Avoidance,
    Final,
    Constraints,
    Events,
    Cpu,
}

impl Aspect {
    /// The aspects of the decision message, in the order a diff reports them.
    pub const DECISION: [Aspect; 12] = [
        Aspect::Time,
        Aspect::Position,
        Aspect::Candidates,
        Aspect::Critical,
        Aspect::Inputs,
        Aspect::Memberships,
        Aspect::FiredRules,
        Aspect::Potential,
        Aspect::VelocityObstacle,
        Aspect::Outputs,
        Aspect::Avoidance,
        Aspect::Final,
    ];

    /// The top-level keys of `DecisionMsg` a decision aspect covers (none for the others).
    pub fn keys(self) -> &'static [&'static str] {
        match self {
            Aspect::Time => &["t"],
            Aspect::Position => &["x", "y", "heading", "goal_bearing", "distance_to_goal_m"],
            Aspect::Candidates => &["candidates"],
            Aspect::Critical => &["critical"],
            Aspect::Inputs => &["inputs"],
            Aspect::Memberships => &["memberships"],
            Aspect::FiredRules => &["fired_rules", "no_rule_fired"],
            Aspect::Potential => &["potential"],
            Aspect::VelocityObstacle => &["velocity_obstacle"],
            Aspect::Outputs => &["outputs", "source"],
            Aspect::Avoidance => &["avoidance"],
            Aspect::Final => &[
                "final_heading",
                "final_deviation_deg",
                "final_accel",
                "kind",
            ],
            Aspect::Constraints | Aspect::Events | Aspect::Cpu => &[],
        }
    }

    /// Its name, as serialised (`fired_rules`).
    pub fn name(self) -> &'static str {
        match self {
            Aspect::Time => "time",
            Aspect::Position => "position",
            Aspect::Candidates => "candidates",
            Aspect::Critical => "critical",
            Aspect::Inputs => "inputs",
            Aspect::Memberships => "memberships",
            Aspect::FiredRules => "fired_rules",
            Aspect::Potential => "potential",
            Aspect::VelocityObstacle => "velocity_obstacle",
            Aspect::Outputs => "outputs",
            Aspect::Avoidance => "avoidance",
            Aspect::Final => "final",
            Aspect::Constraints => "constraints",
            Aspect::Events => "events",
            Aspect::Cpu => "cpu",
        }
    }
}

/// Options of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffOptions {
    /// Absolute tolerance on every number (default: 1e-9).
    pub tolerance: f64,
    /// Compare recordings of different scenarios anyway (default: false).
    pub force: bool,
    /// Also compare the CPU-time fields (default: false; they are wall-clock).
    pub include_cpu: bool,
}

impl Default for DiffOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            force: false,
            include_cpu: false,
        }
    }
}

impl DiffOptions {
    /// Sets the tolerance.
    pub fn tolerance(mut self, t: f64) -> Self {
        self.tolerance = t;
        self
    }
    /// Sets `force`.
    pub fn force(mut self, f: bool) -> Self {
        self.force = f;
        self
    }
    /// Sets `include_cpu`.
    pub fn include_cpu(mut self, c: bool) -> Self {
        self.include_cpu = c;
        self
    }
}

/// The result of a comparison (the JSON of `navrec diff --json`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DiffReport {
    pub a: RunInfo,
    pub b: RunInfo,
    pub tolerance: f64,
    /// No difference within the tolerance (CPU times aside).
    pub same: bool,
    /// How the scenarios differ (only with `--force`; otherwise the diff is refused).
    pub scenario_differences: Vec<String>,
    /// Other configuration differences: approach, knowledge base, avoidance, ...
    pub config_differences: Vec<String>,
    /// Decision steps present in both recordings.
    pub aligned_steps: usize,
    pub first_divergence: Option<StepDiff>,
    /// Every step that differs, the first one included.
    pub divergences: Vec<StepDiff>,
    /// Decision steps only one recording has.
    pub only_in_a: Vec<u32>,
    pub only_in_b: Vec<u32>,
    /// Message-level comparison of every topic.
    pub topics: Vec<TopicDiff>,
    pub consequences: Consequences,
    /// Why one did better, in words.
    pub explanation: String,
}

/// Which run a side of the diff is.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RunInfo {
    pub file: String,
    pub approach: String,
    pub kb_id: Option<String>,
    pub seed: Option<u64>,
    pub obstacles: usize,
    pub format_version: u32,
}

/// The differences at one decision step.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StepDiff {
    pub step: u32,
    pub t_a: f64,
    pub t_b: f64,
    pub fields: Vec<FieldDiff>,
}

/// One aspect of a decision that differs.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct FieldDiff {
    /// The aspect: `time`, `position`, `candidates`, `critical`, `inputs`, `memberships`,
    /// `fired_rules`, `potential`, `outputs`, `avoidance`, `final`, `constraints`, `events`,
    /// `cpu`.
    pub field: Aspect,
    /// First differing JSON path inside the decision (or constraint / event) message.
    pub path: String,
    /// The aspect's value in A and in B.
    pub a: Value,
    pub b: Value,
    /// The difference in words.
    pub text: String,
}

/// Message-level comparison of one topic.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct TopicDiff {
    pub topic: String,
    pub count_a: usize,
    pub count_b: usize,
    /// Messages that differ or have no counterpart.
    pub differing: usize,
    pub first: Option<MessageDiff>,
}

/// The first differing message of a topic.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct MessageDiff {
    /// Index of the message in A's sequence on the topic (or B's if only B has it).
    pub index: usize,
    pub t: f64,
    pub path: String,
    pub a: Value,
    pub b: Value,
}

/// Outcome figures side by side.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Consequences {
    pub a: RunFigures,
    pub b: RunFigures,
    /// `a`, `b`, or null when neither did better.
    pub better: Option<String>,
}

/// Figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RunFigures {
    pub outcome: Outcome,
    pub travel_time_s: f64,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub collisions: u32,
    pub path_length_m: f64,
    pub distance_to_goal_m: f64,
}
