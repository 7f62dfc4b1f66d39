//! `diff`: compares two recordings of the same scenario decision by decision. Checks that
//! both ran the same scenario, aligns decisions by step (and robot states by simulated
//! time), reports the first divergence and every later one by what differed, compares every
//! other message, and puts the consequences side by side with a short account in words.
//! CPU times (the only wall-clock fields) are ignored unless asked for.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::Value;

use super::explain::kind_name;
use super::messages::{brief, json_diff, states_diff, strip, to_value, topic_diff, PathDiff};
use super::words::*;
use super::AnalysisError;
use crate::frame::*;
use crate::record::Recording;
use crate::robot::ConstraintCheck;

/// Options of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffOptions {
    /// Absolute tolerance on every number (default: 1e-9).
    pub tolerance: f64,
    /// Compare recordings of different scenarios anyway (default: false).
    pub force: bool,
    /// Also compare the CPU-time fields (default: false; they are wall-clock).
    pub include_cpu: bool,
}

impl Default for DiffOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            force: false,
            include_cpu: false,
        }
    }
}

impl DiffOptions {
    /// Sets the tolerance.
    pub fn tolerance(mut self, t: f64) -> Self {
        self.tolerance = t;
        self
    }
    /// Sets `force`.
    pub fn force(mut self, f: bool) -> Self {
        self.force = f;
        self
    }
    /// Sets `include_cpu`.
    pub fn include_cpu(mut self, c: bool) -> Self {
        self.include_cpu = c;
        self
    }
}

/// The result of a comparison (the JSON of `navrec diff --json`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DiffReport {
    pub a: RunInfo,
    pub b: RunInfo,
    pub tolerance: f64,
    /// No difference within the tolerance (CPU times aside).
    pub same: bool,
    /// How the scenarios differ (only with `--force`; otherwise the diff is refused).
    pub scenario_differences: Vec<String>,
    /// Other configuration differences: approach, knowledge base, avoidance, ...
    pub config_differences: Vec<String>,
    /// Decision steps present in both recordings.
    pub aligned_steps: usize,
    pub first_divergence: Option<StepDiff>,
    /// Every step that differs, the first one included.
    pub divergences: Vec<StepDiff>,
    /// Decision steps only one recording has.
    pub only_in_a: Vec<u32>,
    pub only_in_b: Vec<u32>,
    /// Message-level comparison of every topic.
    pub topics: Vec<TopicDiff>,
    pub consequences: Consequences,
    /// Why one did better, in words.
    pub explanation: String,
}

/// Which run a side of the diff is.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RunInfo {
    pub file: String,
    pub approach: String,
    pub kb_id: Option<String>,
    pub seed: Option<u64>,
    pub obstacles: usize,
    pub format_version: u32,
}

/// The differences at one decision step.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct StepDiff {
    pub step: u32,
    pub t_a: f64,
    pub t_b: f64,
    pub fields: Vec<FieldDiff>,
}

/// One aspect of a decision that differs.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct FieldDiff {
    /// `time`, `position`, `candidates`, `critical`, `inputs`, `memberships`, `fired_rules`,
    /// `potential`, `outputs`, `avoidance`, `final`, `constraints`, `events`, `cpu`.
    pub field: String,
    /// First differing JSON path inside the decision (or constraint / event) message.
    pub path: String,
    /// The aspect's value in A and in B.
    pub a: Value,
    pub b: Value,
    /// The difference in words.
    pub text: String,
}

/// Message-level comparison of one topic.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct TopicDiff {
    pub topic: String,
    pub count_a: usize,
    pub count_b: usize,
    /// Messages that differ or have no counterpart.
    pub differing: usize,
    pub first: Option<MessageDiff>,
}

/// The first differing message of a topic.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct MessageDiff {
    /// Index of the message in A's sequence on the topic (or B's if only B has it).
    pub index: usize,
    pub t: f64,
    pub path: String,
    pub a: Value,
    pub b: Value,
}

/// Outcome figures side by side.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct Consequences {
    pub a: RunFigures,
    pub b: RunFigures,
    /// `a`, `b`, or null when neither did better.
    pub better: Option<String>,
}

/// Figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct RunFigures {
    pub outcome: Outcome,
    pub travel_time_s: f64,
    pub steps: u32,
    pub stalls: u32,
    pub deadlocks: u32,
    pub collisions: u32,
    pub path_length_m: f64,
    pub distance_to_goal_m: f64,
}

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

/// Decision aspects: name and the top-level keys of `DecisionMsg` it covers.
const ASPECTS: [(&str, &[&str]); 11] = [
    ("time", &["t"]),
    (
        "position",
        &["x", "y", "heading", "goal_bearing", "distance_to_goal_m"],
    ),
    ("candidates", &["candidates"]),
    ("critical", &["critical"]),
    ("inputs", &["inputs"]),
    ("memberships", &["memberships"]),
    ("fired_rules", &["fired_rules", "no_rule_fired"]),
    ("potential", &["potential"]),
    ("outputs", &["outputs", "source"]),
    ("avoidance", &["avoidance"]),
    (
        "final",
        &[
            "final_heading",
            "final_deviation_deg",
            "final_accel",
            "kind",
        ],
    ),
];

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

fn rules_words(d: &DecisionMsg) -> String {
    if d.fired_rules.is_empty() {
        if d.no_rule_fired {
            "no rule fired".into()
        } else {
            "no rules".into()
        }
    } else {
        rules_list(&d.fired_rules)
    }
}

fn opt_id(c: Option<u32>) -> String {
    c.map(|c| format!("obstacle {c}"))
        .unwrap_or_else(|| "none".into())
}

/// The difference of one aspect in words.
fn aspect_words(field: &str, a: &DecisionMsg, b: &DecisionMsg, path: &PathDiff) -> String {
    match field {
        "time" => format!("t {:.3} s vs {:.3} s", a.t, b.t),
        "position" => format!(
            "robot at ({:.3}, {:.3}) heading {:.1} deg vs ({:.3}, {:.3}) heading {:.1} deg, {:.3} m apart",
            a.x,
            a.y,
            a.heading.to_degrees(),
            b.x,
            b.y,
            b.heading.to_degrees(),
            (a.x - b.x).hypot(a.y - b.y)
        ),
        "critical" => format!(
            "critical {} vs {}",
            opt_id(a.critical),
            opt_id(b.critical)
        ),
        "inputs" => {
            let f = |d: &DecisionMsg| {
                d.inputs
                    .map(|i| format!("distance {:.3} m, angle {:.2} deg", i.distance_m, i.angle_deg))
                    .unwrap_or_else(|| "no inputs".into())
            };
            format!("{} vs {}", f(a), f(b))
        }
        "fired_rules" => format!("{} vs {}", rules_words(a), rules_words(b)),
        "outputs" => format!(
            "deviation {:.2} deg, acceleration {:.4} ({}) vs deviation {:.2} deg, acceleration {:.4} ({})",
            a.outputs.deviation_deg, a.outputs.accel, a.source, b.outputs.deviation_deg, b.outputs.accel, b.source
        ),
        "avoidance" => format!(
            "correction {:+.0} deg{}, conflicts {:?} vs correction {:+.0} deg{}, conflicts {:?}",
            a.avoidance.correction_deg,
            if a.avoidance.no_free_direction { ", no free direction" } else { "" },
            a.avoidance.conflicts,
            b.avoidance.correction_deg,
            if b.avoidance.no_free_direction { ", no free direction" } else { "" },
            b.avoidance.conflicts
        ),
        "final" => format!(
            "{:?} at deviation {:.2} deg, acceleration {:.4} vs {:?} at deviation {:.2} deg, acceleration {:.4}",
            a.kind, a.final_deviation_deg, a.final_accel, b.kind, b.final_deviation_deg, b.final_accel
        ),
        "memberships" if a.memberships.is_none() || b.memberships.is_none() => format!(
            "memberships {} vs {}",
            if a.memberships.is_some() { "recorded" } else { "none" },
            if b.memberships.is_some() { "recorded" } else { "none" }
        ),
        "potential" => {
            let f = |d: &DecisionMsg| {
                d.potential
                    .map(|p| {
                        format!(
                            "attractive {:.3}, repulsive {:.3}, total {:.3}",
                            p.attractive[0].hypot(p.attractive[1]),
                            p.repulsive[0].hypot(p.repulsive[1]),
                            p.total[0].hypot(p.total[1])
                        )
                    })
                    .unwrap_or_else(|| "no forces".into())
            };
            format!("{} vs {}", f(a), f(b))
        }
        "candidates" => {
            // Name the obstacle of the first differing candidate.
            let idx: Option<usize> = path
                .path
                .strip_prefix('[')
                .and_then(|r| r.split(']').next())
                .and_then(|i| i.parse().ok());
            match idx.and_then(|i| Some((a.candidates.get(i)?, b.candidates.get(i)?))) {
                Some((x, y)) => format!(
                    "obstacle {}: {} (gap {:.3} m) vs {} (gap {:.3} m)",
                    x.id,
                    verdict(x),
                    x.gap_m,
                    verdict(y),
                    y.gap_m
                ),
                None => format!(
                    "{} candidates vs {}",
                    a.candidates.len(),
                    b.candidates.len()
                ),
            }
        }
        _ => format!(
            "{}{} vs {}",
            match path.path.trim_start_matches('.') {
                "" => String::new(),
                p => format!("{p}: "),
            },
            brief(&path.a),
            brief(&path.b)
        ),
    }
}

