//! `report.html`: the experiment's report as a page. Table 2 beside the paper's numbers, the
//! paired comparisons and the runs are rendered here as plain HTML (numbers there with
//! scripts off); the forest plot of the comparisons, the paths of a chosen scenario and the
//! training curves are drawn by `report.js` from the data embedded in the page.

use std::collections::BTreeMap;

use serde::Serialize;

use super::paths::{self, Scenario};
use super::{escape, problems, rounded, script_json, shell_word, table, Page};
use crate::experiment::render::approach_label;
use crate::experiment::render::plots::{most_varied_scenario, training_of, LEARNED};
use crate::experiment::report::{stats, Cell, Failure, Report, RunRow, PAPER_A1_FAILURES};
use crate::record::Recording;
use crate::train::files::TrainingRecording;

const REPORT_CSS: &str = include_str!("report.css");
const REPORT_JS: &str = include_str!("report.js");

/// What the page's script draws from.
#[derive(Debug, Serialize)]
struct Data<'a> {
    time_limit_s: f64,
    field_m: f64,
    start: [f64; 2],
    goal: [f64; 2],
    /// Approach number to its label (`A4 ga-flc`).
    approaches: BTreeMap<u8, String>,
    comparisons: &'a [stats::Comparison],
    scenarios: Vec<Scenario>,
    /// The scenario shown first: the one whose travel times differ most, at the first N.
    default_scenario: usize,
    trainings: Vec<Curve>,
}

/// One training's curves (the paper's Figs. 16-18).
#[derive(Debug, Serialize)]
struct Curve {
    approach: String,
    n: usize,
    /// `epoch` or `generation`.
    unit: &'static str,
    source: String,
    iteration: Vec<usize>,
    deviation_error: Vec<Option<f64>>,
    accel_error: Vec<Option<f64>>,
    mean_travel_time_s: Vec<Option<f64>>,
}

fn curve(t: &TrainingRecording, approach: crate::control::Approach, n: usize) -> Curve {
    let series = |f: fn(&crate::train::TrainProgressMsg) -> f64| {
        t.progress.iter().map(|p| rounded(f(p), 4)).collect()
    };
    Curve {
        approach: approach.name().to_string(),
        n,
        unit: if approach == crate::control::Approach::NnFlc {
            "epoch"
        } else {
            "generation"
        },
        source: t.path.display().to_string(),
        iteration: t.progress.iter().map(|p| p.iteration).collect(),
        deviation_error: series(|p| p.stats.deviation_error),
        accel_error: series(|p| p.stats.accel_error),
        mean_travel_time_s: series(|p| p.stats.mean_travel_time_s),
    }
}

/// The distinct N of the table, in order.
fn cases(r: &Report) -> Vec<usize> {
    let mut ns: Vec<usize> = r.table.iter().map(|c| c.obstacles).collect();
    ns.sort_unstable();
    ns.dedup();
    ns
}

/// The page's data.
fn data<'a>(r: &'a Report, recs: &[Recording]) -> Data<'a> {
    // A report has at least one recording (one of none is an error before it is drawn); the
    // default model only stands in for a report built by hand without any.
    let model = recs
        .first()
        .map(|x| x.config.model.clone())
        .unwrap_or_default();
    let scenarios = paths::scenarios(r, recs);
    let first_n = cases(r).first().copied();
    let best = first_n.and_then(|n| Some((n, most_varied_scenario(r, n)?)));
    let default_scenario = best
        .and_then(|(n, seed)| {
            scenarios
                .iter()
                .position(|s| s.n == n && s.seed == Some(seed))
        })
        .unwrap_or(0);
    let mut trainings = Vec::new();
    for n in cases(r) {
        for a in LEARNED {
            if let Some(t) = training_of(r, recs, a, n) {
                trainings.push(curve(t, a, n));
            }
        }
    }
    Data {
        time_limit_s: r.time_limit_s,
        field_m: model.field_m,
        start: model.start,
        goal: model.goal,
        approaches: r
            .table
            .iter()
            .map(|c| (c.approach_number, approach_label(c.approach)))
            .collect(),
        comparisons: &r.comparisons,
        scenarios,
        default_scenario,
        trainings,
    }
}

