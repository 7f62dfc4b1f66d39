//! Shared helpers of the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the navrec binary with `args`.
pub fn navrec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(args)
        .output()
        .expect("run navrec")
}

/// A fresh temporary directory for one test.
pub fn tmpdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

/// stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// Records a run with the binary into `dir` and returns its path.
pub fn record(dir: &Path, approach: &str, n: u32, seed: u64) -> PathBuf {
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
