//! `navrec inspect`: read a recording back and print what it holds.

use std::path::PathBuf;

use super::{out, Exit};
use crate::analysis::inspect;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (.mcap) to read.
    pub file: PathBuf,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let r = super::read_recording(&a.file)?;
    if a.json {
        let v = inspect::json(&a.file, &r);
        out(&(serde_json::to_string_pretty(&v)? + "\n"))?;
    } else {
        out(&inspect::render(&a.file, &r))?;
    }
    Ok(Exit::Ok)
}
