//! `navrec report`: the paper's Table 2 for our runs, computed only from the recordings in a
//! directory, next to the paper's published numbers, plus CSVs and the most interesting runs.

use super::training::TrainingRecording;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use rayon::prelude::*;
use serde::Serialize;

use super::{Plan, MANIFEST};
use crate::control::Approach;
use crate::frame::Outcome;
use crate::record::Recording;

/// The paper's Table 2 / section 4.1 (mean, std of travel time, s), by N then approach 1-6.
pub const PAPER_TABLE2: [(usize, [(f64, f64); 6]); 4] = [
    (
        4,
        [
            (193.015, 71.205),
            (165.206, 39.056),
            (143.391, 15.271),
            (141.113, 12.412),
            (140.605, 13.586),
            (145.799, 16.191),
        ],
    ),
    (
        8,
        [
            (206.432, 80.654),
            (174.652, 42.518),
            (148.936, 18.932),
            (147.047, 16.765),
            (145.598, 16.017),
            (159.328, 26.249),
        ],
    ),
    (
        12,
        [
            (242.688, 58.168),
            (197.122, 28.676),
            (174.915, 24.173),
            (166.259, 22.706),
            (169.275, 29.027),
            (183.615, 25.849),
        ],
    ),
    (
        16,
        [
            (249.029, 68.089),
            (190.951, 26.656),
            (179.178, 21.865),
            (171.861, 21.835),
            (171.016, 21.520),
            (182.328, 35.047),
        ],
    ),
];

/// Approach 1's failures (timeouts) in the paper, of 20, by N.
pub const PAPER_A1_FAILURES: [(usize, u32); 4] = [(4, 1), (8, 3), (12, 7), (16, 9)];

/// One recording, reduced to what the report needs.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    pub file: String,
    pub approach: String,
    pub approach_number: u8,
    pub obstacles: usize,
    pub seed: Option<u64>,
    pub outcome: Outcome,
    pub travel_time_s: f64,
    /// Travel time counting a failure at the time limit (the paper's view).
    pub time_with_failures_s: f64,
    /// `timeout`, `collision` (robot moving, frontal), `collision_from_behind` (from behind
    /// or the robot stationary), or empty when reached.
    pub failure: String,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub ignored_contacts: u32,
    pub path_length_m: f64,
    /// The run under the `all` contact policy, derived exactly from a `paper` recording (the
    /// same run cut at its first contact, SPEC 13): its outcome and failure kind.
    pub all_outcome: Outcome,
    pub all_failure: String,
    pub all_time_with_failures_s: f64,
    /// The collision followed a bounce the avoidance did not foresee.
    pub unforeseen_bounce: bool,
    /// The knowledge base's fitness (learned approaches).
    pub kb_fitness: Option<String>,
    #[serde(skip)]
    pub cpu_ns: Vec<u64>,
}

/// One cell of Table 2.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub obstacles: usize,
    pub approach: String,
    pub approach_number: u8,
    pub runs: usize,
    pub reached: usize,
    pub mean_s: Option<f64>,
    pub std_s: Option<f64>,
    pub mean_with_failures_s: f64,
    pub std_with_failures_s: f64,
    pub timeouts: usize,
    pub collisions: usize,
    pub collisions_from_behind: usize,
    pub stalls: u32,
    pub deadlocks: u32,
    pub cpu_median_us: f64,
    pub cpu_p99_us: f64,
    /// The `all` contact view (derived from `paper` recordings): reached, mean with
    /// failures, collisions of any kind.
    pub all_reached: usize,
    pub all_mean_with_failures_s: f64,
    pub all_collisions: usize,
    /// Collisions that followed a bounce the avoidance did not foresee.
    pub unforeseen_bounce_collisions: usize,
    /// The fitness of the knowledge bases (learned approaches).
    pub kb_fitness: Option<String>,
    pub paper_mean_s: Option<f64>,
    pub paper_std_s: Option<f64>,
    /// Our mean counting failures minus the paper's mean.
    pub diff_mean_s: Option<f64>,
}

/// A run worth a look, with the commands that explain and show it.
#[derive(Debug, Clone, Serialize)]
pub struct Interesting {
    pub why: String,
    pub explain: String,
    pub replay: String,
}

