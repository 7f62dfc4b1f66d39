//! The experiment and its report: numbers recomputed from the recordings, valid plots, bad
//! input.

use crate::common;
use common::*;

use navrec::frame::Outcome;
use navrec::record::Recording;

#[test]
fn report_numbers_equal_those_recomputed_from_the_recordings() {
    let d = tmpdir();
    let dir = d.path().join("exp");
    let o = small_experiment(&dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let table = report["table"].as_array().unwrap();
    assert_eq!(table.len(), 6);
    for cell in table {
        let n = cell["obstacles"].as_u64().unwrap() as usize;
        let approach = cell["approach"].as_str().unwrap();
        let mut times = Vec::new();
        let mut with_failures = Vec::new();
        let mut stalls = 0;
        for i in 0..3u64 {
            let p = dir.join(format!("{approach}-n{n}-s{}.mcap", 1_000_000 + i));
            let r = Recording::read(&p).unwrap();
            if r.summary.outcome == Outcome::Reached {
                times.push(r.summary.travel_time_s);
                with_failures.push(r.summary.travel_time_s);
            } else {
                with_failures.push(324.0);
            }
            stalls += r.summary.stalls;
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert_eq!(cell["runs"], 3);
        assert_eq!(cell["reached"].as_u64().unwrap() as usize, times.len());
        assert!(
            (cell["mean_with_failures_s"].as_f64().unwrap() - mean(&with_failures)).abs() < 1e-9
        );
        if !times.is_empty() {
            assert!((cell["mean_s"].as_f64().unwrap() - mean(&times)).abs() < 1e-9);
        }
        assert_eq!(cell["stalls"].as_u64().unwrap(), stalls as u64);
        assert!(cell["paper_mean_s"].as_f64().is_some());
    }
    // Plots exist and are valid PNG / SVG.
    // Training curves (Figs. 16-18) come from the shipped training recordings.
    for stem in [
        "travel_time_n4",
        "travel_time_n8",
        "cpu_per_decision",
        "training_nn-flc_n4",
        "training_ga-anfis_n8",
    ] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## 4 obstacles") && md.contains("A2 flc"));
    assert!(
        std::fs::read_to_string(dir.join("table2.csv"))
            .unwrap()
            .lines()
            .count()
            == 7
    );
    // Deterministic for a seed: a second experiment gives the same outcomes.
    let dir2 = d.path().join("exp2");
    assert!(small_experiment(&dir2).status.success());
    let r2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir2.join("report.json")).unwrap()).unwrap();
    for (a, b) in table.iter().zip(r2["table"].as_array().unwrap()) {
        assert_eq!(a["mean_with_failures_s"], b["mean_with_failures_s"]);
    }
}

#[test]
fn experiment_refuses_a_non_empty_directory() {
    let d = tmpdir();
    std::fs::write(d.path().join("precious.txt"), "keep me").unwrap();
    let o = small_experiment(d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not empty"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.path().join("precious.txt")).unwrap(),
        "keep me"
    );
}

