//! Hardening: recover, report over damaged directories,
//! semantic validation, checked seeds, atomic outputs and Ctrl-C.

use crate::common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::*;
use navrec::frame::Frame;
use navrec::record::Recording;

fn partial_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial"))
        .collect()
}

#[test]
fn recover_keeps_the_complete_chunks_of_a_cut_recording() {
    let d = tmpdir();
    let good = record_cli(d.path(), "flc", 16, 1000001);
    let bytes = std::fs::read(&good).unwrap();
    let cut = d.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 9 / 10]).unwrap();
    let fixed = d.path().join("fixed.mcap");
    let o = navrec(&[
        "recover",
        cut.to_str().unwrap(),
        "-o",
        fixed.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("recovered"), "{}", stdout(&o));
    assert!(stdout(&o).contains("lost"), "{}", stdout(&o));
    let raw = navrec::record::read_mcap_messages(&fixed, "run").expect("a valid file");
    let orig = navrec::record::read_mcap_messages(&good, "run").unwrap();
    assert!(!raw.messages.is_empty() && raw.messages.len() <= orig.messages.len());
    // What was kept is exactly the start of the original.
    for (a, b) in raw.messages.iter().zip(&orig.messages) {
        assert_eq!(
            (&a.topic, a.log_time, &a.data),
            (&b.topic, b.log_time, &b.data)
        );
    }
    // A complete file loses nothing.
    let again = d.path().join("again.mcap");
    let o = navrec(&[
        "recover",
        good.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("nothing lost"), "{}", stdout(&o));
    assert_eq!(
        Recording::read(&again).unwrap().frames,
        Recording::read(&good).unwrap().frames
    );
    // Not MCAP at all.
    let o = navrec(&[
        "recover",
        "Cargo.toml",
        "-o",
        d.path().join("x.mcap").to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
}

#[test]
fn a_killed_training_leaves_its_progress_recoverable() {
    let d = tmpdir();
    let kb = d.path().join("kb.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "train",
            "-a",
            "ga-flc",
            "-n",
            "4",
            "--generations",
            "100000",
            "--population",
            "10",
            "--scenarios",
            "3",
            "-q",
            "-o",
            kb.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until a few generations are in the partial file, then kill -9 (no cleanup).
    let partial = loop {
        assert!(child.try_wait().unwrap().is_none(), "training ended early");
        let found = partial_files(d.path());
        if let Some(p) = found.first() {
            let p = d.path().join(p);
            if std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0) > 20_000 {
                break p;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    let fixed = d.path().join("fixed.train.mcap");
    let o = navrec(&[
        "recover",
        partial.to_str().unwrap(),
        "-o",
        fixed.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("iterations were recovered"),
        "{}",
        stdout(&o)
    );
    let raw = navrec::record::read_mcap_messages(&fixed, "training").unwrap();
    let progress = raw
        .messages
        .iter()
        .filter(|m| m.topic == navrec::train::topics::PROGRESS)
        .count();
    assert!(progress >= 1, "no progress recovered");
    // The note counts the iterations the file holds.
    assert!(
        stdout(&o).contains(&format!("{progress} iterations were recovered")),
        "{progress}: {}",
        stdout(&o)
    );
}

/// Messages per topic of a file as the official-format reader reads them.
fn per_topic(path: &Path, kind: &'static str) -> std::collections::BTreeMap<String, usize> {
    let raw = navrec::record::read_mcap_messages(path, kind).expect("a valid file");
    let mut n = std::collections::BTreeMap::new();
    for m in &raw.messages {
        *n.entry(m.topic.clone()).or_insert(0) += 1;
    }
    n
}

/// Where the data-end record of a navrec recording starts: just before its summary section,
/// whose offset the footer gives (the footer record is the 29 bytes before the closing magic).
fn data_end_offset(bytes: &[u8]) -> usize {
    let footer = bytes.len() - 8 - 29;
    assert_eq!(bytes[footer], 0x02, "a footer record");
    let summary_start = u64::from_le_bytes(bytes[footer + 9..footer + 17].try_into().unwrap());
    assert!(summary_start > 0, "a summary");
    let at = summary_start as usize - 13;
    assert_eq!(bytes[at], 0x0f, "a data-end record before the summary");
    at
}

#[test]
fn recover_in_the_library_counts_what_it_kept_per_topic_and_what_it_lost() {
    use navrec::record::recover::{recover, Loss, RecoverError};
    let d = tmpdir();
    let good = d.path().join("good.mcap");
    record(&setup(navrec::control::Approach::Flc, 8, 1000001), &good);
    let bytes = std::fs::read(&good).unwrap();
    let whole = per_topic(&good, "run");
    let decisions = whole[navrec::frame::topics::DECISION];
    assert!(decisions > 3 && whole.len() > 5, "{whole:?}");

    // A whole file: every message of every topic, nothing lost.
    let out = d.path().join("whole.mcap");
    let r = recover(&good, &out).expect("recovered");
    assert_eq!(r.loss, Loss::Nothing);
    assert_eq!(r.kept, whole);
    assert_eq!(r.messages, whole.values().sum::<usize>());
    assert_eq!(r.kept_of(navrec::frame::topics::DECISION), decisions);
    assert_eq!(r.kept_of("/no/such/topic"), 0);
    assert_eq!(per_topic(&out, "run"), whole);

    // Cut just before the data-end record: every message, but the end is missing.
    let at = data_end_offset(&bytes);
    let cut = d.path().join("cut-at-end.mcap");
    std::fs::write(&cut, &bytes[..at]).unwrap();
    let r = recover(&cut, &d.path().join("at-end.mcap")).expect("recovered");
    assert_eq!(r.loss, Loss::NothingBeforeEnd);
    assert_eq!(r.kept, whole);

    // Cut in the summary section (rebuilt): nothing lost.
    let cut = d.path().join("cut-summary.mcap");
    std::fs::write(&cut, &bytes[..at + 13 + (bytes.len() - at) / 2]).unwrap();
    let r = recover(&cut, &d.path().join("summary.mcap")).expect("recovered");
    assert_eq!((r.loss, r.kept), (Loss::Nothing, whole.clone()));

    // Cut in the middle of the data section: the complete chunks before the cut, counted as
    // the output holds them.
    let half = at / 2;
    let cut = d.path().join("cut-half.mcap");
    std::fs::write(&cut, &bytes[..half]).unwrap();
    let out = d.path().join("half.mcap");
    let r = recover(&cut, &out).expect("recovered");
    let Loss::Tail {
        intact_bytes,
        file_bytes,
        error,
    } = &r.loss
    else {
        panic!("a cut file loses its tail: {:?}", r.loss);
    };
    assert_eq!(*file_bytes, half);
    assert!(*intact_bytes > 0 && *intact_bytes <= half, "{intact_bytes}");
    assert!(!error.is_empty());
    let kept = per_topic(&out, "run");
    assert_eq!(r.kept, kept);
    assert_eq!(r.messages, kept.values().sum::<usize>());
    assert!(
        r.kept_of(navrec::frame::topics::DECISION) < decisions,
        "{kept:?}"
    );

    // The input as its own output, under any name, is refused and left as it was.
    let same = d.path().join(".").join("good.mcap");
    assert!(matches!(recover(&good, &same), Err(RecoverError::SameFile)));
    assert!(matches!(recover(&good, &good), Err(RecoverError::SameFile)));
    assert_eq!(std::fs::read(&good).unwrap(), bytes);
    // Another file of the same name elsewhere is not the same file.
    let sub = d.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(sub.join("good.mcap"), b"old").unwrap();
    assert!(recover(&good, &sub.join("good.mcap")).is_ok());
    assert_eq!(per_topic(&sub.join("good.mcap"), "run"), whole);
}

#[test]
fn report_lists_unreadable_recordings_and_counts_a_run_once() {
    let d = tmpdir();
    let a = record_cli(d.path(), "flc", 4, 1000000);
    // A run whose file name needs quoting in CSV (comma and quote), a copy of a run under
    // another name, and a broken file.
    let b = record_cli(d.path(), "default", 4, 1000000);
    let quoted = "default, \"n4\".mcap";
    std::fs::rename(&b, d.path().join(quoted)).unwrap();
    std::fs::copy(&a, d.path().join("zz copy of flc.mcap")).unwrap();
    std::fs::write(d.path().join("broken.mcap"), b"not an mcap file").unwrap();
    let o = navrec(&["report", d.path().to_str().unwrap(), "--json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 2, "{v}");
    let skipped = v["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 2, "{skipped:?}");
    let text = serde_json::to_string(skipped).unwrap();
    assert!(text.contains("not an MCAP file"), "{text}");
    assert!(text.contains("the same run"), "{text}");
    let md = std::fs::read_to_string(d.path().join("report.md")).unwrap();
    assert!(
        md.contains("broken.mcap") && md.contains("left out"),
        "{md}"
    );
    // CSV through the csv crate: the file name with a comma and a quote reads back whole
    // (parsed as CSV, not counted by lines: a skipped file's name holds a comma).
    let mut r = csv::Reader::from_path(d.path().join("runs.csv")).unwrap();
    assert_eq!(&r.headers().unwrap()[0], "file");
    let files: Vec<String> = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            assert_eq!(rec.len(), 14, "{rec:?}");
            rec[0].to_string()
        })
        .collect();
    assert_eq!(files.len(), 2, "{files:?}");
    assert!(files.iter().any(|f| f.ends_with(quoted)), "{files:?}");
    assert!(partial_files(d.path()).is_empty());
}

fn edited(dir: &Path, name: &str, edit: impl Fn(&mut Vec<Frame>)) -> std::path::PathBuf {
    let mut frames = frames_of(&setup(navrec::control::Approach::Flc, 4, 1000000));
    edit(&mut frames);
    let p = dir.join(name);
    write(&p, &frames);
    p
}

#[test]
fn recordings_with_inconsistent_content_are_refused_naming_topic_index_and_field() {
    let d = tmpdir();
    let wrong_number = edited(d.path(), "n.mcap", |f| {
        if let Frame::Config(c) = &mut f[0] {
            c.approach_number = 0;
        }
    });
    let e = Recording::read(&wrong_number).unwrap_err().to_string();
    assert!(
        e.contains("/run/config message 0, field approach_number") && e.contains("n.mcap"),
        "{e}"
    );
    let twice = edited(d.path(), "twice.mcap", |f| {
        let s = f.last().unwrap().clone();
        f.push(s);
    });
    let e = Recording::read(&twice).unwrap_err().to_string();
    assert!(e.contains("2 /run/summary messages"), "{e}");
    let huge = edited(d.path(), "huge.mcap", |f| {
        for x in f.iter_mut() {
            if let Frame::RobotState(s) = x {
                s.turn_rate = 1e300;
                break;
            }
        }
    });
    let e = Recording::read(&huge).unwrap_err().to_string();
    assert!(e.contains("/robot/state message 0, field turn_rate"), "{e}");
    // Approach 7's chosen candidate outside the evaluated ones (the replay would index it).
    let vo = d.path().join("vo.mcap");
    let mut frames = frames_of(&setup(
        navrec::control::Approach::VelocityObstacle,
        4,
        1000000,
    ));
    for x in frames.iter_mut() {
        if let Frame::Decision(dm) = x {
            let v = dm.velocity_obstacle.as_mut().expect("A7 records its trace");
            v.chosen = v.candidates.len();
            break;
        }
    }
    write(&vo, &frames);
    let e = Recording::read(&vo).unwrap_err().to_string();
    assert!(
        e.contains("/planner/decision message 0, field velocity_obstacle.chosen"),
        "{e}"
    );
    // A non-ASCII knowledge-base id reaches diff's brief(): no panic.
    let accented = edited(d.path(), "accented.mcap", |f| {
        if let Frame::Config(c) = &mut f[0] {
            c.kb_id = Some("é".repeat(120));
        }
    });
    let o = navrec(&[
        "diff",
        accented.to_str().unwrap(),
        wrong_number.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    let plain = edited(d.path(), "plain.mcap", |_| {});
    let o = navrec(&["diff", accented.to_str().unwrap(), plain.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn a_seed_that_would_overflow_is_a_clear_error() {
    let d = tmpdir();
    let out = d.path().join("exp");
    let o = navrec(&[
        "experiment",
        "-n",
        "4",
        "--test",
        "2",
        "--seed",
        &u64::MAX.to_string(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("overflows"), "{}", stderr(&o));
}

#[test]
fn ctrl_c_during_a_retraining_experiment_records_nothing_and_leaves_no_temporary_file() {
    let d = tmpdir();
    let out = d.path().join("exp");
    let child = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "experiment",
            "-n",
            "16",
            "--retrain",
            "--test",
            "1",
            "--approaches",
            "ga-anfis",
            "-o",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut child = child;
    // Wait for the training recording to be open, then interrupt.
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "experiment ended early"
        );
        if out.is_dir() && !partial_files(&out).is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted during the training"), "{err}");
    assert!(partial_files(&out).is_empty(), "{:?}", partial_files(&out));
    let runs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".mcap") && !n.ends_with(".train.mcap"))
        .collect();
    assert!(
        runs.is_empty(),
        "runs recorded with a cut-short KB: {runs:?}"
    );
}

/// A write that fails part-way, as on a full disk (here the process's file size
/// limit, so that every write past 4 KiB fails with "File too large"): exit 2 naming the
/// file, and neither the recording nor its temporary file is left.
#[test]
fn a_recording_that_cannot_be_written_to_the_end_leaves_no_temporary_file() {
    let d = tmpdir();
    let out = d.path().join("run.mcap");
    let o = Command::new("sh")
        .args([
            "-c",
            "trap '' XFSZ; ulimit -f 8; exec \"$0\" \"$@\"",
            env!("CARGO_BIN_EXE_navrec"),
            "record",
            "-a",
            "flc",
            "-n",
            "8",
            "-s",
            "1000000",
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(code(&o), 2, "{err}");
    assert!(
        err.contains("File too large") && err.contains("run.mcap"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn golden_bless_replaces_all_goldens_or_none() {
    let d = tmpdir();
    let manifest =
        r#"{"approaches": ["flc", "ga-anfis"], "obstacles": [4, 5], "seeds": [1000000]}"#;
    std::fs::write(d.path().join("manifest.json"), manifest).unwrap();
    let old = d.path().join("flc-n4-s1000000.mcap");
    std::fs::write(&old, b"old golden").unwrap();
    // ga-anfis has no knowledge base for N = 5: the last entry fails after the others were
    // recorded, and nothing may change.
    let o = navrec(&["golden", "bless", "--dir", d.path().to_str().unwrap()]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert_eq!(std::fs::read(&old).unwrap(), b"old golden");
    assert_eq!(
        std::fs::read_to_string(d.path().join("manifest.json")).unwrap(),
        manifest
    );
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // All: with every entry recordable, the old golden,
    // the missing one and the manifest are all replaced, and nothing else is left.
    let manifest = r#"{"approaches": ["flc", "ga-anfis"], "obstacles": [4], "seeds": [1000000]}"#;
    std::fs::write(d.path().join("manifest.json"), manifest).unwrap();
    let o = navrec(&["golden", "bless", "--dir", d.path().to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    Recording::read(&old).expect("the old golden replaced by a recording");
    Recording::read(&d.path().join("ga-anfis-n4-s1000000.mcap")).expect("the new golden");
    let m = json_file(&d.path().join("manifest.json"));
    assert_eq!(m["obstacles"], serde_json::json!([4]));
    let mut names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "flc-n4-s1000000.mcap",
            "ga-anfis-n4-s1000000.mcap",
            "manifest.json"
        ]
    );
}

#[test]
fn a_string_length_claiming_gigabytes_is_an_error_not_an_allocation() {
    // Regression (found by tests/fuzz.rs): the mcap crate reserves a string's claimed length
    // before reading it; a flipped bit in the header's profile length asked for 2 GiB.
    let d = tmpdir();
    let good = record_cli(d.path(), "flc", 4, 1000000);
    let mut bytes = std::fs::read(&good).unwrap();
    // magic (8), opcode (1), record length (8), then the profile's u32 length.
    bytes[8 + 1 + 8 + 3] = 0x7f;
    let bad = d.path().join("bad.mcap");
    std::fs::write(&bad, bytes).unwrap();
    let o = navrec(&["inspect", bad.to_str().unwrap()]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("bad.mcap") && stderr(&o).contains("string longer than itself"),
        "{}",
        stderr(&o)
    );
}

/// Sends SIGINT to a child process.
fn interrupt(child: &std::process::Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Waits (bounded, only to stop a hung test) until `ready` holds, failing if the child ends
/// first.
fn wait_until(child: &mut std::process::Child, what: &str, ready: impl Fn() -> bool) {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(300);
    while !ready() {
        assert!(child.try_wait().unwrap().is_none(), "ended before {what}");
        assert!(
            std::time::Instant::now() < until,
            "timed out waiting for {what}"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Ctrl-C during `golden bless`: exit 130, the staged recordings removed, the
/// goldens and the manifest untouched.
#[test]
fn ctrl_c_during_golden_bless_leaves_goldens_and_no_temporary_file() {
    let d = tmpdir();
    let seeds: Vec<String> = (0..40).map(|s| s.to_string()).collect();
    let manifest = format!(
        r#"{{"approaches": ["flc", "default"], "obstacles": [16], "seeds": [{}]}}"#,
        seeds.join(", ")
    );
    std::fs::write(d.path().join("manifest.json"), &manifest).unwrap();
    let old = d.path().join("flc-n16-s0.mcap");
    std::fs::write(&old, b"old golden").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(["golden", "bless", "--dir", d.path().to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Two staged recordings: the first is complete, so the interrupt falls mid-bless.
    wait_until(&mut child, "two staged goldens", || {
        partial_files(d.path()).len() >= 2
    });
    interrupt(&child);
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        partial_files(d.path()).is_empty(),
        "{:?}",
        partial_files(d.path())
    );
    assert_eq!(std::fs::read(&old).unwrap(), b"old golden");
    assert_eq!(
        std::fs::read_to_string(d.path().join("manifest.json")).unwrap(),
        manifest
    );
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
}

/// Ctrl-C during an experiment's runs: the runs in progress finish, exit 130, no
/// temporary file, every written recording readable, and the report names what is missing.
#[test]
fn ctrl_c_during_the_experiments_runs_keeps_a_partial_report() {
    let d = tmpdir();
    let out = d.path().join("exp");
    let mut child = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "experiment",
            "-n",
            "16",
            "--test",
            "100",
            "--approaches",
            "flc,potential-field,velocity-obstacle",
            "-o",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let runs = |out: &Path| -> Vec<std::path::PathBuf> {
        std::fs::read_dir(out)
            .map(|r| {
                r.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                    .collect()
            })
            .unwrap_or_default()
    };
    wait_until(&mut child, "three recorded runs", || runs(&out).len() >= 3);
    interrupt(&child);
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(partial_files(&out).is_empty(), "{:?}", partial_files(&out));
    let written = runs(&out);
    assert!(
        written.len() >= 3 && written.len() < 300,
        "{}",
        written.len()
    );
    for p in &written {
        Recording::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Partial experiment"), "{md}");
    let report = json_file(&out.join("report.json"));
    assert_eq!(
        report["missing"].as_array().unwrap().len(),
        300 - written.len(),
        "{}",
        report["missing"]
    );
}

/// A second Ctrl-C: the first one inside a training asks it to finish the
/// current generation (seen on stderr), the second quits at once with 130 and removes the
/// temporary files.
#[test]
fn a_second_ctrl_c_quits_at_once_without_temporary_files() {
    use std::io::BufRead;
    let d = tmpdir();
    let kb = d.path().join("kb.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "train",
            "-a",
            "ga-anfis",
            "-n",
            "16",
            "--generations",
            "100000",
            "--scenarios",
            "20",
            "-q",
            "-o",
            kb.to_str().unwrap(),
        ])
        .current_dir(d.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A generation recorded (the training recording grows by one chunk per generation), so
    // the training's Ctrl-C scope is open; a generation takes seconds, time for a second one.
    let size = || -> u64 {
        partial_files(d.path())
            .iter()
            .filter_map(|n| std::fs::metadata(d.path().join(n)).ok())
            .map(|m| m.len())
            .sum()
    };
    wait_until(&mut child, "the training recording", || size() > 0);
    let first = size();
    wait_until(&mut child, "a recorded generation", || size() > first);
    interrupt(&child);
    // The first Ctrl-C's message, read as it arrives.
    let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        assert!(
            err.read_line(&mut line).unwrap() > 0,
            "stderr closed: {seen}"
        );
        seen += &line;
        if line.contains("Ctrl-C again to quit at once") {
            break;
        }
    }
    interrupt(&child);
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{seen}");
    assert!(
        partial_files(d.path()).is_empty(),
        "{:?}",
        partial_files(d.path())
    );
    assert!(
        !kb.exists(),
        "a knowledge base written after the second Ctrl-C"
    );
}