fn verdict(c: &CandidateMsg) -> String {
    match (c.accepted, c.reason) {
        (true, _) => "critical".into(),
        (false, Some(r)) => serde_json::to_value(r)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        (false, None) => "candidate".into(),
    }
}

/// The checks of two steps matched by name: `name a vs b` for each that differs (a
/// violated one marked), then the checks only one run made, with their values.
fn constraint_changes(x: &ConstraintsMsg, y: &ConstraintsMsg, tol: f64) -> Vec<String> {
    let mark =
        |c: &ConstraintCheck| format!("{:.4}{}", c.value, if c.ok { "" } else { " (violated)" });
    fn find<'m>(m: &'m ConstraintsMsg, name: &str) -> Option<&'m ConstraintCheck> {
        m.checks.iter().find(|c| c.name == name)
    }
    let mut out: Vec<String> = x
        .checks
        .iter()
        .filter_map(|p| {
            let q = find(y, &p.name)?;
            (p.ok != q.ok || (p.value - q.value).abs() > tol)
                .then(|| format!("{} {} vs {}", p.name, mark(p), mark(q)))
        })
        .collect();
    let only = |m: &ConstraintsMsg, other: &ConstraintsMsg, side: &str| -> Option<String> {
        let names: Vec<String> = m
            .checks
            .iter()
            .filter(|c| find(other, &c.name).is_none())
            .map(|c| format!("{} {}", c.name, mark(c)))
            .collect();
        (!names.is_empty()).then(|| format!("only in {side}: {}", names.join(", ")))
    };
    out.extend(only(x, y, "A"));
    out.extend(only(y, x, "B"));
    out
}

