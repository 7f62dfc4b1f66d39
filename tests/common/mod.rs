//! Helpers shared by the analysis tests: record runs in memory, edit frames, write them
//! with the real MCAP sink, and run the binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use navrec::control::Approach;
use navrec::frame::{Frame, FrameSink};
use navrec::params::ModelParams;
use navrec::record::McapSink;

use navrec::sim::{self, RunSetup};
use navrec::world::Scenario;

/// A built-in setup for (approach, N, seed) with CPU timing off.
pub fn setup(approach: Approach, n: usize, seed: u64) -> RunSetup {
    let model = ModelParams::default();
    let scenario = Scenario::generate(n, seed, &model).expect("scenario");
    let mut s = RunSetup::builtin(approach, scenario, Default::default(), model).expect("setup");
    s.cpu_timing = false;
    s
}

/// Every frame of a run.
pub fn frames_of(setup: &RunSetup) -> Vec<Frame> {
    let mut frames = Vec::new();
    sim::run(setup, None, &mut frames, sim::RunMode::Recorded).expect("run");
    frames
}

/// Writes frames to `path` with the pinned MCAP sink.
pub fn write(path: &Path, frames: &[Frame]) {
    let mut sink = McapSink::create(path).expect("create");
    for f in frames {
        sink.emit(f.clone()).expect("emit");
    }
    sink.finish().expect("finish");
}

/// Records a setup to `path` through the library.
pub fn record(setup: &RunSetup, path: &Path) {
    write(path, &frames_of(setup));
}

/// `navrec experiment` at a small size: N = 4 and 8, 3 test scenarios, the three approaches
/// without a knowledge base, into `dir`.
pub fn small_experiment(dir: &Path) -> Output {
    navrec(&[
        "experiment",
        "-n",
        "4,8",
        "--test",
        "3",
        "--approaches",
        "default,flc,potential-field",
        "-o",
        dir.to_str().unwrap(),
    ])
}

/// Runs the navrec binary.
pub fn navrec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run navrec")
}

pub fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `navrec diff A B --json [extra]`: exit code and parsed report (if any).
pub fn diff_json(a: &Path, b: &Path, extra: &[&str]) -> (i32, Option<serde_json::Value>, String) {
    let (a, b) = (a.to_string_lossy(), b.to_string_lossy());
    let mut args = vec!["diff", a.as_ref(), b.as_ref(), "--json"];
    args.extend_from_slice(extra);
    let o = navrec(&args);
    let v = serde_json::from_slice(&o.stdout).ok();
    (code(&o), v, stderr(&o))
}

pub fn p(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

/// A fresh temporary directory for one test.
pub fn tmpdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

/// Records a run with the binary into `dir` and returns its path.
pub fn record_cli(dir: &Path, approach: &str, n: u32, seed: u64) -> PathBuf {
    let p = dir.join(format!("{approach}-n{n}-s{seed}.mcap"));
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
        p.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "record failed: {}", stderr(&o));
    p
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A JSON file, parsed.
pub fn json_file(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A sweep folder's merged report (`report/sweep.json`) without its wall and CPU times, the
/// only fields that may differ between two runs of the same sweep.
pub fn sweep_report_without_times(dir: &Path) -> serde_json::Value {
    let mut v = json_file(&dir.join("report/sweep.json"));
    for c in v["commands"].as_array_mut().unwrap() {
        c["wall_s"] = serde_json::Value::Null;
    }
    for r in v["rows"].as_array_mut().unwrap() {
        r["values"]["cpu_median_us"] = serde_json::Value::Null;
        r["values"]["cpu_p99_us"] = serde_json::Value::Null;
    }
    v
}

/// Runs `python3 ARGS` in `cwd` and returns its standard output. A Python package the tests
/// need (tests/requirements.txt) that is missing fails the test, naming the package and
/// tests/setup.sh, which installs them (the README's test command runs it): no test passes by
/// skipping.
pub fn python3(args: &[&str], cwd: &Path) -> String {
    let o = Command::new("python3")
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap_or_else(|e| panic!("cannot run python3 ({e}): the tests need Python 3"));
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    if let Some(m) = err.split("No module named '").nth(1) {
        let m = m.split('\'').next().unwrap_or(m);
        panic!(
            "the Python package `{m}` is missing: run tests/setup.sh, which installs \
             tests/requirements.txt (python3 {args:?}: {err})"
        );
    }
    assert!(o.status.success(), "python3 {args:?}:\n{out}{err}");
    out.into_owned()
}
