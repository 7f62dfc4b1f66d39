//! navrec: a log-first simulator of the car-like robot of Hui, Mahendar and Pratihar (2006)
//! navigating among moving obstacles with the paper's six approaches and a velocity-obstacle planner (Approach 7), recording every decision to MCAP.
//!
//! The layers, lowest first, one per line (`src/layers.txt`, which `tests/suite/layers.rs` checks
//! against every `crate::` path outside test code): a module may use modules of its own
//! line or of lines above it, never of a line below.
//!
//! ```text
#![doc = include_str!("layers.txt")]
//! ```

pub mod analysis;
pub mod atomic;
pub mod bench;
pub mod cli;
pub mod control;
pub mod event_text;
pub mod experiment;
pub mod export;
pub mod frame;
pub mod fuzzy;
pub mod golden;
pub mod interrupt;
pub mod math;
pub mod params;
pub mod record;
pub mod replay;
pub mod robot;
pub mod setup;
pub mod sim;
pub mod sweep;
pub mod train;
pub mod world;
