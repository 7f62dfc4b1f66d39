//! `navrec explain`: a readable account of one recording and the cause of its outcome.

use std::path::PathBuf;

use super::{out, Exit};
use crate::analysis::explain::{explain, render};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (.mcap) to explain.
    pub file: PathBuf,
    /// Explain only this decision step (0-based).
    #[arg(long)]
    pub step: Option<u32>,
    /// Print as JSON (schema: schemas/explain.schema.json).
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let r = super::read_recording(&a.file)?;
    let e = explain(&r, a.step)?;
    if a.json {
        out(&(serde_json::to_string_pretty(&e)? + "\n"))?;
    } else {
        out(&render(&e))?;
    }
    Ok(Exit::Ok)
}
