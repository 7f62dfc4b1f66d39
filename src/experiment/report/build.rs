//! Computing the report from the recordings of a directory.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::bail;

use super::read::{file_name, read_all, recordings_in};
use super::stats::{self, mean_std, percentile};
use super::{Cell, Failure, Interesting, Report, RunRow, Skipped, TrainingRow, PAPER_TABLE2};
use crate::control::Approach;
use crate::experiment::{Plan, MANIFEST};
use crate::frame::Outcome;
use crate::record::Recording;
use crate::train::files::TrainingRecording;

/// The "did training help?" rows for the learned approaches among `runs`.
fn training_rows(trainings: &[TrainingRecording], recs: &[Recording]) -> Vec<TrainingRow> {
    let mut seen = std::collections::BTreeSet::new();
    let mut rows = Vec::new();
    for r in recs {
        let Some(digest) = r.config.kb_digest.as_deref() else {
            continue;
        };
        let approach = r.approach;
        if !seen.insert((r.config.obstacles, approach, digest.to_string())) {
            continue;
        }
        let Some(t) = trainings.iter().find(|t| t.result.kb_digest == digest) else {
            continue;
        };
        let (config, result) = (&t.config, &t.result);
        // The manual FLC: epoch 1 of an nn-flc training on the same scenarios and model.
        let manual = trainings.iter().find(|m| {
            m.config.approach == Approach::NnFlc.name()
                && m.config.case == config.case
                && m.config.training.scenarios == config.training.scenarios
                && m.config.model == config.model
        });
        let first = manual
            .and_then(|m| m.progress.first())
            .filter(|p| p.iteration == 1);
        rows.push(TrainingRow {
            obstacles: r.config.obstacles,
            approach,
            fitness: r.config.kb_fitness.clone(),
            kb_id: result.kb_id.clone(),
            training_recording: t.path.display().to_string(),
            mean_training_time_s: result.summary.stats.mean_travel_time_s,
            training_failures: result.summary.stats.failures,
            manual_flc_mean_training_time_s: first.map(|p| p.stats.mean_travel_time_s),
            manual_flc_training_failures: first.map(|p| p.stats.failures),
        });
    }
    rows.sort_by_key(|r| (r.obstacles, r.approach.name()));
    rows
}
/// How a recorded run failed, if it did.
fn failure_of(r: &Recording) -> Option<Failure> {
    match (r.summary.outcome, &r.summary.collision) {
        (Outcome::Reached, _) => None,
        (Outcome::Timeout, _) => Some(Failure::Timeout),
        (Outcome::Collision, Some(c)) if c.from_behind || !c.robot_moving => {
            Some(Failure::CollisionFromBehind)
        }
        (Outcome::Collision, _) => Some(Failure::Collision),
    }
}

/// One recording reduced to its row of the report (`time_limit_s`: the time a failed run
/// counts as, the paper's view).
pub fn run_row(r: &Recording, time_limit_s: f64) -> RunRow {
    let s = &r.summary;
    let failure = failure_of(r);
    let (all_outcome, all_failure) = all_contacts_view(r, failure);
    let with_failures = |o: Outcome| {
        if o == Outcome::Reached {
            s.travel_time_s
        } else {
            time_limit_s
        }
    };
    let approach = r.approach;
    RunRow {
        file: file_name(&r.path),
        approach,
        approach_number: approach.number(),
        obstacles: r.config.obstacles,
        seed: r.config.seed,
        outcome: s.outcome,
        travel_time_s: s.travel_time_s,
        time_with_failures_s: with_failures(s.outcome),
        failure,
        steps: s.steps,
        stalls: s.stalls,
        deadlocks: s.deadlocks,
        ignored_contacts: s.ignored_contacts,
        path_length_m: s.path_length_m,
        all_outcome,
        all_failure,
        all_time_with_failures_s: with_failures(all_outcome),
        unforeseen_bounce: s.collision.as_ref().is_some_and(|c| c.unforeseen_bounce),
        kb_fitness: r.config.kb_fitness.clone(),
        cpu_ns: r.decisions.iter().map(|d| d.cpu_time_ns).collect(),
    }
}

