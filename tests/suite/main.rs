//! The integration tests, one test binary: each module is one area of the program, tried
//! through the binary or the library. One binary links the library (with the Rerun SDK and
//! Arrow) once instead of once per file. `tests/fuzz.rs` stays its own binary: it counts
//! every allocation of its process with a global allocator, which the other tests running
//! beside it would disturb.
//!
//! Run one area with its module path, e.g. `cargo test --release --test suite golden::`.

#[path = "../common/mod.rs"]
mod common;

mod browser;
mod cli_bad_input;
mod cli_commands;
mod diff;
mod docs_generated;
mod embedded_schemas;
mod experiment;
mod explain;
mod export;
mod feature_set;
mod foxglove;
mod golden;
mod harden;
mod layers;
mod output_paths;
mod recording;
mod replay;
mod revision2;
mod slurm;
mod sweep;
mod train_cli;
