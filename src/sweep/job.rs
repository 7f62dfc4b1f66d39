//! A point's job in the library's own types, parsed once from the point's options, and how
//! the sweep runs it into the point's folder.

use std::path::Path;

use rayon::prelude::*;

use super::{axes_text, JobSyntax, Manifest, SweepError};
use crate::experiment::{self, Existing};
use crate::interrupt::{Interrupted, Stop};
use crate::train::TrainOptions;

/// The knowledge base a training point writes into its folder (its training recording goes
/// beside it).
pub const TRAINED_KB: &str = "kb.json";

/// What one point runs.
#[derive(Debug, Clone)]
pub enum PointJob {
    /// An experiment. It writes into the point's folder, whatever its spec's `out` says: the
    /// folder is the point's, not the spec's.
    Experiment(Box<experiment::Spec>),
    /// A training of one knowledge base, [`TRAINED_KB`] in the point's folder.
    Train(Box<TrainOptions>),
}

impl PointJob {
    /// The checks that need no run: the world of every case the job simulates.
    pub fn check(&self) -> anyhow::Result<()> {
        match self {
            PointJob::Experiment(spec) => {
                for &n in &spec.obstacles {
                    spec.model.world.check(n, spec.model.field_m)?;
                }
            }
            PointJob::Train(o) => o.model.world.check(o.case, o.model.field_m)?,
        }
        Ok(())
    }
}

/// What the sweep runs at a point: a [`PointJob`] (the sweep's own tests and benchmark run
/// work of their own, to see the sweep without the cost of a job).
pub trait Work: Sync {
    /// Runs into the point's folder `dir` (which holds only the point's `point.json`);
    /// `keep_recordings` keeps an experiment's per-run recordings. Work that `stop` cut short
    /// is an [`Interrupted`] error.
    fn run(
        &self,
        dir: &Path,
        keep_recordings: bool,
        observer: &dyn experiment::Observer,
        stop: &Stop,
    ) -> anyhow::Result<()>;
}

impl Work for PointJob {
    fn run(
        &self,
        dir: &Path,
        keep_recordings: bool,
        observer: &dyn experiment::Observer,
        stop: &Stop,
    ) -> anyhow::Result<()> {
        match self {
            PointJob::Experiment(spec) => {
                let spec = experiment::Spec {
                    out: dir.to_path_buf(),
                    // The folder holds the point's point.json already.
                    existing: Existing::Overwrite,
                    ..(**spec).clone()
                };
                let done = experiment::run(&spec, observer, stop)?;
                if done.recorded.interrupted {
                    return Err(Interrupted(format!(
                        "interrupted after {} of {} runs",
                        done.recorded.written.len(),
                        done.plan.runs.len()
                    ))
                    .into());
                }
                if !keep_recordings {
                    super::remove_run_recordings(dir)?;
                }
            }
            PointJob::Train(o) => {
                let kb = dir.join(TRAINED_KB);
                let files = crate::train::files::train_to_files(o, &kb, None, |_| {}, stop)?;
                if files.trained.summary.interrupted {
                    return Err(Interrupted(format!(
                        "interrupted after {} of {} iterations",
                        files.trained.summary.iterations_run,
                        o.iterations()
                    ))
                    .into());
                }
            }
        }
        Ok(())
    }
}

/// The points `indices` with their jobs (`jobs[k]` is point `indices[k]`'s), as
/// [`run_points`](super::run_points) takes them.
pub fn indexed<'a>(indices: &[usize], jobs: &'a [PointJob]) -> Vec<(usize, &'a dyn Work)> {
    indices
        .iter()
        .zip(jobs)
        .map(|(&i, j)| (i, j as &dyn Work))
        .collect()
}

/// The jobs of the points `indices` of a manifest, parsed by `syntax` and checked (in
/// parallel: a grid may hold thousands); an error names the point.
pub fn jobs_of(
    m: &Manifest,
    indices: &[usize],
    syntax: &dyn JobSyntax,
) -> anyhow::Result<Vec<PointJob>> {
    let jobs = indices
        .par_iter()
        .map(|&i| {
            let p = m
                .points
                .get(i)
                .ok_or_else(|| SweepError::Folder(format!("the manifest has no point {i}")))?;
            syntax
                .parse(m.spec.job, &p.options)
                .and_then(|j| j.check().map(|()| j))
                .map_err(|e| SweepError::Point {
                    id: p.id.clone(),
                    axes: axes_text(&p.axes),
                    message: format!("{e:#}"),
                })
        })
        .collect::<Result<Vec<_>, SweepError>>()?;
    Ok(jobs)
}