/// Builds the report from the recordings in `dir`: reads them, reduces each to its row,
/// groups the rows into Table 2's cells, and adds the paired comparisons, the training
/// rows, the runs worth a look and what the manifest planned but is missing.
pub fn build(dir: &Path) -> anyhow::Result<(Report, Vec<Recording>)> {
    let (recs, skipped) = readable_recordings(dir)?;
    let first = &recs[0];
    let mut warnings: Vec<String> = recs
        .iter()
        .flat_map(|r| {
            r.warnings
                .iter()
                .map(|w| format!("{}: {w}", file_name(&r.path)))
        })
        .collect();
    let time_limit = first.config.model.time_limit(&first.config.robot);
    let runs: Vec<RunRow> = recs.iter().map(|r| run_row(r, time_limit)).collect();
    let table = table(&runs);
    let missing = missing_runs(dir, &mut warnings);
    let interesting = interesting_runs(dir, &runs);
    let trainings = crate::train::files::training_recordings_for(dir);
    let training = training_rows(&trainings, &recs);
    let paired: Vec<stats::Paired> = runs
        .iter()
        .map(|r| {
            (
                r.obstacles,
                r.approach_number,
                r.approach.name(),
                r.seed,
                r.time_with_failures_s,
            )
        })
        .collect();
    let comparisons = stats::comparisons(&paired);
    let per_run: Vec<_> = recs.iter().map(super::mechanism::run_mechanism).collect();
    let mechanism = super::mechanism::mechanism(&per_run);
    let report = Report {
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
        mechanism,
        training,
        trainings,
    };
    Ok((report, recs))
}

/// The readable recordings of `dir` (at least one) and those left out.
fn readable_recordings(dir: &Path) -> anyhow::Result<(Vec<Recording>, Vec<Skipped>)> {
    let files = recordings_in(dir)?;
    if files.is_empty() {
        bail!(
            "{} holds no recordings (*.mcap); run `navrec experiment --out {}` first",
            dir.display(),
            dir.display()
        );
    }
    let (recs, skipped) = read_all(&files)?;
    if recs.is_empty() {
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
    }
    Ok((recs, skipped))
}

/// Table 2: one cell per N and approach, in that order.
fn table(runs: &[RunRow]) -> Vec<Cell> {
    let mut groups: BTreeMap<(usize, u8), Vec<&RunRow>> = BTreeMap::new();
    for r in runs {
        groups
            .entry((r.obstacles, r.approach_number))
            .or_default()
            .push(r);
    }
    groups
        .iter()
        .map(|(&(n, num), rows)| cell(n, num, rows))
        .collect()
}

/// The cell of the runs `rows` of approach number `num` at N = `n`.
fn cell(n: usize, num: u8, rows: &[&RunRow]) -> Cell {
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
    let count = |k: Failure| rows.iter().filter(|r| r.failure == Some(k)).count();
    let all_times: Vec<f64> = rows.iter().map(|r| r.all_time_with_failures_s).collect();
    Cell {
        obstacles: n,
        approach: rows[0].approach,
        approach_number: num,
        runs: rows.len(),
        reached: ok.len(),
        mean_s: (!ok.is_empty()).then_some(m),
        std_s: (!ok.is_empty()).then_some(s),
        mean_with_failures_s: mf,
        std_with_failures_s: sf,
        timeouts: count(Failure::Timeout),
        collisions: count(Failure::Collision),
        collisions_from_behind: count(Failure::CollisionFromBehind),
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
        kb_fitness: rows[0].kb_fitness.clone(),
        paper_mean_s: paper.map(|p| p.0),
        paper_std_s: paper.map(|p| p.1),
        diff_mean_s: paper.map(|p| mf - p.0),
    }
}

/// The runs the experiment manifest of `dir` planned that are not there (none without a
/// manifest; a warning for a manifest that cannot be read).
fn missing_runs(dir: &Path, warnings: &mut Vec<String>) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return Vec::new();
    };
    match serde_json::from_str::<Plan>(&text) {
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
    }
}

/// The run under the `all` contact policy: a `paper` recording is the same run as under
/// `all` up to its first contact (docs/MODEL.md, Contacts), so the first ignored contact, if any, is where
/// the `all` run ends in a collision (from behind or on a stationary robot). A recording made
/// under `all` is its own view. Returns (outcome, failure kind).
pub fn all_contacts_view(r: &Recording, failure: Option<Failure>) -> (Outcome, Option<Failure>) {
    use crate::frame::EventKind;
    let first_ignored = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::IgnoredContact)
        .map(|e| e.t)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))));
    match (r.config.contacts, first_ignored) {
        (crate::params::ContactPolicy::Paper, Some(_)) => {
            (Outcome::Collision, Some(Failure::CollisionFromBehind))
        }
        _ => (r.summary.outcome, failure),
    }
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
                reached_or(worst.failure)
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
                reached_or(r.failure)
            ),
            explain: format!("navrec explain {d}/{}", r.file),
            replay: format!("navrec replay {d}/{}", r.file),
        });
    }
    out
}

/// `reached`, or how the run failed.
fn reached_or(f: Option<Failure>) -> &'static str {
    f.map_or("reached", Failure::name)
}
