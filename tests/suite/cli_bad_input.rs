//! Every bad input gets a clear message and a non-zero exit, never a panic, and never
//! damages an existing recording.

use crate::common;
use common::*;

fn assert_fails(o: &std::process::Output, needle: &str) {
    let err = stderr(o);
    assert!(
        !o.status.success(),
        "expected failure, got success: {}",
        stdout(o)
    );
    assert_eq!(o.status.code(), Some(2), "exit code for: {err}");
    assert!(
        err.contains(needle),
        "stderr should mention '{needle}': {err}"
    );
    assert!(!err.contains("panicked"), "panic: {err}");
}

#[test]
fn unknown_approach() {
    assert_fails(
        &navrec(&["record", "-a", "a9", "-o", "/tmp/never.mcap"]),
        "unknown approach",
    );
}

#[test]
fn too_many_obstacles() {
    let d = tmpdir();
    let out = d.path().join("x.mcap");
    assert_fails(
        &navrec(&[
            "record",
            "-a",
            "flc",
            "-n",
            "65",
            "-o",
            out.to_str().unwrap(),
        ]),
        "between 0 and 64",
    );
    assert!(!out.exists());
}

fn scenario_file(d: &tempfile::TempDir, text: &str) -> String {
    let p = d.path().join("scenario.json");
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().to_string()
}

fn valid_scenario_json() -> serde_json::Value {
    let o = navrec(&["scenario", "-n", "3", "-s", "4"]);
    assert!(o.status.success());
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn scenario_not_json() {
    let d = tmpdir();
    let f = scenario_file(&d, "this is not json");
    assert_fails(
        &navrec(&[
            "record",
            "-a",
            "flc",
            "--scenario",
            &f,
            "-o",
            "/tmp/never.mcap",
        ]),
        "not a valid scenario JSON",
    );
}

#[test]
fn scenario_with_overlapping_obstacles() {
    let d = tmpdir();
    let mut v = valid_scenario_json();
    let first = v["obstacles"][0].clone();
    v["obstacles"][1]["x"] = first["x"].clone();
    v["obstacles"][1]["y"] = first["y"].clone();
    let f = scenario_file(&d, &v.to_string());
    assert_fails(
        &navrec(&[
            "record",
            "-a",
            "flc",
            "--scenario",
            &f,
            "-o",
            "/tmp/never.mcap",
        ]),
        "overlap",
    );
}

#[test]
fn scenario_outside_the_field() {
    let d = tmpdir();
    let mut v = valid_scenario_json();
    v["obstacles"][0]["x"] = serde_json::json!(25.0);
    let f = scenario_file(&d, &v.to_string());
    assert_fails(
        &navrec(&[
            "record",
            "-a",
            "flc",
            "--scenario",
            &f,
            "-o",
            "/tmp/never.mcap",
        ]),
        "not inside the 20 m field",
    );
}

#[test]
fn scenario_with_non_finite_numbers() {
    // JSON has no infinities: 1e999 is refused by the JSON parser, before the scenario's
    // own check (not the word "scenario", which the file name also holds).
    let d = tmpdir();
    let text =
        valid_scenario_json()
            .to_string()
            .replacen("\"radius\":", "\"radius\":1e999,\"r\":", 1);
    let p = d.path().join("s.json");
    std::fs::write(&p, text).unwrap();
    let o = navrec(&[
        "record",
        "-a",
        "flc",
        "--scenario",
        p.to_str().unwrap(),
        "-o",
        "/tmp/never.mcap",
    ]);
    assert_fails(&o, "is not a valid scenario JSON file");
    assert_fails(&o, "number out of range");
}

/// The scenario check itself, which a JSON file cannot reach (see above): every field of an
/// obstacle that is not finite is named, with the obstacle, for NaN and both infinities.
#[test]
fn scenario_check_names_each_non_finite_field() {
    use navrec::world::{Scenario, ScenarioError};
    let m = navrec::params::ModelParams::default();
    let base = Scenario::generate(3, 4, &m).unwrap();
    for field in ["x", "y", "vx", "vy", "radius"] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut s = base.clone();
            let o = &mut s.obstacles[1];
            *match field {
                "x" => &mut o.x,
                "y" => &mut o.y,
                "vx" => &mut o.vx,
                "vy" => &mut o.vy,
                _ => &mut o.radius,
            } = bad;
            let e = s.validate(&m, 0.05).unwrap_err();
            assert_eq!(
                e,
                ScenarioError::NonFinite {
                    id: base.obstacles[1].id,
                    field
                },
                "{field} = {bad}"
            );
            assert!(e
                .to_string()
                .contains(&format!("{field} is not a finite number")));
        }
    }
}

#[test]
fn unwritable_output_path() {
    assert_fails(
        &navrec(&["record", "-a", "flc", "-o", "/nonexistent-dir/x.mcap"]),
        "does not exist",
    );
    let d = tmpdir();
    assert_fails(
        &navrec(&["record", "-a", "flc", "-o", d.path().to_str().unwrap()]),
        "directory",
    );
}

