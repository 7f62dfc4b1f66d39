//! Time series and text of one recording under its root: planner inputs and outputs, the
//! avoidance correction, every constraint's value against its limit, the fired rules with
//! their strengths (a readable table per step and one series per rule), and the event log.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rerun::{RecordingStream, Scalars, SeriesLines, TextDocument, TextLog, TextLogLevel};

use super::{at_step, Palette, ReplayError, Run};
use crate::frame::{ConstraintsMsg, DecisionMsg, EventKind, EventMsg, FiredRuleMsg};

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

/// Static series styles (names and colors), so plots have legends.
pub fn log_styles(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let c = Palette::robot(run.index);
    let styles: [(&str, Vec<&str>); 6] = [
        ("plots/inputs/distance_m", vec!["distance (m)"]),
        ("plots/inputs/angle_deg", vec!["angle (deg)"]),
        (
            "plots/outputs/deviation_deg",
            vec!["planned deviation (deg)", "final deviation (deg)"],
        ),
        (
            "plots/outputs/accel_mps2",
            vec!["planned accel (m/s^2)", "final accel (m/s^2)"],
        ),
        (
            "plots/outputs/correction_deg",
            vec!["avoidance correction (deg)"],
        ),
        ("plots/robot/speed_mps", vec!["speed (m/s)"]),
    ];
    let mut rows = 0;
    for (path, names) in styles {
        let colors: Vec<u32> = (0..names.len())
            .map(|k| {
                if k == 0 {
                    c
                } else {
                    Palette::second(run.index)
                }
            })
            .collect();
        rec.log_static(
            run.ent(path),
            &SeriesLines::new()
                .with_names(names.iter().map(|n| format!("{} {n}", run.label)))
                .with_colors(colors),
        )?;
        rows += 1;
    }
    let names: Vec<&str> = run
        .rec
        .constraints
        .iter()
        .flat_map(|m| m.checks.iter().map(|c| c.name.as_str()))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    for n in names {
        rec.log_static(
            run.ent(&format!("plots/constraints/{}", sanitize(n))),
            &SeriesLines::new()
                .with_names([
                    format!("{} {n} value", run.label),
                    format!("{} {n} limit", run.label),
                ])
                .with_colors([c, 0xE0201BFF]),
        )?;
        rows += 1;
    }
    for (name, label) in rule_names(&run.rec.decisions) {
        rec.log_static(
            run.ent(&format!("plots/rules/{name}")),
            &SeriesLines::new().with_names([format!("{} {label}", run.label)]),
        )?;
        rows += 1;
    }
    Ok(rows)
}

/// Every rule that fires somewhere in the run: entity name -> label.
fn rule_names(decisions: &[DecisionMsg]) -> BTreeMap<String, String> {
    decisions
        .iter()
        .flat_map(|d| d.fired_rules.iter())
        .map(|r| (rule_entity(r), r.label.clone()))
        .collect()
}

/// Inputs, outputs, correction, rule strengths (0 for rules that fired at other steps) and
/// the readable decision table of one decision.
pub fn log_decision(
    rec: &RecordingStream,
    run: &Run,
    d: &DecisionMsg,
    constraints: Option<&ConstraintsMsg>,
) -> Result<usize, ReplayError> {
    at_step(rec, d.step, d.t);
    let mut rows = 0;
    if let Some(i) = &d.inputs {
        rec.log(
            run.ent("plots/inputs/distance_m"),
            &Scalars::single(i.distance_m),
        )?;
        rec.log(
            run.ent("plots/inputs/angle_deg"),
            &Scalars::single(i.angle_deg),
        )?;
        rows += 2;
    }
    rec.log(
        run.ent("plots/outputs/deviation_deg"),
        &Scalars::new([d.outputs.deviation_deg, d.final_deviation_deg]),
    )?;
    rec.log(
        run.ent("plots/outputs/accel_mps2"),
        &Scalars::new([d.outputs.accel, d.final_accel]),
    )?;
    rec.log(
        run.ent("plots/outputs/correction_deg"),
        &Scalars::single(d.avoidance.correction_deg),
    )?;
    rows += 3;
    for name in rule_names(&run.rec.decisions).keys() {
        let strength = d
            .fired_rules
            .iter()
            .filter(|r| &rule_entity(r) == name)
            .map(|r| r.strength)
            .fold(0.0, f64::max);
        rec.log(
            run.ent(&format!("plots/rules/{name}")),
            &Scalars::single(strength),
        )?;
        rows += 1;
    }
    rec.log(
        run.ent("decision"),
        &TextDocument::from_markdown(decision_markdown(run, d, constraints)),
    )?;
    Ok(rows + 1)
}

