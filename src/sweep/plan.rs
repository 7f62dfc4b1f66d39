//! Planning a sweep: its points (the product of its axes, each with its id), each parsed into
//! its typed job (and so checked) before anything runs, into a manifest of one task per point.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use sha2::{Digest, Sha256};

use super::{
    file, indexed, jobs_of, slurm, Job, JobSyntax, Manifest, OptValue, Point, PointJob, SweepError,
    SweepSpec, Work, MANIFEST_FORMAT, MANIFEST_VERSION,
};

/// The id of a point: the first 16 hex digits of SHA-256 over the job and its options in
/// key order (flags that are off are left out, as on a command line), so a point keeps its
/// id (and folder) when the grid around it grows or is reordered.
pub fn point_id(job: Job, options: &BTreeMap<String, OptValue>) -> String {
    let mut h = Sha256::new();
    h.update(b"navrec-sweep-point/1\n");
    h.update(job.name().as_bytes());
    h.update(b"\n");
    for (k, v) in options {
        if *v == OptValue::Flag(false) {
            continue;
        }
        h.update(format!("{k}={v}\n").as_bytes());
    }
    hex(&h.finalize())[..16].to_string()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The hash of a sweep's content (job, name, base, axes).
pub fn spec_hash(spec: &SweepSpec) -> String {
    // A spec is plain data with string keys: writing it as JSON cannot fail.
    let text = serde_json::to_string(spec).unwrap_or_default();
    hex(&Sha256::digest(text.as_bytes()))[..16].to_string()
}

/// Every point of a spec: the full product of its axes (the first axis slowest).
pub fn points(spec: &SweepSpec) -> Result<Vec<Point>, SweepError> {
    let mut points = vec![(spec.base.clone(), BTreeMap::new())];
    for axis in &spec.axes {
        let mut next = Vec::with_capacity(points.len() * axis.values.len());
        for (opts, labels) in &points {
            for (i, values) in axis.values.iter().enumerate() {
                let mut o = opts.clone();
                for (k, v) in axis.keys.iter().zip(values) {
                    o.insert(k.clone(), v.clone());
                }
                let mut l: BTreeMap<String, String> = labels.clone();
                l.insert(axis.name.clone(), axis.label(i));
                next.push((o, l));
            }
        }
        points = next;
    }
    let mut seen = std::collections::BTreeSet::new();
    points
        .into_iter()
        .map(|(options, axes)| {
            let id = point_id(spec.job, &options);
            if !seen.insert(id.clone()) {
                return Err(SweepError::Duplicate {
                    axes: axes_text(&axes),
                });
            }
            Ok(Point { id, options, axes })
        })
        .collect()
}

/// `axis=value, ...` of a point.
pub fn axes_text(axes: &BTreeMap<String, String>) -> String {
    if axes.is_empty() {
        return "no axes".into();
    }
    axes.iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A planned sweep: its manifest and the job of every point (`jobs[i]` is point `i`'s).
#[derive(Debug)]
pub struct Planned {
    pub manifest: Manifest,
    pub jobs: Vec<PointJob>,
}

impl Planned {
    /// Every point's index with its job, to run them all.
    pub fn all_jobs(&self) -> Vec<(usize, &dyn Work)> {
        let all: Vec<usize> = (0..self.jobs.len()).collect();
        indexed(&all, &self.jobs)
    }
}

/// Reads and plans a sweep file: its points, each parsed into its job by `syntax` before
/// anything runs, one task per point and arrays of at most `max_array` tasks.
pub fn plan(text: &str, syntax: &dyn JobSyntax) -> anyhow::Result<Planned> {
    let spec = file::parse(text, syntax)?;
    let points = points(&spec)?;
    let tasks = (0..points.len()).map(|i| vec![i]).collect();
    let mut m = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: MANIFEST_VERSION,
        hash: spec_hash(&spec),
        navrec_version: env!("CARGO_PKG_VERSION").into(),
        spec,
        points,
        tasks,
        arrays: Vec::new(),
    };
    m.arrays = slurm::blocks(m.tasks.len(), usize::MAX);
    let all: Vec<usize> = (0..m.points.len()).collect();
    let jobs = jobs_of(&m, &all, syntax)?;
    Ok(Planned { manifest: m, jobs })
}

/// Reads and plans the sweep file `path` ([`plan`]).
pub fn plan_file(path: &Path, syntax: &dyn JobSyntax) -> anyhow::Result<Planned> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read sweep file {}", path.display()))?;
    plan(&text, syntax).with_context(|| format!("sweep file {}", path.display()))
}
