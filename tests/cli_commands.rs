//! The commands of issue 2 through the binary: record, inspect, fuzzy, scenario.

mod common;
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
    assert!(
        ["reached", "collision", "timeout"].contains(&v["summary"]["outcome"].as_str().unwrap())
    );
    let text = stdout(&navrec(&["inspect", p.to_str().unwrap()]));
    assert!(
        text.contains("outcome") && text.contains("events"),
        "{text}"
    );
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
