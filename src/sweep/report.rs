//! The merged report of a sweep folder (`navrec sweep report`): one row per point and table
//! cell (`sweep.csv`, `sweep.json`, `sweep.md`) and plots of a metric over the axes (a
//! heatmap over two axes, a line over one), written to `DIR/report/`. Read from the points'
//! own reports and markers only, so it is the same bytes wherever the points ran, apart
//! from the wall and CPU times.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;

use super::{point_dir, Job, JobRunner, Manifest, PointState};
use crate::experiment::stats::Verdict;
use crate::params::{ModelParams, WorldParams};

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
/// `comparisons`, SPEC 16).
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
    /// `failed` (with the error) or `missing`.
    pub state: String,
    pub error: Option<String>,
    /// What reruns it.
    pub rerun: String,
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
const CELL_COLUMNS: [&str; 14] = [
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
const TRAIN_COLUMNS: [&str; 8] = [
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
fn world_of(options: &BTreeMap<String, super::OptValue>) -> WorldParams {
    let mut w = WorldParams::default();
    let text = |k: &str| match options.get(k) {
        Some(super::OptValue::Text(t)) => Some(t.clone()),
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

/// The comparisons of a done experiment point's parsed `report.json`.
fn point_comparisons(p: &super::Point, r: &serde_json::Value, world: &WorldParams) -> Vec<CompRow> {
    let field = ModelParams::default().field_m;
    let list = r.get("comparisons").and_then(|c| c.as_array());
    list.into_iter()
        .flatten()
        .map(|c| {
            let num = |k: &str| c.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
            let text = |k: &str| c.get(k).and_then(|x| x.as_str()).unwrap_or("").to_string();
            let iv = c.get("interval").cloned().unwrap_or_default();
            let inum = |k: &str| iv.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
            let n = num("obstacles") as usize;
            let (lo, hi) = (inum("lo_s"), inum("hi_s"));
            CompRow {
                point: p.id.clone(),
                axes: p.axes.clone(),
                obstacles: n,
                coverage: world.coverage(n, field),
                first: text("first"),
                first_number: num("first_number") as u8,
                second: text("second"),
                second_number: num("second_number") as u8,
                scenarios: inum("n") as usize,
                mean_s: inum("mean_s"),
                lo_s: lo,
                hi_s: hi,
                verdict: Verdict::of(lo, hi),
            }
        })
        .collect()
}

/// The rows and comparisons of one done point (its report read once).
fn point_rows(dir: &Path, m: &Manifest, i: usize) -> anyhow::Result<(Vec<Row>, Vec<CompRow>)> {
    let p = &m.points[i];
    let d = point_dir(dir, &p.id);
    let field = ModelParams::default().field_m;
    let world = world_of(&p.options);
    let pick = |v: &serde_json::Value, cols: &[&str]| -> BTreeMap<String, serde_json::Value> {
        cols.iter()
            .map(|c| {
                (
                    c.to_string(),
                    v.get(*c).cloned().unwrap_or(serde_json::Value::Null),
                )
            })
            .collect()
    };
    match m.spec.job {
        Job::Experiment => {
            let r = read_json(&d.join("report.json"))?;
            let table = r
                .get("table")
                .and_then(|t| t.as_array())
                .ok_or_else(|| anyhow::anyhow!("{}: no table", d.join("report.json").display()))?;
            let rows = table
                .iter()
                .map(|c| {
                    let n = c.get("obstacles").and_then(|x| x.as_u64()).unwrap_or(0) as usize;
                    Row {
                        point: p.id.clone(),
                        axes: p.axes.clone(),
                        obstacles: n,
                        approach: c
                            .get("approach")
                            .and_then(|x| x.as_str())
                            .unwrap_or("?")
                            .to_string(),
                        coverage: world.coverage(n, field),
                        values: pick(c, &CELL_COLUMNS),
                    }
                })
                .collect();
            Ok((rows, point_comparisons(p, &r, &world)))
        }
        Job::Train => {
            let kb = read_json(&d.join("kb.json"))?;
            let n = kb.get("case").and_then(|x| x.as_u64()).unwrap_or(0) as usize;
            let result = kb.get("result").cloned().unwrap_or(serde_json::Value::Null);
            let row = Row {
                point: p.id.clone(),
                axes: p.axes.clone(),
                obstacles: n,
                approach: kb
                    .get("approach")
                    .and_then(|x| x.as_str())
                    .unwrap_or("?")
                    .to_string(),
                coverage: world.coverage(n, field),
                values: pick(&result, &TRAIN_COLUMNS),
            };
            Ok((vec![row], Vec::new()))
        }
    }
}

/// Builds the merged report of a sweep folder.
pub fn build(dir: &Path, m: &Manifest, runner: &dyn JobRunner) -> anyhow::Result<SweepReport> {
    type Read = anyhow::Result<(Vec<Row>, Vec<CompRow>)>;
    let per_point: Vec<(PointState, Read)> = (0..m.points.len())
        .into_par_iter()
        .map(|i| {
            let st = super::state(dir, &m.points[i].id);
            let rows = match st {
                PointState::Done(_) => point_rows(dir, m, i),
                _ => Ok((Vec::new(), Vec::new())),
            };
            (st, rows)
        })
        .collect();
    let mut rows = Vec::new();
    let mut comparisons = Vec::new();
    let mut not_done = Vec::new();
    let mut commands = Vec::new();
    let mut done = 0;
    for (i, (st, r)) in per_point.into_iter().enumerate() {
        let p = &m.points[i];
        // Commands are written as run from inside the sweep folder, so that the report is
        // the same wherever the folder is.
        let rerun = format!("navrec sweep task . --point {}", p.id);
        match (st, r) {
            (PointState::Done(marker), Ok((r, c))) => {
                done += 1;
                rows.extend(r);
                comparisons.extend(c);
                commands.push(PointCommand {
                    point: p.id.clone(),
                    command: runner.command(
                        m.spec.job,
                        &p.options,
                        &Path::new("points").join(&p.id),
                    ),
                    wall_s: marker.wall_s,
                });
            }
            (PointState::Done(_), Err(e)) => not_done.push(NotDone {
                point: p.id.clone(),
                axes: p.axes.clone(),
                state: "unreadable".into(),
                error: Some(format!("{e:#}")),
                rerun,
            }),
            (PointState::Failed(f), _) => not_done.push(NotDone {
                point: p.id.clone(),
                axes: p.axes.clone(),
                state: "failed".into(),
                error: Some(f.error),
                rerun,
            }),
            (PointState::Missing, _) => not_done.push(NotDone {
                point: p.id.clone(),
                axes: p.axes.clone(),
                state: "missing".into(),
                error: None,
                rerun,
            }),
        }
    }
    Ok(SweepReport {
        name: m.spec.name.clone(),
        job: m.spec.job,
        hash: m.hash.clone(),
        axes: m
            .spec
            .axes
            .iter()
            .map(|a| AxisSummary {
                name: a.name.clone(),
                keys: a.keys.clone(),
                values: (0..a.values.len()).map(|i| a.label(i)).collect(),
            })
            .collect(),
        points: m.points.len(),
        done,
        rows,
        comparisons,
        not_done,
        commands,
    })
}

fn cell_text(v: &serde_json::Value) -> String {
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

/// `sweep.csv`: one row per point and cell.
pub fn csv(r: &SweepReport) -> anyhow::Result<String> {
    let axis_names: Vec<&str> = r.axes.iter().map(|a| a.name.as_str()).collect();
    let cols: Vec<&str> = match r.job {
        Job::Experiment => CELL_COLUMNS.to_vec(),
        Job::Train => TRAIN_COLUMNS.to_vec(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["point"];
    header.extend(&axis_names);
    header.extend(["obstacles", "approach", "coverage"]);
    header.extend(&cols);
    w.write_record(&header)?;
    for row in &r.rows {
        let mut rec = vec![row.point.clone()];
        rec.extend(
            axis_names
                .iter()
                .map(|a| row.axes.get(*a).cloned().unwrap_or_default()),
        );
        rec.push(row.obstacles.to_string());
        rec.push(row.approach.clone());
        rec.push(format!("{:.6}", row.coverage));
        rec.extend(
            cols.iter()
                .map(|c| cell_text(row.values.get(*c).unwrap_or(&serde_json::Value::Null))),
        );
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// `comparisons.csv`: one row per point, N and compared pair.
pub fn comparisons_csv(r: &SweepReport) -> anyhow::Result<String> {
    let axis_names: Vec<&str> = r.axes.iter().map(|a| a.name.as_str()).collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["point"];
    header.extend(&axis_names);
    header.extend([
        "obstacles",
        "coverage",
        "first",
        "second",
        "scenarios",
        "mean_diff_s",
        "lo_s",
        "hi_s",
        "verdict",
    ]);
    w.write_record(&header)?;
    for c in &r.comparisons {
        let mut rec = vec![c.point.clone()];
        rec.extend(
            axis_names
                .iter()
                .map(|a| c.axes.get(*a).cloned().unwrap_or_default()),
        );
        rec.extend([
            c.obstacles.to_string(),
            format!("{:.6}", c.coverage),
            format!("A{} {}", c.first_number, c.first),
            format!("A{} {}", c.second_number, c.second),
            c.scenarios.to_string(),
            format!("{:.6}", c.mean_s),
            format!("{:.6}", c.lo_s),
            format!("{:.6}", c.hi_s),
            verdict_text(c),
        ]);
        w.write_record(&rec)?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// `A1 faster`, `A2 faster` or `cannot tell`.
pub fn verdict_text(c: &CompRow) -> String {
    match c.verdict {
        Verdict::FirstFaster => format!("A{} faster", c.first_number),
        Verdict::SecondFaster => format!("A{} faster", c.second_number),
        Verdict::CannotTell => "cannot tell".into(),
    }
}

/// The metric a report plots: experiment `mean_with_failures_s`, train `objective`.
pub fn default_metric(job: Job) -> &'static str {
    match job {
        Job::Experiment => "mean_with_failures_s",
        Job::Train => "objective",
    }
}

/// `sweep.md`.
pub fn markdown(r: &SweepReport, metric: &str, plots: &[String]) -> String {
    let mut s = format!(
        "# Sweep {}\n\nJob `{}`, manifest hash `{}`: {} of {} points done.\n\n",
        r.name.as_deref().unwrap_or("(unnamed)"),
        r.job.name(),
        r.hash,
        r.done,
        r.points
    );
    s += "## Axes\n\n| axis | options | values |\n|---|---|---|\n";
    for a in &r.axes {
        s += &format!(
            "| {} | {} | {} |\n",
            a.name,
            a.keys.join(", "),
            a.values.join("; ")
        );
    }
    s += &format!("\n## {metric} per point\n\n| point |");
    for a in &r.axes {
        s += &format!(" {} |", a.name);
    }
    s += " N | approach | coverage | ";
    s += metric;
    s += " |\n|---|";
    for _ in &r.axes {
        s += "---|";
    }
    s += "---|---|---|---|\n";
    for row in &r.rows {
        s += &format!("| {} |", row.point);
        for a in &r.axes {
            s += &format!(
                " {} |",
                row.axes.get(&a.name).map(String::as_str).unwrap_or("")
            );
        }
        s += &format!(
            " {} | {} | {:.1} % | {} |\n",
            row.obstacles,
            row.approach,
            100.0 * row.coverage,
            cell_text(row.values.get(metric).unwrap_or(&serde_json::Value::Null))
        );
    }
    if !r.comparisons.is_empty() {
        s += "\n## Paired comparisons over the points\n\nFor each N and pair (first minus second, failures at the time limit, 95 % bootstrap intervals over the same test scenarios): in how many points the first is faster, the second is faster, or the interval contains 0. Every point's interval is in `comparisons.csv`.\n\n| N | comparison | first faster | second faster | cannot tell |\n|---|---|---|---|---|\n";
        let mut tally: BTreeMap<(usize, u8, u8, String, String), [usize; 3]> = BTreeMap::new();
        for c in &r.comparisons {
            let t = tally
                .entry((
                    c.obstacles,
                    c.first_number,
                    c.second_number,
                    c.first.clone(),
                    c.second.clone(),
                ))
                .or_insert([0; 3]);
            t[match c.verdict {
                Verdict::FirstFaster => 0,
                Verdict::SecondFaster => 1,
                Verdict::CannotTell => 2,
            }] += 1;
        }
        for ((n, a, b, fa, fb), t) in &tally {
            s += &format!(
                "| {n} | A{a} {fa} - A{b} {fb} | {} | {} | {} |\n",
                t[0], t[1], t[2]
            );
        }
    }
    if !r.not_done.is_empty() {
        s += "\n## Points not done\n\n| point | axes | state | error | rerun |\n|---|---|---|---|---|\n";
        for n in &r.not_done {
            s += &format!(
                "| {} | {} | {} | {} | `{}` |\n",
                n.point,
                super::axes_text(&n.axes),
                n.state,
                n.error
                    .as_deref()
                    .unwrap_or("")
                    .replace('|', "\\|")
                    .replace('\n', " "),
                n.rerun
            );
        }
    }
    if !plots.is_empty() {
        s += "\n## Plots\n\n";
        for p in plots {
            s += &format!("![{p}]({p})\n");
        }
    }
    s += "\n## Reproducing a point\n\nEvery command in this report runs from inside the sweep folder. Each done point's job as one command (its runs re-record with `navrec record` and the point's knowledge bases, as its own `report.md` lists):\n\n";
    for c in &r.commands {
        s += &format!("- `{}`: `{}`\n", c.point, c.command);
    }
    s
}

/// One heatmap (two axes) or line (one axis): the values at (x index, y index), each with
/// a verdict colour for comparisons (None: coloured by value).
struct Grid<'a> {
    stem: String,
    title: String,
    x: &'a AxisSummary,
    y: Option<&'a AxisSummary>,
    cells: BTreeMap<(usize, usize), (f64, Option<Verdict>)>,
}

/// The facet of a row: the labels of the varied axes after the first two (empty if none).
fn facet(row_axes: &BTreeMap<String, String>, varied: &[&AxisSummary]) -> String {
    varied
        .iter()
        .skip(2)
        .map(|a| {
            format!(
                "{}={}",
                a.name,
                row_axes.get(&a.name).map(String::as_str).unwrap_or("")
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The grid position of a row's axes.
fn position(
    row_axes: &BTreeMap<String, String>,
    varied: &[&AxisSummary],
) -> Option<(usize, usize)> {
    let at = |a: &AxisSummary| {
        a.values
            .iter()
            .position(|l| row_axes.get(&a.name) == Some(l))
    };
    let xi = at(varied[0])?;
    let yi = match varied.get(1) {
        Some(y) => at(y)?,
        None => 0,
    };
    Some((xi, yi))
}

fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Draws a grid onto a drawing area (SVG or PNG).
fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
) -> anyhow::Result<()> {
    let values: Vec<f64> = g.cells.values().map(|c| c.0).collect();
    let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (x, stem, title) = (g.x, &g.stem, &g.title);
    let e = |e: &dyn std::fmt::Debug| anyhow::anyhow!("plot {stem}: {e:?}");
    root.fill(&WHITE).map_err(|x| e(&x))?;
    match g.y {
        Some(y) => {
            let mut c = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(48)
                .y_label_area_size(110)
                .build_cartesian_2d(
                    // A segmented range 0..k has the k + 1 segments 0..=k.
                    (0..x.values.len() - 1).into_segmented(),
                    (0..y.values.len() - 1).into_segmented(),
                )
                .map_err(|x| e(&x))?;
            let label = |values: &'_ [String], v: &SegmentValue<usize>| match v {
                SegmentValue::CenterOf(i) => values.get(*i).cloned().unwrap_or_default(),
                _ => String::new(),
            };
            c.configure_mesh()
                .disable_mesh()
                .x_desc(&x.name)
                .y_desc(&y.name)
                .x_labels(x.values.len() + 1)
                .y_labels(y.values.len() + 1)
                .x_label_formatter(&|v| label(&x.values, v))
                .y_label_formatter(&|v| label(&y.values, v))
                .draw()
                .map_err(|x| e(&x))?;
            for (&(xi, yi), &(v, verdict)) in &g.cells {
                let colour = match verdict {
                    Some(Verdict::FirstFaster) => RGBColor(110, 190, 110),
                    Some(Verdict::SecondFaster) => RGBColor(225, 110, 100),
                    Some(Verdict::CannotTell) => RGBColor(200, 200, 200),
                    None => {
                        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                        RGBColor(
                            (255.0 * t) as u8,
                            (80.0 + 100.0 * (1.0 - t)) as u8,
                            (255.0 * (1.0 - t)) as u8,
                        )
                    }
                };
                let (x0, x1) = (SegmentValue::Exact(xi), SegmentValue::Exact(xi + 1));
                let (y0, y1) = (SegmentValue::Exact(yi), SegmentValue::Exact(yi + 1));
                c.draw_series(std::iter::once(Rectangle::new(
                    [(x0, y0), (x1, y1)],
                    colour.filled(),
                )))
                .map_err(|x| e(&x))?;
                let style = ("sans-serif", 16).into_font().into_text_style(&root).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ),
                );
                c.draw_series(std::iter::once(Text::new(
                    format!("{v:+.1}"),
                    (SegmentValue::CenterOf(xi), SegmentValue::CenterOf(yi)),
                    style,
                )))
                .map_err(|x| e(&x))?;
            }
        }
        None => {
            let pad = ((hi - lo).abs() * 0.1).max(1e-9);
            let mut c = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(48)
                .y_label_area_size(70)
                .build_cartesian_2d(0..x.values.len(), (lo - pad)..(hi + pad))
                .map_err(|x| e(&x))?;
            c.configure_mesh()
                .x_desc(&x.name)
                .x_labels(x.values.len())
                .x_label_formatter(&|i| x.values.get(*i).cloned().unwrap_or_default())
                .draw()
                .map_err(|x| e(&x))?;
            let pts: Vec<(usize, f64)> =
                g.cells.iter().map(|(&(xi, _), &(v, _))| (xi, v)).collect();
            c.draw_series(LineSeries::new(pts.clone(), &BLUE))
                .map_err(|x| e(&x))?;
            c.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))
                .map_err(|x| e(&x))?;
        }
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Draws a grid into `<stem>.svg` and `<stem>.png` in `out` (each written atomically).
fn draw(out: &Path, g: &Grid) -> anyhow::Result<()> {
    let size = (820, 540);
    crate::atomic::write_with(&out.join(format!("{}.svg", g.stem)), |tmp| {
        draw_on(SVGBackend::new(tmp, size).into_drawing_area(), g)
    })?;
    crate::atomic::write_with(&out.join(format!("{}.png", g.stem)), |tmp| {
        draw_on(BitMapBackend::new(tmp, size).into_drawing_area(), g)
    })
}

/// Writes the plots: `metric` for every (N, approach), and every comparison's mean
/// difference coloured by its verdict (green: the first faster, red: the second, grey: the
/// interval contains 0), as heatmaps over the first two axes with more than one value (a
/// line over one), one plot per value of the axes after those. Returns the SVG names.
fn plots(out: &Path, r: &SweepReport, metric: &str) -> anyhow::Result<Vec<String>> {
    crate::experiment::render::plots::register_font();
    let varied: Vec<&AxisSummary> = r.axes.iter().filter(|a| a.values.len() > 1).collect();
    if varied.is_empty() {
        return Ok(Vec::new());
    }
    let mut grids: BTreeMap<String, Grid> = BTreeMap::new();
    let mut put =
        |stem: String, title: String, pos: (usize, usize), v: f64, verdict: Option<Verdict>| {
            grids
                .entry(stem.clone())
                .or_insert_with(|| Grid {
                    stem,
                    title,
                    x: varied[0],
                    y: varied.get(1).copied(),
                    cells: BTreeMap::new(),
                })
                .cells
                .insert(pos, (v, verdict));
        };
    for row in &r.rows {
        let (Some(v), Some(pos)) = (
            row.values.get(metric).and_then(|v| v.as_f64()),
            position(&row.axes, &varied),
        ) else {
            continue;
        };
        let f = facet(&row.axes, &varied);
        let stem = slug(&format!(
            "{metric}_n{}_{}{}{f}",
            row.obstacles,
            row.approach,
            if f.is_empty() { "" } else { "_" }
        ));
        put(
            stem,
            format!("{}, N = {}: {metric} {f}", row.approach, row.obstacles),
            pos,
            v,
            None,
        );
    }
    for c in &r.comparisons {
        let Some(pos) = position(&c.axes, &varied) else {
            continue;
        };
        let f = facet(&c.axes, &varied);
        let stem = slug(&format!(
            "diff_n{}_A{}-A{}{}{f}",
            c.obstacles,
            c.first_number,
            c.second_number,
            if f.is_empty() { "" } else { "_" }
        ));
        let title = format!(
            "N = {}: A{} {} - A{} {}, s (green: A{} faster) {f}",
            c.obstacles, c.first_number, c.first, c.second_number, c.second, c.first_number
        );
        put(stem, title, pos, c.mean_s, Some(c.verdict));
    }
    let mut names = Vec::new();
    for g in grids.values() {
        draw(out, g)?;
        names.push(format!("{}.png", g.stem));
    }
    Ok(names)
}

/// Builds and writes the merged report into `DIR/report/`.
pub fn write(
    dir: &Path,
    m: &Manifest,
    runner: &dyn JobRunner,
    metric: Option<&str>,
) -> anyhow::Result<SweepReport> {
    let r = build(dir, m, runner)?;
    let out = dir.join("report");
    std::fs::create_dir_all(&out)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    let metric = metric.unwrap_or(default_metric(m.spec.job));
    let names = plots(&out, &r, metric)?;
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
    Ok(r)
}
