//! The analysis of `diff`: checks that both recordings ran the same scenario, aligns
//! decisions by step (and robot states by simulated time), finds every step that differs by
//! aspect, compares every other message, and weighs the outcomes. The words come from
//! `words::diff`.

use std::collections::BTreeMap;

use serde_json::Value;

use super::types::*;
use crate::analysis::compare::{brief, json_diff, states_diff, strip, to_value, topic_diff};
use crate::analysis::words::diff::{aspect_words, constraints_words, events_words, explanation};
use crate::analysis::AnalysisError;
use crate::frame::*;
use crate::record::Recording;

/// Keys never compared: wall-clock and build identity.
const CPU_KEYS: [&str; 3] = ["cpu_time_ns", "cpu_time_ns_mean", "cpu_time_ns_max"];
const BUILD_KEYS: [&str; 2] = ["navrec_version", "cpu_timing"];

/// Differences of a section of the configuration, as `path: a vs b` lines.
fn config_lines(section: &str, a: &Value, b: &Value, tol: f64) -> Vec<String> {
    let mut out = Vec::new();
    json_diff(a, b, tol, section, &mut out, 12);
    out.iter()
        .map(|d| {
            format!(
                "{}: {} vs {}",
                d.path.trim_start_matches('.'),
                brief(&d.a),
                brief(&d.b)
            )
        })
        .collect()
}

/// How the scenarios of two configurations differ (scenario, model, robot); empty when same.
pub fn scenario_differences(a: &RunConfig, b: &RunConfig) -> Vec<String> {
    let (sa, sb) = (&a.scenario, &b.scenario);
    let mut out = Vec::new();
    let seed = |s: Option<u64>| s.map(|s| s.to_string()).unwrap_or_else(|| "custom".into());
    if sa.seed != sb.seed {
        out.push(format!(
            "scenario.seed: {} vs {}",
            seed(sa.seed),
            seed(sb.seed)
        ));
    }
    if sa.obstacles.len() != sb.obstacles.len() {
        out.push(format!(
            "scenario.obstacles: {} vs {} obstacles",
            sa.obstacles.len(),
            sb.obstacles.len()
        ));
    }
    if out.is_empty() {
        out.extend(config_lines("scenario", &to_value(sa), &to_value(sb), 0.0));
    } else if sa.obstacles != sb.obstacles && sa.obstacles.len() == sb.obstacles.len() {
        out.push("scenario.obstacles: different".into());
    }
    out.extend(config_lines(
        "model",
        &to_value(&a.model),
        &to_value(&b.model),
        0.0,
    ));
    out.extend(config_lines(
        "robot",
        &to_value(&a.robot),
        &to_value(&b.robot),
        0.0,
    ));
    out
}

fn run_info(r: &Recording) -> RunInfo {
    RunInfo {
        file: r.path.display().to_string(),
        approach: r.config.approach.clone(),
        kb_id: r.config.kb_id.clone(),
        seed: r.config.seed,
        obstacles: r.config.obstacles,
        format_version: r.config.format_version,
    }
}

fn figures(s: &SummaryMsg) -> RunFigures {
    RunFigures {
        outcome: s.outcome,
        travel_time_s: s.travel_time_s,
        steps: s.steps,
        stalls: s.stalls,
        deadlocks: s.deadlocks,
        collisions: s.collisions,
        path_length_m: s.path_length_m,
        distance_to_goal_m: s.distance_to_goal_m,
    }
}

fn pick(v: &Value, keys: &[&str]) -> Value {
    if keys.len() == 1 {
        return v.get(keys[0]).cloned().unwrap_or(Value::Null);
    }
    let mut m = serde_json::Map::new();
    for k in keys {
        m.insert((*k).to_string(), v.get(*k).cloned().unwrap_or(Value::Null));
    }
    Value::Object(m)
}

