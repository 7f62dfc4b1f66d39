//! Understanding recordings, computed from the MCAP files alone (never by re-running the
//! simulation): `explain` gives a per-step account of one run and the cause of its outcome,
//! `diff` compares two runs of the same scenario decision by decision, `inspect` says what a
//! recording holds.

mod compare;
pub mod diff;
pub mod explain;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod inspect;
mod words;

pub use diff::{diff, DiffOptions, DiffReport};
pub use explain::{explain, Explanation};

/// Why an analysis could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AnalysisError {
    #[error("step {step} is out of range: the recording has {steps} decision steps (0-{last})", last = steps.saturating_sub(1))]
    StepOutOfRange { step: u32, steps: usize },
    #[error("the recordings ran different scenarios ({}); use --force to compare them anyway", differences.join("; "))]
    DifferentScenario { differences: Vec<String> },
    #[error(
        "the recordings have different format versions ({a} and {b}); they cannot be compared"
    )]
    DifferentFormat { a: u32, b: u32 },
}

/// JSON Schemas of the analysis outputs, `(file name, schema)`: `navrec diff --json` and
/// `navrec explain --json`.
pub fn schemas() -> Vec<(String, serde_json::Value)> {
    vec![
        (
            "diff.schema.json".to_string(),
            schemars::schema_for!(DiffReport).to_value(),
        ),
        (
            "explain.schema.json".to_string(),
            schemars::schema_for!(Explanation).to_value(),
        ),
    ]
}
