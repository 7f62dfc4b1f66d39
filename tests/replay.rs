//! `navrec replay` at the process boundary: an .rrd written by the binary, decoded with
//! Rerun's own decoder (`re_log_encoding` through `navrec::replay::rrd`), and the errors of
//! bad inputs and unreachable viewers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use navrec::frame::{Frame, FrameSink};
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
    for e in [
        "/flc/scene/field",
        "/flc/scene/start",
        "/flc/scene/goal",
        "/flc/scene/robot",
        "/flc/scene/robot/body",
        "/flc/scene/robot/heading",
        "/flc/scene/obstacles/ids",
        "/flc/scene/robot/path",
        "/flc/scene/obstacles",
        "/flc/scene/obstacles/velocity",
        "/flc/scene/critical",
        "/flc/scene/search/extended",
        "/flc/scene/search/cone",
        "/flc/scene/decision/planned",
        "/flc/scene/decision/corrected",
        "/flc/plots/inputs/distance_m",
        "/flc/plots/outputs/deviation_deg",
        "/flc/plots/outputs/accel_mps2",
        "/flc/plots/constraints/steering_rate_dps",
        "/flc/decision",
        "/flc/events",
        "/flc/scene/events",
    ] {
        assert!(
            rows.contains_key(e),
            "missing entity {e}; have {:?}",
            rows.keys()
        );
    }
    // One row per recorded step on both timelines.
    for e in ["/flc/scene/obstacles", "/flc/plots/outputs/deviation_deg"] {
        assert_eq!(rows[e].timelines.get("step"), Some(&n), "{e}");
        assert_eq!(rows[e].timelines.get("sim_time"), Some(&n), "{e}");
    }
    assert_eq!(
        rows["/flc/events"].timelines.get("step"),
        Some(&r.events.len())
    );

    // Robot positions: one per decision, then the end of the run.
    let centers = rrd::component_rows::<Position2D>(
        &chunks,
        "/flc/scene/robot",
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
        "/flc/scene/obstacles",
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

    // Direction arrows: planned = goal bearing deviated by the output (negative = left),
    // corrected = the recorded final heading.
    let arrows = |e: &str| {
        rrd::component_rows::<Vector2D>(
            &chunks,
            e,
            Arrows2D::descriptor_vectors().component,
            "step",
        )
    };
    let planned = arrows("/flc/scene/decision/planned");
    let corrected = arrows("/flc/scene/decision/corrected");
    assert_eq!((planned.len(), corrected.len()), (n, n));
    let angle = |v: &Vector2D| f64::from(v.0.y()).atan2(f64::from(v.0.x()));
    for ((d, (_, p)), (_, c)) in r.decisions.iter().zip(&planned).zip(&corrected) {
        let want = navrec::math::apply_deviation(d.goal_bearing, d.outputs.deviation_deg);
        assert!(
            navrec::math::wrap_pi(angle(&p[0]) - want).abs() < 1e-4,
            "step {}",
            d.step
        );
        assert!(
            navrec::math::wrap_pi(angle(&c[0]) - d.final_heading).abs() < 1e-4,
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
        "/flc/plots/outputs/deviation_deg",
        Scalars::descriptor_scalars().component,
        "step",
    );
    let acc = rrd::component_rows::<Scalar>(
        &chunks,
        "/flc/plots/outputs/accel_mps2",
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
        "/flc/plots/outputs/deviation_deg",
        Scalars::descriptor_scalars().component,
        "sim_time",
    );
    for (d, (t, _)) in r.decisions.iter().zip(&dev_t) {
        assert!((*t as f64 / 1e9 - d.t).abs() < 1e-6);
    }
}

fn roots(chunks: &[rerun::log::Chunk]) -> Vec<String> {
    let mut r: Vec<String> = rrd::entity_rows(chunks)
        .keys()
        .filter_map(|k| k.split('/').nth(1).map(|s| format!("/{s}")))
        // Rerun's own recording properties.
        .filter(|r| !r.starts_with("/__"))
        .collect();
    r.dedup();
    r
}

#[test]
fn two_files_give_two_roots() {
    let dir = tempfile::tempdir().expect("tempdir");
    let a = record(dir.path(), "flc", 8, 1_000_001, "a.mcap");
    let b = record(dir.path(), "default", 8, 1_000_001, "b.mcap");
    let c = record(dir.path(), "flc", 8, 1_000_002, "c.mcap");
    let out = dir.path().join("ab.rrd");
    let o = save(&[&a, &b], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, ch) = chunks(&out);
    assert_eq!(roots(&ch), ["/default", "/flc"]);
    let rows = rrd::entity_rows(&ch);
    for root in ["/default", "/flc"] {
        assert!(rows.contains_key(&format!("{root}/scene/robot")), "{root}");
    }
    // The same approach twice: the file stems.
    let out = dir.path().join("ac.rrd");
    let o = save(&[&a, &c], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, ch) = chunks(&out);
    assert_eq!(roots(&ch), ["/a", "/c"]);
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