/// The header: what the page was computed from, and what is missing or left out.
fn header(r: &Report) -> String {
    let mut s = String::from("<header>\n<h1>navrec experiment report</h1>\n");
    s += &format!(
        "<p>Computed from the {} recordings in <code>{}</code> (format v{}). Travel times in seconds; a failed run counts as the {:.0} s time limit (the paper's view), failures in brackets. <code>report.md</code> beside this page has every column.</p>\n</header>\n",
        r.runs.len(),
        escape(&r.dir.display().to_string()),
        r.format_version,
        r.time_limit_s
    );
    let skipped: Vec<String> = r
        .skipped
        .iter()
        .map(|k| format!("<code>{}</code>: {}", escape(&k.file), escape(&k.reason)))
        .collect();
    s += &problems(
        &format!("{} recordings are left out of this report", r.skipped.len()),
        &skipped,
    );
    if !r.missing.is_empty() {
        let missing: Vec<String> = r.missing.iter().map(|m| escape(m)).collect();
        s += &problems(
            &format!(
                "Partial experiment: {} planned recordings are missing",
                r.missing.len()
            ),
            &missing,
        );
    }
    let warnings: Vec<String> = r.warnings.iter().map(|w| escape(w)).collect();
    s += &problems("Warnings", &warnings);
    s
}

/// Our cell: mean with failures, failures in brackets.
fn ours(c: &Cell) -> String {
    format!(
        "<td class=\"num\" data-kind=\"ours\" data-n=\"{}\" data-approach=\"{}\" data-sort=\"{}\" title=\"std {:.1} s; {} of {} reached; mean of reached {}\">{:.1} ({})</td>",
        c.obstacles,
        c.approach_number,
        c.mean_with_failures_s,
        c.std_with_failures_s,
        c.reached,
        c.runs,
        c.mean_s.map_or("-".into(), |m| format!("{m:.1} s")),
        c.mean_with_failures_s,
        c.runs - c.reached
    )
}

/// The paper's cell (its failures are published for Approach 1 only).
fn paper(c: Option<&Cell>) -> String {
    let Some(p) = c.and_then(|c| c.paper_mean_s) else {
        return "<td class=\"num paper\" data-kind=\"paper\" data-sort=\"\">-</td>".into();
    };
    let c = c.map(|c| (c.obstacles, c.approach_number));
    let failures = c
        .filter(|(_, a)| *a == 1)
        .and_then(|(n, _)| PAPER_A1_FAILURES.iter().find(|(pn, _)| *pn == n))
        .map(|(_, f)| format!(" ({f})"))
        .unwrap_or_default();
    format!("<td class=\"num paper\" data-kind=\"paper\" data-sort=\"{p}\">{p:.1}{failures}</td>")
}

/// Table 2: one row per approach, our mean and the paper's for every N.
fn table2(r: &Report) -> String {
    let ns = cases(r);
    let mut head = vec!["approach".to_string()];
    for n in &ns {
        head.push(format!("N = {n}"));
        head.push(format!("N = {n} paper"));
    }
    let mut approaches: Vec<u8> = r.table.iter().map(|c| c.approach_number).collect();
    approaches.sort_unstable();
    approaches.dedup();
    let rows: Vec<String> = approaches
        .iter()
        .filter_map(|&a| {
            let cells: Vec<&Cell> = r.table.iter().filter(|c| c.approach_number == a).collect();
            let first = cells.first()?;
            let fitness = first
                .kb_fitness
                .as_ref()
                .map(|f| format!(" (fitness {})", escape(f)))
                .unwrap_or_default();
            let mut s = format!(
                "<tr><td data-sort=\"{a}\">{}{fitness}</td>",
                escape(&approach_label(first.approach))
            );
            for n in &ns {
                let c = cells.iter().find(|c| c.obstacles == *n).copied();
                s += &c.map_or("<td class=\"num\" data-sort=\"\">-</td>".into(), ours);
                s += &paper(c);
            }
            Some(s + "</tr>")
        })
        .collect();
    format!(
        "<section id=\"table2\">\n<h2>Table 2: mean travel time</h2>\n<p>Ours next to the paper's (section 4.1), mean over the test scenarios with a failure counted at {:.0} s, failures in brackets (the paper gives them for Approach 1 only). Click a column's header to sort by it.</p>\n{}</section>\n",
        r.time_limit_s,
        table("class=\"sortable\" id=\"table2-grid\"", &head, &rows)
    )
}