/// Compares two decisions (with their constraints and events); empty when the same.
pub(super) fn step_fields(
    a: &DecisionMsg,
    b: &DecisionMsg,
    ca: Option<&ConstraintsMsg>,
    cb: Option<&ConstraintsMsg>,
    ea: &[&EventMsg],
    eb: &[&EventMsg],
    opts: &DiffOptions,
) -> Vec<FieldDiff> {
    let tol = opts.tolerance;
    let va = to_value(a);
    let vb = to_value(b);
    let mut fields = Vec::new();
    for aspect in Aspect::DECISION {
        let keys = aspect.keys();
        let (pa, pb) = (pick(&va, keys), pick(&vb, keys));
        let mut d = Vec::new();
        json_diff(&pa, &pb, tol, "", &mut d, 1);
        if let Some(first) = d.first() {
            let path = if keys.len() == 1 {
                let rest = if first.path == "." {
                    ""
                } else {
                    first.path.as_str()
                };
                format!(".{}{rest}", keys[0])
            } else {
                first.path.clone()
            };
            let text = aspect_words(aspect, a, b, first);
            fields.push(FieldDiff {
                field: aspect,
                path,
                a: pa,
                b: pb,
                text,
            });
        }
    }
    if opts.include_cpu && a.cpu_time_ns != b.cpu_time_ns {
        fields.push(FieldDiff {
            field: Aspect::Cpu,
            path: ".cpu_time_ns".into(),
            a: Value::from(a.cpu_time_ns),
            b: Value::from(b.cpu_time_ns),
            text: format!("CPU {} ns vs {} ns", a.cpu_time_ns, b.cpu_time_ns),
        });
    }
    let (vca, vcb) = (to_value(&ca), to_value(&cb));
    let mut d = Vec::new();
    json_diff(&vca, &vcb, tol, "", &mut d, 1);
    if let Some(first) = d.first() {
        let text = constraints_words(ca, cb, first, tol);
        fields.push(FieldDiff {
            field: Aspect::Constraints,
            path: first.path.clone(),
            a: vca,
            b: vcb,
            text,
        });
    }
    let (vea, veb) = (to_value(&ea), to_value(&eb));
    let mut d = Vec::new();
    json_diff(&vea, &veb, tol, "", &mut d, 1);
    if let Some(first) = d.first() {
        fields.push(FieldDiff {
            field: Aspect::Events,
            path: first.path.clone(),
            text: events_words(ea, eb),
            a: vea,
            b: veb,
        });
    }
    fields
}

/// Compares two recordings.
pub fn diff(a: &Recording, b: &Recording, opts: &DiffOptions) -> Result<DiffReport, AnalysisError> {
    let scenario = comparable(&a.config, &b.config, opts)?;
    let tol = opts.tolerance;
    let mut ignore: Vec<&str> = BUILD_KEYS.to_vec();
    if !opts.include_cpu {
        ignore.extend(CPU_KEYS);
    }
    let config_differences = config_differences(a, b, &ignore, tol);
    let steps = align_steps(a, b, opts);
    let topics_diff = topic_diffs(a, b, &ignore, tol);
    let same = steps.divergences.is_empty()
        && steps.only_in_a.is_empty()
        && steps.only_in_b.is_empty()
        && topics_diff.iter().all(|t| t.differing == 0);
    let consequences = consequences(&a.summary, &b.summary);
    let mut report = DiffReport {
        a: run_info(a),
        b: run_info(b),
        tolerance: tol,
        same,
        scenario_differences: scenario,
        config_differences,
        aligned_steps: steps.aligned,
        first_divergence: steps.divergences.first().cloned(),
        divergences: steps.divergences,
        only_in_a: steps.only_in_a,
        only_in_b: steps.only_in_b,
        topics: topics_diff,
        consequences,
        explanation: String::new(),
    };
    report.explanation = explanation(a, b, &report);
    Ok(report)
}

/// Whether the two recordings can be compared: formats that compare message by message and
/// the same scenario (unless forced); the scenario differences (empty when the same).
pub(super) fn comparable(
    a: &RunConfig,
    b: &RunConfig,
    opts: &DiffOptions,
) -> Result<Vec<String>, AnalysisError> {
    // Format 3 only added the world (`model.world`), which format-2 recordings read back as
    // the default world they were made in: those two compare message by message.
    let (va, vb) = (a.format_version, b.format_version);
    if va != vb && (va < 2 || vb < 2) {
        return Err(AnalysisError::DifferentFormat { a: va, b: vb });
    }
    let scenario = scenario_differences(a, b);
    if !scenario.is_empty() && !opts.force {
        return Err(AnalysisError::DifferentScenario {
            differences: scenario,
        });
    }
    Ok(scenario)
}

/// Differences of the configurations apart from scenario, model and robot (and the keys
/// in `ignore`).
fn config_differences(a: &Recording, b: &Recording, ignore: &[&str], tol: f64) -> Vec<String> {
    let cfg = |r: &Recording| {
        let mut v = strip(to_value(&r.config), ignore);
        if let Value::Object(m) = &mut v {
            for k in ["scenario", "model", "robot"] {
                m.remove(k);
            }
        }
        v
    };
    config_lines("", &cfg(a), &cfg(b), tol)
}

/// The decisions of two recordings aligned by step.
struct StepAlignment {
    /// Steps in both.
    aligned: usize,
    /// The aligned steps that differ, in step order.
    divergences: Vec<StepDiff>,
    only_in_a: Vec<u32>,
    only_in_b: Vec<u32>,
}

