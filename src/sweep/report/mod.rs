//! The merged report of a sweep folder (`navrec sweep report`): one row per point and table
//! cell (`sweep.csv`, `sweep.json`, `sweep.md`) and plots of a metric over the axes (a
//! heatmap over two axes, a line over one), written to `DIR/report/`. Read from the points'
//! own reports and markers only, so it is the same bytes wherever the points ran, apart
//! from the wall and CPU times. The model is built first; the renderings (CSV, markdown,
//! plots, the page `sweep.html`) read it.

mod csv;
mod html;
mod markdown;
mod model;
mod plots;

use std::path::Path;

pub use self::csv::{comparisons_csv, csv, verdict_text};
pub use self::html::sweep_html;
pub use self::markdown::markdown;
pub use self::model::{
    build, default_metric, AxisSummary, CompRow, NotDone, NotDoneState, PointCommand, Row,
    SweepReport,
};
use super::{JobSyntax, Manifest};

/// Builds and writes the merged report into `DIR/report/`.
pub fn write(
    dir: &Path,
    m: &Manifest,
    syntax: &dyn JobSyntax,
    metric: Option<&str>,
) -> anyhow::Result<SweepReport> {
    let r = build(dir, m, syntax)?;
    let out = dir.join("report");
    std::fs::create_dir_all(&out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    let metric = metric.unwrap_or(default_metric(m.spec.job));
    let names = plots::write(&out, &r, metric)?;
    crate::atomic::write(&out.join("sweep.csv"), csv(&r)?.as_bytes())?;
    crate::atomic::write(
        &out.join("comparisons.csv"),
        comparisons_csv(&r)?.as_bytes(),
    )?;
    crate::atomic::write(
        &out.join("sweep.json"),
        (serde_json::to_string_pretty(&r)? + "\n").as_bytes(),
    )?;
    crate::atomic::write(
        &out.join("sweep.md"),
        markdown(&r, metric, &names).as_bytes(),
    )?;
    crate::atomic::write(&out.join("sweep.html"), sweep_html(&r, metric)?.as_bytes())?;
    Ok(r)
}
