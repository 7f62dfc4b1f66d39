//! The merged report's model: one row per point and table cell (or training), the points'
//! paired comparisons, the points not done and how to reproduce the done ones, read from the
//! points' own reports and markers only. The renderings (CSV, markdown, plots) read it.

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::experiment::stats::{Comparison, Verdict};
use crate::params::{ModelParams, WorldParams};
use crate::sweep::{point_dir, state, Job, JobSyntax, Manifest, OptValue, Point, PointState};

/// One row: a point's result for one (N, approach) cell, or its training.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub point: String,
    pub axes: BTreeMap<String, String>,
    pub obstacles: usize,
    pub approach: String,
    /// The obstacles' expected share of the field in the point's world at this N.
    pub coverage: f64,
    /// The columns of the point's Table 2 cell (experiment) or training summary (train).
    pub values: BTreeMap<String, serde_json::Value>,
}

/// A point's paired comparison of two approaches at one N (from its report's
/// `comparisons`).
#[derive(Debug, Clone, Serialize)]
pub struct CompRow {
    pub point: String,
    pub axes: BTreeMap<String, String>,
    pub obstacles: usize,
    pub coverage: f64,
    pub first: String,
    pub first_number: u8,
    pub second: String,
    pub second_number: u8,
    pub scenarios: usize,
    pub mean_s: f64,
    pub lo_s: f64,
    pub hi_s: f64,
    pub verdict: Verdict,
}

/// A point that did not finish.
#[derive(Debug, Clone, Serialize)]
pub struct NotDone {
    pub point: String,
    pub axes: BTreeMap<String, String>,
    pub state: NotDoneState,
    pub error: Option<String>,
    /// What reruns it.
    pub rerun: String,
}

/// Why a point is not in the report's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NotDoneState {
    /// Its `failed` marker (with the error).
    Failed,
    /// No marker.
    Missing,
    /// Done, but its report cannot be read (with the error).
    Unreadable,
}

impl std::fmt::Display for NotDoneState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NotDoneState::Failed => "failed",
            NotDoneState::Missing => "missing",
            NotDoneState::Unreadable => "unreadable",
        })
    }
}

/// The merged report.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    pub name: Option<String>,
    pub job: Job,
    pub hash: String,
    pub axes: Vec<AxisSummary>,
    pub points: usize,
    pub done: usize,
    pub rows: Vec<Row>,
    /// The points' paired comparisons (experiment sweeps).
    pub comparisons: Vec<CompRow>,
    pub not_done: Vec<NotDone>,
    /// Each done point's command line outside the sweep, and its wall time.
    pub commands: Vec<PointCommand>,
}

/// An axis and its value labels.
#[derive(Debug, Clone, Serialize)]
pub struct AxisSummary {
    pub name: String,
    pub keys: Vec<String>,
    pub values: Vec<String>,
}

/// A done point: how to reproduce it, and what it cost.
#[derive(Debug, Clone, Serialize)]
pub struct PointCommand {
    pub point: String,
    pub command: String,
    pub wall_s: f64,
}

/// The columns taken from a Table 2 cell, in order.
pub(super) const CELL_COLUMNS: [&str; 14] = [
    "runs",
    "reached",
    "mean_s",
    "std_s",
    "mean_with_failures_s",
    "std_with_failures_s",
    "timeouts",
    "collisions",
    "collisions_from_behind",
    "stalls",
    "deadlocks",
    "paper_mean_s",
    "cpu_median_us",
    "cpu_p99_us",
];

/// The columns taken from a training summary, in order.
pub(super) const TRAIN_COLUMNS: [&str; 8] = [
    "iterations_run",
    "best_iteration",
    "objective",
    "fitness",
    "mean_travel_time_s",
    "failures",
    "simulated_runs",
    "interrupted",
];

/// The world of a point's options (today's defaults where the point does not set them).
fn world_of(options: &BTreeMap<String, OptValue>) -> WorldParams {
    let mut w = WorldParams::default();
    let text = |k: &str| match options.get(k) {
        Some(OptValue::Text(t)) => Some(t.clone()),
        _ => None,
    };
    let range = |t: String| -> Option<[f64; 2]> {
        let (a, b) = t.split_once(',')?;
        Some([a.trim().parse().ok()?, b.trim().parse().ok()?])
    };
    if let Some(r) = text("obstacle-radius").and_then(range) {
        w.obstacle_radius_m = r;
    }
    if let Some(r) = text("obstacle-speed").and_then(range) {
        w.obstacle_speed_mps = r;
    }
    w
}

