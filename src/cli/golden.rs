//! `navrec golden`: the golden recordings in `recordings/golden/` (see docs/GOLDEN.md and
//! `crate::golden`). `check` records every run of the manifest again and diffs it against
//! its golden by decoded messages (exit 1 on any change); `bless` re-records the goldens when
//! a change is intended, and `bless -a APPROACH` adds an approach to the manifest first.

use std::path::PathBuf;

use super::{out, Exit};
use crate::control::Approach;
use crate::golden::{self, Manifest, Verdict, GOLDEN_DIR};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Record every golden run again and diff it against its golden (exit 1 on change).
    Check {
        /// Golden directory (holds manifest.json).
        #[arg(long, default_value = GOLDEN_DIR)]
        dir: PathBuf,
        /// Absolute tolerance on every number.
        #[arg(long, default_value_t = 1e-9)]
        tolerance: f64,
    },
    /// Re-record the goldens (all, or only the given approaches, which are added to the
    /// manifest if missing).
    Bless {
        /// Golden directory (holds manifest.json).
        #[arg(long, default_value = GOLDEN_DIR)]
        dir: PathBuf,
        /// Approach to (add and) bless; repeatable. Default: every approach of the manifest.
        #[arg(long, short = 'a')]
        approach: Vec<Approach>,
    },
    /// List the golden runs of the manifest.
    List {
        #[arg(long, default_value = GOLDEN_DIR)]
        dir: PathBuf,
    },
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    match a.action {
        Action::Check { dir, tolerance } => {
            let (same, changed) = golden::check(&dir, tolerance, |e, v| match v {
                Verdict::Same => out(&format!("same     {}\n", e.file_name())),
                Verdict::Changed(why) => out(&format!("CHANGED  {}: {why}\n", e.file_name())),
            })?;
            out(&format!("{same} same, {changed} changed\n"))?;
            Ok(if changed > 0 {
                Exit::Different
            } else {
                Exit::Ok
            })
        }
        Action::Bless { dir, approach } => {
            for p in golden::bless(&dir, &approach)? {
                let name = p.file_name().unwrap_or_default().to_string_lossy();
                out(&format!("blessed  {name}\n"))?;
            }
            Ok(Exit::Ok)
        }
        Action::List { dir } => {
            for e in Manifest::load(&dir)?.entries()? {
                out(&format!("{}\n", dir.join(e.file_name()).display()))?;
            }
            Ok(Exit::Ok)
        }
    }
}