/// Compares two decisions (with their constraints and events); empty when the same.
fn step_fields(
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
    for (field, keys) in ASPECTS {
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
            let text = aspect_words(field, a, b, first);
            fields.push(FieldDiff {
                field: field.into(),
                path,
                a: pa,
                b: pb,
                text,
            });
        }
    }
    if opts.include_cpu && a.cpu_time_ns != b.cpu_time_ns {
        fields.push(FieldDiff {
            field: "cpu".into(),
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
        let text = match (ca, cb) {
            (Some(x), Some(y)) => {
                let changed = constraint_changes(x, y, tol);
                if changed.is_empty() {
                    format!(
                        "{}: {} vs {}",
                        first.path.trim_start_matches('.'),
                        brief(&first.a),
                        brief(&first.b)
                    )
                } else {
                    changed.join("; ")
                }
            }
            _ => "constraint checks recorded in only one".into(),
        };
        fields.push(FieldDiff {
            field: "constraints".into(),
            path: first.path.clone(),
            a: vca,
            b: vcb,
            text,
        });
    }
    let kinds = |e: &[&EventMsg]| -> Vec<&str> { e.iter().map(|e| kind_name(e.kind)).collect() };
    let (vea, veb) = (to_value(&ea), to_value(&eb));
    let mut d = Vec::new();
    json_diff(&vea, &veb, tol, "", &mut d, 1);
    if let Some(first) = d.first() {
        fields.push(FieldDiff {
            field: "events".into(),
            path: first.path.clone(),
            text: format!("events {:?} vs {:?}", kinds(ea), kinds(eb)),
            a: vea,
            b: veb,
        });
    }
    fields
}

/// Compares two recordings.
pub fn diff(a: &Recording, b: &Recording, opts: &DiffOptions) -> Result<DiffReport, AnalysisError> {
    if a.config.format_version != b.config.format_version {
        return Err(AnalysisError::DifferentFormat {
            a: a.config.format_version,
            b: b.config.format_version,
        });
    }
    let scenario = scenario_differences(&a.config, &b.config);
    if !scenario.is_empty() && !opts.force {
        return Err(AnalysisError::DifferentScenario {
            differences: scenario,
        });
    }
    let tol = opts.tolerance;
    let mut ignore: Vec<&str> = BUILD_KEYS.to_vec();
    if !opts.include_cpu {
        ignore.extend(CPU_KEYS);
    }
    let cfg = |r: &Recording| {
        let mut v = strip(to_value(&r.config), &ignore);
        if let Value::Object(m) = &mut v {
            for k in ["scenario", "model", "robot"] {
                m.remove(k);
            }
        }
        v
    };
    let config_differences = config_lines("", &cfg(a), &cfg(b), tol);

    // Decisions aligned by step.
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

    // Every topic, message by message.
    let mut ign_dec = ignore.clone();
    ign_dec.push("cpu_time_ns");
    let topics_diff = vec![
        {
            let (x, y) = (
                strip(to_value(&a.config), &ignore),
                strip(to_value(&b.config), &ignore),
            );
            topic_diff(topics::CONFIG, &[x], &[y], |_| 0.0, &[], tol)
        },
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
            &ignore,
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
            &ignore,
            tol,
        ),
    ];
    let same = divergences.is_empty()
        && only_in_a.is_empty()
        && only_in_b.is_empty()
        && topics_diff.iter().all(|t| t.differing == 0);
    let consequences = consequences(a, b);
    let mut report = DiffReport {
        a: run_info(a),
        b: run_info(b),
        tolerance: tol,
        same,
        scenario_differences: scenario,
        config_differences,
        aligned_steps: aligned,
        first_divergence: divergences.first().cloned(),
        divergences,
        only_in_a,
        only_in_b,
        topics: topics_diff,
        consequences,
        explanation: String::new(),
    };
    report.explanation = explanation(a, b, &report);
    Ok(report)
}

fn outcome_rank(f: &RunFigures) -> (u8, f64) {
    match f.outcome {
        Outcome::Reached => (0, f.travel_time_s),
        // A timeout is better than a collision (the robot is intact), nearer G is better.
        Outcome::Timeout => (1, f.distance_to_goal_m),
        Outcome::Collision => (2, f.distance_to_goal_m),
    }
}

fn consequences(a: &Recording, b: &Recording) -> Consequences {
    let (fa, fb) = (figures(&a.summary), figures(&b.summary));
    let (ra, rb) = (outcome_rank(&fa), outcome_rank(&fb));
    let better = if ra.0 != rb.0 {
        Some(if ra.0 < rb.0 { "a" } else { "b" })
    } else if (ra.1 - rb.1).abs() > 1e-6 {
        Some(if ra.1 < rb.1 { "a" } else { "b" })
    } else {
        None
    };
    Consequences {
        a: fa,
        b: fb,
        better: better.map(String::from),
    }
}

