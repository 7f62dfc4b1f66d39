//! The report's tables as CSV (`table2.csv`, `runs.csv`).

use crate::experiment::report::{Failure, Report};

/// A CSV file as bytes, through the `csv` crate (quoting fields that need it, e.g. a file
/// name with a comma or a quote).
fn csv_bytes(header: &[&str], rows: &[Vec<String>]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    w.into_inner()
        .map_err(|e| anyhow::anyhow!("cannot build CSV: {}", e.error()))
}

const TABLE2_HEADER: [&str; 19] = [
    "obstacles",
    "approach_number",
    "approach",
    "runs",
    "reached",
    "mean_s",
    "std_s",
    "mean_with_failures_s",
    "std_with_failures_s",
    "paper_mean_s",
    "paper_std_s",
    "diff_mean_s",
    "timeouts",
    "collisions",
    "collisions_from_behind",
    "stalls",
    "deadlocks",
    "cpu_median_us",
    "cpu_p99_us",
];

const RUNS_HEADER: [&str; 14] = [
    "file",
    "obstacles",
    "approach_number",
    "approach",
    "seed",
    "outcome",
    "failure",
    "travel_time_s",
    "time_with_failures_s",
    "steps",
    "stalls",
    "deadlocks",
    "ignored_contacts",
    "path_length_m",
];

/// `table2.csv`: one row per cell of Table 2.
pub fn table2(report: &Report) -> anyhow::Result<Vec<u8>> {
    let o = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_default();
    let rows: Vec<Vec<String>> = report
        .table
        .iter()
        .map(|c| {
            vec![
                c.obstacles.to_string(),
                c.approach_number.to_string(),
                c.approach.name().to_string(),
                c.runs.to_string(),
                c.reached.to_string(),
                o(c.mean_s),
                o(c.std_s),
                format!("{:.6}", c.mean_with_failures_s),
                format!("{:.6}", c.std_with_failures_s),
                o(c.paper_mean_s),
                o(c.paper_std_s),
                o(c.diff_mean_s),
                c.timeouts.to_string(),
                c.collisions.to_string(),
                c.collisions_from_behind.to_string(),
                c.stalls.to_string(),
                c.deadlocks.to_string(),
                format!("{:.3}", c.cpu_median_us),
                format!("{:.3}", c.cpu_p99_us),
            ]
        })
        .collect();
    csv_bytes(&TABLE2_HEADER, &rows)
}

/// `runs.csv`: one row per run.
pub fn runs(report: &Report) -> anyhow::Result<Vec<u8>> {
    let rows: Vec<Vec<String>> = report
        .runs
        .iter()
        .map(|r| {
            vec![
                r.file.clone(),
                r.obstacles.to_string(),
                r.approach_number.to_string(),
                r.approach.name().to_string(),
                r.seed.map(|s| s.to_string()).unwrap_or_default(),
                r.outcome.to_string(),
                Failure::name_of(r.failure).to_string(),
                format!("{:.6}", r.travel_time_s),
                format!("{:.6}", r.time_with_failures_s),
                r.steps.to_string(),
                r.stalls.to_string(),
                r.deadlocks.to_string(),
                r.ignored_contacts.to_string(),
                format!("{:.6}", r.path_length_m),
            ]
        })
        .collect();
    csv_bytes(&RUNS_HEADER, &rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_with_commas_and_quotes_are_quoted() {
        let b = csv_bytes(&["file", "n"], &[vec!["a,\"b\".mcap".into(), "1".into()]]).unwrap();
        assert_eq!(
            String::from_utf8(b).unwrap(),
            "file,n\n\"a,\"\"b\"\".mcap\",1\n"
        );
    }
}
