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

/// What is wrong with an experiment's spec, in the library's words (the command line names
/// its flags).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpecError {
    #[error("the cases N must be listed, each between 0 and {max}")]
    Cases { max: usize },
    #[error("at least one test scenario per case is needed")]
    NoTests,
    #[error("at least one training scenario per case is needed")]
    NoTrainingScenarios,
    #[error("at least one approach is needed")]
    NoApproaches,
    #[error("an experiment writes a folder of files: standard output cannot hold them")]
    StandardOutput,
    #[error("output directory {} is not empty", dir.display())]
    NotEmpty { dir: std::path::PathBuf },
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
fn check(spec: &Spec) -> Result<(), SpecError> {
    let max = crate::world::MAX_OBSTACLES;
    if spec.obstacles.is_empty() || spec.obstacles.iter().any(|&n| n > max) {
        return Err(SpecError::Cases { max });
    }
    if spec.test == 0 {
        return Err(SpecError::NoTests);
    }
    if matches!(&spec.knowledge, Knowledge::Retrain(r) if r.scenarios == 0) {
        return Err(SpecError::NoTrainingScenarios);
    }
    if spec.approaches.is_empty() {
        return Err(SpecError::NoApproaches);
    }
    if spec.out.as_os_str() == crate::atomic::STDOUT {
        return Err(SpecError::StandardOutput);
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
        return Err(SpecError::NotEmpty {
            dir: dir.to_path_buf(),
        }
        .into());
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Approach;

    fn spec(out: &Path) -> Spec {
        Spec {
            obstacles: vec![4],
            test: 1,
            seed: 0,
            approaches: vec![Approach::Flc],
            model: crate::params::ModelParams::default(),
            knowledge: Knowledge::Shipped,
            out: out.to_path_buf(),
            existing: Existing::Refuse,
        }
    }

    /// The error of `prepare` as a spec error.
    fn error_of(s: &Spec) -> Option<SpecError> {
        prepare(s).err()?.downcast::<SpecError>().ok()
    }

    #[test]
    fn every_check_of_a_spec_is_a_spec_error_in_the_librarys_words() {
        let d = tempfile::tempdir().unwrap();
        let ok = spec(d.path());
        assert!(prepare(&ok).is_ok());
        let max = crate::world::MAX_OBSTACLES;
        let cases = [
            (
                Spec {
                    obstacles: vec![],
                    ..ok.clone()
                },
                SpecError::Cases { max },
            ),
            (
                Spec {
                    obstacles: vec![4, max + 1],
                    ..ok.clone()
                },
                SpecError::Cases { max },
            ),
            (
                Spec {
                    test: 0,
                    ..ok.clone()
                },
                SpecError::NoTests,
            ),
            (
                Spec {
                    approaches: vec![],
                    ..ok.clone()
                },
                SpecError::NoApproaches,
            ),
            (
                Spec {
                    out: "-".into(),
                    ..ok.clone()
                },
                SpecError::StandardOutput,
            ),
        ];
        for (s, want) in cases {
            assert_eq!(error_of(&s), Some(want));
        }
        let full = tempfile::tempdir().unwrap();
        std::fs::write(full.path().join("x"), b"").unwrap();
        let e = error_of(&spec(full.path())).expect("a spec error");
        assert!(matches!(e, SpecError::NotEmpty { .. }), "{e}");
        assert!(
            !e.to_string().contains("--"),
            "no flag in the library's words: {e}"
        );
    }
}
