//! `diff`: compares two recordings of the same scenario decision by decision. Checks that
//! both ran the same scenario, aligns decisions by step (and robot states by simulated
//! time), reports the first divergence and every later one by what differed, compares every
//! other message, and puts the consequences side by side with a short account in words.
//! CPU times (the only wall-clock fields) are ignored unless asked for.
//!
//! `types` holds the report (the JSON of `navrec diff --json`), `analyse` computes it,
//! `render` prints it; the sentences are in `analysis::words::diff`.

mod analyse;
mod render;
mod types;

pub use analyse::{diff, scenario_differences};
pub use render::render;
pub use types::*;

#[cfg(test)]
mod tests;
