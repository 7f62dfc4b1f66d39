//! `navrec replay` at the process boundary: an .rrd written by the binary, decoded with
//! Rerun's own decoder (`re_log_encoding` through `navrec::replay::rrd`), and the errors of
//! bad inputs and unreachable viewers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use navrec::frame::{EventKind, EventMsg, Frame, FrameSink};
use navrec::record::{McapSink, Recording};
use navrec::replay::rrd;
use rerun::components::{Position2D, Scalar, Vector2D};
use rerun::{Arrows2D, Ellipses2D, Points2D, Scalars};

fn navrec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(args)
        .output()
        .expect("run navrec")
}

fn record(dir: &Path, approach: &str, n: usize, seed: u64, name: &str) -> PathBuf {
    let out = dir.join(name);
    let o = navrec(&[
        "record",
        "-a",
        approach,
        "-n",
        &n.to_string(),
        "-s",
        &seed.to_string(),
        "--no-cpu-time",
        "-o",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn save(files: &[&Path], out: &Path) -> Output {
    let mut args = vec!["replay"];
    args.extend(files.iter().map(|f| f.to_str().expect("utf-8 path")));
    args.extend(["--save", out.to_str().expect("utf-8 path")]);
    navrec(&args)
}

fn chunks(path: &Path) -> (Vec<rerun::log::LogMsg>, Vec<rerun::log::Chunk>) {
    let msgs = rrd::read_messages(path).expect("decode .rrd");
    let chunks = rrd::recording_chunks(&msgs).expect("chunks");
    (msgs, chunks)
}

#[test]
fn rrd_round_trip_of_a_16_obstacle_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mcap = record(dir.path(), "flc", 16, 1_000_001, "flc.mcap");
    let out = dir.path().join("flc.rrd");
    let o = save(&[&mcap], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = Recording::read(&mcap).expect("recording");
    let (msgs, chunks) = chunks(&out);
    assert!(rrd::has_blueprint(&msgs), "no blueprint in the .rrd");
    let rows = rrd::entity_rows(&chunks);
    let n = r.decisions.len();
    let world = "/n16/s1000001/world";
    let root = "/n16/s1000001/flc";
    for e in [
        "field",
        "start",
        "goal",
        "obstacles",
        "obstacles/ids",
        "obstacles/velocity",
    ] {
        let e = format!("{world}/{e}");
        assert!(rows.contains_key(&e), "missing {e}; have {:?}", rows.keys());
    }
    for e in [
        "scene/robot",
        "scene/robot/path",
        "scene/robot/path/trail",
        "scene/arrows",
        "scene/search",
        "scene/search/cone",
        "plots/inputs",
        "plots/outputs/deviation_deg",
        "plots/outputs/accel_mps2",
        "plots/constraints",
        "decision",
        "events",
        "scene/events",
    ] {
        let e = format!("{root}/{e}");
        assert!(rows.contains_key(&e), "missing {e}; have {:?}", rows.keys());
    }
    // One row per recorded step on both timelines.
    for e in [
        format!("{world}/obstacles"),
        format!("{root}/plots/outputs/deviation_deg"),
    ] {
        assert_eq!(rows[&e].timelines.get("step"), Some(&n), "{e}");
        assert_eq!(rows[&e].timelines.get("sim_time"), Some(&n), "{e}");
    }
    assert_eq!(
        rows[&format!("{root}/events")].timelines.get("step"),
        Some(&r.events.len())
    );

    // Robot positions: one per decision, then the end of the run.
    let centers = rrd::component_rows::<Position2D>(
        &chunks,
        &format!("{root}/scene/robot"),
        Points2D::descriptor_positions().component,
        "step",
    );
    assert_eq!(centers.len(), n + 1);
    for (d, (step, c)) in r.decisions.iter().zip(&centers) {
        assert_eq!(*step, i64::from(d.step));
        assert!((f64::from(c[0].x()) - d.x).abs() < 1e-4, "step {step}");
        assert!((f64::from(c[0].y()) - d.y).abs() < 1e-4, "step {step}");
    }
    let end = &centers[n].1[0];
    assert!((f64::from(end.x()) - r.summary.final_x).abs() < 1e-4);
    assert!((f64::from(end.y()) - r.summary.final_y).abs() < 1e-4);

    // Obstacles at every step.
    let obstacles = rrd::component_rows::<Position2D>(
        &chunks,
        &format!("{world}/obstacles"),
        Ellipses2D::descriptor_centers().component,
        "step",
    );
    assert_eq!(obstacles.len(), r.obstacles.len());
    for (m, (_, c)) in r.obstacles.iter().zip(&obstacles) {
        assert_eq!(c.len(), 16);
        for (o, p) in m.obstacles.iter().zip(c) {
            assert!((f64::from(p.x()) - o.x).abs() < 1e-4 && (f64::from(p.y()) - o.y).abs() < 1e-4);
        }
    }

    // Arrows at each decision: heading, goal bearing, planned = goal bearing deviated by
    // the output (negative = left), corrected = the recorded final heading; at the end the
    // heading alone.
    let arrows = rrd::component_rows::<Vector2D>(
        &chunks,
        &format!("{root}/scene/arrows"),
        Arrows2D::descriptor_vectors().component,
        "step",
    );
    assert_eq!(arrows.len(), n + 1);
    assert_eq!(arrows[n].1.len(), 1);
    let angle = |v: &Vector2D| f64::from(v.0.y()).atan2(f64::from(v.0.x()));
    for (d, (_, a)) in r.decisions.iter().zip(&arrows) {
        assert_eq!(a.len(), 4, "step {}", d.step);
        let want = navrec::math::apply_deviation(d.goal_bearing, d.outputs.deviation_deg);
        assert!(
            navrec::math::wrap_pi(angle(&a[2]) - want).abs() < 1e-4,
            "step {}",
            d.step
        );
        assert!(
            navrec::math::wrap_pi(angle(&a[3]) - d.final_heading).abs() < 1e-4,
            "step {}",
            d.step
        );
        assert!(
            navrec::math::wrap_pi(angle(&a[0]) - d.heading).abs() < 1e-4,
            "step {}",
            d.step
        );
    }
    assert!(
        r.decisions
            .iter()
            .any(|d| d.outputs.deviation_deg.abs() > 1.0),
        "no decision deviates: the arrow check cannot tell left from right"
    );

    // Outputs: planned and final, as f64.
    let dev = rrd::component_rows::<Scalar>(
        &chunks,
        &format!("{root}/plots/outputs/deviation_deg"),
        Scalars::descriptor_scalars().component,
        "step",
    );
    let acc = rrd::component_rows::<Scalar>(
        &chunks,
        &format!("{root}/plots/outputs/accel_mps2"),
        Scalars::descriptor_scalars().component,
        "step",
    );
    assert_eq!(dev.len(), n);
    for ((d, (_, v)), (_, a)) in r.decisions.iter().zip(&dev).zip(&acc) {
        assert!((v[0].0 .0 - d.outputs.deviation_deg).abs() < 1e-9);
        assert!((v[1].0 .0 - d.final_deviation_deg).abs() < 1e-9);
        assert!((a[0].0 .0 - d.outputs.accel).abs() < 1e-12);
        assert!((a[1].0 .0 - d.final_accel).abs() < 1e-12);
    }
    // sim_time carries the recorded decision times (nanoseconds).
    let dev_t = rrd::component_rows::<Scalar>(
        &chunks,
        &format!("{root}/plots/outputs/deviation_deg"),
        Scalars::descriptor_scalars().component,
        "sim_time",
    );
    for (d, (t, _)) in r.decisions.iter().zip(&dev_t) {
        assert!((*t as f64 / 1e9 - d.t).abs() < 1e-6);
    }
}

/// Entity paths of the .rrd cut after `depth` parts (`/n8/s1000001/flc` at 3), without
/// Rerun's own properties.
fn tree(chunks: &[rerun::log::Chunk], depth: usize) -> Vec<String> {
    let mut r: Vec<String> = rrd::entity_rows(chunks)
        .keys()
        .filter(|k| !k.starts_with("/__"))
        .map(|k| {
            let parts: Vec<&str> = k.split('/').skip(1).take(depth).collect();
            format!("/{}", parts.join("/"))
        })
        .collect();
    r.sort();
    r.dedup();
    r
}

/// Entities that draw obstacle circles (an `Ellipses2D` with one per obstacle at a step).
fn obstacle_sets(chunks: &[rerun::log::Chunk], obstacles: usize) -> Vec<String> {
    let mut out: Vec<String> = rrd::entity_rows(chunks)
        .keys()
        .filter(|e| {
            rrd::component_rows::<Position2D>(
                chunks,
                e,
                Ellipses2D::descriptor_centers().component,
                "step",
            )
            .iter()
            .any(|(_, c)| c.len() == obstacles)
        })
        .cloned()
        .collect();
    out.sort();
    out
}

#[test]
fn issue_14_multi_file_tree_is_grouped_by_scenario_then_approach() {
    let dir = tempfile::tempdir().expect("tempdir");
    let a = record(dir.path(), "flc", 8, 1_000_001, "a.mcap");
    let b = record(dir.path(), "default", 8, 1_000_001, "b.mcap");
    let c = record(dir.path(), "flc", 8, 1_000_002, "c.mcap");
    let d = record(dir.path(), "flc", 4, 1_000_001, "d.mcap");
    let out = dir.path().join("abcd.rrd");
    let o = save(&[&a, &b, &c, &d], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, ch) = chunks(&out);
    assert_eq!(tree(&ch, 1), ["/n4", "/n8"]);
    assert_eq!(
        tree(&ch, 2),
        ["/n4/s1000001", "/n8/s1000001", "/n8/s1000002"]
    );
    assert_eq!(
        tree(&ch, 3),
        [
            // The scenario itself holds the y-up flip of its scene.
            "/n4/s1000001",
            "/n4/s1000001/flc",
            "/n4/s1000001/world",
            "/n8/s1000001",
            "/n8/s1000001/default",
            "/n8/s1000001/flc",
            "/n8/s1000001/world",
            "/n8/s1000002",
            "/n8/s1000002/flc",
            "/n8/s1000002/world",
        ]
    );
    // The one-line summary says what went where.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("replayed 4 files (3 scenarios, 2 approaches;"),
        "{err}"
    );
    assert!(err.contains(out.to_str().expect("utf-8 path")), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // The same approach twice on one scenario: the file stems.
    let a2 = dir.path().join("a2.mcap");
    std::fs::copy(&a, &a2).expect("copy");
    let out = dir.path().join("aa.rrd");
    let o = save(&[&a, &a2], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, ch) = chunks(&out);
    assert_eq!(
        tree(&ch, 3),
        [
            "/n8/s1000001",
            "/n8/s1000001/a",
            "/n8/s1000001/a2",
            "/n8/s1000001/world"
        ]
    );
}

#[test]
fn issue_14_two_runs_of_one_scenario_hold_one_obstacle_set() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The default robot ends (collides or stalls out) long before the FLC robot.
    let a = record(dir.path(), "flc", 16, 1_000_001, "flc.mcap");
    let b = record(dir.path(), "default", 16, 1_000_001, "default.mcap");
    let (ra, rb) = (
        Recording::read(&a).expect("a"),
        Recording::read(&b).expect("b"),
    );
    assert!(ra.obstacles.len() > rb.obstacles.len());
    let out = dir.path().join("ab.rrd");
    let o = save(&[&a, &b], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, ch) = chunks(&out);
    let world = "/n16/s1000001/world/obstacles";
    assert_eq!(obstacle_sets(&ch, 16), [world]);
    let ids: Vec<String> = rrd::entity_rows(&ch)
        .keys()
        .filter(|k| k.ends_with("/obstacles/ids"))
        .cloned()
        .collect();
    assert_eq!(ids, [format!("{world}/ids")]);
    // The world runs to the end of the longer run, one row per step.
    let rows = rrd::entity_rows(&ch);
    assert_eq!(rows[world].timelines.get("step"), Some(&ra.obstacles.len()));
    // The run that ended first keeps its robot at its final pose, marked ended.
    let labels = rrd::component_rows::<rerun::components::Text>(
        &ch,
        "/n16/s1000001/default/scene/robot",
        Points2D::descriptor_labels().component,
        "step",
    );
    let (end_step, last) = labels.last().expect("robot rows");
    assert_eq!(*end_step, i64::from(rb.decisions.len() as u32));
    // The marker, and its label on a point beside it (clear of G).
    assert_eq!(last.len(), 2);
    assert_eq!(
        last[1].as_str(),
        format!("default (ended: {})", rb.summary.outcome)
    );
    let at = rrd::component_rows::<Position2D>(
        &ch,
        "/n16/s1000001/default/scene/robot",
        Points2D::descriptor_positions().component,
        "step",
    );
    let end = &at.last().expect("robot rows").1[0];
    assert!((f64::from(end.x()) - rb.summary.final_x).abs() < 1e-4);
    assert!((f64::from(end.y()) - rb.summary.final_y).abs() < 1e-4);
    assert!(labels[..labels.len() - 1]
        .iter()
        .all(|(_, l)| l[0].as_str() == "default"));
}

#[test]
fn issue_14_constraints_plot_the_ratio_of_value_to_limit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mcap = record(dir.path(), "flc", 16, 1_000_001, "flc.mcap");
    let out = dir.path().join("flc.rrd");
    let o = save(&[&mcap], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = Recording::read(&mcap).expect("recording");
    let (_, ch) = chunks(&out);
    let plotted = rrd::component_rows::<Scalar>(
        &ch,
        "/n16/s1000001/flc/plots/constraints",
        Scalars::descriptor_scalars().component,
        "step",
    );
    let names = navrec::replay::plotted_checks(&r);
    assert!(
        names.contains(&"steering_rate_dps".to_string()),
        "{names:?}"
    );
    assert_eq!(plotted.len(), r.constraints.len());
    let mut compared = 0;
    for (m, (step, v)) in r.constraints.iter().zip(&plotted) {
        assert_eq!(*step, i64::from(m.step));
        assert_eq!(v.len(), names.len(), "one value per check a step");
        for (name, x) in names.iter().zip(v) {
            let want = match m.checks.iter().find(|c| &c.name == name) {
                Some(c) if navrec::replay::LOWER_BOUNDS.contains(&name.as_str()) => {
                    c.limit / c.value
                }
                Some(c) => c.value / c.limit,
                // A check the step did not make (a straight step makes no turn checks).
                None => 0.0,
            };
            assert!(
                (x.0 .0 - want).abs() < 1e-12,
                "{name} step {step}: {} vs {want}",
                x.0 .0
            );
            compared += 1;
        }
    }
    assert!(compared >= r.constraints.len(), "{compared}");
}

#[test]
fn issue_14_event_labels_show_only_at_their_step() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mcap = record(dir.path(), "potential-field", 16, 1_000_001, "pf.mcap");
    let out = dir.path().join("pf.rrd");
    let o = save(&[&mcap], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = Recording::read(&mcap).expect("recording");
    let (_, ch) = chunks(&out);
    let root = "/n16/s1000001/potential-field";
    let labels = rrd::component_rows::<rerun::components::Text>(
        &ch,
        &format!("{root}/scene/events"),
        Points2D::descriptor_labels().component,
        "step",
    );
    let markers = rrd::component_rows::<Position2D>(
        &ch,
        &format!("{root}/scene/events"),
        Points2D::descriptor_positions().component,
        "step",
    );
    // The label an event of the step should show: its recorded name in words, none for the
    // frequent kinds (the text log has them).
    let expected_label = |e: &EventMsg| match e.kind {
        EventKind::AvoidanceCorrection | EventKind::InfeasiblePlan | EventKind::NoRuleFired => None,
        k => Some(k.name().replace('_', " ")),
    };
    let sorted = |mut v: Vec<String>| {
        v.sort();
        v
    };
    let mut labelled = 0;
    for (i, (step, l)) in labels.iter().enumerate() {
        let of_step: Vec<String> = r
            .events
            .iter()
            .filter(|e| i64::from(e.step) == *step)
            .filter_map(expected_label)
            .collect();
        let shown: Vec<String> = l
            .iter()
            .map(|t| t.as_str().to_string())
            .filter(|t| !t.is_empty())
            .collect();
        // A row shows some of its step's labels, never another step's (the text
        // compared with the events); the last row of a step shows them all.
        let mut left = of_step.clone();
        for t in &shown {
            let at = left.iter().position(|x| x == t);
            assert!(
                at.is_some(),
                "step {step}: '{t}' shown, the step has {of_step:?}"
            );
            left.remove(at.unwrap());
        }
        let last_of_step = labels.get(i + 1).is_none_or(|(next, _)| next != step);
        if last_of_step {
            assert_eq!(sorted(shown.clone()), sorted(of_step), "step {step}");
        }
        labelled += shown.len();
    }
    assert!(labelled > 0, "no event labelled");
    // Markers accumulate: the last row holds every event.
    assert_eq!(markers.last().map(|(_, m)| m.len()), Some(r.events.len()));
}

/// Exit code 2 and the expected words. How fast it fails is not asserted here (wall-clock
/// limits are flaky on a loaded machine): `benches/replay.rs` measures the refusal.
fn assert_fails_clearly(args: &[&str], expect: &[&str]) {
    let o = navrec(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "{args:?}: expected '{e}' in: {err}");
    }
}

#[test]
fn bad_inputs_fail_clearly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = record(dir.path(), "flc", 4, 1_000_000, "good.mcap");
    let out = dir.path().join("x.rrd");
    let out = out.to_str().expect("utf-8 path");

    // A foreign MCAP file.
    let foreign = dir.path().join("foreign.mcap");
    {
        let f = std::io::BufWriter::new(std::fs::File::create(&foreign).expect("create"));
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .library("someone else")
            .create(f)
            .expect("writer");
        w.finish().expect("finish");
    }
    let p = foreign.to_str().expect("utf-8 path");
    assert_fails_clearly(
        &["replay", p, "--save", out],
        &["profile 'ros2'", "not a navrec"],
    );

    // A truncated recording.
    let bytes = std::fs::read(&good).expect("read");
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let p = cut.to_str().expect("utf-8 path");
    assert_fails_clearly(&["replay", p, "--save", out], &["truncated"]);

    // A newer format version.
    let r = Recording::read(&good).expect("recording");
    let newer = dir.path().join("newer.mcap");
    let mut sink = McapSink::create(&newer).expect("sink");
    for f in &r.frames {
        let f = match f {
            Frame::Config(c) => {
                let mut c = c.clone();
                c.format_version = 99;
                Frame::Config(c)
            }
            f => f.clone(),
        };
        sink.emit(f).expect("emit");
    }
    sink.finish().expect("finish");
    let p = newer.to_str().expect("utf-8 path");
    assert_fails_clearly(&["replay", p, "--save", out], &["version 99", "newer"]);

    // Not a file at all.
    assert_fails_clearly(
        &["replay", "/nonexistent.mcap", "--save", out],
        &["nonexistent"],
    );
    assert!(
        !Path::new(out).exists(),
        "an .rrd was written for bad input"
    );
}

