//! `navrec export`: the tables read back by pyarrow and pandas equal the recordings row for
//! row, the CSV equals the Parquet, docs/EXPORT.md's pandas snippet reproduces an experiment's
//! Table 2, and bad input (unreadable files, an existing output) is handled as documented.

use crate::common;
use common::*;

use std::path::{Path, PathBuf};

use navrec::experiment::report::run_row;
use navrec::export::tables::options;
use navrec::frame::{Outcome, StepKind};
use navrec::record::Recording;
use serde_json::{json, Value};

/// The export folder read back: Parquet by pyarrow, CSV by pandas (tests/export_read.py).
fn read_back(dir: &Path, format: &str) -> Value {
    let script = root().join("tests/export_read.py");
    let text = python3(
        &[script.to_str().unwrap(), dir.to_str().unwrap(), format],
        &root(),
    );
    serde_json::from_str(&text).expect("export_read.py prints JSON")
}

fn export(args: &[&str]) -> std::process::Output {
    let mut a = vec!["export"];
    a.extend_from_slice(args);
    navrec(&a)
}

/// The seven sample recordings, by path as the export names them (`run`).
fn samples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 7);
    v
}

fn name<T: serde::Serialize>(v: &T) -> Value {
    serde_json::to_value(v).unwrap()
}

/// What the rows of each table must be, straight from the recordings' messages.
fn expected(recs: &[Recording]) -> [Vec<Value>; 4] {
    let (mut runs, mut decisions, mut constraints, mut events) = (vec![], vec![], vec![], vec![]);
    for r in recs {
        let run = r.path.display().to_string();
        let (c, s) = (&r.config, &r.summary);
        // The report's reading of the run (failure kinds, the `all` contacts view).
        let row = serde_json::to_value(run_row(r, c.model.time_limit(&c.robot))).unwrap();
        let time_limit_s = c.model.time_limit(&c.robot);
        let with_failures = if s.outcome == Outcome::Reached {
            s.travel_time_s
        } else {
            time_limit_s
        };
        runs.push(json!({
            "run": run, "file": r.path.file_name().unwrap().to_string_lossy(),
            "approach": c.approach, "approach_number": c.approach_number,
            "obstacles": c.obstacles, "seed": c.seed, "kb_id": c.kb_id, "kb_fitness": c.kb_fitness,
            "avoidance": name(&c.avoidance), "prediction": name(&c.prediction),
            "contacts": name(&c.contacts), "options": options(c), "cpu_timing": c.cpu_timing,
            "outcome": name(&s.outcome), "failure": row["failure"],
            "travel_time_s": s.travel_time_s, "time_with_failures_s": with_failures,
            "time_limit_s": time_limit_s, "steps": s.steps,
            "decisions": r.decisions.len(), "stalls": s.stalls, "deadlocks": s.deadlocks,
            "collisions": s.collisions, "ignored_contacts": s.ignored_contacts,
            "collision_obstacle": s.collision.as_ref().map(|x| x.obstacle),
            "unforeseen_bounce": s.collision.as_ref().is_some_and(|x| x.unforeseen_bounce),
            "all_contacts_outcome": row["all_outcome"],
            "all_contacts_time_with_failures_s": row["all_time_with_failures_s"],
            "path_length_m": s.path_length_m, "final_x_m": s.final_x, "final_y_m": s.final_y,
            "distance_to_goal_m": s.distance_to_goal_m,
            "cpu_time_mean_ns": s.cpu_time_ns_mean, "cpu_time_max_ns": s.cpu_time_ns_max,
            "format_version": c.format_version, "navrec_version": c.navrec_version,
        }));
        for d in &r.decisions {
            let stall = matches!(
                d.kind,
                StepKind::StallNoFreeDirection | StepKind::StallInfeasible
            );
            decisions.push(json!({
                "run": run, "step": d.step, "t_s": d.t, "x_m": d.x, "y_m": d.y,
                "heading_rad": d.heading, "goal_bearing_rad": d.goal_bearing,
                "distance_to_goal_m": d.distance_to_goal_m, "critical_obstacle": d.critical,
                "distance_m": d.inputs.map(|i| i.distance_m), "angle_deg": d.inputs.map(|i| i.angle_deg),
                "planner_deviation_deg": d.outputs.deviation_deg, "planner_accel_mps2": d.outputs.accel,
                "correction_deg": d.avoidance.correction_deg,
                "correction_applied": d.avoidance.correction_applied,
                "deviation_deg": d.final_deviation_deg, "final_heading_rad": d.final_heading,
                "accel_mps2": d.final_accel,
                "source": d.source.name(), "fired_rules": d.fired_rules.len(), "stall": stall,
                "step_kind": name(&d.kind), "cpu_time_ns": d.cpu_time_ns,
            }));
        }
        for m in &r.constraints {
            for k in &m.checks {
                constraints.push(json!({
                    "run": run, "step": m.step, "t_s": m.t, "plan_rejected": m.plan_rejected,
                    "name": k.name, "value": k.value, "limit": k.limit, "ok": k.ok,
                }));
            }
        }
        for e in &r.events {
            events.push(json!({
                "run": run, "step": e.step, "t_s": e.t, "kind": e.kind.name(),
                "x_m": e.x, "y_m": e.y, "obstacle": e.obstacle, "sentence": e.detail,
            }));
        }
    }
    [runs, decisions, constraints, events]
}