/// The paired comparisons: the forest plot the script draws, over their table.
fn comparisons(r: &Report) -> String {
    use stats::Verdict;
    let head: Vec<String> = [
        "N",
        "comparison",
        "scenarios",
        "mean difference s",
        "95 % interval s",
        "verdict",
    ]
    .iter()
    .map(|h| h.to_string())
    .collect();
    let rows: Vec<String> = r
        .comparisons
        .iter()
        .map(|c| {
            let i = &c.interval;
            let verdict = match i.verdict {
                Verdict::FirstFaster => format!("A{} faster", c.first_number),
                Verdict::SecondFaster => format!("A{} faster", c.second_number),
                Verdict::CannotTell => "cannot tell".into(),
            };
            format!(
                "<tr><td>{}</td><td>A{} {} - A{} {}</td><td class=\"num\">{}</td><td class=\"num\">{:+.1}</td><td class=\"num\">[{:+.1}, {:+.1}]</td><td>{verdict}</td></tr>",
                c.obstacles, c.first_number, escape(&c.first), c.second_number, escape(&c.second), i.n, i.mean_s, i.lo_s, i.hi_s
            )
        })
        .collect();
    format!(
        "<section id=\"comparisons\">\n<h2>Paired comparisons</h2>\n<p>First minus second over the same test scenarios (failures at {:.0} s), the mean difference and its 95 % bootstrap interval ({} resamples); a claim holds only where the interval excludes 0.</p>\n<div id=\"forest\" class=\"plot\"></div>\n<details><summary>The numbers</summary>\n{}</details>\n</section>\n",
        r.time_limit_s,
        stats::RESAMPLES,
        table("id=\"comparisons-table\"", &head, &rows)
    )
}

/// The scenario picker and the field the script draws the paths in.
fn paths_section(data: &Data) -> String {
    let mut s = String::from("<section id=\"paths\">\n<h2>Paths of one scenario</h2>\n<p><label>Scenario <select id=\"scenario\">");
    for (i, sc) in data.scenarios.iter().enumerate() {
        let sel = if i == data.default_scenario {
            " selected"
        } else {
            ""
        };
        let seed = sc.seed.map_or("-".into(), |s| s.to_string());
        s += &format!(
            "<option value=\"{i}\"{sel}>N = {}, seed {seed}</option>",
            sc.n
        );
    }
    s += "</select></label> Hover a path for its approach, travel time and outcome; the grey circles are the obstacles at the start, their lines where they went.</p>\n<div class=\"paths-box\"><svg id=\"paths-svg\" role=\"img\" aria-label=\"robot and obstacle paths\"></svg><ul id=\"paths-legend\" class=\"legend\"></ul></div>\n</section>\n";
    s
}

/// The run to diff `row` against: the fastest other run of its scenario.
fn partner<'a>(r: &'a Report, row: &RunRow) -> Option<&'a RunRow> {
    r.runs
        .iter()
        .filter(|o| o.obstacles == row.obstacles && o.seed == row.seed && o.file != row.file)
        .min_by(|a, b| {
            a.time_with_failures_s
                .total_cmp(&b.time_with_failures_s)
                .then(a.approach_number.cmp(&b.approach_number))
        })
}

/// The commands that explain, diff and replay a run.
fn commands(r: &Report, row: &RunRow) -> Vec<String> {
    let file = |f: &str| shell_word(&r.dir.join(f).display().to_string());
    let mut v = vec![format!("navrec explain {}", file(&row.file))];
    if let Some(o) = partner(r, row) {
        v.push(format!("navrec diff {} {}", file(&row.file), file(&o.file)));
    }
    v.push(format!("navrec replay {}", file(&row.file)));
    v
}

