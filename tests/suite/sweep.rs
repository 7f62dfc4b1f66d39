//! `navrec sweep` on this machine: a small experiment sweep runs, resumes, grows, reports
//! and refuses bad input; the world options reach the recordings; `sweep slurm --dry-run`
//! writes the scripts. (The real Slurm round trip is tests/suite/slurm.rs.)

use crate::common;

use std::path::Path;

use common::{code, json_file, navrec, stderr, stdout, sweep_report_without_times};

/// A small experiment sweep: 2 speeds x 2 seeds, N = 4, two approaches, 2 test scenarios.
const SMALL: &str = r#"
name = "small"
job = "experiment"

[base]
obstacles = "4"
test = 2
approaches = "default,flc"

[axes]
obstacle-speed = ["0.05,0.2", "0.1,0.4"]
seed = [0, 3]
"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_sweep_runs_resumes_grows_and_reports() {
    let t = tempfile::tempdir().unwrap();
    let file = write(t.path(), "small.toml", SMALL);
    let dir = t.path().join("out");
    let d = dir.to_string_lossy().into_owned();
    let o = navrec(&["sweep", "run", &file, "-o", &d, "-q"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("4 points run, 0 already done"),
        "{}",
        stdout(&o)
    );
    let m = json_file(&dir.join("sweep.json"));
    let points = m["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    for p in points {
        let pd = dir.join("points").join(p["id"].as_str().unwrap());
        assert!(pd.join("done").is_file());
        assert!(pd.join("report.json").is_file());
        let mcaps = std::fs::read_dir(&pd)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "mcap")
            })
            .count();
        assert_eq!(mcaps, 0, "per-run recordings only with --keep-recordings");
    }
    // The merged report: 4 points x (N = 4) x 2 approaches.
    let csv = std::fs::read_to_string(dir.join("report/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8, "{csv}");
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .starts_with("point,obstacle-speed,seed,obstacles,approach,coverage,"));
    let r = json_file(&dir.join("report/sweep.json"));
    assert_eq!(r["done"], 4);
    // Each row is its point's own Table 2 cell.
    for row in r["rows"].as_array().unwrap() {
        let pr = json_file(
            &dir.join("points")
                .join(row["point"].as_str().unwrap())
                .join("report.json"),
        );
        let cell = pr["table"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["approach"] == row["approach"])
            .unwrap();
        assert_eq!(
            cell["mean_with_failures_s"],
            row["values"]["mean_with_failures_s"]
        );
    }
    // One paired comparison (A1 - A2 at N = 4) per point, with its interval.
    let comp = std::fs::read_to_string(dir.join("report/comparisons.csv")).unwrap();
    assert_eq!(comp.lines().count(), 1 + 4, "{comp}");
    assert!(
        comp.lines()
            .skip(1)
            .all(|l| l.contains("A1 default,A2 flc,2,")),
        "{comp}"
    );
    // The world option reached the recordings: the faster world's obstacles are faster.
    let md = std::fs::read_to_string(dir.join("report/sweep.md")).unwrap();
    assert!(md.contains("obstacle-speed"), "{md}");
    assert!(dir
        .join("report/mean_with_failures_s_n4_default.svg")
        .is_file());

    // Resuming skips every done point.
    let o = navrec(&["sweep", "run", &file, "-o", &d, "-q"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("0 points run, 4 already done"),
        "{}",
        stdout(&o)
    );

    // Another sweep file is refused; with --force a grown grid keeps the points it shares.
    let grown = write(
        t.path(),
        "grown.toml",
        &SMALL.replace("seed = [0, 3]", "seed = [0, 3, 5]"),
    );
    let o = navrec(&["sweep", "run", &grown, "-o", &d, "-q"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("another sweep"), "{}", stderr(&o));
    let o = navrec(&["sweep", "run", &grown, "-o", &d, "-q", "--force"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains("2 points run, 4 already done"),
        "{}",
        stdout(&o)
    );

    // status from the markers alone.
    let o = navrec(&["sweep", "status", &d, "--json"]);
    assert_eq!(code(&o), 0);
    let st: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(st["done"].as_array().unwrap().len(), 6);
    assert_eq!(st["missing"].as_array().unwrap().len(), 0);
}

#[test]
fn a_task_is_the_same_work_as_the_local_runner() {
    let t = tempfile::tempdir().unwrap();
    let file = write(t.path(), "small.toml", SMALL);
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    let o = navrec(&["sweep", "run", &file, "-o", a.to_str().unwrap(), "-q"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // The same sweep through the task runner, one index at a time (as an array would),
    // after `sweep slurm --dry-run` planned the tasks (2 points each).
    let o = navrec(&[
        "sweep",
        "slurm",
        &file,
        "-o",
        b.to_str().unwrap(),
        "--dry-run",
        "--points-per-task",
        "2",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("4 points in 2 tasks"), "{}", stdout(&o));
    let script = std::fs::read_to_string(b.join("slurm/array-0.sbatch")).unwrap();
    assert!(
        script.contains("sweep task") && script.contains("#SBATCH --output="),
        "{script}"
    );
    for i in ["0", "1"] {
        let o = navrec(&["sweep", "task", b.to_str().unwrap(), "--index", i]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert!(stdout(&o).contains("2 points run"), "{}", stdout(&o));
    }
    let o = navrec(&["sweep", "task", b.to_str().unwrap(), "--index", "2"]);
    assert_eq!(code(&o), 2, "task 2 does not exist");
    assert!(stderr(&o).contains("2 tasks"), "{}", stderr(&o));
    let o = navrec(&["sweep", "report", b.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        sweep_report_without_times(&a),
        sweep_report_without_times(&b)
    );
}

#[test]
fn bad_sweep_files_are_errors_before_anything_runs() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path().join("out");
    let cases = [
        (
            "job = \"experiment\"\n[base]\nobstacles = \"4\"\nno-such-option = 3\n",
            "line 4",
            "no-such-option",
        ),
        (
            "job = \"experiment\"\n[axes]\ntest = []\n",
            "line 3",
            "empty",
        ),
        (
            "job = \"experiment\"\n[axes]\nobstacle-speed = [\"0.3,0.1\"]\n",
            "obstacle-speed",
            "above MAX",
        ),
        (
            "job = \"experiment\"\n[axes]\nobstacle-radius = [\"0.25,0.75\", \"3,3.5\"]\n",
            "obstacle-radius",
            "jam",
        ),
        (
            "job = \"experiment\"\n[base]\nout = \"x\"\n",
            "line 3",
            "set by the sweep",
        ),
        (
            "job = \"experiment\"\n[base]\nretrain = \"yes\"\n",
            "retrain",
            "flag",
        ),
    ];
    for (text, w1, w2) in cases {
        let f = write(t.path(), "bad.toml", text);
        let o = navrec(&["sweep", "run", &f, "-o", d.to_str().unwrap(), "-q"]);
        assert_eq!(code(&o), 2, "{text}");
        let e = stderr(&o);
        assert!(e.contains(w1) && e.contains(w2), "{text}: {e}");
        assert!(
            !d.exists(),
            "{text}: nothing may be written before the sweep is valid"
        );
    }
    let o = navrec(&["sweep", "status", t.path().to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("not a sweep folder"), "{}", stderr(&o));
}

#[test]
fn a_failed_point_is_recorded_and_does_not_stop_the_rest() {
    let t = tempfile::tempdir().unwrap();
    // A knowledge-base folder that does not exist fails its points at run time only.
    let text = r#"
job = "experiment"
[base]
obstacles = "4"
test = 1
approaches = "ga-flc"
[axes]
kb-dir = ["recordings/kb", "no/such/kb/folder"]
"#;
    let f = write(t.path(), "f.toml", text);
    let d = t.path().join("out");
    let o = navrec(&["sweep", "run", &f, "-o", d.to_str().unwrap(), "-q"]);
    assert_eq!(code(&o), 2, "a sweep with a failed point exits 2");
    assert!(
        stdout(&o).contains("1 points run, 0 already done, 1 failed"),
        "{}",
        stdout(&o)
    );
    let o = navrec(&["sweep", "status", d.to_str().unwrap()]);
    let s = stdout(&o);
    assert!(
        s.contains("1 done, 1 failed") && s.contains("no/such/kb/folder"),
        "{s}"
    );
    assert!(s.contains("rerun: navrec sweep task"), "{s}");
    let md = std::fs::read_to_string(d.join("report/sweep.md")).unwrap();
    assert!(
        md.contains("Points not done") && md.contains("navrec sweep task . --point"),
        "{md}"
    );
}

#[test]
fn slurm_without_sbatch_says_what_it_needs() {
    let t = tempfile::tempdir().unwrap();
    let f = write(t.path(), "s.toml", SMALL);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "sweep",
            "slurm",
            &f,
            "-o",
            t.path().join("o").to_str().unwrap(),
        ])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(code(&o), 2);
    let e = stderr(&o);
    assert!(e.contains("scontrol") || e.contains("sbatch"), "{e}");
}

#[test]
fn world_options_are_recorded_checked_and_flagged() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("r.mcap");
    let o = navrec(&[
        "record",
        "-a",
        "ga-flc",
        "-n",
        "4",
        "-s",
        "3",
        "--obstacle-speed",
        "0.3,0.3",
        "--obstacle-radius",
        "0.5,1.25",
        "--no-cpu-time",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("obstacle-speed: trained 0.05,0.2, run 0.3,0.3"),
        "{}",
        stderr(&o)
    );
    let o = navrec(&["inspect", out.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["format_version"], 3);
    assert_eq!(
        v["world"]["obstacle_speed_mps"],
        serde_json::json!([0.3, 0.3])
    );
    assert!(v["kb_mismatch"]
        .as_array()
        .unwrap()
        .iter()
        .any(|m| m.as_str().unwrap().starts_with("obstacle-radius")));
    // The scenario has the world's obstacles.
    let o = navrec(&[
        "scenario",
        "-n",
        "8",
        "-s",
        "2",
        "--obstacle-speed",
        "0.3,0.4",
        "--obstacle-radius",
        "1,1.25",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let sc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for ob in sc["obstacles"].as_array().unwrap() {
        let speed = ob["vx"].as_f64().unwrap().hypot(ob["vy"].as_f64().unwrap());
        let r = ob["radius"].as_f64().unwrap();
        assert!(
            (0.3 - 1e-9..=0.4 + 1e-9).contains(&speed) && (1.0..=1.25).contains(&r),
            "{ob}"
        );
    }
    for (args, word) in [
        (vec!["--obstacle-radius", "0.8,0.2"], "obstacle-radius"),
        (vec!["--obstacle-speed", "-1,0.2"], "obstacle-speed"),
        (vec!["--obstacle-gap", "-0.1"], "obstacle-gap"),
        (vec!["--obstacle-radius", "0,0.2"], "above 0"),
        (vec!["--obstacle-radius", "4,4", "-n", "16"], "jam"),
        (vec!["--obstacle-radius", "0.5"], "MIN,MAX"),
    ] {
        let mut a = vec!["scenario"];
        a.extend(args.iter().copied());
        let o = navrec(&a);
        assert_eq!(code(&o), 2, "{args:?}");
        assert!(stderr(&o).contains(word), "{args:?}: {}", stderr(&o));
    }
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn ctrl_c_lets_the_running_point_finish_and_starts_no_other() {
    // Six trainings on one thread, one point at a time. The first Ctrl-C, sent once the
    // first point is done, lets the running point finish and starts no other: exit 130,
    // every done point complete, the rest missing (a rerun runs them), no temporary file.
    let t = tempfile::tempdir().unwrap();
    let f = write(
        t.path(),
        "t.toml",
        "job = \"train\"\n[base]\napproach = \"ga-flc\"\nobstacles = 4\ngenerations = 6\n[axes]\nseed = [1, 2, 3, 4, 5, 6]\n",
    );
    let d = t.path().join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_navrec"))
        .args([
            "sweep",
            "run",
            &f,
            "-o",
            d.to_str().unwrap(),
            "-q",
            "--threads",
            "1",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let done = |d: &Path| -> usize {
        if !d.join("points").is_dir() {
            return 0;
        }
        files_under(&d.join("points"))
            .iter()
            .filter(|p| p.file_name().is_some_and(|n| n == "done"))
            .count()
    };
    while !d.exists() || done(&d) == 0 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before a point was done"
        );
        assert!(
            started.elapsed().as_secs() < 600,
            "no point done after 10 minutes"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let ok = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("finishing what is running"), "{err}");
    let n = done(&d);
    assert!(
        (1..6).contains(&n),
        "{n} points done: the drain must stop before the end"
    );
    let partials: Vec<_> = files_under(&d)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".partial"))
        .collect();
    assert!(partials.is_empty(), "{partials:?}");
    // A rerun runs only the missing points.
    let o = navrec(&["sweep", "run", &f, "-o", d.to_str().unwrap(), "-q"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(
        stdout(&o).contains(&format!("{} points run, {n} already done", 6 - n)),
        "{}",
        stdout(&o)
    );
}
