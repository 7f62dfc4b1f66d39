//! `navrec export`: the arguments of [`crate::export::export`] and what it prints (the files
//! written and their rows on stdout; left-out recordings and warnings on stderr).

use std::path::PathBuf;

use super::{out, Exit};
use crate::export::Format;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// Apache Parquet, zstd-compressed (for pandas, polars, DuckDB, Arrow).
    Parquet,
    /// CSV with a header line.
    Csv,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recordings (`*.mcap`) and folders of recordings (their run recordings, not
    /// `*.train.mcap`); each file once, in the order given.
    #[arg(required = true, value_name = "FILE|DIR")]
    pub inputs: Vec<PathBuf>,
    /// Output folder (created if missing): OUT/runs, OUT/decisions, OUT/constraints and
    /// OUT/events, with the format's extension.
    #[arg(long, short = 'o', value_name = "OUT")]
    pub out: PathBuf,
    /// File format of the tables.
    #[arg(long, value_enum, default_value_t = FormatArg::Parquet)]
    pub format: FormatArg,
    /// Replace tables that already exist in OUT.
    #[arg(long)]
    pub force: bool,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let format = match a.format {
        FormatArg::Parquet => Format::Parquet,
        FormatArg::Csv => Format::Csv,
    };
    let e = crate::export::export(&a.inputs, &a.out, format, a.force)?;
    super::print_left_out(&e.skipped);
    for w in &e.warnings {
        eprintln!("warning: {w}");
    }
    let mut s = String::new();
    for (f, (_, rows)) in e.files.iter().zip(&e.rows) {
        s += &format!("wrote {} ({rows} rows)\n", f.display());
    }
    out(&s)?;
    Ok(Exit::Ok)
}
