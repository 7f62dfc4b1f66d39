//! Time series and text of one recording under its root: planner inputs and outputs, the
//! avoidance correction, every constraint as its ratio to its limit (the raw values are in
//! the decision table), the fired rules with their strengths (one series per rule), the
//! readable decision table of each step (written by `markdown`), and the event log. Every
//! entity is sent as columns.

use std::collections::BTreeMap;

use rerun::components::{MediaType, Text};
use rerun::{RecordingStream, Scalars, SeriesLines, TextDocument, TextLog, TextLogLevel};

use super::columns::{both, send, Times};
use super::markdown::decision_markdown;
use super::{Palette, ReplayError, Run};
use crate::frame::{ConstraintsMsg, DecisionMsg, EventKind, EventMsg, FiredRuleMsg};
use crate::robot::ConstraintCheck;

/// Entity name of a rule's strength series, e.g. `r07_VN_AL`.
pub fn rule_entity(rule: &FiredRuleMsg) -> String {
    format!(
        "r{:02}_{}_{}",
        rule.rule,
        sanitize(&rule.antecedents[0]),
        sanitize(&rule.antecedents[1])
    )
}

fn sanitize(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// Whether a check's limit is a lower bound (the value must stay at or above it). The
/// others are upper bounds. Names as `robot` records them.
pub const LOWER_BOUNDS: [&str; 5] = [
    "curvature_speed_mps",
    "turn_speed_mps",
    "accel_min_mps2",
    "cruise_speed_min_mps",
    "field_clearance_m",
];

/// A check as a ratio to its limit, so that every check shares one axis: 1 = at the limit,
/// above 1 = violated. `value / limit` for an upper bound, `limit / value` for a lower one;
/// none where that is not a finite number or the limit is zero (the field clearance: its
/// value stays in the decision panel).
pub fn limit_ratio(c: &ConstraintCheck) -> Option<f64> {
    let r = if LOWER_BOUNDS.contains(&c.name.as_ref()) {
        c.limit / c.value
    } else {
        c.value / c.limit
    };
    (c.limit != 0.0 && r.is_finite()).then_some(r)
}

/// Every rule that fires somewhere in the run: entity name -> label.
fn rule_names(decisions: &[DecisionMsg]) -> BTreeMap<String, String> {
    decisions
        .iter()
        .flat_map(|d| d.fired_rules.iter())
        .map(|r| (rule_entity(r), r.label.clone()))
        .collect()
}

/// Sends the scalar rows of `entity`, one value a row for each series in `names`, with the
/// series names and colors in the same chunk (a static style would be a chunk of its own).
fn series(
    rec: &RecordingStream,
    entity: &str,
    times: &Times,
    values: Vec<f64>,
    names: &[String],
    colors: &[u32],
) -> Result<usize, ReplayError> {
    let (n, k) = (times.len(), names.len());
    let per_row = || std::iter::repeat_n(k, n);
    send(
        rec,
        entity,
        times,
        both(
            Scalars::update_fields()
                .with_scalars(values)
                .columns(per_row()),
            SeriesLines::update_fields()
                .with_names((0..n).flat_map(|_| names.iter().cloned()))
                .with_colors((0..n).flat_map(|_| colors.iter().copied()))
                .columns(per_row()),
        ),
    )
}

/// Names `<run> <what>` of a run's series.
fn names(run: &Run, what: &[&str]) -> Vec<String> {
    what.iter().map(|w| format!("{} {w}", run.series)).collect()
}

/// Inputs, outputs with the correction, rule strengths (0 for rules that fired at other
/// steps) and the readable decision table of every decision of a run.
pub fn log_decisions(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let mut times = Times::stepped();
    for d in &run.rec.decisions {
        times.push(d.step, d.t);
    }
    Ok(log_inputs(rec, run)?
        + log_outputs(rec, run, &times)?
        + log_rule_strengths(rec, run, &times)?
        + log_decision_tables(rec, run, &times)?)
}

/// The planner inputs (distance and angle) at the steps that had a critical obstacle.
fn log_inputs(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let mut with_inputs = Times::stepped();
    let mut inputs = Vec::new();
    for d in &run.rec.decisions {
        if let Some(i) = &d.inputs {
            with_inputs.push(d.step, d.t);
            inputs.extend([i.distance_m, i.angle_deg]);
        }
    }
    series(
        rec,
        &run.ent("plots/inputs"),
        &with_inputs,
        inputs,
        &names(run, &["distance (m)", "angle (deg)"]),
        &[Palette::robot(run.index), Palette::second(run.index)],
    )
}

/// The planned and final deviation with the avoidance's correction, and the planned and
/// final acceleration, on the decision rows `times`.
fn log_outputs(rec: &RecordingStream, run: &Run, times: &Times) -> Result<usize, ReplayError> {
    let decisions = &run.rec.decisions;
    let (first, second) = (Palette::robot(run.index), Palette::second(run.index));
    let rows = series(
        rec,
        &run.ent("plots/outputs/deviation_deg"),
        times,
        decisions
            .iter()
            .flat_map(|d| {
                [
                    d.outputs.deviation_deg,
                    d.final_deviation_deg,
                    d.avoidance.correction_deg,
                ]
            })
            .collect(),
        &names(
            run,
            &[
                "planned deviation (deg)",
                "final deviation (deg)",
                "avoidance correction (deg)",
            ],
        ),
        &[first, second, 0x2CA02CFF],
    )?;
    Ok(rows
        + series(
            rec,
            &run.ent("plots/outputs/accel_mps2"),
            times,
            decisions
                .iter()
                .flat_map(|d| [d.outputs.accel, d.final_accel])
                .collect(),
            &names(run, &["planned accel (m/s^2)", "final accel (m/s^2)"]),
            &[first, second],
        )?)
}

/// Rule strengths: one series per rule that fires in the run, in one entity (nothing when
/// no rule fires).
fn log_rule_strengths(
    rec: &RecordingStream,
    run: &Run,
    times: &Times,
) -> Result<usize, ReplayError> {
    let decisions = &run.rec.decisions;
    let rules = rule_names(decisions);
    if rules.is_empty() {
        return Ok(0);
    }
    let strengths = decisions
        .iter()
        .flat_map(|d| {
            rules.keys().map(move |name| {
                d.fired_rules
                    .iter()
                    .filter(|r| &rule_entity(r) == name)
                    .map(|r| r.strength)
                    .fold(0.0, f64::max)
            })
        })
        .collect();
    let labels: Vec<&str> = rules.values().map(String::as_str).collect();
    let colors: Vec<u32> = (0..labels.len()).map(Palette::rule).collect();
    series(
        rec,
        &run.ent("plots/rules"),
        times,
        strengths,
        &names(run, &labels),
        &colors,
    )
}

/// The readable decision table ([`decision_markdown`]) of every step.
fn log_decision_tables(
    rec: &RecordingStream,
    run: &Run,
    times: &Times,
) -> Result<usize, ReplayError> {
    let constraints: BTreeMap<u32, &ConstraintsMsg> =
        run.rec.constraints.iter().map(|c| (c.step, c)).collect();
    let texts: Vec<Text> = run
        .rec
        .decisions
        .iter()
        .map(|d| Text::from(decision_markdown(run, d, constraints.get(&d.step).copied())))
        .collect();
    let n = texts.len();
    send(
        rec,
        &run.ent("decision"),
        times,
        TextDocument::update_fields()
            .with_many_text(texts)
            .with_many_media_type(std::iter::repeat_n(MediaType::markdown(), n))
            .columns_of_unit_batches(),
    )
}

/// Every constraint check of a run as its ratio to its limit ([`limit_ratio`]), one series
/// per check in one entity, at every step with checks; 0 at a step that did not make the
/// check (a straight step makes no turn checks: nothing of them is used).
pub fn log_constraints(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let names_ = plotted_checks(run.rec);
    if names_.is_empty() {
        return Ok(0);
    }
    let mut times = Times::stepped();
    let mut values = Vec::new();
    for m in &run.rec.constraints {
        times.push(m.step, m.t);
        values.extend(names_.iter().map(|n| {
            m.checks
                .iter()
                .find(|c| &c.name == n)
                .and_then(limit_ratio)
                .unwrap_or(0.0)
        }));
    }
    let labels: Vec<String> = names_
        .iter()
        .map(|n| {
            let ratio = if LOWER_BOUNDS.contains(&n.as_str()) {
                "limit/value"
            } else {
                "value/limit"
            };
            format!("{n} ({ratio}, 1 = at the limit)")
        })
        .collect();
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    let colors: Vec<u32> = (0..labels.len()).map(Palette::rule).collect();
    series(
        rec,
        &run.ent("plots/constraints"),
        &times,
        values,
        &names(run, &labels),
        &colors,
    )
}

/// The checks plotted for a run, in the order of the series of `plots/constraints`.
pub fn plotted_checks(rec: &crate::record::Recording) -> Vec<String> {
    let mut names: Vec<String> = rec
        .constraints
        .iter()
        .flat_map(|m| &m.checks)
        .filter(|c| limit_ratio(c).is_some())
        .map(|c| c.name.to_string())
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The line at 1 (the limit) of the constraint plots of a scenario, from its first to its
/// last decision point.
pub fn log_limit_line(
    rec: &RecordingStream,
    entity: &str,
    first: (u32, f64),
    last: (u32, f64),
) -> Result<usize, ReplayError> {
    let mut times = Times::stepped();
    times.push(first.0, first.1);
    times.push(last.0, last.1);
    series(
        rec,
        entity,
        &times,
        vec![1.0, 1.0],
        &["limit (1; above = violated)".to_string()],
        &[0xE0201BFF],
    )
}

/// Robot speed on the robot's rows (see `scene::Poses`).
pub fn log_speed(
    rec: &RecordingStream,
    run: &Run,
    times: &Times,
    speeds: Vec<f64>,
) -> Result<usize, ReplayError> {
    series(
        rec,
        &run.ent("plots/robot/speed_mps"),
        times,
        speeds,
        &names(run, &["speed (m/s)"]),
        &[Palette::robot(run.index)],
    )
}

/// Level of an event in the text log.
pub fn event_level(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Collision => TextLogLevel::ERROR,
        EventKind::Stall
        | EventKind::Deadlock
        | EventKind::InfeasiblePlan
        | EventKind::NoRuleFired
        | EventKind::IgnoredContact
        | EventKind::Timeout => TextLogLevel::WARN,
        EventKind::AvoidanceCorrection | EventKind::GoalReached => TextLogLevel::INFO,
    }
}

/// Short name of an event kind.
pub fn event_name(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Stall => "stall",
        EventKind::Deadlock => "deadlock",
        EventKind::InfeasiblePlan => "infeasible plan",
        EventKind::NoRuleFired => "no rule fired",
        EventKind::AvoidanceCorrection => "avoidance correction",
        EventKind::Collision => "collision",
        EventKind::IgnoredContact => "ignored contact",
        EventKind::GoalReached => "goal reached",
        EventKind::Timeout => "timeout",
    }
}

/// Every event of a run into the text log, with its level.
pub fn log_events(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let events = &run.rec.events;
    let mut times = Times::stepped();
    for e in events {
        times.push(e.step, e.t);
    }
    let text = |e: &EventMsg| {
        let obstacle = e
            .obstacle
            .map(|o| format!(" (obstacle #{o})"))
            .unwrap_or_default();
        Text::from(format!(
            "{}: step {} t={:.3}s at ({:.2}, {:.2}){obstacle}: {}",
            event_name(e.kind),
            e.step,
            e.t,
            e.x,
            e.y,
            e.detail
        ))
    };
    send(
        rec,
        &run.ent("events"),
        &times,
        TextLog::update_fields()
            .with_many_text(events.iter().map(text))
            .with_many_level(events.iter().map(|e| event_level(e.kind)))
            .columns_of_unit_batches(),
    )
}