/// Every constraint check of one step: `[value, limit]`.
pub fn log_constraints(
    rec: &RecordingStream,
    run: &Run,
    m: &ConstraintsMsg,
) -> Result<usize, ReplayError> {
    at_step(rec, m.step, m.t);
    for c in &m.checks {
        rec.log(
            run.ent(&format!("plots/constraints/{}", sanitize(&c.name))),
            &Scalars::new([c.value, c.limit]),
        )?;
    }
    Ok(m.checks.len())
}

/// Robot speed at the current time of `rec`.
pub fn log_speed(rec: &RecordingStream, run: &Run, speed: f64) -> Result<usize, ReplayError> {
    rec.log(run.ent("plots/robot/speed_mps"), &Scalars::single(speed))?;
    Ok(1)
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

/// Every event into the text log, with its level.
pub fn log_events(
    rec: &RecordingStream,
    run: &Run,
    events: &[EventMsg],
) -> Result<usize, ReplayError> {
    for e in events {
        at_step(rec, e.step, e.t);
        let obstacle = e
            .obstacle
            .map(|o| format!(" (obstacle #{o})"))
            .unwrap_or_default();
        rec.log(
            run.ent("events"),
            &TextLog::new(format!(
                "{}: step {} t={:.3}s at ({:.2}, {:.2}){obstacle}: {}",
                event_name(e.kind),
                e.step,
                e.t,
                e.x,
                e.y,
                e.detail
            ))
            .with_level(event_level(e.kind)),
        )?;
    }
    Ok(events.len())
}

/// The decision of one step as markdown: critical obstacle, inputs, memberships, fired rules
/// with strengths, outputs, avoidance, constraints.
pub fn decision_markdown(run: &Run, d: &DecisionMsg, c: Option<&ConstraintsMsg>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "### {}: step {}, t = {:.3} s\n\nrobot at ({:.3}, {:.3}), heading {:.1} deg, {:.3} m from G\n",
        run.label,
        d.step,
        d.t,
        d.x,
        d.y,
        d.heading.to_degrees(),
        d.distance_to_goal_m
    );
    match (d.critical, &d.inputs) {
        (Some(id), Some(i)) => {
            let _ = writeln!(
                s,
                "critical obstacle **#{id}**: distance {:.3} m, angle {:+.2} deg\n",
                i.distance_m, i.angle_deg
            );
        }
        _ => {
            let _ = writeln!(s, "no critical obstacle\n");
        }
    }
    if let Some(m) = &d.memberships {
        let fmt = |v: &[crate::frame::TermValue]| {
            v.iter()
                .filter(|t| t.value > 0.0)
                .map(|t| format!("{} {:.3}", t.term, t.value))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            s,
            "memberships: distance {}; angle {}\n",
            fmt(&m.distance),
            fmt(&m.angle)
        );
    }
    if d.fired_rules.is_empty() {
        let _ = writeln!(s, "fired rules: none ({})\n", d.source);
    } else {
        let _ = writeln!(s, "| rule | strength | consequents |\n|---|---|---|");
        for r in &d.fired_rules {
            let cons = match (&r.consequents, &r.consequent_values) {
                (Some(c), _) => format!("{}, {}", c[0], c[1]),
                (None, Some(v)) => format!("{:+.2} deg, {:.4} m/s^2", v[0], v[1]),
                _ => String::new(),
            };
            let _ = writeln!(s, "| {} | {:.4} | {cons} |", r.label, r.strength);
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "outputs ({}): deviation {:+.3} deg, acceleration {:.5} m/s^2\n",
        d.source, d.outputs.deviation_deg, d.outputs.accel
    );
    let a = &d.avoidance;
    let _ = writeln!(
        s,
        "avoidance: conflicts {:?}, correction {:+.0} deg{}; final deviation {:+.3} deg, acceleration {:.5} m/s^2, {:?}\n",
        a.conflicts,
        a.correction_deg,
        if a.no_free_direction { ", no free direction" } else { "" },
        d.final_deviation_deg,
        d.final_accel,
        d.kind
    );
    if let Some(c) = c {
        let _ = writeln!(s, "| constraint | value | limit | ok |\n|---|---|---|---|");
        for k in &c.checks {
            let _ = writeln!(
                s,
                "| {} | {:.5} | {:.5} | {} |",
                k.name,
                k.value,
                k.limit,
                if k.ok { "yes" } else { "**no**" }
            );
        }
        if c.plan_rejected {
            let _ = writeln!(s, "\nplan rejected: the robot stood still");
        }
    }
    s
}