/// A recording of the directory that the report leaves out, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    pub file: String,
    pub reason: String,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub dir: PathBuf,
    pub format_version: u32,
    pub time_limit_s: f64,
    pub runs: Vec<RunRow>,
    pub table: Vec<Cell>,
    pub missing: Vec<String>,
    /// Recordings left out: unreadable, or a second copy of a run.
    pub skipped: Vec<Skipped>,
    /// Warnings of the recordings read (`file: problem`).
    pub warnings: Vec<String>,
    pub interesting: Vec<Interesting>,
    /// Paired differences between approaches over the same test scenarios, with 95 %
    /// bootstrap intervals (SPEC 16, `experiment::stats`).
    pub comparisons: Vec<super::stats::Comparison>,
    /// "Did training help?" on the training scenarios themselves.
    pub training: Vec<TrainingRow>,
    /// The training recordings found for these runs (read once; the plots' training curves
    /// come from them too).
    #[serde(skip)]
    pub trainings: Vec<TrainingRecording>,
}

/// A learned approach on its own training scenarios, next to the manual FLC on the same
/// scenarios, from the training recordings (`*.train.mcap` whose `/train/result` digest is
/// the `kb_digest` of the runs): mean effective training travel times (a failed run counts
/// as the 20-step time plus the failure penalty, 424 s).
#[derive(Debug, Clone, Serialize)]
pub struct TrainingRow {
    pub obstacles: usize,
    pub approach: String,
    pub fitness: Option<String>,
    pub kb_id: String,
    pub training_recording: String,
    pub mean_training_time_s: f64,
    pub training_failures: u32,
    /// The manual FLC on the same scenarios and model: the first epoch (nominal widths,
    /// every rule) of the nn-flc training of the same set, if found.
    pub manual_flc_mean_training_time_s: Option<f64>,
    pub manual_flc_training_failures: Option<u32>,
}