const TABLES: [&str; 4] = ["runs", "decisions", "constraints", "events"];

/// Every column of every row read back equals the recording's (numbers as f64, exactly):
/// the rows have exactly the expected columns, so none goes unchecked.
fn assert_rows(table: &str, got: &Value, want: &[Value]) {
    let rows = got[table]["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), want.len(), "{table}: row count");
    let columns: Vec<&String> = got[table]["types"].as_object().unwrap().keys().collect();
    for (i, (g, w)) in rows.iter().zip(want).enumerate() {
        let keys = |v: &Value| -> Vec<String> {
            let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
            k.sort();
            k
        };
        assert_eq!(keys(g), keys(w), "{table} row {i}: the columns");
        assert_eq!(columns.len(), keys(w).len(), "{table}: the columns");
        for (k, v) in w.as_object().unwrap() {
            let same = match (&g[k], v) {
                (Value::Number(a), Value::Number(b)) => a.as_f64() == b.as_f64(),
                (a, b) => a == b,
            };
            assert!(
                same,
                "{table} row {i} column {k}: read back {} but recorded {v}",
                g[k]
            );
        }
    }
}

#[test]
fn pyarrow_reads_the_parquet_export_of_the_samples_back_row_for_row() {
    let d = tmpdir();
    let out = d.path().join("export");
    let files = samples();
    let o = export(&["recordings", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for t in TABLES {
        assert!(
            stdout(&o).contains(&format!("{t}.parquet")),
            "{}",
            stdout(&o)
        );
    }
    let got = read_back(&out, "parquet");
    // The export names each run by its path as given: `recordings/<file>`.
    let recs: Vec<Recording> = files
        .iter()
        .map(|f| {
            let mut r = Recording::read(f).unwrap();
            r.path = Path::new("recordings").join(f.file_name().unwrap());
            r
        })
        .collect();
    let want = expected(&recs);
    for (t, w) in TABLES.iter().zip(&want) {
        assert_rows(t, &got, w);
    }
    assert!(want[1].len() > 50 && !want[2].is_empty() && !want[3].is_empty());
    // Typed columns.
    let types = |t: &str| got[t]["types"].clone();
    assert_eq!(types("runs")["travel_time_s"], "double");
    assert_eq!(types("runs")["steps"], "uint32");
    assert_eq!(types("runs")["seed"], "uint64");
    assert_eq!(types("runs")["approach"], "string");
    assert_eq!(types("runs")["cpu_timing"], "bool");
    assert_eq!(types("decisions")["critical_obstacle"], "uint32");
    assert_eq!(types("decisions")["accel_mps2"], "double");
    assert_eq!(types("decisions")["stall"], "bool");
    assert_eq!(types("constraints")["ok"], "bool");
    let nullable = got["decisions"]["nullable"].as_array().unwrap();
    assert!(nullable.contains(&json!("critical_obstacle")) && !nullable.contains(&json!("step")));
}

/// A value as CSV can hold it: no difference between a missing and an empty string, numbers
/// as f64.
fn as_csv(v: &Value) -> Value {
    match v {
        Value::String(s) if s.is_empty() => Value::Null,
        Value::Number(n) => json!(n.as_f64()),
        other => other.clone(),
    }
}

/// A row as CSV can hold it.
fn csv_row(r: &Value) -> serde_json::Map<String, Value> {
    let r = r.as_object().expect("row");
    r.iter().map(|(k, v)| (k.clone(), as_csv(v))).collect()
}

#[test]
fn pandas_reads_the_csv_export_back_equal_to_the_parquet_one() {
    let d = tmpdir();
    let (pq, csv) = (d.path().join("pq"), d.path().join("csv"));
    let o = export(&["recordings", "-o", pq.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = export(&["recordings", "-o", csv.to_str().unwrap(), "--format", "csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = read_back(&pq, "parquet");
    let c = read_back(&csv, "csv");
    for t in TABLES {
        let (pr, cr) = (
            p[t]["rows"].as_array().unwrap(),
            c[t]["rows"].as_array().unwrap(),
        );
        assert_eq!(pr.len(), cr.len(), "{t}");
        for (i, (a, b)) in pr.iter().zip(cr).enumerate() {
            assert_eq!(csv_row(a), csv_row(b), "{t} row {i}");
        }
    }
    // pandas types the CSV columns too.
    assert_eq!(c["runs"]["types"]["travel_time_s"], "float64");
    assert_eq!(c["decisions"]["types"]["stall"], "bool");
    assert_eq!(c["decisions"]["types"]["step"], "int64");
}

/// The first ```python block of docs/EXPORT.md after the line `<!-- table2-snippet -->`.
fn doc_snippet() -> String {
    let doc = std::fs::read_to_string(root().join("docs/EXPORT.md")).unwrap();
    let after = doc
        .split("<!-- table2-snippet -->")
        .nth(1)
        .expect("marker in docs/EXPORT.md");
    let code = after
        .split("```python\n")
        .nth(1)
        .expect("a python block after the marker");
    code.split("```").next().unwrap().to_string()
}

#[test]
fn the_pandas_snippet_of_export_md_reproduces_table2_of_an_experiment() {
    let snippet = doc_snippet();
    assert_eq!(
        snippet.lines().count(),
        5,
        "the snippet is five lines:\n{snippet}"
    );
    let d = tmpdir();
    let exp = d.path().join("exp");
    let o = small_experiment(&exp);
    assert!(o.status.success(), "{}", stderr(&o));
    // The snippet reads `export/runs.parquet`, relative to where it runs.
    let o = export(&[
        exp.to_str().unwrap(),
        "-o",
        d.path().join("export").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let script = d.path().join("snippet.py");
    let dump = "\nprint(table2.reset_index().to_json(orient='records'))\n";
    std::fs::write(&script, snippet + dump).unwrap();
    let text = python3(&[script.to_str().unwrap()], d.path());
    let rows: Vec<Value> = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let mut csv = csv::Reader::from_path(exp.join("table2.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let cells: Vec<csv::StringRecord> = csv.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), cells.len());
    assert_eq!(cells.len(), 6);
    for cell in &cells {
        let (n, a): (u64, u64) = (
            cell[col("obstacles")].parse().unwrap(),
            cell[col("approach_number")].parse().unwrap(),
        );
        let row = rows
            .iter()
            .find(|r| r["obstacles"] == n && r["approach_number"] == a)
            .unwrap_or_else(|| panic!("no row for N = {n}, A{a}: {rows:?}"));
        for k in ["mean_s", "mean_with_failures_s"] {
            let want: Option<f64> = cell[col(k)].parse().ok();
            let got = row[k].as_f64();
            match (want, got) {
                (Some(w), Some(g)) => assert!(
                    (w - g).abs() < 1e-6,
                    "N = {n} A{a} {k}: {g} vs table2.csv {w}"
                ),
                (None, None) => {}
                other => panic!("N = {n} A{a} {k}: {other:?}"),
            }
        }
    }
}

/// Writes the seven samples and a broken recording into one folder.
fn folder_with_a_broken_file(dir: &Path) -> PathBuf {
    let recs = dir.join("recs");
    std::fs::create_dir(&recs).unwrap();
    for f in samples().iter().take(2) {
        std::fs::copy(f, recs.join(f.file_name().unwrap())).unwrap();
    }
    let good = std::fs::read(&samples()[0]).unwrap();
    std::fs::write(recs.join("cut.mcap"), &good[..good.len() / 2]).unwrap();
    std::fs::write(recs.join("notes.mcap"), b"not a recording").unwrap();
    recs
}

#[test]
fn a_folder_with_unreadable_files_exports_the_readable_ones_and_lists_the_others() {
    let d = tmpdir();
    let recs = folder_with_a_broken_file(d.path());
    let out = d.path().join("out");
    let o = export(&[
        recs.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    // As `report`: exit 0, the left-out files on stderr with the reason.
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("left out") && err.contains("cut.mcap") && err.contains("truncated"),
        "{err}"
    );
    assert!(
        err.contains("notes.mcap") && err.contains("not an MCAP file"),
        "{err}"
    );
    // Each file named once on its line.
    let line = err.lines().find(|l| l.contains("notes.mcap")).unwrap();
    assert_eq!(line.matches("notes.mcap").count(), 1, "{line}");
    assert!(stdout(&o).contains("runs.csv (2 rows)"), "{}", stdout(&o));
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 3);
    // Nothing but the four tables: no temporary file is left.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["constraints.csv", "decisions.csv", "events.csv", "runs.csv"]
    );
}

#[test]
fn nothing_readable_is_an_error_and_writes_nothing() {
    let d = tmpdir();
    let recs = d.path().join("recs");
    std::fs::create_dir(&recs).unwrap();
    std::fs::write(recs.join("a.mcap"), b"junk").unwrap();
    let out = d.path().join("out");
    let o = export(&[recs.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("none of the 1 recordings can be read"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    let empty = d.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = export(&[empty.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("no recordings"), "{}", stderr(&o));
    let o = export(&["no/such/dir", "-o", out.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("no/such/dir: no such file or directory"),
        "{}",
        stderr(&o)
    );
    let file = d.path().join("file");
    std::fs::write(&file, b"x").unwrap();
    let o = export(&["recordings", "-o", file.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("is not a directory"), "{}", stderr(&o));
}

#[test]
fn an_existing_output_needs_force() {
    let d = tmpdir();
    let out = d.path().join("out");
    let one = samples()[0].to_str().unwrap().to_string();
    let o = export(&[&one, "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(out.join("runs.parquet")).unwrap();
    let o = export(&["recordings", "-o", out.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("runs.parquet already exists; pass --force"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), before);
    // The other format's files are other files.
    let o = export(&["recordings", "-o", out.to_str().unwrap(), "--format", "csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = export(&["recordings", "-o", out.to_str().unwrap(), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("runs.parquet (7 rows)"),
        "{}",
        stdout(&o)
    );
    assert_ne!(std::fs::read(out.join("runs.parquet")).unwrap(), before);
}

#[test]
fn a_file_and_its_folder_export_each_run_once() {
    let d = tmpdir();
    let out = d.path().join("out");
    let one = samples()[0].to_str().unwrap().to_string();
    let o = export(&[
        &one,
        "recordings",
        "-o",
        out.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("runs.csv (7 rows)"), "{}", stdout(&o));
}
