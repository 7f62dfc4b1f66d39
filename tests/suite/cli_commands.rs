//! The basic commands through the binary: record, inspect, fuzzy, scenario.

use crate::common;
use common::*;

#[test]
fn fuzzy_reproduces_the_papers_worked_example() {
    let o = navrec(&["fuzzy", "--distance", "0.05", "--angle", "-40", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let dev = v["deviation_deg"].as_f64().unwrap();
    assert!((dev - 31.475).abs() < 5e-4, "{dev}");
    let rules = v["fired_rules"].as_array().unwrap();
    assert_eq!(rules.len(), 2);
    assert_eq!(rules[0]["label"], "VN&LT->AH,H");
    assert!((rules[0]["strength"].as_f64().unwrap() - 1.0 / 7.0).abs() < 1e-12);
    assert!((rules[1]["deviation"]["area"].as_f64().unwrap() - 1920.0 / 49.0).abs() < 1e-9);
    let text = stdout(&navrec(&["fuzzy", "-d", "0.7", "-a", "0"]));
    assert!(
        text.contains("VN=0.1429") && text.contains("NR=0.8571"),
        "{text}"
    );
}

#[test]
fn record_then_inspect() {
    let d = tmpdir();
    let p = record_cli(d.path(), "potential-field", 8, 11);
    let o = navrec(&["inspect", p.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["approach"], "potential-field");
    assert_eq!(v["approach_number"], 6);
    assert_eq!(v["obstacles"], 8);
    assert_eq!(v["seed"], 11);
    // The summary is the recording's own (not any outcome), read through the
    // library, and the text names the same outcome and step count.
    let r = navrec::record::Recording::read(&p).unwrap();
    assert_eq!(v["summary"], serde_json::to_value(&r.summary).unwrap());
    let text = stdout(&navrec(&["inspect", p.to_str().unwrap()]));
    assert!(
        text.contains(&format!("outcome {}", r.summary.outcome))
            || text.contains(&format!("outcome: {}", r.summary.outcome)),
        "{text}"
    );
    assert!(text.contains(&r.summary.steps.to_string()), "{text}");
    assert!(text.contains("events"), "{text}");
}

#[test]
fn record_accepts_paper_aliases_and_prints_json() {
    let d = tmpdir();
    let out = d.path().join("a1.mcap");
    let o = navrec(&[
        "record",
        "-a",
        "a1",
        "-n",
        "4",
        "-s",
        "2",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["approach"], "default");
    assert!(v["summary"]["travel_time_s"].as_f64().unwrap() > 100.0);
}

#[test]
fn equal_runs_give_identical_bytes_without_cpu_timing() {
    let d = tmpdir();
    // Approach 7 too: its decisions (candidates, conflicts, choice) are deterministic.
    for approach in ["flc", "velocity-obstacle"] {
        let a = record_cli(d.path(), approach, 16, 7);
        let b_dir = d.path().join(format!("b-{approach}"));
        std::fs::create_dir(&b_dir).unwrap();
        let b = record_cli(&b_dir, approach, 16, 7);
        assert_eq!(
            std::fs::read(a).unwrap(),
            std::fs::read(b).unwrap(),
            "{approach}"
        );
    }
}

#[test]
fn scenario_output_is_what_record_reads() {
    let d = tmpdir();
    let o = navrec(&["scenario", "-n", "12", "-s", "42"]);
    assert!(o.status.success());
    let f = d.path().join("s.json");
    std::fs::write(&f, &o.stdout).unwrap();
    let from_file = d.path().join("file.mcap");
    let o = navrec(&[
        "record",
        "-a",
        "flc",
        "--scenario",
        f.to_str().unwrap(),
        "--no-cpu-time",
        "-o",
        from_file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let generated = record_cli(d.path(), "flc", 12, 42);
    assert_eq!(
        std::fs::read(from_file).unwrap(),
        std::fs::read(generated).unwrap()
    );
}

/// Runs the binary in `dir` (for the default output paths, which are relative).
fn navrec_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run navrec")
}

#[test]
fn record_writes_to_its_default_path() {
    // recordings/<approach>-n<N>-s<seed>.mcap under the working directory (created), or
    // -custom for a scenario file without a seed.
    let d = tmpdir();
    let o = navrec_in(d.path(), &["record", "-a", "flc", "-n", "4", "-s", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = d.path().join("recordings/flc-n4-s3.mcap");
    let r = navrec::record::Recording::read(&p).expect("the default path");
    assert_eq!((r.config.obstacles, r.config.seed), (4, Some(3)));
    assert!(
        stdout(&o)
            .trim_end()
            .ends_with("-> recordings/flc-n4-s3.mcap"),
        "{}",
        stdout(&o)
    );
    let mut sc: serde_json::Value =
        serde_json::from_slice(&navrec(&["scenario", "-n", "3", "-s", "4"]).stdout).unwrap();
    sc["seed"] = serde_json::Value::Null;
    std::fs::write(d.path().join("mine.json"), sc.to_string()).unwrap();
    let o = navrec_in(
        d.path(),
        &["record", "-a", "default", "--scenario", "mine.json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r = navrec::record::Recording::read(&d.path().join("recordings/default-n3-custom.mcap"))
        .expect("the default path of a hand-made scenario");
    assert_eq!(r.config.seed, None);
    let names: Vec<_> = std::fs::read_dir(d.path().join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // A bare file name is written in the working directory.
    let o = navrec_in(
        d.path(),
        &[
            "record",
            "-a",
            "flc",
            "-n",
            "4",
            "-s",
            "3",
            "-o",
            "here.mcap",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    navrec::record::Recording::read(&d.path().join("here.mcap")).expect("a bare -o name");
}

fn config_of(path: &std::path::Path) -> navrec::frame::RunConfig {
    navrec::record::Recording::read(path).unwrap().config
}

#[test]
fn record_puts_a_knowledge_base_mismatch_into_run_config() {
    // Not only the warning on stderr: the recording says it too.
    let d = tmpdir();
    let p = d.path().join("critical.mcap");
    let o = navrec(&[
        "record",
        "-a",
        "ga-flc",
        "-n",
        "4",
        "-s",
        "1",
        "--avoidance",
        "critical",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("kb_mismatch"), "{}", stderr(&o));
    assert_eq!(
        config_of(&p).kb_mismatch,
        ["avoidance: trained single, run critical"]
    );
    let q = d.path().join("default.mcap");
    let o = navrec(&[
        "record",
        "-a",
        "ga-flc",
        "-n",
        "4",
        "-s",
        "1",
        "-o",
        q.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("kb_mismatch"), "{}", stderr(&o));
    assert!(config_of(&q).kb_mismatch.is_empty());
}

/// `--prediction`, `--contacts` and `--accel-anchor` on record's command line reach the
/// recording and do what they say, set through the command line.
#[test]
fn record_model_options_reach_the_recording() {
    let d = tmpdir();
    let rec = |name: &str, args: &[&str]| {
        let p = d.path().join(name);
        let mut v = vec!["record", "--no-cpu-time", "-o", p.to_str().unwrap()];
        v.extend_from_slice(args);
        let o = navrec(&v);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        navrec::record::Recording::read(&p).unwrap()
    };
    // Straight prediction ignores the walls: recorded, and some decision changes.
    let mut changed = 0;
    for s in ["1", "2", "3"] {
        let base = ["-a", "flc", "-n", "16", "-s", s];
        let walls = rec("walls.mcap", &base);
        let straight = rec(
            "straight.mcap",
            &[&base[..], &["--prediction", "straight"]].concat(),
        );
        assert_eq!(straight.config.prediction.to_string(), "straight");
        assert_eq!(walls.config.prediction.to_string(), "walls");
        changed += usize::from(walls.decisions != straight.decisions);
    }
    assert!(changed > 0, "straight prediction changed no decision");
    // Every contact ends the run: a run that passed through ignored contacts under the
    // paper's policy ends at its first contact.
    let (a, n, s) = ("default", "8", "1000001");
    let paper = rec("paper.mcap", &["-a", a, "-n", n, "-s", s]);
    let first = paper
        .events
        .iter()
        .find(|e| e.kind == navrec::frame::EventKind::IgnoredContact)
        .expect("default N=8 seed 1000001 has an ignored contact");
    let all = rec(
        "all.mcap",
        &["-a", a, "-n", n, "-s", s, "--contacts", "all"],
    );
    assert_eq!(all.config.contacts.to_string(), "all");
    assert_eq!(all.summary.outcome, navrec::frame::Outcome::Collision);
    assert_eq!(all.summary.collision.as_ref().unwrap().t, first.t);
    // The anchor is recorded; a knowledge base carries its own, so a learned run is the same.
    let top = rec("top.mcap", &["-a", "ga-flc", "-n", "8", "-s", "2"]);
    let bottom = rec(
        "bottom.mcap",
        &[
            "-a",
            "ga-flc",
            "-n",
            "8",
            "-s",
            "2",
            "--accel-anchor",
            "bottom",
        ],
    );
    assert_eq!(config_json(&bottom)["model"]["accel_anchor"], "bottom");
    assert_eq!(config_json(&top)["model"]["accel_anchor"], "top");
    assert_eq!(top.decisions, bottom.decisions);
}

fn config_json(r: &navrec::record::Recording) -> serde_json::Value {
    serde_json::to_value(&r.config).unwrap()
}

/// `navrec demo` end to end at a small size: every approach
/// recorded for every test scenario, the report over them, the overlay `.rrd` holding every
/// approach, and a second demo into the same directory replacing its own files only.
#[test]
fn demo_writes_runs_report_and_overlay() {
    let d = tmpdir();
    let out = d.path().join("demo");
    let args = [
        "demo",
        "-o",
        out.to_str().unwrap(),
        "-n",
        "4",
        "--test",
        "2",
    ];
    let o = navrec(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("navrec demo finished"),
        "{}",
        stdout(&o)
    );
    let approaches = [
        "default",
        "flc",
        "nn-flc",
        "ga-flc",
        "ga-anfis",
        "potential-field",
        "velocity-obstacle",
    ];
    for a in approaches {
        for s in [1000000, 1000001] {
            let r = navrec::record::Recording::read(&out.join(format!("{a}-n4-s{s}.mcap")))
                .unwrap_or_else(|e| panic!("{a} {s}: {e}"));
            assert_eq!(r.config.approach, a);
        }
    }
    let report = json_file(&out.join("report.json"));
    let table = report["table"].as_array().unwrap();
    assert_eq!(table.len(), 7);
    assert!(table.iter().all(|c| c["runs"] == 2));
    assert!(
        json_file(&out.join("experiment.json"))["runs"]
            .as_array()
            .unwrap()
            .len()
            == 14
    );
    // The overlay: one scenario, every approach as its own entity tree.
    let rrd = out.join("demo-n4-s1000000.rrd");
    let msgs = navrec::replay::rrd::read_messages(&rrd).unwrap();
    let chunks = navrec::replay::rrd::recording_chunks(&msgs).unwrap();
    let entities = navrec::replay::rrd::entity_rows(&chunks);
    for a in approaches {
        assert!(
            entities.keys().any(|e| e.contains(&format!("/{a}/"))),
            "{a} missing from the overlay: {:?}",
            entities.keys().take(20).collect::<Vec<_>>()
        );
    }
    // Again into the same directory: its own files are replaced, a foreign one kept.
    std::fs::write(out.join("mine.txt"), "keep").unwrap();
    let o = navrec(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("mine.txt")).unwrap(),
        "keep"
    );
    assert!(rrd.exists());
}

/// `navrec bench --json`: every group of figures is there
/// with a finite, positive value and a unit, and its scratch directory is gone afterwards.
/// No figure is compared with a time (STYLE: no timed assertions).
#[test]
fn bench_reports_every_figure_and_cleans_up() {
    let tmp = tmpdir();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(["bench", "--json"])
        .current_dir(root())
        .env("TMPDIR", tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let figures: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    for f in &figures {
        let v = f["value"].as_f64().unwrap();
        assert!(v.is_finite() && v > 0.0, "{f}");
        assert!(!f["unit"].as_str().unwrap().is_empty(), "{f}");
        assert!(!f["workload"].as_str().unwrap().is_empty(), "{f}");
    }
    let whats: Vec<&str> = figures
        .iter()
        .map(|f| f["what"].as_str().unwrap())
        .collect();
    for group in [
        "FLC inference",
        "ANFIS inference",
        "whole decision at N = ",
        "one run, not recorded",
        "one run, recorded to MCAP",
        "training throughput",
        "replay --save throughput",
        "sweep: plan",
        "sweep: report",
    ] {
        assert!(
            whats.iter().any(|w| w.starts_with(group)),
            "{group}: {whats:?}"
        );
    }
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
