//! The regression gate: every run of `recordings/golden/manifest.json` is recorded again
//! (CPU time off) and diffed against its golden by decoded messages, with --fail-on-change
//! semantics. Bless intended changes with `navrec golden bless` (docs/GOLDEN.md).

use crate::common;

use std::path::{Path, PathBuf};

use common::*;
use navrec::control::{Approach, Controller};
use serde_json::Value;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/golden")
}

/// (approach, N, seed) of every golden run.
fn manifest() -> Vec<(String, u64, u64)> {
    let text = std::fs::read_to_string(golden_dir().join("manifest.json")).expect("manifest");
    let m: Value = serde_json::from_str(&text).expect("manifest JSON");
    let list = |k: &str| m[k].as_array().expect(k).clone();
    let mut out = Vec::new();
    for a in list("approaches") {
        for n in list("obstacles") {
            for s in list("seeds") {
                out.push((
                    a.as_str().unwrap().to_string(),
                    n.as_u64().unwrap(),
                    s.as_u64().unwrap(),
                ));
            }
        }
    }
    for x in m["extra"].as_array().cloned().unwrap_or_default() {
        out.push((
            x["approach"].as_str().unwrap().to_string(),
            x["obstacles"].as_u64().unwrap(),
            x["seed"].as_u64().unwrap(),
        ));
    }
    out
}

fn golden(a: &str, n: u64, s: u64) -> PathBuf {
    golden_dir().join(format!("{a}-n{n}-s{s}.mcap"))
}

