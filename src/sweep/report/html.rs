//! The merged report as a page (`sweep.html`): the points as a plain HTML table (numbers
//! there with scripts off), and from the data embedded in the page `sweep.js` draws a
//! heatmap over the axes for every comparison, coloured by verdict (a cell opens its
//! point's `report.html`), and a parallel-coordinates view over axes and outcomes whose
//! brushes filter the points.

use std::collections::BTreeMap;

use serde::Serialize;

use super::model::{CompRow, SweepReport};
use crate::control::Approach;
use crate::experiment::render::html::{escape, problems, rounded, script_json, table, Page};
use crate::experiment::stats::Verdict;
use crate::sweep::{axes_text, Job};

const SWEEP_CSS: &str = include_str!("sweep.css");
const SWEEP_JS: &str = include_str!("sweep.js");

/// What the page's script draws from.
#[derive(Debug, Serialize)]
struct Data<'a> {
    job: &'static str,
    metric: &'a str,
    axes: &'a [super::model::AxisSummary],
    /// The axes with more than one value, by index into `axes`: the heatmaps' and the
    /// parallel coordinates' axes.
    varied: Vec<usize>,
    /// The outcomes: `metric` of each (N, approach) cell.
    dims: Vec<String>,
    points: Vec<PointData>,
    comparisons: Vec<Comparison>,
}

/// One point: its value of each axis (an index into the axis' values), its state, the
/// command that reproduces it (or reruns it), and its outcomes, parallel to `dims`.
#[derive(Debug, Serialize)]
struct PointData {
    id: String,
    ax: Vec<Option<usize>>,
    state: String,
    command: String,
    error: Option<String>,
    /// Its report page, relative to `DIR/report/` (done experiment points).
    href: Option<String>,
    v: Vec<Option<f64>>,
}

/// One comparison (N, pair) over the points: (point index, mean, lo, hi, verdict).
#[derive(Debug, Serialize)]
struct Comparison {
    n: usize,
    first_number: u8,
    first: String,
    second_number: u8,
    second: String,
    cells: Vec<Cell>,
}

/// One heatmap cell as the page's script reads it: the point's index, the mean difference,
/// the interval's low and high ends, and the verdict.
type Cell = (usize, Option<f64>, Option<f64>, Option<f64>, Verdict);

/// An approach's place in the paper's order (unknown names last).
fn order(name: &str) -> usize {
    Approach::ALL
        .iter()
        .position(|a| a.name() == name)
        .unwrap_or(Approach::ALL.len())
}

/// The outcome columns: one per (N, approach) of the rows, by N then the paper's order.
fn dims(r: &SweepReport) -> Vec<(usize, String)> {
    let mut d: Vec<(usize, usize, String)> = r
        .rows
        .iter()
        .map(|x| (x.obstacles, order(&x.approach), x.approach.clone()))
        .collect();
    d.sort();
    d.dedup();
    d.into_iter().map(|(n, _, a)| (n, a)).collect()
}

/// Every point, done first (in the manifest's order), then those not done.
fn points(r: &SweepReport, dims: &[(usize, String)], metric: &str) -> Vec<PointData> {
    let index = |axes: &BTreeMap<String, String>| -> Vec<Option<usize>> {
        r.axes
            .iter()
            .map(|a| a.values.iter().position(|v| axes.get(&a.name) == Some(v)))
            .collect()
    };
    let mut rows_of: BTreeMap<&str, Vec<&super::model::Row>> = BTreeMap::new();
    for row in &r.rows {
        rows_of.entry(row.point.as_str()).or_default().push(row);
    }
    let axes_of = |id: &str| {
        rows_of
            .get(id)
            .and_then(|v| v.first())
            .map(|x| &x.axes)
            .or_else(|| {
                r.comparisons
                    .iter()
                    .find(|c| c.point == id)
                    .map(|c| &c.axes)
            })
    };
    let mut out: Vec<PointData> = r
        .commands
        .iter()
        .map(|c| {
            let rows = rows_of.get(c.point.as_str());
            let v = dims
                .iter()
                .map(|(n, a)| {
                    let row = rows?
                        .iter()
                        .find(|x| x.obstacles == *n && &x.approach == a)?;
                    rounded(row.values.get(metric)?.as_f64()?, 3)
                })
                .collect();
            PointData {
                id: c.point.clone(),
                ax: axes_of(&c.point).map_or_else(|| vec![None; r.axes.len()], index),
                state: "done".into(),
                command: c.command.clone(),
                error: None,
                href: (r.job == Job::Experiment)
                    .then(|| format!("../points/{}/report.html", c.point)),
                v,
            }
        })
        .collect();
    out.extend(r.not_done.iter().map(|n| PointData {
        id: n.point.clone(),
        ax: index(&n.axes),
        state: n.state.to_string(),
        command: n.rerun.clone(),
        error: n.error.clone(),
        href: None,
        v: vec![None; dims.len()],
    }));
    out
}