/// What a run did at a step, in words: `fired VN&AH->LT,H at 0.83, turned 31 deg left`.
fn action_words(r: &Recording, d: &DecisionMsg) -> String {
    let mut parts = Vec::new();
    if let Some(rule) = strongest_rule(&d.fired_rules) {
        parts.push(format!("fired {rule}"));
    } else if let Some(p) = &d.potential {
        parts.push(format!(
            "felt attraction {:.2} and repulsion {:.2} (total {:.2})",
            p.attractive[0].hypot(p.attractive[1]),
            p.repulsive[0].hypot(p.repulsive[1]),
            p.total[0].hypot(p.total[1])
        ));
    } else if d.source == "no_rule_fired" {
        parts.push("fired no rule".into());
    }
    let a_max = r.config.robot.accel_max_mps2;
    let stall_run = |k: u32| -> u32 {
        let mut last = k;
        while r
            .decisions
            .iter()
            .any(|x| x.step == last + 1 && is_stall(x.kind))
        {
            last += 1;
        }
        last
    };
    if is_stall(d.kind) {
        if parts.is_empty() && (d.outputs.accel - a_max).abs() < 1e-9 {
            parts.push("kept maximum acceleration".into());
        }
        let what = if d.kind == StepKind::StallInfeasible {
            "had an infeasible plan"
        } else {
            "found no free direction"
        };
        parts.push(format!(
            "{what} and stalled for {}",
            step_range(d.step, stall_run(d.step))
        ));
    } else {
        if parts.is_empty() {
            if (d.outputs.accel - a_max).abs() < 1e-9 && d.outputs.deviation_deg.abs() < 1e-9 {
                parts.push("kept maximum acceleration and zero deviation".into());
            } else {
                parts.push(format!(
                    "planned deviation {:.1} deg at {:.4} m/s^2",
                    d.outputs.deviation_deg, d.outputs.accel
                ));
            }
        }
        if d.avoidance.correction_applied {
            parts.push(format!(
                "was corrected {} by the avoidance",
                turn_words(d.avoidance.correction_deg)
            ));
        }
        parts.push(format!(
            "{} at {:.3} m/s^2",
            heading_words(d),
            d.final_accel
        ));
    }
    parts.join(", ")
}

fn fate_words(f: &RunFigures, r: &Recording) -> String {
    match f.outcome {
        Outcome::Reached => format!("reached G in {:.1} s", f.travel_time_s),
        Outcome::Collision => format!(
            "collided with {} at {:.1} s",
            r.summary
                .collision
                .as_ref()
                .map(|c| format!("obstacle {}", c.obstacle))
                .unwrap_or_else(|| "an obstacle".into()),
            f.travel_time_s
        ),
        Outcome::Timeout => format!("timed out {:.2} m from G", f.distance_to_goal_m),
    }
}

/// A short account in words of where the runs parted and why one did better.
fn explanation(a: &Recording, b: &Recording, rep: &DiffReport) -> String {
    if rep.same {
        return format!(
            "the recordings are the same within {} (CPU times {})",
            rep.tolerance, "ignored"
        );
    }
    let (na, nb) = if a.config.approach != b.config.approach {
        (a.config.approach.clone(), b.config.approach.clone())
    } else {
        ("A".to_string(), "B".to_string())
    };
    let mut s = String::new();
    match &rep.first_divergence {
        Some(first) => {
            let k = first.step;
            let da = a.decisions.iter().find(|d| d.step == k);
            let db = b.decisions.iter().find(|d| d.step == k);
            if let (Some(da), Some(db)) = (da, db) {
                let seen = |d: &DecisionMsg| match d.critical {
                    Some(c) => format!("obstacle {c} {}", situation_words(d).unwrap_or_default()),
                    None => "no critical obstacle".into(),
                };
                let (sa, sb) = (seen(da), seen(db));
                if sa == sb {
                    s += &format!("at step {k} both saw {sa}; ");
                } else {
                    s += &format!("at step {k} {na} saw {sa} and {nb} saw {sb}; ");
                }
                let what: Vec<&str> = first.fields.iter().map(|f| f.field.as_str()).collect();
                s += &format!(
                    "{na} {}; {nb} {} (differing: {})",
                    action_words(a, da),
                    action_words(b, db),
                    what.join(", ")
                );
            }
        }
        None if !rep.only_in_a.is_empty() || !rep.only_in_b.is_empty() => {
            s += &format!(
                "every common step agrees, but {} has more steps",
                if rep.only_in_a.is_empty() { &nb } else { &na }
            );
        }
        None => {
            let t: Vec<&str> = rep
                .topics
                .iter()
                .filter(|t| t.differing > 0)
                .map(|t| t.topic.as_str())
                .collect();
            s += &format!("the decisions agree; messages differ on {}", t.join(", "));
        }
    }
    let c = &rep.consequences;
    s += &format!(
        ". In the end {na} {} and {nb} {}",
        fate_words(&c.a, a),
        fate_words(&c.b, b)
    );
    match c.better.as_deref() {
        Some(w) => {
            let (win, lose, fw, fl) = if w == "a" {
                (&na, &nb, &c.a, &c.b)
            } else {
                (&nb, &na, &c.b, &c.a)
            };
            s += &format!("; {win} did better");
            if fw.outcome == Outcome::Reached && fl.outcome == Outcome::Reached {
                s += &format!(
                    " by {:.1} s ({} stalls vs {}, path {:.2} m vs {:.2} m)",
                    fl.travel_time_s - fw.travel_time_s,
                    fw.stalls,
                    fl.stalls,
                    fw.path_length_m,
                    fl.path_length_m
                );
            } else {
                s += &format!(" ({lose}: {})", fl.outcome);
            }
        }
        None => s += "; neither did better",
    }
    s
}