#[test]
fn failed_run_never_touches_an_existing_recording() {
    let d = tmpdir();
    let good = record_cli(d.path(), "flc", 4, 3);
    let before = std::fs::read(&good).unwrap();
    let f = scenario_file(&d, "{ broken");
    let o = navrec(&[
        "record",
        "-a",
        "flc",
        "--scenario",
        &f,
        "-o",
        good.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&good).unwrap(), before);
    let leftovers: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "partial files left: {leftovers:?}");
}

#[test]
fn inspect_rejects_a_file_that_is_not_mcap() {
    let d = tmpdir();
    let p = d.path().join("notes.mcap");
    std::fs::write(&p, "hello, I am text").unwrap();
    assert_fails(
        &navrec(&["inspect", p.to_str().unwrap()]),
        "not an MCAP file",
    );
}

#[test]
fn inspect_rejects_a_truncated_recording() {
    let d = tmpdir();
    let good = record_cli(d.path(), "default", 8, 2);
    let bytes = std::fs::read(&good).unwrap();
    for cut in [bytes.len() / 2, bytes.len() - 3, 20] {
        let p = d.path().join(format!("cut{cut}.mcap"));
        std::fs::write(&p, &bytes[..cut]).unwrap();
        assert_fails(&navrec(&["inspect", p.to_str().unwrap()]), "truncated");
    }
}

#[test]
fn inspect_rejects_an_mcap_file_from_another_program() {
    let d = tmpdir();
    let p = d.path().join("foreign.mcap");
    {
        let f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .library("someone-else")
            .create(f)
            .unwrap();
        let sid = w
            .add_schema("std_msgs/String", "ros2msg", b"string data")
            .unwrap();
        let cid = w
            .add_channel(sid, "/chatter", "cdr", &Default::default())
            .unwrap();
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: cid,
                sequence: 0,
                log_time: 1,
                publish_time: 1,
            },
            b"\x00\x01\x00\x00hi",
        )
        .unwrap();
        w.finish().unwrap();
    }
    assert_fails(
        &navrec(&["inspect", p.to_str().unwrap()]),
        "another program",
    );
}

#[test]
fn inspect_rejects_a_newer_format_version() {
    use navrec::frame::{Frame, FrameSink};
    let d = tmpdir();
    let good = record_cli(d.path(), "flc", 4, 5);
    let rec = navrec::record::Recording::read(&good).unwrap();
    let p = d.path().join("future.mcap");
    let mut sink = navrec::record::McapSink::create(&p).unwrap();
    for f in rec.frames {
        let f = match f {
            Frame::Config(mut c) => {
                c.format_version = 99;
                Frame::Config(c)
            }
            other => other,
        };
        sink.emit(f).unwrap();
    }
    sink.finish().unwrap();
    assert_fails(
        &navrec(&["inspect", p.to_str().unwrap()]),
        "newer than this navrec supports",
    );
}

#[test]
fn fuzzy_rejects_impossible_inputs() {
    assert_fails(
        &navrec(&["fuzzy", "--distance", "-1", "--angle", "0"]),
        "negative",
    );
    assert_fails(
        &navrec(&["fuzzy", "--distance", "1", "--angle", "400"]),
        "outside",
    );
    assert_fails(
        &navrec(&["fuzzy", "--distance", "abc", "--angle", "0"]),
        "invalid value",
    );
}

#[test]
fn impossible_velocity_obstacle_parameters() {
    let d = tmpdir();
    let out = d.path().join("vo.mcap");
    for (flag, value, needle) in [
        ("--vo-step-deg", "120", "deviation step"),
        ("--vo-step-deg", "0", "above zero"),
        ("--vo-range", "nan", "above zero"),
        ("--vo-accels", "0", "--vo-accels"),
    ] {
        let o = navrec(&[
            "record",
            "-a",
            "a7",
            flag,
            value,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_fails(&o, needle);
    }
    assert!(!out.exists());
}

#[test]
fn an_error_says_each_cause_once() {
    // An error that formats its source into its own message must not print it again as a
    // cause, not "Is a directory (os error 21): Is a directory (os error 21)".
    let d = tempfile::tempdir().unwrap();
    let missing = d.path().join("missing.mcap");
    let no_dir = d.path().join("nodir").join("x.mcap");
    for (args, cause) in [
        (
            vec!["record", "-a", "flc", "-o", d.path().to_str().unwrap()],
            "the output path is a directory",
        ),
        (
            vec!["record", "-a", "flc", "-o", no_dir.to_str().unwrap()],
            "does not exist",
        ),
        (
            vec!["inspect", missing.to_str().unwrap()],
            "No such file or directory",
        ),
    ] {
        let o = navrec(&args);
        assert_fails(&o, cause);
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(e.matches(cause).count(), 1, "{args:?}: {e}");
        // And the file once: "cannot record P: P: ..." said the path twice.
        let named = args.last().unwrap();
        assert_eq!(e.matches(named).count(), 1, "{args:?}: {e}");
    }
}
