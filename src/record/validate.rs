//! Semantic checks of a decoded run recording: every number within a sane magnitude, times
//! not negative, the approach name known and its number matching it, obstacle ids that exist
//! (a warning), one `/run/config` and one `/run/summary`. A problem that makes the file unusable is an
//! error naming topic, message index and field; an inconsistency the analyses survive is a
//! warning.

use std::collections::BTreeSet;

use serde_json::Value;

use crate::control::Approach;
use crate::frame::*;

/// Largest magnitude of any recorded number (seeds, CPU times and the potential field's
/// forces excepted): far above any
/// physical quantity of the model (a 20 m field, speeds below 1 m/s, runs of minutes).
pub const MAX_MAGNITUDE: f64 = 1e9;

/// A problem at one field of one message.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub topic: &'static str,
    /// Index of the message among the messages of its topic (0-based).
    pub index: usize,
    pub field: String,
    pub detail: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} message {}, field {}: {}",
            self.topic, self.index, self.field, self.detail
        )
    }
}

fn problem(topic: &'static str, index: usize, field: &str, detail: String) -> Problem {
    Problem {
        topic,
        index,
        field: field.to_string(),
        detail,
    }
}

/// Integer digits of a number that stays below [`MAX_MAGNITUDE`] = 10^9 whatever follows
/// them (a mantissa of `k` integer digits and an exponent `e` is below 10^(k + e)).
const SAFE_DIGITS: i64 = 9;

/// Whether the JSON text `json` may hold a number above [`MAX_MAGNITUDE`]: false only when
/// every number outside its strings is, by its digits alone, below it (rounding can reach
/// 10^9 at most, which is not above it). Reading a recording walks the parsed message with
/// [`oversized_number`] only when this says it may: most messages are far inside.
pub fn may_hold_oversized(json: &[u8]) -> bool {
    let (n, mut i) = (json.len(), 0);
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < n && json[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    while i < n {
        match json[i] {
            b'"' => {
                i += 1;
                while i < n && json[i] != b'"' {
                    i += if json[i] == b'\\' { 2 } else { 1 };
                }
                i += 1;
            }
            b'-' | b'0'..=b'9' => {
                if json[i] == b'-' {
                    i += 1;
                }
                let int_digits = digits(&mut i) as i64;
                if i < n && json[i] == b'.' {
                    i += 1;
                    digits(&mut i);
                }
                let mut exponent = 0i64;
                if i < n && (json[i] == b'e' || json[i] == b'E') {
                    i += 1;
                    let negative = i < n && json[i] == b'-';
                    if i < n && (json[i] == b'-' || json[i] == b'+') {
                        i += 1;
                    }
                    let start = i;
                    if digits(&mut i) > 4 {
                        return true;
                    }
                    let e = json[start..i]
                        .iter()
                        .fold(0i64, |e, d| 10 * e + i64::from(d - b'0'));
                    exponent = if negative { -e } else { e };
                }
                if int_digits + exponent > SAFE_DIGITS {
                    return true;
                }
            }
            _ => i += 1,
        }
    }
    false
}

/// The first number in `v` whose magnitude exceeds [`MAX_MAGNITUDE`], as (JSON path, value).
pub fn oversized_number(v: &Value) -> Option<(String, f64)> {
    fn walk(v: &Value, path: &mut String, key: &str) -> Option<(String, f64)> {
        match v {
            Value::Number(n) => {
                // The potential field's forces grow as 1 / d^2 near an obstacle: legitimately
                // huge, and only ever shown, never used to size anything.
                let exempt = key == "seed"
                    || key.starts_with("cpu_time_ns")
                    || path.starts_with("potential.");
                let x = n.as_f64().unwrap_or(f64::INFINITY);
                (!exempt && (x.is_nan() || x.abs() > MAX_MAGNITUDE)).then(|| (path.clone(), x))
            }
            Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                let r = walk(x, path, key);
                path.truncate(len);
                r
            }),
            Value::Object(m) => m.iter().find_map(|(k, x)| {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                let r = walk(x, path, k);
                path.truncate(len);
                r
            }),
            _ => None,
        }
    }
    walk(v, &mut String::new(), "")
}