#[test]
fn every_golden_run_records_the_same_again() {
    let runs = manifest();
    assert!(runs.len() >= 12, "the golden set shrank to {}", runs.len());
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (a, n, s) in &runs {
        let fresh = dir.path().join(format!("{a}-n{n}-s{s}.mcap"));
        let o = navrec(&[
            "record",
            "-a",
            a,
            "-n",
            &n.to_string(),
            "-s",
            &s.to_string(),
            "--no-cpu-time",
            "-o",
            &fresh.to_string_lossy(),
        ]);
        assert_eq!(code(&o), 0, "record {a} {n} {s}: {}", stderr(&o));
        let g = golden(a, *n, *s);
        let o = navrec(&[
            "diff",
            &g.to_string_lossy(),
            &fresh.to_string_lossy(),
            "--fail-on-change",
        ]);
        if code(&o) != 0 {
            failures.push(format!(
                "{a} N={n} seed={s} (exit {}):\n{}{}",
                code(&o),
                stdout(&o),
                stderr(&o)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} golden runs changed; if intended, run `navrec golden bless`:\n{}",
        failures.len(),
        runs.len(),
        failures.join("\n")
    );
}

#[test]
fn golden_check_command_passes() {
    let o = navrec(&["golden", "check"]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains(" 0 changed"), "{}", stdout(&o));
}

/// A deliberately changed parameter must make the gate fail. A behaviour change with the
/// recorded configuration unchanged (here: the potential field's repulsive gain, changed in
/// the controller only, as a code change would) gives exit 1 and names the step; a changed
/// model parameter is a different scenario and is refused (exit 2).
#[test]
fn a_changed_parameter_makes_the_golden_diff_fail() {
    let runs = manifest();
    // The first potential-field golden that meets a critical obstacle.
    let (a, n, s) = runs
        .iter()
        .filter(|(a, _, _)| a == "potential-field")
        .find(|(a, n, s)| {
            navrec::record::Recording::read(&golden(a, *n, *s))
                .unwrap()
                .decisions
                .iter()
                .any(|d| d.critical.is_some())
        })
        .expect("a potential-field golden with a critical obstacle");
    let dir = tempfile::tempdir().unwrap();
    let g = golden(a, *n, *s);

    // Unchanged: passes (guards against a test that cannot pass).
    let base = setup(Approach::PotentialField, *n as usize, *s);
    let same = dir.path().join("same.mcap");
    record(&base, &same);
    let (c, _, err) = diff_json(&g, &same, &["--fail-on-change"]);
    assert_eq!(c, 0, "{err}");

    // The controller's gain changed, the recorded config not.
    let mut changed = base.clone();
    match &mut changed.controller {
        Controller::PotentialField(pf) => pf.xi_rep *= 3.0,
        other => panic!("unexpected controller {other:?}"),
    }
    let path = dir.path().join("changed.mcap");
    record(&changed, &path);
    let (c, v, err) = diff_json(&g, &path, &["--fail-on-change"]);
    assert_eq!(c, 1, "{err}");
    let v = v.unwrap();
    let first = &v["first_divergence"];
    let fields: Vec<&str> = first["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["field"].as_str().unwrap())
        .collect();
    assert!(fields.contains(&"potential"), "{fields:?}");
    // The first divergence is the first step with a critical obstacle in the golden.
    let golden_rec = navrec::record::Recording::read(&g).unwrap();
    let expected = golden_rec
        .decisions
        .iter()
        .find(|d| d.critical.is_some())
        .map(|d| d.step)
        .unwrap();
    assert_eq!(first["step"], expected);

    // A changed model parameter: refused as a different scenario.
    let mut model_changed = base.clone();
    model_changed.model.pf_xi_rep *= 3.0;
    let path = dir.path().join("model.mcap");
    record(&model_changed, &path);
    let (c, _, err) = diff_json(&g, &path, &["--fail-on-change"]);
    assert_eq!(c, 2);
    assert!(err.contains("model.pf_xi_rep"), "{err}");
}

/// `golden list`, `bless`, `bless -a` and `check` on a scratch golden directory
/// (not only the real set's passing check and a failing bless): list names the grid
/// and the extra runs, bless writes exactly what `record --no-cpu-time` writes and rewrites
/// the manifest, check passes on them and exits 1 naming the golden whose recorded value
/// changed, and `bless -a` adds an approach without touching the others.
#[test]
fn golden_list_bless_and_check_on_a_scratch_set() {
    let d = tmpdir();
    let dir = d.path().join("golden");
    std::fs::create_dir(&dir).unwrap();
    let ds = dir.to_str().unwrap();
    std::fs::write(
        dir.join("manifest.json"),
        r#"{"approaches": ["flc", "ga-anfis"], "obstacles": [4], "seeds": [1000000],
            "extra": [{"approach": "default", "obstacles": 4, "seed": 7, "note": "kept"}]}"#,
    )
    .unwrap();
    let names = [
        "flc-n4-s1000000.mcap",
        "ga-anfis-n4-s1000000.mcap",
        "default-n4-s7.mcap",
    ];

    let o = navrec(&["golden", "list", "--dir", ds]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let listed: Vec<String> = stdout(&o).lines().map(String::from).collect();
    let expected: Vec<String> = names
        .iter()
        .map(|n| dir.join(n).to_string_lossy().into_owned())
        .collect();
    assert_eq!(listed, expected);

    let o = navrec(&["golden", "bless", "--dir", ds]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let reference = d.path().join("reference");
    std::fs::create_dir(&reference).unwrap();
    for (name, (a, n, s)) in names.iter().zip([
        ("flc", 4, 1000000),
        ("ga-anfis", 4, 1000000),
        ("default", 4, 7),
    ]) {
        assert!(
            stdout(&o).contains(&format!("blessed  {name}")),
            "{}",
            stdout(&o)
        );
        let fresh = record_cli(&reference, a, n, s);
        assert_eq!(
            std::fs::read(dir.join(name)).unwrap(),
            std::fs::read(fresh).unwrap(),
            "{name}"
        );
    }
    // The manifest is rewritten as the same manifest.
    let m = json_file(&dir.join("manifest.json"));
    assert_eq!(m["approaches"], serde_json::json!(["flc", "ga-anfis"]));
    assert_eq!(m["extra"][0]["seed"], 7);

    let o = navrec(&["golden", "check", "--dir", ds]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("3 same, 0 changed"), "{}", stdout(&o));

    // One recorded value of one golden changed (a deviation in its last decision, by far
    // more than the tolerance): check exits 1 and names that golden only.
    let flc = dir.join(names[0]);
    let mut frames = navrec::record::Recording::read(&flc).unwrap().frames;
    let last = frames
        .iter_mut()
        .rev()
        .find_map(|f| match f {
            navrec::frame::Frame::Decision(d) => Some(d),
            _ => None,
        })
        .expect("a decision");
    last.final_deviation_deg += 0.5;
    write(&flc, &frames);
    let o = navrec(&["golden", "check", "--dir", ds]);
    assert_eq!(code(&o), 1, "{}{}", stdout(&o), stderr(&o));
    let out = stdout(&o);
    assert!(out.contains(&format!("CHANGED  {}", names[0])), "{out}");
    assert!(out.contains(&format!("same     {}", names[1])), "{out}");
    assert!(out.contains("2 same, 1 changed"), "{out}");

    // `bless -a` adds an approach and blesses only its runs: the changed golden stays.
    let o = navrec(&["golden", "bless", "--dir", ds, "-a", "potential-field"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        stdout(&o).lines().collect::<Vec<_>>(),
        ["blessed  potential-field-n4-s1000000.mcap"]
    );
    let m = json_file(&dir.join("manifest.json"));
    assert_eq!(
        m["approaches"],
        serde_json::json!(["flc", "ga-anfis", "potential-field"])
    );
    let o = navrec(&["golden", "check", "--dir", ds]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    assert!(stdout(&o).contains("3 same, 1 changed"), "{}", stdout(&o));
}
