//! navrec: a log-first simulator of the car-like robot of Hui, Mahendar and Pratihar (2006)
//! navigating among moving obstacles with six approaches, recording every decision to MCAP.
//!
//! Layers, lower never importing higher: `math params atomic interrupt` -> `fuzzy world
//! robot` -> `control` -> `frame sim` -> `train record` -> `replay analysis experiment`
//! -> `setup cli`.

pub mod analysis;
pub mod atomic;
pub mod bench;
pub mod cli;
pub mod control;
pub mod experiment;
pub mod frame;
pub mod fuzzy;
pub mod interrupt;
pub mod math;
pub mod params;
pub mod record;
pub mod replay;
pub mod robot;
pub mod setup;
pub mod sim;
pub mod train;
pub mod words;
pub mod world;
