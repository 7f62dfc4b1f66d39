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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::fixtures::{decision, event, recording, summary};
    use crate::frame::{CollisionMsg, EventKind};
    use crate::params::ContactPolicy;

    /// The time a failed run counts as in these tests (the default model's 324 s).
    const LIMIT: f64 = 324.0;

    /// A recording of `approach` among `n` obstacles of scenario `seed`: `outcome` after
    /// `t` s, no stall or deadlock, one decision per CPU time in `cpu_ns`.
    fn run(approach: Approach, n: usize, seed: u64, outcome: Outcome, t: f64) -> Recording {
        let mut r = recording(Vec::new(), Vec::new(), Vec::new());
        r.path = format!("out/{}-n{n}-s{seed}.mcap", approach.name()).into();
        r.approach = approach;
        r.config.obstacles = n;
        r.config.seed = Some(seed);
        r.summary = summary(outcome, t, 0.0);
        r.summary.stalls = 0;
        r.summary.deadlocks = 0;
        r
    }

    fn with_cpu(mut r: Recording, cpu_ns: &[u64]) -> Recording {
        r.decisions = (0u32..)
            .zip(cpu_ns)
            .map(|(i, &c)| {
                let mut d = decision(i);
                d.cpu_time_ns = c;
                d
            })
            .collect();
        r
    }

    fn collided(mut r: Recording, moving: bool, from_behind: bool, bounce: bool) -> Recording {
        r.summary.collision = Some(CollisionMsg {
            obstacle: 2,
            t: r.summary.travel_time_s,
            x: 5.0,
            y: 6.0,
            robot_moving: moving,
            contact_angle_deg: if from_behind { 170.0 } else { 10.0 },
            from_behind,
            unforeseen_bounce: bounce,
        });
        r
    }

    /// The run with an ignored contact (an obstacle hit it from behind) at step 3.
    fn hit_from_behind(mut r: Recording) -> Recording {
        r.events = vec![event(EventKind::IgnoredContact, 3, Some(1))];
        r.summary.ignored_contacts = 1;
        r
    }

    #[test]
    fn a_run_row_counts_a_failure_at_the_time_limit_and_names_how_it_failed() {
        let mut r = with_cpu(run(Approach::Flc, 8, 5, Outcome::Reached, 150.5), &[7, 9]);
        r.summary.steps = 11;
        r.summary.stalls = 2;
        r.summary.deadlocks = 3;
        r.summary.ignored_contacts = 4;
        r.summary.path_length_m = 31.25;
        r.config.kb_fitness = Some("time".into());
        let row = run_row(&r, LIMIT);
        assert_eq!(row.file, "flc-n8-s5.mcap");
        assert_eq!((row.approach, row.approach_number), (Approach::Flc, 2));
        assert_eq!((row.obstacles, row.seed), (8, Some(5)));
        assert_eq!((row.outcome, row.failure), (Outcome::Reached, None));
        assert_eq!(
            (row.travel_time_s, row.time_with_failures_s),
            (150.5, 150.5)
        );
        assert_eq!(
            (row.steps, row.stalls, row.deadlocks, row.ignored_contacts),
            (11, 2, 3, 4)
        );
        assert_eq!(row.path_length_m, 31.25);
        assert_eq!((row.all_outcome, row.all_failure), (Outcome::Reached, None));
        assert_eq!(row.all_time_with_failures_s, 150.5);
        assert!(!row.unforeseen_bounce);
        assert_eq!(row.kb_fitness.as_deref(), Some("time"));
        assert_eq!(row.cpu_ns, vec![7, 9]);

        // A failure counts at the time limit, whatever time the run ended.
        let kind = |r: Recording| {
            let row = run_row(&r, LIMIT);
            assert_eq!(row.time_with_failures_s, LIMIT, "{}", row.file);
            assert_eq!(row.travel_time_s, r.summary.travel_time_s);
            (row.failure, row.unforeseen_bounce)
        };
        let at = |o| run(Approach::Default, 4, 1, o, 200.0);
        assert_eq!(kind(at(Outcome::Timeout)), (Some(Failure::Timeout), false));
        let c = || at(Outcome::Collision);
        assert_eq!(
            kind(collided(c(), true, false, false)),
            (Some(Failure::Collision), false)
        );
        assert_eq!(
            kind(collided(c(), true, false, true)),
            (Some(Failure::Collision), true)
        );
        assert_eq!(
            kind(collided(c(), true, true, false)),
            (Some(Failure::CollisionFromBehind), false),
            "hit from behind"
        );
        assert_eq!(
            kind(collided(c(), false, false, false)),
            (Some(Failure::CollisionFromBehind), false),
            "hit while standing"
        );
    }

    #[test]
    fn a_paper_run_with_an_ignored_contact_is_a_collision_under_all_contacts() {
        let r = hit_from_behind(run(Approach::Default, 4, 1, Outcome::Reached, 150.0));
        let row = run_row(&r, LIMIT);
        assert_eq!((row.outcome, row.failure), (Outcome::Reached, None));
        assert_eq!(row.time_with_failures_s, 150.0);
        assert_eq!(
            (row.all_outcome, row.all_failure),
            (Outcome::Collision, Some(Failure::CollisionFromBehind))
        );
        assert_eq!(row.all_time_with_failures_s, LIMIT);
        // Recorded under `all`, a run is its own view (there, the contact would have ended it).
        let mut all = r.clone();
        all.config.contacts = ContactPolicy::All;
        let row = run_row(&all, LIMIT);
        assert_eq!((row.all_outcome, row.all_failure), (Outcome::Reached, None));
        assert_eq!(row.all_time_with_failures_s, 150.0);
        // A timeout stays a timeout under `all` when nothing touched it.
        let t = run(Approach::Default, 4, 1, Outcome::Timeout, 324.0);
        assert_eq!(
            all_contacts_view(&t, Some(Failure::Timeout)),
            (Outcome::Timeout, Some(Failure::Timeout))
        );
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn table_2_has_one_cell_per_n_and_approach_with_its_means_counts_and_the_papers_numbers() {
        let mut recs = [
            run(Approach::Default, 8, 1, Outcome::Reached, 160.0),
            collided(
                run(Approach::Flc, 4, 1, Outcome::Collision, 90.0),
                true,
                false,
                true,
            ),
            with_cpu(
                run(Approach::Default, 4, 1, Outcome::Reached, 150.0),
                &[10_000, 30_000],
            ),
            collided(
                run(Approach::Flc, 4, 2, Outcome::Collision, 120.0),
                false,
                false,
                false,
            ),
            with_cpu(
                hit_from_behind(run(Approach::Default, 4, 2, Outcome::Reached, 170.0)),
                &[20_000],
            ),
            run(Approach::VelocityObstacle, 4, 1, Outcome::Reached, 140.0),
            run(Approach::Default, 4, 3, Outcome::Timeout, 324.0),
        ];
        recs[1].config.kb_fitness = Some("flc fitness".into());
        recs[2].summary.stalls = 2;
        recs[4].summary.stalls = 1;
        recs[4].summary.deadlocks = 1;
        let rows: Vec<RunRow> = recs.iter().map(|r| run_row(r, LIMIT)).collect();
        let cells = table(&rows);
        let keys: Vec<(usize, u8, usize)> = cells
            .iter()
            .map(|c| (c.obstacles, c.approach_number, c.runs))
            .collect();
        assert_eq!(keys, [(4, 1, 3), (4, 2, 2), (4, 7, 1), (8, 1, 1)]);

        // Default at N = 4: 150 and 170 s reached, one timeout (324 s with failures).
        let d = &cells[0];
        assert_eq!(d.approach, Approach::Default);
        assert_eq!(d.reached, 2);
        assert_eq!(d.mean_s, Some(160.0));
        assert!(close(d.std_s.unwrap(), 200f64.sqrt()), "{:?}", d.std_s);
        let mf = (150.0 + 170.0 + 324.0) / 3.0;
        assert!(close(d.mean_with_failures_s, mf));
        let var = [150.0, 170.0, 324.0]
            .iter()
            .map(|x: &f64| (x - mf).powi(2))
            .sum::<f64>()
            / 2.0;
        assert!(close(d.std_with_failures_s, var.sqrt()));
        assert_eq!(
            (d.timeouts, d.collisions, d.collisions_from_behind),
            (1, 0, 0)
        );
        assert_eq!((d.stalls, d.deadlocks), (3, 1));
        // CPU times 10, 20, 30 us: median rank 2, 99th percentile rank 3.
        assert_eq!((d.cpu_median_us, d.cpu_p99_us), (20.0, 30.0));
        // Under `all`, the 170 s run hit from behind is a collision at 324 s.
        assert_eq!((d.all_reached, d.all_collisions), (1, 1));
        assert!(close(
            d.all_mean_with_failures_s,
            (150.0 + 324.0 + 324.0) / 3.0
        ));
        assert_eq!(d.unforeseen_bounce_collisions, 0);
        assert_eq!(d.kb_fitness, None);
        assert_eq!(
            (d.paper_mean_s, d.paper_std_s),
            (Some(193.015), Some(71.205))
        );
        assert!(close(d.diff_mean_s.unwrap(), mf - 193.015));

        // The FLC at N = 4: a frontal collision after a bounce, one while standing.
        let f = &cells[1];
        assert_eq!(f.approach, Approach::Flc);
        assert_eq!((f.reached, f.mean_s, f.std_s), (0, None, None));
        assert_eq!(
            (f.mean_with_failures_s, f.std_with_failures_s),
            (LIMIT, 0.0)
        );
        assert_eq!(
            (f.timeouts, f.collisions, f.collisions_from_behind),
            (0, 1, 1)
        );
        assert_eq!((f.all_reached, f.all_collisions), (0, 2));
        assert_eq!(f.unforeseen_bounce_collisions, 1);
        assert_eq!(f.kb_fitness.as_deref(), Some("flc fitness"));
        assert_eq!(
            (f.paper_mean_s, f.paper_std_s),
            (Some(165.206), Some(39.056))
        );
        assert_eq!((f.stalls, f.deadlocks), (0, 0));
        assert_eq!((f.cpu_median_us, f.cpu_p99_us), (0.0, 0.0), "no decisions");

        // Approach 7 is not in the paper; one run has no spread.
        let v = &cells[2];
        assert_eq!(
            (v.paper_mean_s, v.paper_std_s, v.diff_mean_s),
            (None, None, None)
        );
        assert_eq!((v.mean_s, v.std_s), (Some(140.0), Some(0.0)));
        assert_eq!(cells[3].paper_mean_s, Some(206.432));
    }

    #[test]
    fn the_runs_worth_a_look_are_the_widest_spreads_then_the_stalled_runs() {
        let mut recs = Vec::new();
        // Seven scenarios at N = 4, the spread between the two approaches growing with the
        // seed (seed s: 10 s times s); one run alone at N = 8.
        for seed in 1..=7u64 {
            let worst = 140.0 + 10.0 * seed as f64;
            recs.push(run(Approach::Default, 4, seed, Outcome::Reached, 140.0));
            recs.push(run(Approach::Flc, 4, seed, Outcome::Reached, worst));
        }
        recs[13] = run(Approach::Flc, 4, 7, Outcome::Timeout, 300.0);
        recs.push(run(Approach::GaFlc, 8, 1, Outcome::Reached, 150.0));
        recs[0].summary.stalls = 1;
        recs[3].summary.deadlocks = 2;
        let rows: Vec<RunRow> = recs.iter().map(|r| run_row(r, LIMIT)).collect();
        let out = interesting_runs(Path::new("exp"), &rows);
        let why: Vec<&str> = out.iter().map(|i| i.why.as_str()).collect();
        assert_eq!(
            why,
            [
                "N=4 seed 7: default took 140.0 s, flc 324.0 s (timeout), a spread of 184.0 s",
                "N=4 seed 6: default took 140.0 s, flc 200.0 s (reached), a spread of 60.0 s",
                "N=4 seed 5: default took 140.0 s, flc 190.0 s (reached), a spread of 50.0 s",
                "N=4 seed 4: default took 140.0 s, flc 180.0 s (reached), a spread of 40.0 s",
                "N=4 seed 3: default took 140.0 s, flc 170.0 s (reached), a spread of 30.0 s",
                "default-n4-s1.mcap: 1 stalls, 0 deadlocks, reached",
                "flc-n4-s2.mcap: 0 stalls, 2 deadlocks, reached",
            ]
        );
        assert_eq!(
            out[0].explain,
            "navrec diff exp/default-n4-s7.mcap exp/flc-n4-s7.mcap"
        );
        assert_eq!(
            out[0].replay,
            "navrec replay exp/default-n4-s7.mcap exp/flc-n4-s7.mcap"
        );
        assert_eq!(out[5].explain, "navrec explain exp/default-n4-s1.mcap");
        assert_eq!(out[6].replay, "navrec replay exp/flc-n4-s2.mcap");
    }

    #[test]
    fn the_manifests_runs_not_in_the_folder_are_missing() {
        let dir = tempfile::tempdir().unwrap();
        let mut warnings = Vec::new();
        assert!(missing_runs(dir.path(), &mut warnings).is_empty());
        assert!(warnings.is_empty(), "no manifest: nothing to say");
        let planned = |file: &str| crate::experiment::PlannedRun {
            file: file.into(),
            approach: Approach::Default,
            obstacles: 4,
            seed: 1,
        };
        let plan = Plan {
            navrec_version: "0".into(),
            obstacles: vec![4],
            test_scenarios: 3,
            seed: 1,
            approaches: vec![Approach::Default],
            model: crate::params::ModelParams::default(),
            runs: vec![planned("a.mcap"), planned("b.mcap"), planned("c.mcap")],
        };
        std::fs::write(
            dir.path().join(MANIFEST),
            serde_json::to_string(&plan).unwrap(),
        )
        .unwrap();
        std::fs::write(dir.path().join("b.mcap"), b"").unwrap();
        assert_eq!(
            missing_runs(dir.path(), &mut warnings),
            ["a.mcap", "c.mcap"]
        );
        assert!(warnings.is_empty());
        std::fs::write(dir.path().join(MANIFEST), "{").unwrap();
        assert!(missing_runs(dir.path(), &mut warnings).is_empty());
        assert_eq!(warnings.len(), 1);
        assert!(
            warnings[0].starts_with(&format!("{MANIFEST} is not a valid experiment manifest (")),
            "{}",
            warnings[0]
        );
        assert!(
            warnings[0].ends_with("); missing runs are not listed"),
            "{}",
            warnings[0]
        );
    }

    #[test]
    fn a_learned_run_is_set_beside_its_training_and_the_manual_flc_on_the_same_scenarios() {
        let dir = tempfile::tempdir().unwrap();
        let trainings = crate::train::files::training_recordings_for(dir.path());
        let learned = |a: Approach| {
            trainings
                .iter()
                .find(|t| t.config.approach == a.name())
                .unwrap_or_else(|| panic!("a shipped {a} training"))
        };
        let (ga, nn) = (learned(Approach::GaFlc), learned(Approach::NnFlc));
        let of = |a: Approach, n: usize, seed: u64, t: &TrainingRecording| {
            let mut r = run(a, n, seed, Outcome::Reached, 150.0);
            r.config.kb_digest = Some(t.result.kb_digest.clone());
            r.config.kb_fitness = Some(format!("{a} fitness"));
            r
        };
        let mut unknown = of(Approach::GaAnfis, 4, 1, ga);
        unknown.config.kb_digest = Some("no such digest".into());
        let recs = [
            of(Approach::NnFlc, 8, 1, nn),
            of(Approach::GaFlc, 8, 1, ga),
            of(Approach::GaFlc, 8, 2, ga), // the same N, approach and knowledge base
            of(Approach::GaFlc, 4, 1, ga),
            unknown,
            run(Approach::Flc, 4, 1, Outcome::Reached, 150.0), // no knowledge base
        ];
        // Trainings that are not the manual FLC on the same scenarios, listed first: an
        // nn-flc training of another case, and another approach's on the same scenarios.
        let decoy = |t: &TrainingRecording, name: &str| {
            let mut d = t.clone();
            d.result.kb_digest = name.into();
            d.progress.truncate(1);
            d.progress[0].stats.mean_travel_time_s = 999.0;
            d.progress[0].stats.failures = 99;
            d
        };
        let mut other_case = decoy(nn, "nn-flc of another case");
        other_case.config.case += 1;
        let mut all = vec![other_case, decoy(ga, "ga-flc on the same scenarios")];
        all.extend(trainings.iter().cloned());
        let rows = training_rows(&all, &recs);
        let keys: Vec<(usize, Approach)> = rows.iter().map(|r| (r.obstacles, r.approach)).collect();
        assert_eq!(
            keys,
            [
                (4, Approach::GaFlc),
                (8, Approach::GaFlc),
                (8, Approach::NnFlc)
            ],
            "one row per N, approach and knowledge base, sorted by N then name"
        );
        let manual = nn
            .progress
            .first()
            .filter(|p| p.iteration == 1)
            .expect("epoch 1");
        for row in &rows {
            let t = if row.approach == Approach::GaFlc {
                ga
            } else {
                nn
            };
            assert_eq!(row.fitness, Some(format!("{} fitness", row.approach)));
            assert_eq!(row.kb_id, t.result.kb_id);
            assert_eq!(row.training_recording, t.path.display().to_string());
            assert_eq!(
                row.mean_training_time_s,
                t.result.summary.stats.mean_travel_time_s
            );
            assert_eq!(row.training_failures, t.result.summary.stats.failures);
            let same_set = nn.config.case == t.config.case
                && nn.config.training.scenarios == t.config.training.scenarios
                && nn.config.model == t.config.model;
            assert!(same_set, "the shipped trainings share their scenarios");
            assert_eq!(
                row.manual_flc_mean_training_time_s,
                Some(manual.stats.mean_travel_time_s)
            );
            assert_eq!(
                row.manual_flc_training_failures,
                Some(manual.stats.failures)
            );
        }
    }

    #[test]
    fn the_report_of_a_folder_reads_its_recordings_and_says_what_it_left_out() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let e = build(d).unwrap_err().to_string();
        let shown = d.display();
        assert_eq!(
            e,
            format!(
                "{shown} holds no recordings (*.mcap); run `navrec experiment --out {shown}` first"
            )
        );
        std::fs::write(d.join("bad.mcap"), b"not a recording").unwrap();
        let e = build(d).unwrap_err().to_string();
        let head = format!("none of the 1 recordings in {shown} can be read:\n  bad.mcap: ");
        assert!(e.starts_with(&head), "{e}");
        // Two of the shipped samples beside it: the report of those two, the bad one listed.
        let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings");
        for f in ["default-n8-s1000011.mcap", "flc-n8-s1000011.mcap"] {
            std::fs::copy(samples.join(f), d.join(f)).unwrap();
        }
        let (report, recs) = build(d).unwrap();
        assert_eq!(recs.len(), 2);
        let files: Vec<&str> = report.runs.iter().map(|r| r.file.as_str()).collect();
        assert_eq!(files, ["default-n8-s1000011.mcap", "flc-n8-s1000011.mcap"]);
        let skipped: Vec<&str> = report.skipped.iter().map(|s| s.file.as_str()).collect();
        assert_eq!(skipped, ["bad.mcap"]);
        assert_eq!(report.time_limit_s, LIMIT);
        assert_eq!(report.format_version, recs[0].config.format_version);
        assert_eq!(report.dir, d);
        for (row, r) in report.runs.iter().zip(&recs) {
            let expected = run_row(r, LIMIT);
            assert_eq!(
                (row.approach, row.travel_time_s, row.time_with_failures_s),
                (
                    expected.approach,
                    expected.travel_time_s,
                    expected.time_with_failures_s
                )
            );
        }
        let cells: Vec<(usize, u8)> = report
            .table
            .iter()
            .map(|c| (c.obstacles, c.approach_number))
            .collect();
        assert_eq!(cells, [(8, 1), (8, 2)]);
        assert!(report.missing.is_empty() && report.warnings.is_empty());
        // One scenario, both approaches: one paired comparison of the two.
        assert_eq!(report.comparisons.len(), 1, "{:?}", report.comparisons);
    }
}