#[test]
fn unreachable_viewer_fails_clearly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = record(dir.path(), "flc", 4, 1_000_000, "good.mcap");
    let p = good.to_str().expect("utf-8 path");
    // Port 9 (discard) on the loopback: nothing listens there.
    assert_fails_clearly(
        &["replay", p, "--connect", "rerun+http://127.0.0.1:9/proxy"],
        &["could not deliver", "127.0.0.1:9"],
    );
    // A malformed URL.
    assert_fails_clearly(&["replay", p, "--connect", "not a url"], &["replay failed"]);
}

#[test]
fn no_viewer_on_path_says_how_to_get_one() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = record(dir.path(), "flc", 4, 1_000_000, "good.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(["replay", good.to_str().expect("utf-8 path")])
        .env("PATH", dir.path())
        .output()
        .expect("run navrec");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("pip install rerun-sdk==0.36.3"), "{err}");
    assert!(err.contains("--save"), "{err}");
}

#[cfg(unix)]
#[test]
fn issue_14_a_viewer_of_another_version_names_the_version_to_install() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().expect("tempdir");
    let good = record(dir.path(), "flc", 4, 1_000_000, "good.mcap");
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).expect("bin");
    let fake = bin.join("rerun");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho 'rerun-cli 0.21.0 [rustc 1.81.0] x86_64-unknown-linux-gnu'\n",
    )
    .expect("write");
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let o = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(["replay", good.to_str().expect("utf-8 path"), "--spawn"])
        .env("PATH", &bin)
        .output()
        .expect("run navrec");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is Rerun 0.21.0"), "{err}");
    assert!(err.contains("pip install rerun-sdk==0.36.3"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // A `rerun` that is not a viewer at all.
    std::fs::write(&fake, "#!/bin/sh\necho 'something else'\n").expect("write");
    let o = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(["replay", good.to_str().expect("utf-8 path")])
        .env("PATH", &bin)
        .output()
        .expect("run navrec");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("does not run as a Rerun viewer"), "{err}");
}