/// The "did training help?" rows for the learned approaches among `runs`.
fn training_rows(trainings: &[TrainingRecording], recs: &[Recording]) -> Vec<TrainingRow> {
    let mut seen = std::collections::BTreeSet::new();
    let mut rows = Vec::new();
    for r in recs {
        let Some(digest) = r.config.kb_digest.as_deref() else {
            continue;
        };
        if !seen.insert((
            r.config.obstacles,
            r.config.approach.clone(),
            digest.to_string(),
        )) {
            continue;
        }
        let Some(t) = trainings.iter().find(|t| t.result.kb_digest == digest) else {
            continue;
        };
        let (config, result) = (&t.config, &t.result);
        // The manual FLC: epoch 1 of an nn-flc training on the same scenarios and model.
        let manual = trainings.iter().find(|m| {
            m.config.approach == "nn-flc"
                && m.config.case == config.case
                && m.config.training.scenarios == config.training.scenarios
                && m.config.model == config.model
        });
        let first = manual
            .and_then(|m| m.progress.first())
            .filter(|p| p.iteration == 1);
        rows.push(TrainingRow {
            obstacles: r.config.obstacles,
            approach: r.config.approach.clone(),
            fitness: r.config.kb_fitness.clone(),
            kb_id: result.kb_id.clone(),
            training_recording: t.path.display().to_string(),
            mean_training_time_s: result.summary.mean_travel_time_s,
            training_failures: result.summary.failures,
            manual_flc_mean_training_time_s: first.map(|p| p.mean_travel_time_s),
            manual_flc_training_failures: first.map(|p| p.failures),
        });
    }
    rows.sort_by(|a, b| (a.obstacles, &a.approach).cmp(&(b.obstacles, &b.approach)));
    rows
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Reads every run recording of `files` (in parallel on the current rayon pool), each
/// readable one handed to `keep` as soon as it is read so that only what `keep` returns is
/// held; results in the order of `files`. The recordings that cannot be read are returned
/// with the reason (`file` as `name` gives it), as `report` and `export` list them.
pub fn read_readable<T: Send>(
    files: &[PathBuf],
    name: impl Fn(&Path) -> String + Sync,
    keep: impl Fn(Recording) -> T + Sync,
) -> (Vec<T>, Vec<Skipped>) {
    let read: Vec<Result<T, Skipped>> = files
        .par_iter()
        .map(|f| {
            Recording::read(f).map(&keep).map_err(|e| Skipped {
                file: name(f),
                reason: e.to_string(),
            })
        })
        .collect();
    let mut kept = Vec::with_capacity(read.len());
    let mut skipped = Vec::new();
    for r in read {
        match r {
            Ok(t) => kept.push(t),
            Err(s) => skipped.push(s),
        }
    }
    (kept, skipped)
}

/// Reads every recording; those that cannot be read, and second copies of a run, are
/// returned with the reason. Readable recordings of different configurations are an error.
fn read_all(files: &[PathBuf]) -> anyhow::Result<(Vec<Recording>, Vec<Skipped>)> {
    let (read, mut skipped) = read_readable(files, file_name, |r| r);
    let mut recs: Vec<Recording> = Vec::with_capacity(read.len());
    let mut seen: BTreeMap<(String, String), String> = BTreeMap::new();
    for r in read {
        let f = &r.path;
        let skip = |reason: String| Skipped {
            file: file_name(f),
            reason,
        };
        // Same format version and the same robot and model parameters everywhere: a table
        // over mixed configurations would compare unlike runs, so that is an error.
        if let Some(first) = recs.first() {
            if r.config.format_version != first.config.format_version {
                bail!(
                    "recordings from different format versions: {} is v{}, {} is v{}",
                    first.path.display(),
                    first.config.format_version,
                    r.path.display(),
                    r.config.format_version
                );
            }
            if r.config.model != first.config.model || r.config.robot != first.config.robot {
                let what = config_difference(&first.config, &r.config);
                bail!(
                    "recordings with different configurations: {} and {} differ in {what}",
                    first.path.display(),
                    r.path.display()
                );
            }
        }
        // One run counts once, whatever its file is called.
        let key = (
            r.config.approach.clone(),
            serde_json::to_string(&r.config.scenario).unwrap_or_default(),
        );
        if let Some(other) = seen.get(&key) {
            skipped.push(skip(format!(
                "the same run ({} on the same scenario) as {other}",
                r.config.approach
            )));
            continue;
        }
        seen.insert(key, file_name(f));
        recs.push(r);
    }
    // In file order (the files are sorted), unreadable and second copies together.
    skipped.sort_by(|a, b| a.file.cmp(&b.file));
    Ok((recs, skipped))
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (m, s)
}

/// Percentile (nearest rank) of sorted values.
fn percentile(sorted: &[u64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[rank.min(sorted.len()) - 1] as f64
}

/// Run recordings in a directory (not training recordings), sorted by name.
pub fn recordings_in(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "mcap")
                && !p.to_string_lossy().ends_with(".train.mcap")
        })
        .collect();
    v.sort();
    Ok(v)
}

/// One recording reduced to its row of the report (`time_limit_s`: the time a failed run
/// counts as, the paper's view).
pub fn run_row(r: &Recording, time_limit_s: f64) -> RunRow {
    let s = &r.summary;
    let failure = match (s.outcome, &s.collision) {
        (Outcome::Reached, _) => String::new(),
        (Outcome::Timeout, _) => "timeout".into(),
        (Outcome::Collision, Some(c)) if c.from_behind || !c.robot_moving => {
            "collision_from_behind".into()
        }
        (Outcome::Collision, _) => "collision".into(),
    };
    let all_view = all_contacts_view(r, &failure);
    RunRow {
        file: file_name(&r.path),
        approach: r.config.approach.clone(),
        // From the name (the reader checked that the recorded number matches it).
        approach_number: Approach::ALL
            .iter()
            .find(|a| a.name() == r.config.approach)
            .map_or(r.config.approach_number, |a| a.number()),
        obstacles: r.config.obstacles,
        seed: r.config.seed,
        outcome: s.outcome,
        travel_time_s: s.travel_time_s,
        time_with_failures_s: if s.outcome == Outcome::Reached {
            s.travel_time_s
        } else {
            time_limit_s
        },
        failure,
        steps: s.steps,
        stalls: s.stalls,
        deadlocks: s.deadlocks,
        ignored_contacts: s.ignored_contacts,
        path_length_m: s.path_length_m,
        all_outcome: all_view.0,
        all_failure: all_view.1,
        all_time_with_failures_s: if all_view.0 == Outcome::Reached {
            s.travel_time_s
        } else {
            time_limit_s
        },
        unforeseen_bounce: s.collision.as_ref().is_some_and(|c| c.unforeseen_bounce),
        kb_fitness: r.config.kb_fitness.clone(),
        cpu_ns: r.decisions.iter().map(|d| d.cpu_time_ns).collect(),
    }
}