/// The parts of a recording the checks look at.
pub struct Parts<'a> {
    pub config: &'a RunConfig,
    pub obstacles: &'a [ObstaclesMsg],
    pub states: &'a [RobotStateMsg],
    pub decisions: &'a [DecisionMsg],
    pub constraints: &'a [ConstraintsMsg],
    pub events: &'a [EventMsg],
    pub summary: &'a SummaryMsg,
}

/// Checks a decoded recording: `Err` with the first fatal problem, else its approach and
/// the warnings.
pub fn check(r: &Parts) -> Result<(Approach, Vec<Problem>), Problem> {
    let approach = check_config(r.config)?;
    let mut ids = KnownIds::of(r.config);
    for (i, m) in r.obstacles.iter().enumerate() {
        check_obstacles(i, m, &mut ids)?;
    }
    for (i, m) in r.states.iter().enumerate() {
        not_negative(topics::ROBOT_STATE, i, m.t)?;
    }
    for (i, d) in r.decisions.iter().enumerate() {
        check_decision(i, d, &mut ids)?;
    }
    for (i, m) in r.constraints.iter().enumerate() {
        not_negative(topics::CONSTRAINTS, i, m.t)?;
    }
    for (i, e) in r.events.iter().enumerate() {
        not_negative(topics::EVENTS, i, e.t)?;
        if let Some(id) = e.obstacle {
            ids.check(topics::EVENTS, i, "obstacle", id);
        }
    }
    check_summary(r.summary, &mut ids)?;
    let mut w = ids.unknown;
    // One warning per kind is enough to say the file was edited.
    w.truncate(3);
    w.extend(warnings(r));
    Ok((approach, w))
}

/// The run's configuration: a known approach with its number, as many obstacles as the
/// scenario has, positive step, size, speed, field and substep, a valid scenario. Returns
/// the approach.
fn check_config(c: &RunConfig) -> Result<Approach, Problem> {
    let cfg = |field: &str, detail: String| problem(topics::CONFIG, 0, field, detail);
    let approach = Approach::ALL
        .iter()
        .copied()
        .find(|a| a.name() == c.approach)
        .ok_or_else(|| {
            cfg(
                "approach",
                format!("unknown approach '{}'", c.approach.escape_debug()),
            )
        })?;
    if c.approach_number != approach.number() {
        return Err(cfg(
            "approach_number",
            format!(
                "{} does not match approach {} (A{})",
                c.approach_number,
                approach.name(),
                approach.number()
            ),
        ));
    }
    if c.obstacles != c.scenario.obstacles.len() {
        return Err(cfg(
            "obstacles",
            format!(
                "{} but the scenario has {} obstacles",
                c.obstacles,
                c.scenario.obstacles.len()
            ),
        ));
    }
    for (field, v) in [
        ("robot.dt_secs", c.robot.dt_secs),
        ("robot.radius_m", c.robot.radius_m),
        ("robot.speed_max_mps", c.robot.speed_max_mps),
        ("model.field_m", c.model.field_m),
        ("model.substep_secs", c.model.substep_secs),
    ] {
        if v.is_nan() || v <= 0.0 {
            return Err(cfg(field, format!("{v} must be positive")));
        }
    }
    c.scenario
        .validate(&c.model, c.robot.radius_m)
        .map_err(|e| cfg("scenario", e.to_string()))?;
    Ok(approach)
}

/// The scenario's obstacle ids, and a warning for every recorded id that is not one of them:
/// the analyses show such an id as recorded (a hand-edited file stays comparable).
struct KnownIds {
    ids: BTreeSet<u32>,
    unknown: Vec<Problem>,
}

