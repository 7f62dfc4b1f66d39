//! The experiment and its report: numbers recomputed from the recordings, valid plots, bad
//! input.

mod common;
use common::*;

use navrec::frame::Outcome;
use navrec::record::Recording;

#[test]
fn report_numbers_equal_those_recomputed_from_the_recordings() {
    let d = tmpdir();
    let dir = d.path().join("exp");
    let o = small_experiment(&dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let table = report["table"].as_array().unwrap();
    assert_eq!(table.len(), 6);
    for cell in table {
        let n = cell["obstacles"].as_u64().unwrap() as usize;
        let approach = cell["approach"].as_str().unwrap();
        let mut times = Vec::new();
        let mut with_failures = Vec::new();
        let mut stalls = 0;
        for i in 0..3u64 {
            let p = dir.join(format!("{approach}-n{n}-s{}.mcap", 1_000_000 + i));
            let r = Recording::read(&p).unwrap();
            if r.summary.outcome == Outcome::Reached {
                times.push(r.summary.travel_time_s);
                with_failures.push(r.summary.travel_time_s);
            } else {
                with_failures.push(324.0);
            }
            stalls += r.summary.stalls;
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert_eq!(cell["runs"], 3);
        assert_eq!(cell["reached"].as_u64().unwrap() as usize, times.len());
        assert!(
            (cell["mean_with_failures_s"].as_f64().unwrap() - mean(&with_failures)).abs() < 1e-9
        );
        if !times.is_empty() {
            assert!((cell["mean_s"].as_f64().unwrap() - mean(&times)).abs() < 1e-9);
        }
        assert_eq!(cell["stalls"].as_u64().unwrap(), stalls as u64);
        assert!(cell["paper_mean_s"].as_f64().is_some());
    }
    // Plots exist and are valid PNG / SVG.
    // Training curves (Figs. 16-18) come from the shipped training recordings.
    for stem in [
        "travel_time_n4",
        "travel_time_n8",
        "cpu_per_decision",
        "training_nn-flc_n4",
        "training_ga-anfis_n8",
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## 4 obstacles") && md.contains("A2 flc"));
    assert!(
        std::fs::read_to_string(dir.join("table2.csv"))
            .unwrap()
            .lines()
            .count()
            == 7
    );
    // Deterministic for a seed: a second experiment gives the same outcomes.
    let dir2 = d.path().join("exp2");
    assert!(small_experiment(&dir2).status.success());
    let r2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir2.join("report.json")).unwrap()).unwrap();
    for (a, b) in table.iter().zip(r2["table"].as_array().unwrap()) {
        assert_eq!(a["mean_with_failures_s"], b["mean_with_failures_s"]);
    }
}

#[test]
fn experiment_refuses_a_non_empty_directory() {
    let d = tmpdir();
    std::fs::write(d.path().join("precious.txt"), "keep me").unwrap();
    let o = small_experiment(d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not empty"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.path().join("precious.txt")).unwrap(),
        "keep me"
    );
}

#[test]
fn report_of_a_directory_without_recordings_fails() {
    let d = tmpdir();
    let o = navrec(&["report", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no recordings"), "{}", stderr(&o));
}

#[test]
fn report_refuses_mixed_configurations() {
    let d = tmpdir();
    let a = d.path().join("a.mcap");
    let b = d.path().join("b.mcap");
    assert!(navrec(&[
        "record",
        "-a",
        "flc",
        "-n",
        "4",
        "-s",
        "1",
        "-o",
        a.to_str().unwrap()
    ])
    .status
    .success());
    assert!(navrec(&[
        "record",
        "-a",
        "flc",
        "-n",
        "4",
        "-s",
        "1",
        "--avoidance",
        "critical",
        "-o",
        b.to_str().unwrap()
    ])
    .status
    .success());
    let o = navrec(&["report", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("different configurations") && stderr(&o).contains("avoidance"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn report_of_a_partial_experiment_names_what_is_missing() {
    let d = tmpdir();
    let dir = d.path().join("exp");
    assert!(small_experiment(&dir).status.success());
    std::fs::remove_file(dir.join("flc-n8-s1000002.mcap")).unwrap();
    let o = navrec(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("Partial experiment") && md.contains("flc-n8-s1000002.mcap"),
        "{md}"
    );
}