/// Builds the report from the recordings in `dir`.
pub fn build(dir: &Path) -> anyhow::Result<(Report, Vec<Recording>)> {
    let files = recordings_in(dir)?;
    if files.is_empty() {
        bail!(
            "{} holds no recordings (*.mcap); run `navrec experiment --out {}` first",
            dir.display(),
            dir.display()
        );
    }
    let (recs, skipped) = read_all(&files)?;
    let Some(first) = recs.first() else {
        let reasons: Vec<String> = skipped
            .iter()
            .map(|s| format!("  {}: {}", s.file, s.reason))
            .collect();
        bail!(
            "none of the {} recordings in {} can be read:\n{}",
            files.len(),
            dir.display(),
            reasons.join("\n")
        );
    };
    let warnings: Vec<String> = recs
        .iter()
        .flat_map(|r| {
            r.warnings
                .iter()
                .map(|w| format!("{}: {w}", file_name(&r.path)))
        })
        .collect();
    let time_limit = first.config.model.time_limit(&first.config.robot);
    let runs: Vec<RunRow> = recs.iter().map(|r| run_row(r, time_limit)).collect();
    let mut groups: BTreeMap<(usize, u8), Vec<&RunRow>> = BTreeMap::new();
    for r in &runs {
        groups
            .entry((r.obstacles, r.approach_number))
            .or_default()
            .push(r);
    }
    let table = groups
        .iter()
        .map(|(&(n, num), rows)| {
            let ok: Vec<f64> = rows
                .iter()
                .filter(|r| r.outcome == Outcome::Reached)
                .map(|r| r.travel_time_s)
                .collect();
            let all: Vec<f64> = rows.iter().map(|r| r.time_with_failures_s).collect();
            let (m, s) = mean_std(&ok);
            let (mf, sf) = mean_std(&all);
            let mut cpu: Vec<u64> = rows.iter().flat_map(|r| r.cpu_ns.iter().copied()).collect();
            cpu.sort_unstable();
            let paper = PAPER_TABLE2
                .iter()
                .find(|(pn, _)| *pn == n)
                .and_then(|(_, v)| v.get(usize::from(num).checked_sub(1)?))
                .copied();
            let count = |k: &str| rows.iter().filter(|r| r.failure == k).count();
            let all_times: Vec<f64> = rows.iter().map(|r| r.all_time_with_failures_s).collect();
            let kb_fitness = rows[0].kb_fitness.clone();
            Cell {
                obstacles: n,
                approach: rows[0].approach.clone(),
                approach_number: num,
                runs: rows.len(),
                reached: ok.len(),
                mean_s: (!ok.is_empty()).then_some(m),
                std_s: (!ok.is_empty()).then_some(s),
                mean_with_failures_s: mf,
                std_with_failures_s: sf,
                timeouts: count("timeout"),
                collisions: count("collision"),
                collisions_from_behind: count("collision_from_behind"),
                stalls: rows.iter().map(|r| r.stalls).sum(),
                deadlocks: rows.iter().map(|r| r.deadlocks).sum(),
                cpu_median_us: percentile(&cpu, 50.0) / 1e3,
                cpu_p99_us: percentile(&cpu, 99.0) / 1e3,
                all_reached: rows
                    .iter()
                    .filter(|r| r.all_outcome == Outcome::Reached)
                    .count(),
                all_mean_with_failures_s: mean_std(&all_times).0,
                all_collisions: rows
                    .iter()
                    .filter(|r| r.all_outcome == Outcome::Collision)
                    .count(),
                unforeseen_bounce_collisions: rows.iter().filter(|r| r.unforeseen_bounce).count(),
                kb_fitness,
                paper_mean_s: paper.map(|p| p.0),
                paper_std_s: paper.map(|p| p.1),
                diff_mean_s: paper.map(|p| mf - p.0),
            }
        })
        .collect();
    let mut warnings = warnings;
    let missing = match std::fs::read_to_string(dir.join(MANIFEST)) {
        Ok(text) => match serde_json::from_str::<Plan>(&text) {
            Ok(plan) => plan
                .runs
                .iter()
                .filter(|r| !dir.join(&r.file).exists())
                .map(|r| r.file.clone())
                .collect(),
            Err(e) => {
                warnings.push(format!(
                    "{MANIFEST} is not a valid experiment manifest ({e}); missing runs are not listed"
                ));
                Vec::new()
            }
        },
        Err(_) => Vec::new(),
    };
    let interesting = interesting_runs(dir, &runs);
    let trainings = super::training::training_recordings_for(dir);
    let training = training_rows(&trainings, &recs);
    let paired: Vec<super::stats::Paired> = runs
        .iter()
        .map(|r| {
            (
                r.obstacles,
                r.approach_number,
                r.approach.as_str(),
                r.seed,
                r.time_with_failures_s,
            )
        })
        .collect();
    let comparisons = super::stats::comparisons(&paired);
    Ok((
        Report {
            dir: dir.to_path_buf(),
            format_version: first.config.format_version,
            time_limit_s: time_limit,
            runs,
            table,
            missing,
            skipped,
            warnings,
            interesting,
            comparisons,
            training,
            trainings,
        },
        recs,
    ))
}

