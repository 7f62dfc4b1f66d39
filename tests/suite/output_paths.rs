//! `-o` onto what is not a regular file: standard output, a FIFO, a symbolic link,
//! a full device. Nothing that is not a regular file is replaced, and a failed write is an
//! error (exit 2).

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::{code, navrec, stderr};

const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Reads a recording back with `navrec inspect --json`: its outcome.
fn outcome_of(path: &std::path::Path) -> String {
    let o = navrec(&["inspect", path.to_str().unwrap(), "--json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["summary"]["outcome"]
        .as_str()
        .unwrap_or_default()
        .to_string()
}

fn record_args(out: &str) -> Vec<String> {
    [
        "record",
        "-a",
        "flc",
        "-n",
        "4",
        "-s",
        "3",
        "--no-cpu-time",
        "-o",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// `navrec record` of that run to `out`.
fn record_to(out: &str) -> std::process::Output {
    let args = record_args(out);
    navrec(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn record_to_standard_output_writes_the_recording_there_and_the_summary_to_stderr() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("a.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(record_args("-"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::from(std::fs::File::create(&file).unwrap()))
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let bytes = std::fs::read(&file).unwrap();
    assert!(bytes.starts_with(MCAP_MAGIC) && bytes.ends_with(MCAP_MAGIC));
    assert!(stderr(&o).contains("flc"), "{}", stderr(&o));
    // The same run written to a regular file reads back the same.
    let reference = d.path().join("ref.mcap");
    let o = record_to(reference.to_str().unwrap());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(outcome_of(&file), outcome_of(&reference));
    assert!(!std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("-")
        .exists());
}

#[test]
fn record_into_a_fifo_streams_to_its_reader() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("pipe.mcap");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let got = d.path().join("got.mcap");
    let reader = Command::new("sh")
        .arg("-c")
        .arg(format!("cat '{}' > '{}'", fifo.display(), got.display()))
        .spawn()
        .unwrap();
    let o = record_to(fifo.to_str().unwrap());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(reader.wait_with_output().unwrap().status.success());
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert!(std::fs::read(&got).unwrap().starts_with(MCAP_MAGIC));
    assert!(!outcome_of(&got).is_empty());
}

#[test]
fn record_through_a_symlink_replaces_its_target_and_keeps_the_link() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("data")).unwrap();
    let target = d.path().join("data/run.mcap");
    std::fs::write(&target, b"old").unwrap();
    let link = d.path().join("link.mcap");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = record_to(link.to_str().unwrap());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read(&target).unwrap().starts_with(MCAP_MAGIC));
    // No temporary file is left in either folder.
    assert_eq!(std::fs::read_dir(d.path().join("data")).unwrap().count(), 1);
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
}

/// A full device of the test's own: a node like /dev/full in `dir` where mknod is allowed (as
/// root), so that a wrong replacement of the output replaces that node, not the system's
/// /dev/full that other tests write to; else /dev/full itself.
fn full_device(dir: &Path) -> PathBuf {
    let node = dir.join("full");
    let made = std::process::Command::new("mknod")
        .args(["-m", "666"])
        .arg(&node)
        .args(["c", "1", "7"])
        .output()
        .is_ok_and(|o| o.status.success());
    if made {
        node
    } else {
        PathBuf::from("/dev/full")
    }
}

#[test]
fn record_onto_a_full_device_fails_and_leaves_the_device() {
    let d = tempfile::tempdir().unwrap();
    let full = full_device(d.path());
    let o = record_to(full.to_str().unwrap());
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("No space left"), "{}", stderr(&o));
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&full)
        .unwrap()
        .file_type()
        .is_char_device());
}

#[test]
fn train_refuses_standard_output() {
    let o = navrec(&["train", "-a", "ga-flc", "-n", "4", "-o", "-"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("two files"), "{}", stderr(&o));
}