/// The report as text.
pub fn render(r: &DiffReport) -> String {
    let mut t = format!(
        "A: {} ({}, N={}, seed {})\nB: {} ({}, N={}, seed {})\n",
        r.a.file,
        r.a.approach,
        r.a.obstacles,
        r.a.seed
            .map(|s| s.to_string())
            .unwrap_or_else(|| "custom".into()),
        r.b.file,
        r.b.approach,
        r.b.obstacles,
        r.b.seed
            .map(|s| s.to_string())
            .unwrap_or_else(|| "custom".into()),
    );
    if !r.scenario_differences.is_empty() {
        t += "different scenarios (compared with --force):\n";
        for d in &r.scenario_differences {
            t += &format!("  {d}\n");
        }
    }
    for d in &r.config_differences {
        t += &format!("config: {d}\n");
    }
    if r.same {
        t += &format!(
            "same: {} steps, every message equal within {}\n",
            r.aligned_steps, r.tolerance
        );
        return t;
    }
    match &r.first_divergence {
        Some(f) => {
            t += &format!("first divergence at step {} (t={:.1} s):\n", f.step, f.t_a);
            for x in &f.fields {
                t += &format!("  {:<12} {}\n", x.field, x.text);
            }
        }
        None => t += "no decision differs\n",
    }
    let later: Vec<&StepDiff> = r.divergences.iter().skip(1).collect();
    if !later.is_empty() {
        t += "later divergences:\n";
        for d in later {
            let f: Vec<&str> = d.fields.iter().map(|f| f.field.as_str()).collect();
            t += &format!("  step {:>2}: {}\n", d.step, f.join(", "));
        }
    }
    if !r.only_in_a.is_empty() {
        t += &format!("steps only in A: {:?}\n", r.only_in_a);
    }
    if !r.only_in_b.is_empty() {
        t += &format!("steps only in B: {:?}\n", r.only_in_b);
    }
    let diffs: Vec<String> = r
        .topics
        .iter()
        .filter(|x| x.differing > 0)
        .map(|x| format!("{} {}/{}", x.topic, x.differing, x.count_a.max(x.count_b)))
        .collect();
    if !diffs.is_empty() {
        t += &format!("differing messages: {}\n", diffs.join(", "));
    }
    let (a, b) = (&r.consequences.a, &r.consequences.b);
    t += &format!("{:<20} {:>14} {:>14}\n", "", "A", "B");
    t += &format!(
        "{:<20} {:>14} {:>14}\n",
        "outcome",
        a.outcome.to_string(),
        b.outcome.to_string()
    );
    let row = |name: &str, x: String, y: String| format!("{name:<20} {x:>14} {y:>14}\n");
    t += &row(
        "travel time s",
        format!("{:.3}", a.travel_time_s),
        format!("{:.3}", b.travel_time_s),
    );
    t += &row("steps", a.steps.to_string(), b.steps.to_string());
    t += &row("stalls", a.stalls.to_string(), b.stalls.to_string());
    t += &row(
        "deadlocks",
        a.deadlocks.to_string(),
        b.deadlocks.to_string(),
    );
    t += &row(
        "collisions",
        a.collisions.to_string(),
        b.collisions.to_string(),
    );
    t += &row(
        "path length m",
        format!("{:.3}", a.path_length_m),
        format!("{:.3}", b.path_length_m),
    );
    t += &row(
        "to goal m",
        format!("{:.3}", a.distance_to_goal_m),
        format!("{:.3}", b.distance_to_goal_m),
    );
    t += &format!("{}\n", r.explanation);
    t
}