impl KnownIds {
    fn of(c: &RunConfig) -> Self {
        Self {
            ids: c.scenario.obstacles.iter().map(|o| o.id).collect(),
            unknown: Vec::new(),
        }
    }

    fn check(&mut self, topic: &'static str, index: usize, field: &str, id: u32) {
        if !self.ids.contains(&id) {
            self.unknown.push(problem(
                topic,
                index,
                field,
                format!("obstacle {id} is not in the scenario"),
            ));
        }
    }
}

/// A message time `t` that is not negative.
fn not_negative(topic: &'static str, index: usize, t: f64) -> Result<(), Problem> {
    if t >= 0.0 {
        Ok(())
    } else {
        Err(problem(topic, index, "t", format!("negative time {t}")))
    }
}

/// One `/world/obstacles` message: its time, known ids, positive radii.
fn check_obstacles(i: usize, m: &ObstaclesMsg, ids: &mut KnownIds) -> Result<(), Problem> {
    not_negative(topics::OBSTACLES, i, m.t)?;
    for (k, o) in m.obstacles.iter().enumerate() {
        ids.check(topics::OBSTACLES, i, &format!("obstacles[{k}].id"), o.id);
        if o.radius.is_nan() || o.radius <= 0.0 {
            return Err(problem(
                topics::OBSTACLES,
                i,
                &format!("obstacles[{k}].radius"),
                format!("{} must be positive", o.radius),
            ));
        }
    }
    Ok(())
}

/// One decision: its time, the obstacles it names, its velocity-obstacle search, its rules.
fn check_decision(i: usize, d: &DecisionMsg, ids: &mut KnownIds) -> Result<(), Problem> {
    let topic = topics::DECISION;
    not_negative(topic, i, d.t)?;
    if let Some(id) = d.critical {
        ids.check(topic, i, "critical", id);
    }
    for (k, c) in d.candidates.iter().enumerate() {
        ids.check(topic, i, &format!("candidates[{k}].id"), c.id);
    }
    for (k, id) in d.avoidance.checked.iter().enumerate() {
        ids.check(topic, i, &format!("avoidance.checked[{k}]"), *id);
    }
    for (k, id) in d.avoidance.conflicts.iter().enumerate() {
        ids.check(topic, i, &format!("avoidance.conflicts[{k}]"), *id);
    }
    for (k, b) in d.avoidance.blocked.iter().enumerate() {
        for (j, id) in b.obstacles.iter().enumerate() {
            let field = format!("avoidance.blocked[{k}].obstacles[{j}]");
            ids.check(topic, i, &field, *id);
        }
    }
    if let Some(v) = &d.velocity_obstacle {
        check_velocity_obstacle(i, v, ids)?;
    }
    for (k, f) in d.fired_rules.iter().enumerate() {
        if f.rule >= 20 {
            return Err(problem(
                topic,
                i,
                &format!("fired_rules[{k}].rule"),
                format!("{} is not a rule of the 4 x 5 table (0-19)", f.rule),
            ));
        }
    }
    Ok(())
}

/// A decision's velocity-obstacle search: a chosen candidate among those evaluated, no more
/// evaluated than the set holds, the obstacles it names.
fn check_velocity_obstacle(i: usize, v: &VoTraceMsg, ids: &mut KnownIds) -> Result<(), Problem> {
    let topic = topics::DECISION;
    if v.chosen >= v.candidates.len() || v.candidates.len() > v.candidate_count {
        return Err(problem(
            topic,
            i,
            "velocity_obstacle.chosen",
            format!(
                "candidate {} of {} evaluated ({} in the set)",
                v.chosen,
                v.candidates.len(),
                v.candidate_count
            ),
        ));
    }
    for (k, id) in v.considered.iter().enumerate() {
        ids.check(topic, i, &format!("velocity_obstacle.considered[{k}]"), *id);
    }
    for (k, c) in v.candidates.iter().enumerate() {
        if let Some(x) = c.conflict {
            let field = format!("velocity_obstacle.candidates[{k}].conflict.obstacle");
            ids.check(topic, i, &field, x.obstacle);
        }
    }
    Ok(())
}

