//! `explain`: a per-step account of one run (where the robot was, which obstacle was critical
//! and why the others were not, rules fired, outputs, avoidance, the binding constraint) and
//! the cause of its outcome (stalls, deadlocks, collision, timeout), from the recording alone.
//!
//! `types` holds the account (the JSON of `navrec explain --json`), `analyse` computes it
//! (with `stall` and `deadlock` for those episodes), `render` prints it; the sentences are in
//! `analysis::words::explain`.

pub(crate) mod analyse;
mod deadlock;
mod render;
mod stall;
mod types;

pub use analyse::{binding_constraint, explain};
pub use render::render;
pub use types::*;

#[cfg(test)]
mod tests;
