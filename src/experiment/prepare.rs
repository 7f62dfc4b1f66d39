//! The prepare stage: an experiment's [`Spec`] checked, its plan made, and its output folder
//! made ready to write into.

use std::path::Path;

use anyhow::{bail, Context};

use super::{Knowledge, Plan, Spec, MANIFEST};

/// What to do with an output folder that is not empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Refuse to write into it.
    Refuse,
    /// Write into it anyway (`--force`), first removing an earlier experiment's files.
    Overwrite,
    /// Replace an earlier experiment's files (`navrec demo`); refuse any other folder.
    ReplaceOwn,
}

/// A checked spec, its plan, and an output folder ready to write into.
pub struct Prepared<'a> {
    pub spec: &'a Spec,
    pub plan: Plan,
}

/// Checks `spec`, plans its runs and prepares its output folder.
pub fn prepare(spec: &Spec) -> anyhow::Result<Prepared<'_>> {
    check(spec)?;
    let plan = Plan::new(
        spec.obstacles.clone(),
        spec.test,
        spec.seed,
        spec.approaches.clone(),
        spec.model.clone(),
    )?;
    prepare_dir(&spec.out, spec.existing)?;
    Ok(Prepared { spec, plan })
}

/// The checks of a spec that its types do not make.
fn check(spec: &Spec) -> anyhow::Result<()> {
    let max = crate::world::MAX_OBSTACLES;
    if spec.obstacles.is_empty() || spec.obstacles.iter().any(|&n| n > max) {
        bail!("--obstacles must list cases between 0 and {max}");
    }
    if spec.test == 0 {
        bail!("--test must be at least 1");
    }
    if matches!(&spec.knowledge, Knowledge::Retrain(r) if r.scenarios == 0) {
        bail!("--train must be at least 1");
    }
    if spec.approaches.is_empty() {
        bail!("--approaches must name at least one approach");
    }
    if spec.out.as_os_str() == "-" {
        bail!("an experiment writes a folder of files: -o - (standard output) cannot hold them");
    }
    Ok(())
}

/// Checks that `dir` can be written, refusing a non-empty one unless `existing` allows it.
fn prepare_dir(dir: &Path, existing: Existing) -> anyhow::Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            bail!("{} exists and is not a directory", dir.display());
        }
        clear_dir(dir, existing)?;
    } else {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    }
    let probe = dir.join(".navrec-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Refuses a non-empty `dir` unless `existing` allows writing into it; removes an earlier
/// experiment's own files (recordings, plots, tables, the report and its manifest) when it
/// is replaced.
fn clear_dir(dir: &Path, existing: Existing) -> anyhow::Result<()> {
    let entries: Vec<_> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok())
        .collect();
    let own = dir.join(MANIFEST).exists();
    let allowed = entries.is_empty()
        || existing == Existing::Overwrite
        || (existing == Existing::ReplaceOwn && own);
    if !allowed {
        bail!(
            "output directory {} is not empty; use --force to write into it anyway",
            dir.display()
        );
    }
    if !own || existing == Existing::Refuse {
        return Ok(());
    }
    for e in entries {
        let p = e.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let ours = [".mcap", ".png", ".svg", ".csv", ".rrd"]
            .iter()
            .any(|x| name.ends_with(x))
            || name.starts_with("report.")
            || name == MANIFEST;
        if ours && p.is_file() {
            std::fs::remove_file(&p).with_context(|| format!("cannot remove {}", p.display()))?;
        }
    }
    Ok(())
}
