//! `navrec diff`: compare two recordings of the same scenario decision by decision.

use std::path::PathBuf;

use anyhow::bail;

use super::{out, Exit};
use crate::analysis::diff::{diff, render, DiffOptions};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// First recording (A).
    pub a: PathBuf,
    /// Second recording (B).
    pub b: PathBuf,
    /// Print as JSON (schema: schemas/diff.schema.json).
    #[arg(long)]
    pub json: bool,
    /// Exit with 1 when the recordings differ (0 when the same within tolerance).
    #[arg(long)]
    pub fail_on_change: bool,
    /// Absolute tolerance on every number.
    #[arg(long, default_value_t = 1e-9)]
    pub tolerance: f64,
    /// Compare recordings of different scenarios anyway.
    #[arg(long)]
    pub force: bool,
    /// Also compare the CPU-time fields (wall clock; ignored by default).
    #[arg(long)]
    pub include_cpu: bool,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    if !(a.tolerance >= 0.0 && a.tolerance.is_finite()) {
        bail!(
            "--tolerance must be a finite number >= 0, not {}",
            a.tolerance
        );
    }
    let ra = super::read_recording(&a.a)?;
    let rb = super::read_recording(&a.b)?;
    let opts = DiffOptions::default()
        .tolerance(a.tolerance)
        .force(a.force)
        .include_cpu(a.include_cpu);
    let report = diff(&ra, &rb, &opts)?;
    if a.json {
        out(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        out(&render(&report))?;
    }
    Ok(if a.fail_on_change && !report.same {
        Exit::Different
    } else {
        Exit::Ok
    })
}
