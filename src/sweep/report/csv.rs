//! The merged report as CSV: `sweep.csv` (one row per point and cell) and
//! `comparisons.csv` (one row per point, N and compared pair).

use std::collections::BTreeMap;

use super::model::{cell_text, CompRow, SweepReport, CELL_COLUMNS, TRAIN_COLUMNS};
use crate::experiment::stats::Verdict;
use crate::sweep::Job;

/// A record's first cells: the point's id and its value of each axis named.
fn point_cells(point: &str, axes: &BTreeMap<String, String>, axis_names: &[&str]) -> Vec<String> {
    let mut rec = vec![point.to_string()];
    rec.extend(
        axis_names
            .iter()
            .map(|a| axes.get(*a).cloned().unwrap_or_default()),
    );
    rec
}

/// `sweep.csv`: one row per point and cell.
pub fn csv(r: &SweepReport) -> anyhow::Result<String> {
    let axis_names: Vec<&str> = r.axes.iter().map(|a| a.name.as_str()).collect();
    let cols: Vec<&str> = match r.job {
        Job::Experiment => CELL_COLUMNS.to_vec(),
        Job::Train => TRAIN_COLUMNS.to_vec(),
    };
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let mut header = vec!["point"];
    header.extend(&axis_names);
    header.extend(["obstacles", "approach", "coverage"]);
    header.extend(&cols);
    w.write_record(&header)?;
    for row in &r.rows {
        let mut rec = point_cells(&row.point, &row.axes, &axis_names);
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
    let mut w = ::csv::Writer::from_writer(Vec::new());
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
        let mut rec = point_cells(&c.point, &c.axes, &axis_names);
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
