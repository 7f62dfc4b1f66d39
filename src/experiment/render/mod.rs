//! The report's renderings: Markdown, CSV, plots and the web page, and the writing of them
//! into the experiment's folder. They depend on the report's model ([`super::report`]),
//! never the reverse.

pub mod csv;
pub mod html;
pub mod markdown;
pub mod plots;

use std::path::Path;

use super::report::Report;
use crate::control::Approach;
use crate::record::Recording;

/// `A4 ga-flc`; Approach 7 marked as not in the paper.
pub(crate) fn approach_label(approach: Approach) -> String {
    if approach.in_paper() {
        format!("A{} {}", approach.number(), approach.name())
    } else {
        format!(
            "A{} {} (not in the paper)",
            approach.number(),
            approach.name()
        )
    }
}

/// Writes `report.md`, `report.json`, `table2.csv`, `runs.csv`, the plots and `report.html`
/// into `dir`, each file atomically.
pub fn write(dir: &Path, report: &Report, recs: &[Recording]) -> anyhow::Result<()> {
    let plots = plots::write_all(dir, report, recs)?;
    let atomic = |name: &str, bytes: &[u8]| crate::atomic::write(&dir.join(name), bytes);
    atomic("report.md", markdown::markdown(report, &plots).as_bytes())?;
    atomic(
        "report.json",
        (serde_json::to_string_pretty(report)? + "\n").as_bytes(),
    )?;
    atomic("table2.csv", &csv::table2(report)?)?;
    atomic("runs.csv", &csv::runs(report)?)?;
    atomic("report.html", html::report_html(report, recs)?.as_bytes())?;
    Ok(())
}