/// The run under the `all` contact policy: a `paper` recording is the same run as under
/// `all` up to its first contact (SPEC 13), so the first ignored contact, if any, is where
/// the `all` run ends in a collision (from behind or on a stationary robot). A recording made
/// under `all` is its own view. Returns (outcome, failure kind).
pub fn all_contacts_view(r: &Recording, failure: &str) -> (Outcome, String) {
    use crate::frame::EventKind;
    let first_ignored = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::IgnoredContact)
        .map(|e| e.t)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))));
    match (r.config.contacts, first_ignored) {
        (crate::params::ContactPolicy::Paper, Some(_)) => {
            (Outcome::Collision, "collision_from_behind".into())
        }
        _ => (r.summary.outcome, failure.to_string()),
    }
}

/// Names the first top-level section of the configuration that differs.
fn config_difference(a: &crate::frame::RunConfig, b: &crate::frame::RunConfig) -> String {
    let (va, vb) = (
        serde_json::to_value(&a.model).unwrap_or_default(),
        serde_json::to_value(&b.model).unwrap_or_default(),
    );
    if let (Some(ma), Some(mb)) = (va.as_object(), vb.as_object()) {
        for (k, x) in ma {
            if mb.get(k) != Some(x) {
                return format!(
                    "model.{k} ({x} vs {})",
                    mb.get(k).cloned().unwrap_or_default()
                );
            }
        }
    }
    "robot parameters".into()
}

