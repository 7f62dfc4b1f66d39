//! `navrec train` and knowledge-base loading through the binary: tiny training runs write a
//! readable training recording and a knowledge base that `navrec record --kb` uses; bad
//! knowledge bases, zero budgets and unwritable outputs give a clear error and exit 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use navrec::record::{read_mcap_messages, Recording};
use navrec::train::{TrainProgressMsg, TrainResultMsg};

fn navrec(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run navrec")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Trains tiny ga-flc, nn-flc and ga-anfis knowledge bases once per test binary.
fn tiny(dir: &Path, approach: &str, extra: &[&str]) -> PathBuf {
    let kb = dir.join(format!("{approach}.json"));
    let mut args = vec![
        "train",
        "--approach",
        approach,
        "-n",
        "12",
        "--scenarios",
        "3",
        "-q",
        "-o",
        kb.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = navrec(&args, dir);
    assert!(o.status.success(), "train {approach}: {}", stderr(&o));
    kb
}

fn progress_and_result(rec: &Path) -> (Vec<TrainProgressMsg>, TrainResultMsg, usize) {
    let raw = read_mcap_messages(rec, "training").expect("readable training recording");
    let progress: Vec<TrainProgressMsg> = raw
        .messages
        .iter()
        .filter(|m| m.topic == "/train/progress")
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect();
    let results: Vec<TrainResultMsg> = raw
        .messages
        .iter()
        .filter(|m| m.topic == "/train/result")
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect();
    assert_eq!(results.len(), 1);
    assert_eq!(
        raw.messages
            .iter()
            .filter(|m| m.topic == "/train/config")
            .count(),
        1
    );
    (progress, results[0].clone(), raw.attachments.len())
}

#[test]
fn tiny_ga_flc_run_records_every_generation_and_drives_record() {
    let dir = tempfile::tempdir().unwrap();
    let kb = tiny(
        dir.path(),
        "ga-flc",
        &["--generations", "3", "--population", "6"],
    );
    let rec = dir.path().join("ga-flc.train.mcap");
    let (progress, result, attachments) = progress_and_result(&rec);
    assert_eq!(progress.len(), 3);
    assert_eq!(
        progress.iter().map(|p| p.iteration).collect::<Vec<_>>(),
        [1, 2, 3]
    );
    assert!(progress
        .windows(2)
        .all(|w| w[1].best_ever_fitness <= w[0].best_ever_fitness));
    assert_eq!(attachments, 1);
    assert!(!result.summary.interrupted);
    let bytes = std::fs::read(&kb).unwrap();
    assert_eq!(result.kb_digest, navrec::train::kb::digest(&bytes));

    let out = dir.path().join("run.mcap");
    let o = navrec(
        &[
            "record",
            "--approach",
            "ga-flc",
            "-n",
            "12",
            "--kb",
            kb.to_str().unwrap(),
            "--no-cpu-time",
            "-o",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r = Recording::read(&out).unwrap();
    assert_eq!(r.config.kb_id.as_deref(), Some(result.kb_id.as_str()));
    assert_eq!(r.config.kb_digest, Some(result.kb_digest));
}

#[test]
fn tiny_anfis_and_bp_runs_write_usable_knowledge_bases() {
    let dir = tempfile::tempdir().unwrap();
    let anfis = tiny(
        dir.path(),
        "ga-anfis",
        &["--generations", "2", "--population", "4"],
    );
    let (progress, _, _) = progress_and_result(&dir.path().join("ga-anfis.train.mcap"));
    assert_eq!(progress.len(), 2);
    let bp = tiny(dir.path(), "nn-flc", &["--epochs", "2"]);
    let (progress, result, _) = progress_and_result(&dir.path().join("nn-flc.train.mcap"));
    assert_eq!(progress.len(), 2);
    assert!(result.summary.best_iteration >= 1 && result.summary.best_iteration <= 2);

    // The ANFIS recording traces each fired rule's normalised strength and consequents.
    let out = dir.path().join("anfis.mcap");
    let mut found = false;
    for seed in 1..6 {
        let o = navrec(
            &[
                "record",
                "-a",
                "a5",
                "-n",
                "16",
                "-s",
                &seed.to_string(),
                "--kb",
                anfis.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let r = Recording::read(&out).unwrap();
        for d in r.decisions.iter().filter(|d| !d.fired_rules.is_empty()) {
            found = true;
            let s: f64 = d.fired_rules.iter().map(|f| f.normalized.unwrap()).sum();
            assert!((s - 1.0).abs() < 1e-9);
            assert!(d.fired_rules.iter().all(|f| f.consequent_values.is_some()));
        }
    }
    assert!(found, "no ANFIS decision in five N = 16 scenarios");
    let o = navrec(
        &[
            "record",
            "-a",
            "nn-flc",
            "-n",
            "4",
            "--kb",
            bp.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

fn bad_kb(dir: &Path, name: &str, text: &str, approach: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let o = navrec(
        &[
            "record",
            "-a",
            approach,
            "--kb",
            p.to_str().unwrap(),
            "-o",
            dir.join("x.mcap").to_str().unwrap(),
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    assert!(!dir.join("x.mcap").exists());
    stderr(&o)
}

#[test]
fn bad_knowledge_bases_are_refused_with_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let kb = tiny(
        dir.path(),
        "ga-flc",
        &["--generations", "1", "--population", "2"],
    );
    let good = std::fs::read_to_string(&kb).unwrap();
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let with = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut x = v.clone();
        f(&mut x);
        serde_json::to_string(&x).unwrap()
    };
    let d = dir.path();
    let e = bad_kb(d, "garbage.json", "{ not json", "ga-flc");
    assert!(e.contains("not a valid knowledge-base JSON file"), "{e}");
    let e = bad_kb(
        d,
        "nan.json",
        &good.replace(
            "\"distance_width_m\": ",
            "\"distance_width_m\": NaN, \"x\": ",
        ),
        "ga-flc",
    );
    assert!(e.contains("not a valid knowledge-base JSON file"), "{e}");
    let e = bad_kb(
        d,
        "version.json",
        &with(&|x| x["version"] = 7.into()),
        "ga-flc",
    );
    assert!(e.contains("version 7 is not supported"), "{e}");
    let e = bad_kb(d, "approach.json", &good, "nn-flc");
    assert!(e.contains("for approach 'ga-flc', not nn-flc"), "{e}");
    let e = bad_kb(d, "anfis.json", &good, "ga-anfis");
    assert!(e.contains("for approach 'ga-flc', not ga-anfis"), "{e}");
    let e = bad_kb(
        d,
        "range.json",
        &with(&|x| x["memberships"]["distance_width_m"] = 5.0.into()),
        "ga-flc",
    );
    assert!(
        e.contains("memberships.distance_width_m = 5 is outside its range"),
        "{e}"
    );
    let e = bad_kb(
        d,
        "huge.json",
        &good.replace(
            "\"angle_width_deg\": ",
            "\"angle_width_deg\": 1e999, \"y\": ",
        ),
        "ga-flc",
    );
    assert!(e.contains("not a valid knowledge-base JSON file"), "{e}");
    let e = bad_kb(
        d,
        "genome.json",
        &with(&|x| x["memberships"]["angle_width_deg"] = 20.0.into()),
        "ga-flc",
    );
    assert!(e.contains("genome does not decode"), "{e}");
    let e = bad_kb(
        d,
        "format.json",
        &with(&|x| x["format"] = "something".into()),
        "ga-flc",
    );
    assert!(e.contains("not a navrec knowledge base"), "{e}");
    let e = bad_kb(d, "missing.json", "", "ga-flc");
    assert!(e.contains("not a valid knowledge-base JSON file"), "{e}");
    let o = navrec(
        &["record", "-a", "ga-flc", "--kb", "/nonexistent/kb.json"],
        d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read knowledge base"));
}

#[test]
fn zero_budgets_and_unwritable_outputs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, msg) in [
        (
            vec!["train", "-a", "ga-flc", "--generations", "0"],
            "generations must be at least 1",
        ),
        (
            vec!["train", "-a", "ga-anfis", "--population", "0"],
            "population must be at least 1",
        ),
        (
            vec!["train", "-a", "nn-flc", "--epochs", "0"],
            "epochs must be at least 1",
        ),
        (
            vec!["train", "-a", "nn-flc", "--scenarios", "0"],
            "training scenarios must be at least 1",
        ),
        (
            vec!["train", "-a", "ga-flc", "--scenarios", "10001"],
            "between 1 and 10000",
        ),
        (
            vec!["train", "-a", "nn-flc", "--init", "manual"],
            "only for the GA approaches",
        ),
        (vec!["train", "-a", "ga-anfis", "--budget", "0"], "--budget"),
        (
            vec!["train", "-a", "ga-flc", "--mutation-prob", "1.5"],
            "must be a probability",
        ),
        (
            vec!["train", "-a", "nn-flc", "--generations", "3"],
            "--generations is only for",
        ),
        (vec!["train", "-a", "flc"], "is not trained"),
        (
            vec!["train", "-a", "ga-flc", "-o", "/nonexistent/dir/kb.json"],
            "cannot create training recording",
        ),
    ] {
        let o = navrec(&args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(msg), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "nothing written");
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_the_best_knowledge_base_and_a_readable_recording() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let kb = d.join("kb.json");
    let child = Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "train",
            "-a",
            "ga-flc",
            "-n",
            "16",
            "--generations",
            "100000",
            "--population",
            "20",
            "--scenarios",
            "5",
            "-q",
            "-o",
            kb.to_str().unwrap(),
        ])
        .current_dir(d)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The partial recording appears before the training starts; give the run a moment to
    // get into its generations. (No wall-clock limit: a training that ends early is caught
    // by try_wait.)
    let mut child = child;
    while !std::fs::read_dir(d).unwrap().any(|e| {
        e.unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".partial")
    }) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "training ended before it started"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // Into its generations: the recording grows by one chunk per generation (watched,
    // not a fixed sleep, which races); a few generations, so that "best" has a choice.
    let size = || -> u64 {
        std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
            .filter_map(|e| e.metadata().ok())
            .map(|m| m.len())
            .sum()
    };
    let until = std::time::Instant::now() + std::time::Duration::from_secs(300);
    let mut last = size();
    for _ in 0..5 {
        while size() <= last {
            assert!(child.try_wait().unwrap().is_none(), "training ended early");
            assert!(std::time::Instant::now() < until, "no generation recorded");
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        last = size();
    }
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (progress, result, _) = progress_and_result(&d.join("kb.train.mcap"));
    let s = &result.summary;
    assert!(s.interrupted);
    assert!(!progress.is_empty());
    assert_eq!(s.iterations_run, progress.len());
    // The kept knowledge base is the best one found, checked, not assumed: its
    // generation has the lowest best fitness of all, the first to reach it, and the file holds
    // that generation's best memberships and fitness.
    let lowest = progress
        .iter()
        .map(|p| p.best_fitness)
        .fold(f64::INFINITY, f64::min);
    let first_lowest = progress
        .iter()
        .position(|p| p.best_fitness == lowest)
        .unwrap();
    assert_eq!(s.best_iteration, progress[first_lowest].iteration, "{s:?}");
    assert_eq!(s.objective, lowest);
    assert_eq!(progress.last().unwrap().best_ever_fitness, lowest);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&kb).unwrap()).unwrap();
    assert_eq!(
        file["memberships"],
        serde_json::to_value(progress[first_lowest].memberships).unwrap()
    );
    navrec::train::kb::load(&kb, navrec::control::Approach::GaFlc).expect("usable KB");
}

#[test]
fn the_shipped_knowledge_bases_are_in_the_binary_wherever_it_runs() {
    // From a folder with no recordings/ in it: the run uses the shipped knowledge base, the
    // bytes of recordings/kb/ga-flc-n4.json.
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run.mcap");
    let o = navrec(
        &[
            "record",
            "-a",
            "ga-flc",
            "-n",
            "4",
            "-s",
            "1",
            "-o",
            out.to_str().unwrap(),
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let r = navrec::record::Recording::read(&out).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/kb/ga-flc-n4.json");
    let digest = navrec::train::kb::digest(&std::fs::read(shipped).unwrap());
    assert_eq!(r.config.kb_digest, Some(digest));
    // Every file of recordings/kb/ is compiled in, byte for byte.
    for s in navrec::train::kb::shipped::all() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        assert_eq!(
            std::fs::read(root.join(s.json_path())).unwrap(),
            s.json,
            "{}",
            s.name
        );
        assert_eq!(
            std::fs::read(root.join(s.training_path())).unwrap(),
            s.training,
            "{}",
            s.name
        );
    }
    let in_tree = |f: &str| {
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(f))
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "json")
            })
            .count()
    };
    assert_eq!(
        navrec::train::kb::shipped::all().count(),
        in_tree("recordings/kb") + in_tree("recordings/kb/travel-time"),
        "a knowledge base in recordings/kb/ that is not compiled in"
    );
    // N = 5 has none: the error says so and what to do.
    let o = navrec(
        &[
            "record", "-a", "ga-flc", "-n", "5", "-s", "1", "-o", "x.mcap",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no knowledge base for ga-flc with N = 5 is shipped"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("--kb FILE"), "{}", stderr(&o));
}