fn read_json(path: &Path) -> anyhow::Result<serde_json::Value> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{} is not valid JSON: {e}", path.display()))
}

/// The comparisons of a done experiment point's parsed `report.json` (at `path`): a
/// comparison that does not read as one is an error naming the file.
fn point_comparisons(
    p: &Point,
    r: &serde_json::Value,
    world: &WorldParams,
    path: &Path,
) -> anyhow::Result<Vec<CompRow>> {
    let field = ModelParams::default().field_m;
    let list = match r.get("comparisons") {
        Some(c) => Vec::<Comparison>::deserialize(c)
            .map_err(|e| anyhow::anyhow!("{}: comparisons: {e}", path.display()))?,
        None => Vec::new(),
    };
    Ok(list
        .into_iter()
        .map(|c| {
            let iv = c.interval;
            CompRow {
                point: p.id.clone(),
                axes: p.axes.clone(),
                obstacles: c.obstacles,
                coverage: world.coverage(c.obstacles, field),
                first: c.first,
                first_number: c.first_number,
                second: c.second,
                second_number: c.second_number,
                scenarios: iv.n,
                mean_s: iv.mean_s,
                lo_s: iv.lo_s,
                hi_s: iv.hi_s,
                verdict: Verdict::of(iv.lo_s, iv.hi_s),
            }
        })
        .collect())
}

/// The columns of `v` named `cols` (null where missing).
fn pick(v: &serde_json::Value, cols: &[&str]) -> BTreeMap<String, serde_json::Value> {
    cols.iter()
        .map(|c| {
            (
                c.to_string(),
                v.get(*c).cloned().unwrap_or(serde_json::Value::Null),
            )
        })
        .collect()
}

/// A row of point `p` for `obstacles` obstacles: its `approach` and `values`.
fn row(
    p: &Point,
    world: &WorldParams,
    obstacles: usize,
    approach: Option<&str>,
    values: BTreeMap<String, serde_json::Value>,
) -> Row {
    Row {
        point: p.id.clone(),
        axes: p.axes.clone(),
        obstacles,
        approach: approach.unwrap_or("?").to_string(),
        coverage: world.coverage(obstacles, ModelParams::default().field_m),
        values,
    }
}

/// The rows (one per Table 2 cell) and comparisons of a done experiment point.
fn experiment_rows(p: &Point, d: &Path) -> anyhow::Result<(Vec<Row>, Vec<CompRow>)> {
    let world = world_of(&p.options);
    let r = read_json(&d.join("report.json"))?;
    let table = r
        .get("table")
        .and_then(|t| t.as_array())
        .ok_or_else(|| anyhow::anyhow!("{}: no table", d.join("report.json").display()))?;
    let rows = table
        .iter()
        .map(|c| {
            let n = c.get("obstacles").and_then(|x| x.as_u64()).unwrap_or(0) as usize;
            let approach = c.get("approach").and_then(|x| x.as_str());
            row(p, &world, n, approach, pick(c, &CELL_COLUMNS))
        })
        .collect();
    let comparisons = point_comparisons(p, &r, &world, &d.join("report.json"))?;
    Ok((rows, comparisons))
}

/// The row of a done train point (its knowledge base's training summary).
fn train_row(p: &Point, d: &Path) -> anyhow::Result<Row> {
    let kb = read_json(&d.join("kb.json"))?;
    let n = kb.get("case").and_then(|x| x.as_u64()).unwrap_or(0) as usize;
    let result = kb.get("result").cloned().unwrap_or(serde_json::Value::Null);
    let approach = kb.get("approach").and_then(|x| x.as_str());
    Ok(row(
        p,
        &world_of(&p.options),
        n,
        approach,
        pick(&result, &TRAIN_COLUMNS),
    ))
}

/// The rows and comparisons of one done point (its report read once).
fn point_rows(dir: &Path, m: &Manifest, i: usize) -> anyhow::Result<(Vec<Row>, Vec<CompRow>)> {
    let p = &m.points[i];
    let d = point_dir(dir, &p.id);
    match m.spec.job {
        Job::Experiment => experiment_rows(p, &d),
        Job::Train => Ok((vec![train_row(p, &d)?], Vec::new())),
    }
}

/// What one point adds to the report.
enum PointPart {
    Done {
        rows: Vec<Row>,
        comparisons: Vec<CompRow>,
        command: PointCommand,
    },
    NotDone(NotDone),
}