fn interesting_runs(dir: &Path, runs: &[RunRow]) -> Vec<Interesting> {
    let d = dir.display();
    let mut out = Vec::new();
    // Largest travel-time spread between approaches on one scenario.
    let mut by_scenario: BTreeMap<(usize, Option<u64>), Vec<&RunRow>> = BTreeMap::new();
    for r in runs {
        by_scenario
            .entry((r.obstacles, r.seed))
            .or_default()
            .push(r);
    }
    let mut spreads: Vec<(f64, &RunRow, &RunRow)> = by_scenario
        .values()
        .filter_map(|v| {
            let best = v
                .iter()
                .min_by(|a, b| a.time_with_failures_s.total_cmp(&b.time_with_failures_s))?;
            let worst = v
                .iter()
                .max_by(|a, b| a.time_with_failures_s.total_cmp(&b.time_with_failures_s))?;
            Some((
                worst.time_with_failures_s - best.time_with_failures_s,
                *best,
                *worst,
            ))
        })
        .collect();
    spreads.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (spread, best, worst) in spreads.iter().take(5) {
        out.push(Interesting {
            why: format!(
                "N={} seed {}: {} took {:.1} s, {} {:.1} s ({}), a spread of {spread:.1} s",
                best.obstacles,
                best.seed.unwrap_or(0),
                best.approach,
                best.time_with_failures_s,
                worst.approach,
                worst.time_with_failures_s,
                if worst.failure.is_empty() {
                    "reached"
                } else {
                    &worst.failure
                }
            ),
            explain: format!("navrec diff {d}/{} {d}/{}", best.file, worst.file),
            replay: format!("navrec replay {d}/{} {d}/{}", best.file, worst.file),
        });
    }
    for r in runs.iter().filter(|r| r.stalls > 0 || r.deadlocks > 0) {
        out.push(Interesting {
            why: format!(
                "{}: {} stalls, {} deadlocks, {}",
                r.file,
                r.stalls,
                r.deadlocks,
                if r.failure.is_empty() {
                    "reached"
                } else {
                    &r.failure
                }
            ),
            explain: format!("navrec explain {d}/{}", r.file),
            replay: format!("navrec replay {d}/{}", r.file),
        });
    }
    out
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into())
}

/// The Markdown report.
/// The paired differences at N as a Markdown table (empty if none).
fn comparisons_markdown(r: &Report, n: usize) -> String {
    use super::stats::Verdict;
    let rows: Vec<_> = r.comparisons.iter().filter(|c| c.obstacles == n).collect();
    if rows.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "\nPaired differences over the same test scenarios (first minus second, failures at {:.0} s), with 95 % bootstrap intervals ({} resamples, seeded); a claim holds only where the interval excludes 0:\n\n| comparison | scenarios | mean difference s | 95 % interval s | verdict |\n|---|---|---|---|---|\n",
        r.time_limit_s,
        super::stats::RESAMPLES
    );
    for c in rows {
        let i = &c.interval;
        let verdict = match i.verdict {
            Verdict::FirstFaster => format!("A{} faster", c.first_number),
            Verdict::SecondFaster => format!("A{} faster", c.second_number),
            Verdict::CannotTell => "cannot tell".to_string(),
        };
        s += &format!(
            "| A{} {} - A{} {} | {} | {:+.1} | [{:+.1}, {:+.1}] | {verdict} |\n",
            c.first_number, c.first, c.second_number, c.second, i.n, i.mean_s, i.lo_s, i.hi_s
        );
    }
    s
}