/// One run as a row of the runs table.
fn run_row(r: &Report, row: &RunRow) -> String {
    let outcome = row.failure.map_or("reached", Failure::name);
    let cmds: Vec<String> = commands(r, row)
        .iter()
        .map(|c| format!("<code>{}</code>", escape(c)))
        .collect();
    format!(
        "<tr data-approach=\"{}\" data-n=\"{}\" data-outcome=\"{outcome}\" data-file=\"{}\"><td data-sort=\"{}\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"outcome-{outcome}\">{outcome}</td><td class=\"num\" data-sort=\"{}\">{:.1}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"cmds\">{}</td><td><button type=\"button\" class=\"copy\">copy</button></td></tr>",
        row.approach.name(),
        row.obstacles,
        escape(&row.file),
        row.approach_number,
        escape(&approach_label(row.approach)),
        row.obstacles,
        row.seed.map_or("-".into(), |s| s.to_string()),
        row.travel_time_s,
        row.travel_time_s,
        row.stalls,
        row.deadlocks,
        cmds.join("<br>")
    )
}

/// A filter of the runs table: a select of the distinct `values` of the rows' `key`.
fn filter(key: &str, label: &str, values: &[String]) -> String {
    let mut s = format!("<label>{label} <select class=\"filter\" data-key=\"{key}\"><option value=\"\">all</option>");
    for v in values {
        s += &format!("<option value=\"{0}\">{0}</option>", escape(v));
    }
    s + "</select></label> "
}

/// Every run, filterable, with the commands that explain, diff and replay it.
fn runs(r: &Report) -> String {
    let distinct = |f: &dyn Fn(&RunRow) -> (u64, String)| {
        let mut v: Vec<(u64, String)> = r.runs.iter().map(f).collect();
        v.sort();
        v.dedup();
        v.into_iter().map(|x| x.1).collect::<Vec<_>>()
    };
    let approaches = distinct(&|x| (u64::from(x.approach_number), x.approach.name().to_string()));
    let ns = distinct(&|x| (x.obstacles as u64, x.obstacles.to_string()));
    let outcomes = distinct(&|x| {
        (
            u64::from(x.failure.is_some()),
            x.failure.map_or("reached", Failure::name).to_string(),
        )
    });
    let head: Vec<String> = [
        "approach",
        "N",
        "seed",
        "outcome",
        "travel time s",
        "stalls",
        "deadlocks",
        "commands",
        "",
    ]
    .iter()
    .map(|h| h.to_string())
    .collect();
    let rows: Vec<String> = r.runs.iter().map(|row| run_row(r, row)).collect();
    format!(
        "<section id=\"runs\">\n<h2>Every run</h2>\n<p class=\"filters\">{}{}{}<span id=\"runs-count\"></span></p>\n{}</section>\n",
        filter("approach", "Approach", &approaches),
        filter("n", "N", &ns),
        filter("outcome", "Outcome", &outcomes),
        table("class=\"sortable\" id=\"runs-table\"", &head, &rows)
    )
}

/// The runs worth a look, with their commands (empty without any).
fn interesting(r: &Report) -> String {
    if r.interesting.is_empty() {
        return String::new();
    }
    let mut s = String::from("<section id=\"interesting\">\n<h2>Runs worth a look</h2>\n<ul>\n");
    for i in &r.interesting {
        s += &format!(
            "<li>{}<br><code>{}</code><br><code>{}</code></li>\n",
            escape(&i.why),
            escape(&i.explain),
            escape(&i.replay)
        );
    }
    s + "</ul>\n</section>\n"
}

/// `report.html` of a report computed from `recs` (the recordings its runs came from, in
/// the same order).
pub fn report_html(r: &Report, recs: &[Recording]) -> anyhow::Result<String> {
    let data = data(r, recs);
    let mut body = header(r);
    body += "<main>\n";
    body += &table2(r);
    body += &comparisons(r);
    body += &paths_section(&data);
    if !data.trainings.is_empty() {
        body += "<section id=\"training\">\n<h2>Training curves</h2>\n<p>Of the knowledge bases the learned approaches used (the paper's Figs. 16-18): the best candidate of each epoch or generation.</p>\n<div id=\"training-plots\"></div>\n</section>\n";
    }
    body += &runs(r);
    body += &interesting(r);
    body += "</main>\n";
    Ok(Page {
        title: "navrec experiment report",
        body,
        data_json: script_json(&data)?,
        css: REPORT_CSS,
        js: REPORT_JS,
    }
    .render())
}