/// The summary: a travel time that is not negative, a collision with a known obstacle.
fn check_summary(s: &SummaryMsg, ids: &mut KnownIds) -> Result<(), Problem> {
    if s.travel_time_s.is_nan() || s.travel_time_s < 0.0 {
        return Err(problem(
            topics::SUMMARY,
            0,
            "travel_time_s",
            format!("negative time {}", s.travel_time_s),
        ));
    }
    if let Some(col) = &s.collision {
        ids.check(topics::SUMMARY, 0, "collision.obstacle", col.obstacle);
    }
    Ok(())
}

/// Inconsistencies the analyses survive.
fn warnings(r: &Parts) -> Vec<Problem> {
    let mut w = Vec::new();
    let s = r.summary;
    if s.steps as usize != r.decisions.len() {
        w.push(problem(
            topics::SUMMARY,
            0,
            "steps",
            format!(
                "{} but the recording has {} decisions",
                s.steps,
                r.decisions.len()
            ),
        ));
    }
    if s.outcome == Outcome::Collision && s.collision.is_none() {
        w.push(problem(
            topics::SUMMARY,
            0,
            "collision",
            "outcome is collision but no collision is described".into(),
        ));
    }
    if let Some(i) = r.decisions.windows(2).position(|p| p[1].step <= p[0].step) {
        w.push(problem(
            topics::DECISION,
            i + 1,
            "step",
            format!(
                "{} after {}: steps are not increasing",
                r.decisions[i + 1].step,
                r.decisions[i].step
            ),
        ));
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn potential_field_forces_near_contact_are_not_out_of_range() {
        // Seen in an experiment: a repulsion of -3.99e9 at a surface gap of ~1 mm (found
        // when the validator made `report` leave two real runs out).
        let v: Value = serde_json::json!({
            "step": 4,
            "potential": { "repulsive": [-3_987_755_605.11, 12.0], "attractive": [1.0, 1.0] },
        });
        assert_eq!(oversized_number(&v), None);
        let v: Value = serde_json::json!({ "step": 4, "x": 2.0e12 });
        assert_eq!(oversized_number(&v).map(|p| p.0), Some("x".to_string()));
    }

    #[test]
    fn the_quick_scan_passes_no_oversized_number_by() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut caught, mut quick) = (0, 0);
        for _ in 0..5000 {
            // Numbers of every magnitude around the limit, as serde_json writes them (with
            // and without exponents), next to strings that look like numbers.
            let x = rng.random_range(-1.0..1.0f64) * 10f64.powi(rng.random_range(-12..14));
            let n = rng.random_range(0..2_000_000_000u64);
            let v = serde_json::json!({
                "label": "1e99 \"9999999999\"",
                "x": x,
                "k": n,
                "list": [0.5, { "y": -x }],
            });
            let text = serde_json::to_vec(&v).unwrap();
            let scan = may_hold_oversized(&text);
            if oversized_number(&v).is_some() {
                assert!(scan, "{}", String::from_utf8_lossy(&text));
                caught += 1;
            }
            quick += usize::from(!scan);
        }
        assert!(
            caught > 500 && quick > 500,
            "{caught} caught, {quick} quick"
        );
        for (text, may) in [
            ("[999999999.99]", false),
            ("[1000000000.5]", true),
            ("[-9.5e8, 2.5e-300]", false),
            ("[1.5e9]", true),
            ("[1E+10]", true),
            ("[\"12345678901\"]", false),
        ] {
            assert_eq!(may_hold_oversized(text.as_bytes()), may, "{text}");
        }
    }
}
