//! A sweep through a real Slurm: the single-node cluster that
//! `tests/slurm/cluster.sh` brings up (the README's test command and `.ci/run` run it, with
//! MaxArraySize = 4). Five points in five tasks are split into two arrays; one point fails
//! on purpose (its knowledge-base folder does not exist yet), is reported with its rerun
//! command, and after the folder is made `--resume` submits only its task. The merged
//! report equals `navrec sweep run`'s on the same sweep.
//!
//! Without a running Slurm this test fails and says how to start one; set
//! NAVREC_NO_SLURM=1 to leave it out on a machine that cannot run Slurm (it says so).

use crate::common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use common::{code, json_file, navrec, stderr, stdout, sweep_report_without_times};

fn slurm_up() -> Result<(), String> {
    let o = Command::new("sinfo")
        .args(["-h", "-o", "%t"])
        .output()
        .map_err(|e| format!("cannot run sinfo: {e}"))?;
    let s = String::from_utf8_lossy(&o.stdout);
    if o.status.success()
        && s.lines()
            .any(|l| l.trim() == "idle" || l.trim() == "mix" || l.trim() == "alloc")
    {
        Ok(())
    } else {
        Err(format!(
            "sinfo says {:?} {}",
            s.trim(),
            String::from_utf8_lossy(&o.stderr).trim()
        ))
    }
}

/// Waits until job `id` has left the queue (bounded: only stops a hung test).
fn wait_for(id: &str) {
    let started = Instant::now();
    loop {
        let o = Command::new("squeue")
            .args(["-h", "-j", id])
            .output()
            .unwrap();
        let s = String::from_utf8_lossy(&o.stdout);
        if s.trim().is_empty() {
            return;
        }
        assert!(
            started.elapsed() < Duration::from_secs(600),
            "job {id} still queued after 10 minutes: {s}"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// The job id of the merge job in `sweep slurm`'s output.
fn merge_job(out: &str) -> String {
    out.lines()
        .find(|l| l.contains("merge: job "))
        .and_then(|l| l.rsplit("job ").next())
        .unwrap_or_else(|| panic!("no merge job in {out}"))
        .trim()
        .to_string()
}

#[test]
fn a_sweep_through_real_slurm_splits_fails_resumes_and_merges() {
    if std::env::var_os("NAVREC_NO_SLURM").is_some() {
        eprintln!("NAVREC_NO_SLURM is set: the real-Slurm test is LEFT OUT");
        return;
    }
    if let Err(e) = slurm_up() {
        panic!("no Slurm cluster is up ({e}): run `tests/slurm/cluster.sh` first (the README's test command does), or set NAVREC_NO_SLURM=1 to leave this test out");
    }
    let t = tempfile::tempdir().unwrap();
    let kbs = t.path().join("kbs");
    let file = t.path().join("s.toml");
    std::fs::write(
        &file,
        format!(
            r#"
name = "slurm-test"
job = "experiment"
[base]
obstacles = "4"
test = 1
approaches = "default,ga-flc"
[zip.case]
seed = [0, 1, 2, 3, 4]
kb-dir = ["recordings/kb", "recordings/kb", "recordings/kb", "recordings/kb", "{}"]
"#,
            kbs.display()
        ),
    )
    .unwrap();
    let dir = t.path().join("slurm");
    let d = dir.to_str().unwrap();
    let o = navrec(&[
        "sweep",
        "slurm",
        file.to_str().unwrap(),
        "-o",
        d,
        "--points-per-task",
        "1",
        "--max-parallel",
        "2",
    ]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("5 points in 5 tasks, 2 array(s) of at most 4"),
        "{s}"
    );
    assert!(
        s.contains("--array=0-3%2") && s.contains("--array=0%2"),
        "{s}"
    );
    wait_for(&merge_job(&s));

    let m = json_file(&dir.join("sweep.json"));
    assert_eq!(
        m["arrays"].as_array().unwrap().len(),
        2,
        "the arrays were split"
    );
    let logs = std::fs::read_dir(dir.join("logs")).unwrap().count();
    assert!(logs >= 6, "one log per task and the merge job's: {logs}");
    let o = navrec(&["sweep", "status", d, "--json"]);
    let st: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(st["done"].as_array().unwrap().len(), 4, "{st}");
    let failed = st["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 1, "{st}");
    assert!(failed[0][1].as_str().unwrap().contains("kbs"), "{st}");
    assert_eq!(st["tasks_to_rerun"], serde_json::json!([4]));
    let md = std::fs::read_to_string(dir.join("report/sweep.md")).unwrap();
    let failed_id = failed[0][0].as_str().unwrap();
    assert!(
        md.contains(&format!("navrec sweep task . --point {failed_id}")),
        "{md}"
    );

    // Fix the failing point and resubmit only it.
    let done_before: Vec<(String, std::time::SystemTime)> = st["done"]
        .as_array()
        .unwrap()
        .iter()
        .map(|id| {
            let p = dir.join("points").join(id.as_str().unwrap()).join("done");
            (
                id.as_str().unwrap().to_string(),
                std::fs::metadata(p).unwrap().modified().unwrap(),
            )
        })
        .collect();
    std::fs::create_dir_all(&kbs).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/kb/ga-flc-n4.json"),
        kbs.join("ga-flc-n4.json"),
    )
    .unwrap();
    let o = navrec(&["sweep", "slurm", d, "--resume", "--max-parallel", "2"]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("array-1.sbatch --array=0%2"),
        "only the failed task's array: {s}"
    );
    assert!(!s.contains("array-0.sbatch"), "{s}");
    wait_for(&merge_job(&s));
    let o = navrec(&["sweep", "status", d, "--json"]);
    let st: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(st["done"].as_array().unwrap().len(), 5, "{st}");
    for (id, t) in done_before {
        let p = dir.join("points").join(&id).join("done");
        assert_eq!(
            std::fs::metadata(p).unwrap().modified().unwrap(),
            t,
            "point {id} ran again"
        );
    }

    // The same sweep on this machine gives the same merged report.
    let local = t.path().join("local");
    let o = navrec(&[
        "sweep",
        "run",
        file.to_str().unwrap(),
        "-o",
        local.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        sweep_report_without_times(&dir),
        sweep_report_without_times(&local)
    );
}