/// The comparisons grouped by (N, pair), each over the points.
fn comparisons(r: &SweepReport, points: &[PointData]) -> Vec<Comparison> {
    let at: BTreeMap<&str, usize> = points
        .iter()
        .enumerate()
        .map(|(i, p)| (p.id.as_str(), i))
        .collect();
    let mut by: BTreeMap<(usize, u8, u8), Comparison> = BTreeMap::new();
    for c in &r.comparisons {
        let Some(&i) = at.get(c.point.as_str()) else {
            continue;
        };
        by.entry((c.obstacles, c.first_number, c.second_number))
            .or_insert_with(|| Comparison {
                n: c.obstacles,
                first_number: c.first_number,
                first: c.first.clone(),
                second_number: c.second_number,
                second: c.second.clone(),
                cells: Vec::new(),
            })
            .cells
            .push((
                i,
                rounded(c.mean_s, 3),
                rounded(c.lo_s, 3),
                rounded(c.hi_s, 3),
                c.verdict,
            ));
    }
    by.into_values().collect()
}

/// A comparison's cell of the points table: mean [lo, hi], coloured by its verdict.
fn comparison_cell(c: Option<&CompRow>) -> String {
    let Some(c) = c else {
        return "<td></td>".into();
    };
    let class = match c.verdict {
        Verdict::FirstFaster => "v-first-faster",
        Verdict::SecondFaster => "v-second-faster",
        Verdict::CannotTell => "v-cannot-tell",
    };
    format!(
        "<td class=\"num {class}\" data-sort=\"{}\">{:+.1} [{:+.1}, {:+.1}]</td>",
        c.mean_s, c.mean_s, c.lo_s, c.hi_s
    )
}

/// The points as a table: axes, state, outcomes, comparisons and the command.
fn points_table(r: &SweepReport, data: &Data, metric: &str) -> String {
    let mut head = vec!["point".to_string()];
    head.extend(r.axes.iter().map(|a| escape(&a.name)));
    head.push("state".into());
    head.extend(data.dims.iter().map(|d| escape(&format!("{d}: {metric}"))));
    head.extend(data.comparisons.iter().map(|c| {
        escape(&format!(
            "N = {}: A{} - A{} s",
            c.n, c.first_number, c.second_number
        ))
    }));
    head.push("command".into());
    let mut comps: BTreeMap<(&str, usize, u8, u8), &CompRow> = BTreeMap::new();
    for c in &r.comparisons {
        comps.insert(
            (
                c.point.as_str(),
                c.obstacles,
                c.first_number,
                c.second_number,
            ),
            c,
        );
    }
    let rows: Vec<String> = data
        .points
        .iter()
        .map(|p| {
            let id = escape(&p.id);
            let mut s = match &p.href {
                Some(h) => format!(
                    "<tr data-point=\"{id}\"><td><a href=\"{}\">{id}</a></td>",
                    escape(h)
                ),
                None => format!("<tr data-point=\"{id}\"><td>{id}</td>"),
            };
            for (a, i) in r.axes.iter().zip(&p.ax) {
                let label = i.and_then(|i| a.values.get(i)).map_or("", String::as_str);
                s += &format!("<td>{}</td>", escape(label));
            }
            let title = p
                .error
                .as_deref()
                .map(|e| format!(" title=\"{}\"", escape(e)))
                .unwrap_or_default();
            s += &format!("<td class=\"state-{}\"{title}>{}</td>", p.state, p.state);
            for v in &p.v {
                s += &format!(
                    "<td class=\"num\">{}</td>",
                    v.map(|x| x.to_string()).unwrap_or_default()
                );
            }
            for c in &data.comparisons {
                s += &comparison_cell(
                    comps
                        .get(&(p.id.as_str(), c.n, c.first_number, c.second_number))
                        .copied(),
                );
            }
            s + &format!("<td><code>{}</code></td></tr>", escape(&p.command))
        })
        .collect();
    table("class=\"sortable\" id=\"points-table\"", &head, &rows)
}