/// Reads the point `i`'s markers and, when done, its rows.
fn point_part(dir: &Path, m: &Manifest, syntax: &dyn JobSyntax, i: usize) -> PointPart {
    let p = &m.points[i];
    let not_done = |state: NotDoneState, error: Option<String>| {
        PointPart::NotDone(NotDone {
            point: p.id.clone(),
            axes: p.axes.clone(),
            state,
            error,
            // Commands are written as run from inside the sweep folder, so that the report
            // is the same wherever the folder is.
            rerun: format!("navrec sweep task . --point {}", p.id),
        })
    };
    match state(dir, &p.id) {
        PointState::Done(marker) => match point_rows(dir, m, i) {
            Ok((rows, comparisons)) => PointPart::Done {
                rows,
                comparisons,
                command: PointCommand {
                    point: p.id.clone(),
                    command: syntax.command(
                        m.spec.job,
                        &p.options,
                        &Path::new("points").join(&p.id),
                    ),
                    wall_s: marker.wall_s,
                },
            },
            Err(e) => not_done(NotDoneState::Unreadable, Some(format!("{e:#}"))),
        },
        PointState::Failed(f) => not_done(NotDoneState::Failed, Some(f.error)),
        PointState::Missing => not_done(NotDoneState::Missing, None),
    }
}

/// The axes of a manifest with their value labels.
fn axis_summaries(m: &Manifest) -> Vec<AxisSummary> {
    m.spec
        .axes
        .iter()
        .map(|a| AxisSummary {
            name: a.name.clone(),
            keys: a.keys.clone(),
            values: (0..a.values.len()).map(|i| a.label(i)).collect(),
        })
        .collect()
}

/// Builds the merged report of a sweep folder.
pub fn build(dir: &Path, m: &Manifest, syntax: &dyn JobSyntax) -> anyhow::Result<SweepReport> {
    let parts: Vec<PointPart> = (0..m.points.len())
        .into_par_iter()
        .map(|i| point_part(dir, m, syntax, i))
        .collect();
    let mut r = SweepReport {
        name: m.spec.name.clone(),
        job: m.spec.job,
        hash: m.hash.clone(),
        axes: axis_summaries(m),
        points: m.points.len(),
        done: 0,
        rows: Vec::new(),
        comparisons: Vec::new(),
        not_done: Vec::new(),
        commands: Vec::new(),
    };
    for part in parts {
        match part {
            PointPart::Done {
                rows,
                comparisons,
                command,
            } => {
                r.done += 1;
                r.rows.extend(rows);
                r.comparisons.extend(comparisons);
                r.commands.push(command);
            }
            PointPart::NotDone(n) => r.not_done.push(n),
        }
    }
    Ok(r)
}

/// The text of a report value in a table cell (empty for null, floats with 6 decimals).
pub fn cell_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!("{f:.6}"),
            _ => n.to_string(),
        },
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The metric a report plots: experiment `mean_with_failures_s`, train `objective`.
pub fn default_metric(job: Job) -> &'static str {
    match job {
        Job::Experiment => "mean_with_failures_s",
        Job::Train => "objective",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_comparison_reads_whole_or_is_an_error_naming_the_file() {
        let p = Point {
            id: "p1".into(),
            options: BTreeMap::new(),
            axes: BTreeMap::new(),
        };
        let w = WorldParams::default();
        let path = Path::new("points/p1/report.json");
        let good = serde_json::json!({"comparisons": [{
            "obstacles": 8, "first": "default", "first_number": 1, "second": "flc",
            "second_number": 2,
            "interval": {"n": 5, "mean_s": -1.5, "lo_s": -2.0, "hi_s": -1.0,
                         "verdict": "first-faster"}
        }]});
        let rows = point_comparisons(&p, &good, &w, path).unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!(
            (r.obstacles, r.scenarios, r.first_number, r.second_number),
            (8, 5, 1, 2)
        );
        assert_eq!((r.mean_s, r.lo_s, r.hi_s), (-1.5, -2.0, -1.0));
        assert_eq!((r.first.as_str(), r.second.as_str()), ("default", "flc"));
        assert_eq!(r.verdict, Verdict::FirstFaster);
        let mut bad = good.clone();
        bad["comparisons"][0]
            .as_object_mut()
            .unwrap()
            .remove("interval");
        let e = point_comparisons(&p, &bad, &w, path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("points/p1/report.json") && e.contains("interval"),
            "{e}"
        );
        assert!(point_comparisons(&p, &serde_json::json!({}), &w, path)
            .unwrap()
            .is_empty());
    }
}