/// Aligns the decisions by step and compares each pair with its constraints and events.
fn align_steps(a: &Recording, b: &Recording, opts: &DiffOptions) -> StepAlignment {
    let cons = |r: &'_ Recording| -> BTreeMap<u32, usize> {
        r.constraints
            .iter()
            .enumerate()
            .map(|(i, c)| (c.step, i))
            .collect()
    };
    let (cons_a, cons_b) = (cons(a), cons(b));
    let by_step_b: BTreeMap<u32, usize> = b
        .decisions
        .iter()
        .enumerate()
        .map(|(i, d)| (d.step, i))
        .collect();
    let steps_a: Vec<u32> = a.decisions.iter().map(|d| d.step).collect();
    let only_in_a: Vec<u32> = steps_a
        .iter()
        .copied()
        .filter(|s| !by_step_b.contains_key(s))
        .collect();
    let only_in_b: Vec<u32> = b
        .decisions
        .iter()
        .map(|d| d.step)
        .filter(|s| !steps_a.contains(s))
        .collect();
    let events_at = |r: &'_ Recording, k: u32| -> Vec<EventMsg> {
        r.events.iter().filter(|e| e.step == k).cloned().collect()
    };
    let mut divergences = Vec::new();
    let mut aligned = 0;
    for da in &a.decisions {
        let Some(&ib) = by_step_b.get(&da.step) else {
            continue;
        };
        aligned += 1;
        let db = &b.decisions[ib];
        let ca = cons_a.get(&da.step).map(|&i| &a.constraints[i]);
        let cb = cons_b.get(&db.step).map(|&i| &b.constraints[i]);
        let (ea, eb) = (events_at(a, da.step), events_at(b, db.step));
        let ea: Vec<&EventMsg> = ea.iter().collect();
        let eb: Vec<&EventMsg> = eb.iter().collect();
        let fields = step_fields(da, db, ca, cb, &ea, &eb, opts);
        if !fields.is_empty() {
            divergences.push(StepDiff {
                step: da.step,
                t_a: da.t,
                t_b: db.t,
                fields,
            });
        }
    }
    StepAlignment {
        aligned,
        divergences,
        only_in_a,
        only_in_b,
    }
}

/// Every topic compared message by message (the keys in `ignore` left out).
fn topic_diffs(a: &Recording, b: &Recording, ignore: &[&str], tol: f64) -> Vec<TopicDiff> {
    let config = |r: &Recording| strip(to_value(&r.config), ignore);
    vec![
        topic_diff(
            topics::CONFIG,
            &[config(a)],
            &[config(b)],
            |_| 0.0,
            &[],
            tol,
        ),
        topic_diff(
            topics::OBSTACLES,
            &a.obstacles,
            &b.obstacles,
            |m| m.t,
            &[],
            tol,
        ),
        states_diff(&a.states, &b.states, tol),
        topic_diff(
            topics::DECISION,
            &a.decisions,
            &b.decisions,
            |m| m.t,
            ignore,
            tol,
        ),
        topic_diff(
            topics::CONSTRAINTS,
            &a.constraints,
            &b.constraints,
            |m| m.t,
            &[],
            tol,
        ),
        topic_diff(topics::EVENTS, &a.events, &b.events, |m| m.t, &[], tol),
        topic_diff(
            topics::SUMMARY,
            std::slice::from_ref(&a.summary),
            std::slice::from_ref(&b.summary),
            |m| m.travel_time_s,
            ignore,
            tol,
        ),
    ]
}

fn outcome_rank(f: &RunFigures) -> (u8, f64) {
    match f.outcome {
        Outcome::Reached => (0, f.travel_time_s),
        // A timeout is better than a collision (the robot is intact), nearer G is better.
        Outcome::Timeout => (1, f.distance_to_goal_m),
        Outcome::Collision => (2, f.distance_to_goal_m),
    }
}

/// The two runs' figures, and which did better: reaching G beats a timeout, which beats a
/// collision; then the shorter travel time, or (neither reached G) the smaller distance left.
pub(super) fn consequences(a: &SummaryMsg, b: &SummaryMsg) -> Consequences {
    let (fa, fb) = (figures(a), figures(b));
    let (ra, rb) = (outcome_rank(&fa), outcome_rank(&fb));
    let better = match ra.0.cmp(&rb.0) {
        std::cmp::Ordering::Less => Some("a"),
        std::cmp::Ordering::Greater => Some("b"),
        std::cmp::Ordering::Equal if (ra.1 - rb.1).abs() > 1e-6 => {
            Some(if ra.1 < rb.1 { "a" } else { "b" })
        }
        std::cmp::Ordering::Equal => None,
    };
    Consequences {
        a: fa,
        b: fb,
        better: better.map(String::from),
    }
}
