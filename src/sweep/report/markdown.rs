//! The merged report as `sweep.md`: the axes, a metric per point, the paired comparisons
//! tallied over the points, the points not done, the plots and each done point's command.

use std::collections::BTreeMap;

use super::model::{cell_text, CompRow, NotDone, Row, SweepReport};
use crate::experiment::stats::Verdict;
use crate::sweep::axes_text;

/// The title line and the axes table.
fn axes(r: &SweepReport) -> String {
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
    s
}

/// One row of the per-point table.
fn metric_row(r: &SweepReport, row: &Row, metric: &str) -> String {
    let mut s = format!("| {} |", row.point);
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
    s
}

/// The table of `metric` per point and cell.
fn metric_table(r: &SweepReport, metric: &str) -> String {
    let mut s = format!("\n## {metric} per point\n\n| point |");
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
        s += &metric_row(r, row, metric);
    }
    s
}

/// A comparison's N, numbers and names: what the tally counts over the points.
type Pair = (usize, u8, u8, String, String);

/// How many points found the first faster, the second faster, or cannot tell, per N and
/// pair.
fn tally(comparisons: &[CompRow]) -> BTreeMap<Pair, [usize; 3]> {
    let mut tally: BTreeMap<Pair, [usize; 3]> = BTreeMap::new();
    for c in comparisons {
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
    tally
}

/// The paired comparisons tallied over the points.
fn comparisons(comparisons: &[CompRow]) -> String {
    let mut s = String::from("\n## Paired comparisons over the points\n\nFor each N and pair (first minus second, failures at the time limit, 95 % bootstrap intervals over the same test scenarios): in how many points the first is faster, the second is faster, or the interval contains 0. Every point's interval is in `comparisons.csv`.\n\n| N | comparison | first faster | second faster | cannot tell |\n|---|---|---|---|---|\n");
    for ((n, a, b, fa, fb), t) in &tally(comparisons) {
        s += &format!(
            "| {n} | A{a} {fa} - A{b} {fb} | {} | {} | {} |\n",
            t[0], t[1], t[2]
        );
    }
    s
}

/// The points not done, each with its rerun command.
fn not_done(not_done: &[NotDone]) -> String {
    let mut s = String::from(
        "\n## Points not done\n\n| point | axes | state | error | rerun |\n|---|---|---|---|---|\n",
    );
    for n in not_done {
        s += &format!(
            "| {} | {} | {} | {} | `{}` |\n",
            n.point,
            axes_text(&n.axes),
            n.state,
            n.error
                .as_deref()
                .unwrap_or("")
                .replace('|', "\\|")
                .replace('\n', " "),
            n.rerun
        );
    }
    s
}

/// The plots, as images.
fn plots(plots: &[String]) -> String {
    let mut s = String::from("\n## Plots\n\n");
    for p in plots {
        s += &format!("![{p}]({p})\n");
    }
    s
}

/// Each done point's job as one command.
fn reproducing(r: &SweepReport) -> String {
    let mut s = String::from("\n## Reproducing a point\n\nEvery command in this report runs from inside the sweep folder. Each done point's job as one command (its runs re-record with `navrec record` and the point's knowledge bases, as its own `report.md` lists):\n\n");
    for c in &r.commands {
        s += &format!("- `{}`: `{}`\n", c.point, c.command);
    }
    s
}

/// `sweep.md`, with `metric` per point and the plots `plot_names`.
pub fn markdown(r: &SweepReport, metric: &str, plot_names: &[String]) -> String {
    let mut s = axes(r);
    s += &metric_table(r, metric);
    if !r.comparisons.is_empty() {
        s += &comparisons(&r.comparisons);
    }
    if !r.not_done.is_empty() {
        s += &not_done(&r.not_done);
    }
    if !plot_names.is_empty() {
        s += &plots(plot_names);
    }
    s += &reproducing(r);
    s
}