/// The title, the axes and the points not done.
fn header(r: &SweepReport) -> String {
    let mut s = format!(
        "<header>\n<h1>Sweep {}</h1>\n<p>Job <code>{}</code>, manifest hash <code>{}</code>: {} of {} points done. Every command runs from inside the sweep folder; <code>sweep.md</code> beside this page has the tallies.</p>\n</header>\n",
        escape(r.name.as_deref().unwrap_or("(unnamed)")),
        r.job.name(),
        escape(&r.hash),
        r.done,
        r.points
    );
    let rows: Vec<String> = r
        .axes
        .iter()
        .map(|a| {
            format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(&a.name),
                escape(&a.keys.join(", ")),
                escape(&a.values.join("; "))
            )
        })
        .collect();
    let head = ["axis", "options", "values"].map(String::from);
    s += &format!(
        "<section id=\"axes\">\n<h2>Axes</h2>\n{}</section>\n",
        table("id=\"axes-table\"", &head, &rows)
    );
    let not_done: Vec<String> = r
        .not_done
        .iter()
        .map(|n| {
            format!(
                "<code>{}</code> ({}, {}): {}<br>rerun: <code>{}</code>",
                escape(&n.point),
                escape(&axes_text(&n.axes)),
                n.state,
                escape(n.error.as_deref().unwrap_or("")),
                escape(&n.rerun)
            )
        })
        .collect();
    s + &problems(
        &format!("{} points are not done", r.not_done.len()),
        &not_done,
    )
}

/// `sweep.html` of a merged report, with `metric` as the points' outcome.
pub fn sweep_html(r: &SweepReport, metric: &str) -> anyhow::Result<String> {
    let dims = dims(r);
    let points = points(r, &dims, metric);
    let comparisons = comparisons(r, &points);
    let data = Data {
        job: r.job.name(),
        metric,
        axes: &r.axes,
        varied: (0..r.axes.len())
            .filter(|&i| r.axes[i].values.len() > 1)
            .collect(),
        dims: dims.iter().map(|(n, a)| format!("N = {n} {a}")).collect(),
        points,
        comparisons,
    };
    let mut body = header(r);
    body += "<main>\n<section id=\"heatmaps\">\n<h2>Comparisons over the axes</h2>\n<p>One heatmap per compared pair and N (experiment sweeps; a train sweep shows its outcome instead): green where the first is faster, red where the second is, grey where the interval contains 0, dark where the point did not finish (its tooltip has the rerun command). Hover a cell for its point; click it to open the point's <code>report.html</code>.</p>\n<div id=\"heatmap-plots\"></div>\n</section>\n";
    body += "<section id=\"parallel\">\n<h2>Axes and outcomes</h2>\n<p>One line per point. Drag along an axis to keep only the points within; drag again elsewhere on it to move the range, click it to clear. <button type=\"button\" id=\"clear-brushes\">clear all</button> <span id=\"selected-count\"></span></p>\n<div id=\"parallel-plot\"></div>\n</section>\n";
    body += &format!(
        "<section id=\"points\">\n<h2>Points</h2>\n{}</section>\n</main>\n",
        points_table(r, &data, metric)
    );
    Ok(Page {
        title: &format!("Sweep {}", r.name.as_deref().unwrap_or("(unnamed)")),
        body,
        data_json: script_json(&data)?,
        css: SWEEP_CSS,
        js: SWEEP_JS,
    }
    .render())
}
