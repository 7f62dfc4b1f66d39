//! The golden recordings in `recordings/golden/` (see docs/GOLDEN.md): the manifest of the
//! golden runs, recording them, checking fresh runs against them by decoded messages, and
//! re-blessing them when a change is intended. `navrec golden` is its command line.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

use crate::analysis::diff::{diff, DiffOptions};
use crate::atomic::TempFile;
use crate::control::Approach;
use crate::params::ModelParams;
use crate::record::Recording;
use crate::world::Scenario;

/// Default directory of the goldens (relative to the working directory).
pub const GOLDEN_DIR: &str = "recordings/golden";
/// Name of the manifest inside the golden directory.
pub const MANIFEST: &str = "manifest.json";

/// The golden set: every approach x every N x every seed, plus single runs kept for what
/// they show (a stall, a deadlock).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub approaches: Vec<String>,
    pub obstacles: Vec<usize>,
    pub seeds: Vec<u64>,
    #[serde(default)]
    pub extra: Vec<ExtraRun>,
}

/// A single golden run outside the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraRun {
    pub approach: String,
    pub obstacles: usize,
    pub seed: u64,
    /// Why it is kept.
    #[serde(default)]
    pub note: String,
}

/// One golden run.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub approach: Approach,
    pub obstacles: usize,
    pub seed: u64,
}

impl Entry {
    /// File name inside the golden directory: `<approach>-n<N>-s<seed>.mcap`.
    pub fn file_name(&self) -> String {
        crate::experiment::run_file_name(self.approach, self.obstacles, self.seed)
    }
}

impl Manifest {
    pub fn load(dir: &Path) -> anyhow::Result<Self> {
        let p = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&p)
            .with_context(|| format!("cannot read the golden manifest {}", p.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not a valid golden manifest", p.display()))
    }

    /// The manifest staged as a temporary file, to commit with the goldens.
    fn stage(&self, dir: &Path) -> anyhow::Result<TempFile> {
        let t = TempFile::new(&dir.join(MANIFEST))?;
        let text = serde_json::to_string_pretty(self)? + "\n";
        use std::io::Write;
        t.create()?
            .write_all(text.as_bytes())
            .with_context(|| format!("cannot write {}", t.path().display()))?;
        Ok(t)
    }

    pub fn entries(&self) -> anyhow::Result<Vec<Entry>> {
        let mut out = Vec::new();
        for a in &self.approaches {
            let approach = Approach::parse(a)
                .with_context(|| format!("unknown approach '{a}' in the golden manifest"))?;
            for &obstacles in &self.obstacles {
                for &seed in &self.seeds {
                    out.push(Entry {
                        approach,
                        obstacles,
                        seed,
                    });
                }
            }
        }
        for x in &self.extra {
            let e = Entry {
                approach: Approach::parse(&x.approach).with_context(|| {
                    format!("unknown approach '{}' in the golden manifest", x.approach)
                })?,
                obstacles: x.obstacles,
                seed: x.seed,
            };
            if !out.contains(&e) {
                out.push(e);
            }
        }
        Ok(out)
    }
}

/// Records one golden run (CPU time off) to `path`.
pub fn record_entry(e: &Entry, path: &Path) -> anyhow::Result<()> {
    let model = ModelParams::default();
    let scenario = Scenario::generate(e.obstacles, e.seed, &model)
        .with_context(|| format!("cannot generate scenario N={} seed {}", e.obstacles, e.seed))?;
    let (mut setup, _) = crate::setup::run_setup(e.approach, scenario, model, None)?;
    setup.cpu_timing = false;
    crate::record::record_run(&setup, path)?;
    Ok(())
}

/// What a check found for one golden run.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Same,
    /// Changed, with the diff's explanation.
    Changed(String),
}

/// Records every run of the manifest in `dir` again and diffs it against its golden with
/// `tolerance` on every number, handing each run's verdict to `on_run` as it is found;
/// returns (same, changed).
pub fn check(
    dir: &Path,
    tolerance: f64,
    mut on_run: impl FnMut(&Entry, &Verdict) -> anyhow::Result<()>,
) -> anyhow::Result<(usize, usize)> {
    let m = Manifest::load(dir)?;
    let tmp = std::env::temp_dir().join(format!("navrec-golden-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let result = (|| -> anyhow::Result<(usize, usize)> {
        let opts = DiffOptions::default().tolerance(tolerance);
        let (mut same, mut changed) = (0, 0);
        for e in m.entries()? {
            let verdict = check_entry(dir, &tmp, &e, &opts)?;
            match verdict {
                Verdict::Same => same += 1,
                Verdict::Changed(_) => changed += 1,
            }
            on_run(&e, &verdict)?;
        }
        Ok((same, changed))
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

/// Records `e` into `tmp` and diffs it against its golden in `dir`.
fn check_entry(dir: &Path, tmp: &Path, e: &Entry, opts: &DiffOptions) -> anyhow::Result<Verdict> {
    let golden = dir.join(e.file_name());
    let fresh = tmp.join(e.file_name());
    record_entry(e, &fresh)?;
    let g = Recording::read(&golden)
        .with_context(|| format!("golden {} (run `navrec golden bless`)", e.file_name()))?;
    let f = Recording::read(&fresh)?;
    let report = diff(&g, &f, opts)?;
    Ok(if report.same {
        Verdict::Same
    } else {
        Verdict::Changed(report.explanation)
    })
}

/// Re-records the goldens in `dir` (all, or only those of `approaches`, which are added to
/// the manifest if missing); returns the files blessed. Everything is recorded to temporary
/// files first, so a failing approach (or Ctrl-C) leaves manifest and goldens untouched;
/// then they replace the old ones together.
pub fn bless(dir: &Path, approaches: &[Approach]) -> anyhow::Result<Vec<PathBuf>> {
    let mut m = Manifest::load(dir)?;
    for a in approaches {
        if !m.approaches.iter().any(|x| Approach::parse(x) == Some(*a)) {
            m.approaches.push(a.name().to_string());
        }
    }
    let entries: Vec<Entry> = m
        .entries()?
        .into_iter()
        .filter(|e| approaches.is_empty() || approaches.contains(&e.approach))
        .collect();
    if entries.is_empty() {
        bail!("nothing to bless: the manifest has no runs");
    }
    let mut staged = Vec::with_capacity(entries.len() + 1);
    for e in &entries {
        let t = TempFile::new(&dir.join(e.file_name()))?;
        record_entry(e, t.path())?;
        staged.push(t);
    }
    staged.push(m.stage(dir)?);
    Ok(crate::atomic::commit_all(staged)?
        .into_iter()
        .filter(|p| p.file_name().is_some_and(|n| n != MANIFEST))
        .collect())
}