#[test]
fn report_of_a_directory_without_recordings_fails() {
    let d = tmpdir();
    let o = navrec(&["report", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no recordings"), "{}", stderr(&o));
}

#[test]
fn report_refuses_mixed_configurations() {
    let d = tmpdir();
    let a = d.path().join("a.mcap");
    let b = d.path().join("b.mcap");
    assert!(navrec(&[
        "record",
        "-a",
        "flc",
        "-n",
        "4",
        "-s",
        "1",
        "-o",
        a.to_str().unwrap()
    ])
    .status
    .success());
    assert!(navrec(&[
        "record",
        "-a",
        "flc",
        "-n",
        "4",
        "-s",
        "1",
        "--avoidance",
        "critical",
        "-o",
        b.to_str().unwrap()
    ])
    .status
    .success());
    let o = navrec(&["report", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("different configurations") && stderr(&o).contains("avoidance"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn report_of_a_partial_experiment_names_what_is_missing() {
    let d = tmpdir();
    let dir = d.path().join("exp");
    assert!(small_experiment(&dir).status.success());
    std::fs::remove_file(dir.join("flc-n8-s1000002.mcap")).unwrap();
    let o = navrec(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("Partial experiment") && md.contains("flc-n8-s1000002.mcap"),
        "{md}"
    );
}

/// The paper's Table 2 (docs/FIDELITY.md), typed in again here rather than taken from the code under
/// test: (mean, std) by approach 1-6 for N = 4 and 8.
const PAPER_N4: [(f64, f64); 6] = [
    (193.015, 71.205),
    (165.206, 39.056),
    (143.391, 15.271),
    (141.113, 12.412),
    (140.605, 13.586),
    (145.799, 16.191),
];
const PAPER_N8: [(f64, f64); 6] = [
    (206.432, 80.654),
    (174.652, 42.518),
    (148.936, 18.932),
    (147.047, 16.765),
    (145.598, 16.017),
    (159.328, 26.249),
];

/// Sample mean and standard deviation (n - 1), by Welford's update rather than the report's
/// two passes.
fn welford(v: &[f64]) -> (f64, f64) {
    let (mut mean, mut m2) = (0.0, 0.0);
    for (i, x) in v.iter().enumerate() {
        let d = x - mean;
        mean += d / (i + 1) as f64;
        m2 += d * (x - mean);
    }
    let std = if v.len() > 1 {
        (m2 / (v.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (mean, std)
}

/// The nearest-rank percentile: the smallest value with at least p % of the values at or
/// below it (by counting, not by computing a rank).
fn nearest_rank(v: &[u64], p: u64) -> u64 {
    let mut sorted = v.to_vec();
    sorted.sort_unstable();
    *sorted
        .iter()
        .find(|&&x| 100 * sorted.iter().filter(|&&y| y <= x).count() as u64 >= p * v.len() as u64)
        .unwrap()
}

fn near(a: &serde_json::Value, b: f64, what: &str) {
    let a = a.as_f64().unwrap_or_else(|| panic!("{what}: {a}"));
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

/// Every column of the report's table against a recomputation from the recordings (issue
/// 26: std, failures by kind, CPU median and p99 and the paper's columns were barely
/// checked), on runs with CPU timing on and failures of more than one kind.
#[test]
fn every_report_column_equals_an_independent_recomputation() {
    let d = tmpdir();
    let dir = d.path().join("exp");
    let o = navrec(&[
        "experiment",
        "-n",
        "4,8",
        "--test",
        "5",
        "--approaches",
        "default,flc,potential-field,velocity-obstacle",
        // Every contact ends a run: failures of more than one kind to count.
        "--contacts",
        "all",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report = json_file(&dir.join("report.json"));
    let table = report["table"].as_array().unwrap();
    assert_eq!(table.len(), 8);
    let (mut timeouts, mut collisions, mut cpu_checked) = (0, 0, 0);
    for cell in table {
        let n = cell["obstacles"].as_u64().unwrap() as usize;
        let approach = cell["approach"].as_str().unwrap();
        let what = |c: &str| format!("{approach} N={n} {c}");
        let recs: Vec<Recording> = (0..5u64)
            .map(|i| {
                Recording::read(&dir.join(format!("{approach}-n{n}-s{}.mcap", 1_000_000 + i)))
                    .unwrap()
            })
            .collect();
        let limit = 324.0;
        let reached: Vec<f64> = recs
            .iter()
            .filter(|r| r.summary.outcome == Outcome::Reached)
            .map(|r| r.summary.travel_time_s)
            .collect();
        let with_failures: Vec<f64> = recs
            .iter()
            .map(|r| match r.summary.outcome {
                Outcome::Reached => r.summary.travel_time_s,
                _ => limit,
            })
            .collect();
        let kind = |r: &Recording| match (&r.summary.outcome, &r.summary.collision) {
            (Outcome::Timeout, _) => "timeout",
            (Outcome::Collision, Some(c)) if c.from_behind || !c.robot_moving => "behind",
            (Outcome::Collision, _) => "collision",
            _ => "",
        };
        let count = |k: &str| recs.iter().filter(|r| kind(r) == k).count();
        assert_eq!(cell["runs"], 5);
        assert_eq!(cell["reached"].as_u64().unwrap() as usize, reached.len());
        let (m, s) = welford(&reached);
        if reached.is_empty() {
            assert!(cell["mean_s"].is_null() && cell["std_s"].is_null());
        } else {
            near(&cell["mean_s"], m, &what("mean_s"));
            near(&cell["std_s"], s, &what("std_s"));
        }
        let (mf, sf) = welford(&with_failures);
        near(
            &cell["mean_with_failures_s"],
            mf,
            &what("mean_with_failures_s"),
        );
        near(
            &cell["std_with_failures_s"],
            sf,
            &what("std_with_failures_s"),
        );
        assert_eq!(cell["timeouts"], count("timeout"), "{}", what("timeouts"));
        assert_eq!(
            cell["collisions"],
            count("collision"),
            "{}",
            what("collisions")
        );
        assert_eq!(
            cell["collisions_from_behind"],
            count("behind"),
            "{}",
            what("behind")
        );
        timeouts += count("timeout");
        collisions += count("collision") + count("behind");
        let stalls: u32 = recs.iter().map(|r| r.summary.stalls).sum();
        let deadlocks: u32 = recs.iter().map(|r| r.summary.deadlocks).sum();
        assert_eq!(cell["stalls"], stalls);
        assert_eq!(cell["deadlocks"], deadlocks);
        let cpu: Vec<u64> = recs
            .iter()
            .flat_map(|r| r.decisions.iter().map(|d| d.cpu_time_ns))
            .collect();
        assert!(
            cpu.iter().any(|&c| c > 0),
            "{}: CPU timing was on",
            what("cpu")
        );
        near(
            &cell["cpu_median_us"],
            nearest_rank(&cpu, 50) as f64 / 1e3,
            &what("cpu_median_us"),
        );
        near(
            &cell["cpu_p99_us"],
            nearest_rank(&cpu, 99) as f64 / 1e3,
            &what("cpu_p99_us"),
        );
        cpu_checked += cpu.len();
        // The paper's columns: approaches 1-6 have them, approach 7 has none.
        let number = cell["approach_number"].as_u64().unwrap() as usize;
        let paper = if number <= 6 {
            Some(if n == 4 { PAPER_N4 } else { PAPER_N8 }[number - 1])
        } else {
            None
        };
        match paper {
            Some((pm, ps)) => {
                near(&cell["paper_mean_s"], pm, &what("paper_mean_s"));
                near(&cell["paper_std_s"], ps, &what("paper_std_s"));
                near(&cell["diff_mean_s"], mf - pm, &what("diff_mean_s"));
            }
            None => {
                assert!(cell["paper_mean_s"].is_null() && cell["diff_mean_s"].is_null());
            }
        }
    }
    // The counts had something to count.
    assert!(
        timeouts + collisions > 0 && cpu_checked > 100,
        "{timeouts} {collisions}"
    );
    // table2.csv holds the same cells.
    let mut csv = csv::Reader::from_path(dir.join("table2.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (row, cell) in csv.records().zip(table) {
        let row = row.unwrap();
        for c in ["timeouts", "collisions", "collisions_from_behind", "stalls"] {
            assert_eq!(row[col(c)], cell[c].to_string(), "{c}");
        }
        let cpu: f64 = row[col("cpu_p99_us")].parse().unwrap();
        assert!((cpu - cell["cpu_p99_us"].as_f64().unwrap()).abs() <= 5e-4);
    }
}

/// The SHA-256 of a file, as the recordings carry it.
fn sha256(path: &std::path::Path) -> String {
    use sha2::Digest;
    let d = sha2::Sha256::digest(std::fs::read(path).unwrap());
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// `--retrain` at a tiny budget (`--train 2`) with `--fitness travel-time` and an early-end
/// penalty, then `--kb-dir` with the knowledge base it wrote, then `--force`, each of them
/// through the binary, `FitnessKind::TravelTime` included.
#[test]
fn retrain_with_travel_time_then_kb_dir_then_force() {
    let d = tmpdir();
    let a = d.path().join("a");
    let o = navrec(&[
        "experiment",
        "-n",
        "4",
        "--test",
        "1",
        "--approaches",
        "ga-flc",
        "--retrain",
        "--train",
        "2",
        "--seed",
        "3",
        "--fitness",
        "travel-time",
        "--early-end-penalty",
        "50",
        "-o",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let kb = a.join("ga-flc-n4.json");
    let shipped = root().join("recordings/kb/ga-flc-n4.json");
    assert_ne!(sha256(&kb), sha256(&shipped));
    // The training ran as asked: two scenarios, the travel-time fitness, seed + 1.
    let raw =
        navrec::record::read_mcap_messages(&a.join("ga-flc-n4.train.mcap"), "training").unwrap();
    let of = |topic: &str| -> Vec<serde_json::Value> {
        raw.messages
            .iter()
            .filter(|m| m.topic == topic)
            .map(|m| serde_json::from_slice(&m.data).unwrap())
            .collect()
    };
    let config = &of("/train/config")[0];
    assert_eq!(config["seed"], 4);
    assert_eq!(config["training"]["scenarios"], 2);
    assert_eq!(config["training"]["fitness"], "travel-time");
    assert_eq!(config["training"]["early_end_penalty"], 50.0);
    // The travel-time fitness is the mean travel time with a failure at the time limit: the
    // recorded mean effective time less the failure penalty of each failed run.
    let penalty = config["training"]["failure_penalty_s"].as_f64().unwrap();
    let progress = of("/train/progress");
    assert!(progress.len() > 1);
    for p in &progress {
        let failures = p["failures"].as_f64().unwrap();
        let expect = p["mean_travel_time_s"].as_f64().unwrap() - penalty * failures / 2.0;
        near(&p["best_fitness"], expect, "travel-time fitness");
        assert!(p["best_fitness"].as_f64().unwrap() > 100.0, "{p}");
    }
    // The run used it.
    let run = Recording::read(&a.join("ga-flc-n4-s1000003.mcap")).unwrap();
    assert_eq!(run.config.kb_digest.as_deref(), Some(sha256(&kb).as_str()));
    assert_eq!(run.config.kb_fitness.as_deref(), Some("travel-time"));

    // --kb-dir: a plain experiment takes the knowledge base of that directory.
    let b = d.path().join("b");
    let kb_args = |extra: &[&str]| {
        let mut v = vec![
            "experiment",
            "-n",
            "4",
            "--test",
            "1",
            "--approaches",
            "ga-flc,flc",
            "--kb-dir",
            a.to_str().unwrap(),
            "-o",
            b.to_str().unwrap(),
        ];
        v.extend_from_slice(extra);
        navrec(&v)
    };
    let o = kb_args(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let run = Recording::read(&b.join("ga-flc-n4-s1000000.mcap")).unwrap();
    assert_eq!(run.config.kb_digest.as_deref(), Some(sha256(&kb).as_str()));
    let flc = Recording::read(&b.join("flc-n4-s1000000.mcap")).unwrap();
    assert_eq!(flc.config.kb_digest, None);

    // --force: refused without it (the directory holds an experiment and a foreign file),
    // written with it, and the foreign file kept.
    std::fs::write(b.join("notes.txt"), "mine").unwrap();
    let o = kb_args(&[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = kb_args(&["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(b.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(b.join("ga-flc-n4-s1000000.mcap").exists());
}

/// `experiment.json`, the plan an experiment writes first, read back, names
/// exactly the recordings it wrote, with the seeds and options asked for, and the model
/// options reach every run's /run/config, with a learned approach's mismatch recorded.
#[test]
fn experiment_json_is_the_plan_the_recordings_follow() {
    let d = tmpdir();
    let dir = d.path().join("exp");
    let o = navrec(&[
        "experiment",
        "-n",
        "4,8",
        "--test",
        "2",
        "--seed",
        "7",
        "--approaches",
        "flc,nn-flc",
        "--avoidance",
        "critical",
        "--prediction",
        "straight",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("kb_mismatch"), "{}", stderr(&o));
    let plan = json_file(&dir.join("experiment.json"));
    assert_eq!(plan["obstacles"], serde_json::json!([4, 8]));
    assert_eq!(plan["test_scenarios"], 2);
    assert_eq!(plan["seed"], 7);
    assert_eq!(plan["approaches"], serde_json::json!(["flc", "nn-flc"]));
    assert_eq!(plan["model"]["avoidance"], "critical");
    let planned: std::collections::BTreeSet<String> = plan["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let (a, n, s) = (&r["approach"], &r["obstacles"], &r["seed"]);
            let name = format!("{}-n{n}-s{s}.mcap", a.as_str().unwrap());
            assert_eq!(r["file"], name.as_str());
            name
        })
        .collect();
    let written: std::collections::BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".mcap"))
        .collect();
    assert_eq!(planned, written);
    assert_eq!(planned.len(), 8);
    for name in &planned {
        let r = Recording::read(&dir.join(name)).unwrap();
        let seed = r.config.seed.unwrap();
        assert!((1_000_007..1_000_009).contains(&seed), "{name}");
        assert_eq!(r.config.avoidance.to_string(), "critical", "{name}");
        assert_eq!(r.config.prediction.to_string(), "straight", "{name}");
        // The shipped nn-flc bases were trained under the defaults: the run says so.
        if r.config.approach == "nn-flc" {
            let m = r.config.kb_mismatch.join("; ");
            assert!(
                m.contains("avoidance: trained single, run critical")
                    && m.contains("prediction: trained walls, run straight"),
                "{name}: {m}"
            );
        } else {
            assert!(r.config.kb_mismatch.is_empty(), "{name}");
        }
    }
}

/// Bad values of `-n`, `--approaches`, `--test` and `--train`: exit 2, the option named, and
/// no output directory created.
#[test]
fn experiment_refuses_bad_case_approach_and_budget_values() {
    let d = tmpdir();
    let out = d.path().join("never");
    let o = out.to_str().unwrap();
    for (args, expect) in [
        (vec!["-n", "4,x"], "--obstacles"),
        (
            vec!["-n", "65"],
            "--obstacles must list cases between 0 and 64",
        ),
        (vec!["-n", "-4"], "'-4'"),
        (vec!["--approaches", "flc,a9"], "unknown approach"),
        (vec!["--approaches", ""], "--approaches"),
        (vec!["--test", "0"], "--test must be at least 1"),
        (
            vec!["--retrain", "--train", "0"],
            "--train must be at least 1",
        ),
    ] {
        let mut v = vec!["experiment", "-o", o];
        v.extend_from_slice(&args);
        let r = navrec(&v);
        assert_eq!(code(&r), 2, "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(expect), "{args:?}: {}", stderr(&r));
        assert!(!stderr(&r).contains("panicked"), "{args:?}");
        assert!(!out.exists(), "{args:?} created the output directory");
    }
}

/// The paired bootstrap's interval is the 2.5 % and 97.5 % points of its resampled means
/// (a 90 % interval must not pass as 95 %): of fifty zeros and fifty ones, every resample's mean is a Binomial(100, 1/2)
/// count over 100, whose 2.5 % and 97.5 % points (the smallest k with P(X <= k) at least
/// the share) are 0.40 and 0.60 (the 5 % and 95 % points are 0.42 and 0.58). With 100,000
/// resamples each point is more than six standard errors from the next value.
#[test]
fn the_bootstrap_interval_is_the_2_5_and_97_5_percent_points_of_a_known_distribution() {
    use navrec::experiment::report::stats::paired_bootstrap;
    let n = 100;
    // P(X = k) for X ~ Binomial(100, 1/2), then the point of each share.
    let mut pmf = vec![0.5f64.powi(n as i32)];
    for k in 0..n {
        pmf.push(pmf[k] * (n - k) as f64 / (k + 1) as f64);
    }
    let point = |share: f64| {
        let mut cdf = 0.0;
        (0..=n)
            .find(|&k| {
                cdf += pmf[k];
                cdf >= share
            })
            .unwrap() as f64
            / n as f64
    };
    let (lo, hi) = (point(0.025), point(0.975));
    assert_eq!((lo, hi), (0.40, 0.60));
    assert_eq!((point(0.05), point(0.95)), (0.42, 0.58));
    let diffs: Vec<f64> = (0..n).map(|i| (i % 2) as f64).collect();
    for seed in [1, 2, 3] {
        let i = paired_bootstrap(&diffs, 100_000, seed).unwrap();
        assert_eq!(i.mean_s, 0.5);
        assert_eq!((i.lo_s, i.hi_s), (lo, hi), "seed {seed}");
    }
}
