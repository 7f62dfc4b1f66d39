//! `navrec export`: recordings as four tables for pandas and polars (`runs`, `decisions`,
//! `constraints`, `events`), written as Parquet (zstd) or CSV files into one folder:
//! `OUT/runs.parquet`, `OUT/decisions.parquet`, ... (columns and layout: docs/EXPORT.md).
//! A pipeline: list the inputs -> read each recording (in parallel, through the report's
//! reader, unreadable ones listed) into its rows -> join the rows in input order -> write
//! every file to a temporary file and rename them all into place.

mod csv;
mod parquet;
pub mod table;
pub mod tables;

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::atomic::{TempFile, WriteError};
use crate::experiment::report::{read_readable, recordings_in, Skipped};
pub use tables::Tables;

/// The file format of the tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Apache Parquet, zstd-compressed column chunks (default).
    #[default]
    Parquet,
    /// Comma-separated values with a header line.
    Csv,
}

impl Format {
    /// The file extension (`parquet`, `csv`).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Parquet => "parquet",
            Format::Csv => "csv",
        }
    }
}

/// What an export wrote and what it left out.
#[derive(Debug, Clone)]
pub struct Exported {
    /// The files written, in the order runs, decisions, constraints, events.
    pub files: Vec<PathBuf>,
    /// Rows of each table, in the same order.
    pub rows: Vec<(&'static str, usize)>,
    /// Recordings left out (unreadable), by path, with the reason.
    pub skipped: Vec<Skipped>,
    /// Warnings of the recordings read (`path: problem`).
    pub warnings: Vec<String>,
}

/// A table that could not be encoded.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error(transparent)]
    Parquet(#[from] ::parquet::errors::ParquetError),
    #[error(transparent)]
    Arrow(#[from] arrow_schema::ArrowError),
    #[error(transparent)]
    Csv(#[from] ::csv::Error),
}

/// Why an export wrote nothing.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{}: no such file or directory", path.display())]
    MissingInput { path: PathBuf },
    #[error("{detail}")]
    List { detail: String },
    #[error("no recordings (*.mcap) in {inputs}")]
    NoRecordings { inputs: String },
    #[error("none of the {count} recordings can be read:\n{reasons}")]
    NoneReadable { count: usize, reasons: String },
    #[error("{} already exists; pass --force to replace it", path.display())]
    Exists { path: PathBuf },
    #[error("the output {} is not a directory", path.display())]
    NotADirectory { path: PathBuf },
    #[error("cannot create the output directory {}: {source}", path.display())]
    CreateDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot encode {}: {source}", path.display())]
    Encode { path: PathBuf, source: EncodeError },
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// The recordings named by `inputs`: a file as it is, a folder's run recordings (`*.mcap`
/// but not `*.train.mcap`, sorted by name); each path once, in the order given.
pub fn input_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, ExportError> {
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let listed = recordings_in(input).map_err(|e| ExportError::List {
                detail: format!("{e:#}"),
            })?;
            files.extend(listed);
        } else if input.exists() {
            files.push(input.clone());
        } else {
            return Err(ExportError::MissingInput {
                path: input.clone(),
            });
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    files.retain(|f| seen.insert(f.canonicalize().unwrap_or_else(|_| f.clone())));
    if files.is_empty() {
        let names: Vec<String> = inputs.iter().map(|p| p.display().to_string()).collect();
        return Err(ExportError::NoRecordings {
            inputs: names.join(", "),
        });
    }
    Ok(files)
}

/// The paths of the four tables in `out` (runs, decisions, constraints, events).
pub fn table_paths(out: &Path, format: Format) -> Vec<PathBuf> {
    ["runs", "decisions", "constraints", "events"]
        .iter()
        .map(|t| out.join(format!("{t}.{}", format.extension())))
        .collect()
}

/// Reads `files` into the four tables: the rows of every readable recording in the order of
/// `files`, the unreadable ones left out with the reason, and the recordings' warnings.
pub fn read_tables(files: &[PathBuf]) -> (Option<Tables>, Vec<Skipped>, Vec<String>) {
    let (read, skipped) = read_readable(
        files,
        |p| p.display().to_string(),
        |r| {
            let warnings: Vec<String> = r
                .warnings
                .iter()
                .map(|w| format!("{}: {w}", r.path.display()))
                .collect();
            (Tables::of(&r), warnings)
        },
    );
    // The reader's messages name the file already; the listing names it once.
    let skipped = skipped
        .into_iter()
        .map(|s| Skipped {
            reason: match s.reason.strip_prefix(&format!("{}: ", s.file)) {
                Some(rest) => rest.to_string(),
                None => s.reason,
            },
            file: s.file,
        })
        .collect();
    let mut tables: Option<Tables> = None;
    let mut warnings = Vec::new();
    for (t, w) in read {
        warnings.extend(w);
        match &mut tables {
            Some(all) => all.append(t),
            None => tables = Some(t),
        }
    }
    (tables, skipped, warnings)
}

/// Writes one table to its temporary file.
fn write_table(t: &table::Table, format: Format, tmp: &TempFile) -> Result<(), ExportError> {
    let file = BufWriter::new(tmp.create()?);
    let encoded = match format {
        Format::Parquet => parquet::write(t, file),
        Format::Csv => csv::write(t, file),
    };
    let file = encoded.map_err(|source| ExportError::Encode {
        path: tmp.dest().to_path_buf(),
        source,
    })?;
    file.into_inner().map_err(|e| WriteError {
        path: tmp.path().to_path_buf(),
        source: e.into_error(),
    })?;
    Ok(())
}

/// Exports the recordings of `inputs` (files and folders) into the folder `out` (created if
/// missing). An existing table file is replaced only with `force`; the four files are
/// written to temporary files and renamed into place together, so a failed export leaves
/// `out` as it was. Fails when no recording can be read; the unreadable ones of a partly
/// readable input are left out and listed in [`Exported::skipped`].
pub fn export(
    inputs: &[PathBuf],
    out: &Path,
    format: Format,
    force: bool,
) -> Result<Exported, ExportError> {
    let files = input_files(inputs)?;
    let dests = table_paths(out, format);
    if out.exists() && !out.is_dir() {
        return Err(ExportError::NotADirectory {
            path: out.to_path_buf(),
        });
    }
    if let Some(d) = dests.iter().find(|d| d.exists() && !force) {
        return Err(ExportError::Exists { path: d.clone() });
    }
    let (tables, skipped, warnings) = read_tables(&files);
    let Some(tables) = tables else {
        let reasons: Vec<String> = skipped
            .iter()
            .map(|s| format!("  {}: {}", s.file, s.reason))
            .collect();
        return Err(ExportError::NoneReadable {
            count: files.len(),
            reasons: reasons.join("\n"),
        });
    };
    std::fs::create_dir_all(out).map_err(|source| ExportError::CreateDir {
        path: out.to_path_buf(),
        source,
    })?;
    let mut temps = Vec::with_capacity(dests.len());
    for (t, dest) in tables.all().into_iter().zip(&dests) {
        let tmp = TempFile::new(dest)?;
        write_table(t, format, &tmp)?;
        temps.push(tmp);
    }
    let files = crate::atomic::commit_all(temps)?;
    Ok(Exported {
        files,
        rows: tables.all().iter().map(|t| (t.name, t.rows())).collect(),
        skipped,
        warnings,
    })
}