pub fn markdown(r: &Report, plots: &[String]) -> String {
    let mut s = String::from("# navrec experiment report\n\n");
    s += &format!(
        "Computed from the {} recordings in `{}` (format v{}). Travel times in seconds; a failed run counts as the {:.0} s time limit in the \"with failures\" columns (the paper's view). Standard deviations are sample (n-1). Failures: `timeout`; `collision` = the robot, moving, ran into an obstacle; `behind` = an obstacle hit the robot from behind or while it stood still (the paper neglects these). `after unforeseen bounce` = collisions whose obstacle had bounced (off another obstacle, or off a wall the prediction ignored) since the decision. The `all` view columns are the same runs under the contact policy `all` (every contact ends the run), derived exactly from `paper` recordings: a run under `all` is the same run cut at its first contact. CPU time is per decision on this machine.\n\n",
        r.runs.len(),
        r.dir.display(),
        r.format_version,
        r.time_limit_s
    );
    if !r.missing.is_empty() {
        s += &format!(
            "**Partial experiment: {} planned recordings are missing** (interrupted?): {}\n\n",
            r.missing.len(),
            r.missing.join(", ")
        );
    }
    if !r.skipped.is_empty() {
        s += &format!(
            "**{} recordings are left out of this report:**\n\n",
            r.skipped.len()
        );
        for k in &r.skipped {
            s += &format!("- `{}`: {}\n", k.file, k.reason);
        }
        s += "\n";
    }
    if !r.warnings.is_empty() {
        s += "Warnings:\n\n";
        for w in &r.warnings {
            s += &format!("- {w}\n");
        }
        s += "\n";
    }
    let ns: Vec<usize> = {
        let mut v: Vec<usize> = r.table.iter().map(|c| c.obstacles).collect();
        v.dedup();
        v
    };
    for n in ns {
        // Table 2 as the paper shows it first (a screen wide), the rest in a second table.
        s += &format!("## {n} obstacles\n\n| approach | runs | reached | mean with failures | std with failures | paper mean | paper std | ours - paper | failures |\n|---|---|---|---|---|---|---|---|---|\n");
        let label = |c: &Cell| {
            format!(
                "{}{}",
                super::approach_label(c.approach_number, &c.approach),
                c.kb_fitness
                    .as_ref()
                    .map(|f| format!(" (fitness {f})"))
                    .unwrap_or_default()
            )
        };
        for c in r.table.iter().filter(|c| c.obstacles == n) {
            s += &format!(
                "| {} | {} | {} | {:.3} | {:.3} | {} | {} | {} | {} |\n",
                label(c),
                c.runs,
                c.reached,
                c.mean_with_failures_s,
                c.std_with_failures_s,
                opt(c.paper_mean_s),
                opt(c.paper_std_s),
                c.diff_mean_s
                    .map(|x| format!("{x:+.1}"))
                    .unwrap_or_else(|| "-".into()),
                c.runs - c.reached,
            );
        }
        s += "\n| approach | mean of reached | std of reached | timeouts | collisions | behind | after unforeseen bounce | `all` view: reached | `all` view: mean with failures | stalls | deadlocks | CPU median us | CPU p99 us |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for c in r.table.iter().filter(|c| c.obstacles == n) {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {} | {} | {:.1} | {:.1} |\n",
                label(c),
                opt(c.mean_s),
                opt(c.std_s),
                c.timeouts,
                c.collisions,
                c.collisions_from_behind,
                c.unforeseen_bounce_collisions,
                c.all_reached,
                c.all_mean_with_failures_s,
                c.stalls,
                c.deadlocks,
                c.cpu_median_us,
                c.cpu_p99_us
            );
        }
        s += &comparisons_markdown(r, n);
        if let Some((_, f)) = PAPER_A1_FAILURES.iter().find(|(pn, _)| *pn == n) {
            s += &format!(
                "\nThe paper's Approach 1 failed (timeout) in {f} of 20 scenarios at N = {n}.\n"
            );
        }
        s += "\n";
    }
    if !plots.is_empty() {
        s += "## Plots\n\n";
        for p in plots {
            s += &format!("![{p}]({p})\n\n");
        }
    }
    if !r.training.is_empty() {
        s += "## Did training help? On the training scenarios\n\nMean effective travel time on the 100 training scenarios of each case (a failed run counts as 324 s + 100 s), from the training recordings: the kept knowledge base against the manual FLC on the same scenarios and model (epoch 1 of the nn-flc training, nominal widths and every rule).\n\n| N | approach | fitness | knowledge base | training time | failures | manual FLC | failures |\n|---|---|---|---|---|---|---|---|\n";
        for t in &r.training {
            s += &format!(
                "| {} | {} | {} | {} | {:.3} | {} | {} | {} |\n",
                t.obstacles,
                t.approach,
                t.fitness.as_deref().unwrap_or("-"),
                t.kb_id,
                t.mean_training_time_s,
                t.training_failures,
                opt(t.manual_flc_mean_training_time_s),
                t.manual_flc_training_failures
                    .map(|f| f.to_string())
                    .unwrap_or_else(|| "-".into())
            );
        }
        s += "\n";
    }
    if !r.interesting.is_empty() {
        s += "## Runs worth a look\n\n";
        for i in &r.interesting {
            s += &format!("- {}\n  - `{}`\n  - `{}`\n", i.why, i.explain, i.replay);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics() {
        let (m, s) = mean_std(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-12);
        assert!((s - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(percentile(&[1, 2, 3, 4, 5, 6, 7, 8, 9, 10], 50.0), 5.0);
        assert_eq!(percentile(&[1, 2, 3, 4, 5, 6, 7, 8, 9, 10], 99.0), 10.0);
    }
}