/// The `rerun` binary of the `rerun-sdk` package (tests/requirements.txt, installed by
/// tests/setup.sh), not its Python wrapper, so that a SIGTERM reaches the receiver itself.
fn real_rerun() -> PathBuf {
    let o = Command::new("python3")
        .args([
            "-c",
            "import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun'))",
        ])
        .output()
        .expect("python3");
    let p = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
    assert!(
        o.status.success() && p.is_file(),
        "no rerun-sdk for python3 (run tests/setup.sh): {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = Command::new(&p)
        .arg("--version")
        .output()
        .expect("rerun --version");
    let v = String::from_utf8_lossy(&v.stdout);
    assert!(
        v.contains(&format!(" {} ", navrec::replay::RERUN_VERSION)),
        "the receiver must be Rerun {}: {v}",
        navrec::replay::RERUN_VERSION
    );
    p
}

/// Waits (bounded, only to stop a hung test) until something listens on `port`.
fn wait_for_listener(port: u16, child: &mut std::process::Child) {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(child.try_wait().unwrap().is_none(), "the receiver exited");
        assert!(
            std::time::Instant::now() < until,
            "no receiver on port {port}"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Stops a receiver with SIGTERM and waits for it (bounded).
fn stop(pid: u32) {
    let ok = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let until = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while Path::new(&format!("/proc/{pid}")).exists()
        && std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| !s.contains(") Z "))
    {
        assert!(
            std::time::Instant::now() < until,
            "receiver {pid} did not stop"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// `rerun rrd compare --unordered A B`: whether the two .rrd files hold the same data (in
/// any order: what arrives over gRPC is batched on the way).
fn same_rrd(rerun: &Path, a: &Path, b: &Path) -> Result<(), String> {
    let o = Command::new(rerun)
        .args(["rrd", "compare", "--unordered"])
        .args([a, b])
        .output()
        .unwrap();
    if o.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&o.stderr).into_owned())
    }
}

/// Waits (bounded, only to stop a hung test) until the receiver has written all it got,
/// which it does after the sender is done: until `rrd compare` finds `recv` equal to `local`.
fn wait_until_same(rerun: &Path, recv: &Path, local: &Path) -> Result<(), String> {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let r = same_rrd(rerun, recv, local);
        if r.is_ok() || std::time::Instant::now() > until {
            return r;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

/// `replay --connect` to a real receiver, not only its failures: what arrives
/// is exactly what `--save` writes, compared chunk by chunk by Rerun itself, and the
/// comparison fails on another run's replay (so it can fail).
#[test]
fn connect_delivers_what_save_writes_to_a_real_receiver() {
    let rerun = real_rerun();
    let dir = tempfile::tempdir().expect("tempdir");
    let a = record(dir.path(), "flc", 8, 1_000_000, "a.mcap");
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let recv = dir.path().join("recv.rrd");
    let mut child = Command::new(&rerun)
        .args(["--bind", "127.0.0.1", "--port", &port.to_string(), "--save"])
        .arg(&recv)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    wait_for_listener(port, &mut child);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let o = navrec(&["replay", a.to_str().unwrap(), "--connect", &url]);
    let local = dir.path().join("local.rrd");
    assert!(save(&[&a], &local).status.success());
    let same = wait_until_same(&rerun, &recv, &local);
    stop(child.id());
    let _ = child.wait();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    same.expect("what arrived differs from --save");
    let (_, ch) = chunks(&recv);
    let rows = rrd::entity_rows(&ch);
    let e = "/n8/s1000000/flc/scene/robot";
    assert!(
        rows.contains_key(e),
        "{e} did not arrive: {:?}",
        rows.keys()
    );
    // The comparison can fail: another run's replay differs.
    let b = record(dir.path(), "potential-field", 8, 1_000_000, "b.mcap");
    let other = dir.path().join("other.rrd");
    assert!(save(&[&b], &other).status.success());
    assert!(same_rrd(&rerun, &recv, &other).is_err());
}

/// `replay --spawn` with a real viewer process: a `rerun` on PATH that runs the real binary
/// as a headless receiver (`--save`), so the test sees the arguments navrec spawns it with
/// (bound to 127.0.0.1) and what arrives.
#[test]
fn spawn_starts_a_loopback_viewer_that_receives_the_replay() {
    use std::os::unix::fs::PermissionsExt;
    let rerun = real_rerun();
    let dir = tempfile::tempdir().expect("tempdir");
    let a = record(dir.path(), "flc", 4, 1_000_000, "a.mcap");
    // Rerun's default port: skip nothing silently if another viewer holds it.
    assert!(
        std::net::TcpStream::connect(("127.0.0.1", 9876)).is_err(),
        "port 9876 is taken: the spawn test needs it free"
    );
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let (args, pid, recv) = (
        dir.path().join("args"),
        dir.path().join("pid"),
        dir.path().join("spawned.rrd"),
    );
    std::fs::write(
        bin.join("rerun"),
        format!(
            "#!/bin/sh\nif [ \"$1\" = --version ]; then exec '{r}' --version; fi\necho \"$@\" > '{args}'\necho $$ > '{pid}'\nexec '{r}' \"$@\" --save '{recv}' >/dev/null 2>&1\n",
            r = rerun.display(),
            args = args.display(),
            pid = pid.display(),
            recv = recv.display()
        ),
    )
    .unwrap();
    std::fs::set_permissions(bin.join("rerun"), std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let o = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(["replay", a.to_str().unwrap(), "--spawn"])
        .env("PATH", path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
        .wait_with_output()
        .unwrap();
    let spawned: u32 = std::fs::read_to_string(&pid)
        .ok()
        .and_then(|p| p.trim().parse().ok())
        .expect("navrec spawned the viewer");
    let local = dir.path().join("local.rrd");
    assert!(save(&[&a], &local).status.success());
    let same = wait_until_same(&rerun, &recv, &local);
    stop(spawned);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let argv = std::fs::read_to_string(&args).unwrap();
    assert!(argv.contains("--bind 127.0.0.1"), "{argv}");
    same.expect("what the spawned viewer got differs from --save");
}
