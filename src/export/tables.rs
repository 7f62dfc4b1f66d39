//! The four exported tables of one recording, column by column: their names (units at the
//! end), types and row order. Every table starts with `run`, the recording's path as the
//! export was given it, which joins the tables.

use serde::Serialize;
use serde_json::Value;

use super::table::{col, Table};
use crate::experiment::report::run_row;
use crate::frame::{RunConfig, StepKind};
use crate::params::{ModelParams, RobotParams};
use crate::record::Recording;

/// The four tables, each with the rows of some runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Tables {
    pub runs: Table,
    pub decisions: Table,
    pub constraints: Table,
    pub events: Table,
}

impl Tables {
    /// The tables of one recording.
    pub fn of(r: &Recording) -> Self {
        let run = r.path.display().to_string();
        Self {
            runs: runs(r, &run),
            decisions: decisions(r, &run),
            constraints: constraints(r, &run),
            events: events(r, &run),
        }
    }

    /// Appends the rows of `other` (tables of later runs).
    pub fn append(&mut self, other: Tables) {
        self.runs.append(other.runs);
        self.decisions.append(other.decisions);
        self.constraints.append(other.constraints);
        self.events.append(other.events);
    }

    /// The four tables in a fixed order.
    pub fn all(&self) -> [&Table; 4] {
        [&self.runs, &self.decisions, &self.constraints, &self.events]
    }
}

/// The recorded name of a value (an enum's serde name, `single`).
fn name<T: Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => String::new(),
    }
}

/// Leaf fields of `v` that differ from `default`, as `path=value`.
fn changes(prefix: &str, v: &Value, default: &Value, out: &mut Vec<String>) {
    match (v, default) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, x) in a {
                let path = format!("{prefix}.{k}");
                changes(&path, x, b.get(k).unwrap_or(&Value::Null), out);
            }
        }
        _ if v != default => out.push(format!("{prefix}={v}")),
        _ => {}
    }
}

/// The model and robot options of a run that differ from navrec's defaults
/// (`model.avoidance="all"; robot.dt_secs=8.0`), empty for a run on the defaults.
pub fn options(c: &RunConfig) -> String {
    let value = |x: Result<Value, serde_json::Error>| x.unwrap_or(Value::Null);
    let mut out = Vec::new();
    changes(
        "model",
        &value(serde_json::to_value(&c.model)),
        &value(serde_json::to_value(ModelParams::default())),
        &mut out,
    );
    changes(
        "robot",
        &value(serde_json::to_value(&c.robot)),
        &value(serde_json::to_value(RobotParams::default())),
        &mut out,
    );
    out.join("; ")
}

/// `runs`: one row per recording.
fn runs(r: &Recording, run: &str) -> Table {
    let c = &r.config;
    let s = &r.summary;
    let time_limit_s = c.model.time_limit(&c.robot);
    let row = run_row(r, time_limit_s);
    Table {
        name: "runs",
        columns: vec![
            col("run", [run.to_string()]),
            col("file", [row.file]),
            col("approach", [row.approach.name().to_string()]),
            col("approach_number", [row.approach_number]),
            col("obstacles", [c.obstacles as u64]),
            col("seed", [c.seed]),
            col("kb_id", [c.kb_id.clone()]),
            col("kb_fitness", [c.kb_fitness.clone()]),
            col("avoidance", [name(&c.avoidance)]),
            col("prediction", [name(&c.prediction)]),
            col("contacts", [name(&c.contacts)]),
            col("options", [options(c)]),
            col("cpu_timing", [c.cpu_timing]),
            col("outcome", [name(&s.outcome)]),
            col(
                "failure",
                [crate::experiment::report::Failure::name_of(row.failure).to_string()],
            ),
            col("travel_time_s", [s.travel_time_s]),
            col("time_with_failures_s", [row.time_with_failures_s]),
            col("time_limit_s", [time_limit_s]),
            col("steps", [s.steps]),
            col("decisions", [r.decisions.len() as u64]),
            col("stalls", [s.stalls]),
            col("deadlocks", [s.deadlocks]),
            col("collisions", [s.collisions]),
            col("ignored_contacts", [s.ignored_contacts]),
            col(
                "collision_obstacle",
                [s.collision.as_ref().map(|x| x.obstacle)],
            ),
            col("unforeseen_bounce", [row.unforeseen_bounce]),
            col("all_contacts_outcome", [name(&row.all_outcome)]),
            col(
                "all_contacts_time_with_failures_s",
                [row.all_time_with_failures_s],
            ),
            col("path_length_m", [s.path_length_m]),
            col("final_x_m", [s.final_x]),
            col("final_y_m", [s.final_y]),
            col("distance_to_goal_m", [s.distance_to_goal_m]),
            col("cpu_time_mean_ns", [s.cpu_time_ns_mean]),
            col("cpu_time_max_ns", [s.cpu_time_ns_max]),
            col("format_version", [c.format_version]),
            col("navrec_version", [c.navrec_version.clone()]),
        ],
    }
}

/// `decisions`: one row per decision, in step order.
fn decisions(r: &Recording, run: &str) -> Table {
    let d = &r.decisions;
    let stall = |k: StepKind| {
        matches!(
            k,
            StepKind::StallNoFreeDirection | StepKind::StallInfeasible
        )
    };
    Table {
        name: "decisions",
        columns: vec![
            col("run", d.iter().map(|_| run.to_string())),
            col("step", d.iter().map(|m| m.step)),
            col("t_s", d.iter().map(|m| m.t)),
            col("x_m", d.iter().map(|m| m.x)),
            col("y_m", d.iter().map(|m| m.y)),
            col("heading_rad", d.iter().map(|m| m.heading)),
            col("goal_bearing_rad", d.iter().map(|m| m.goal_bearing)),
            col("distance_to_goal_m", d.iter().map(|m| m.distance_to_goal_m)),
            col("critical_obstacle", d.iter().map(|m| m.critical)),
            col(
                "distance_m",
                d.iter().map(|m| m.inputs.map(|i| i.distance_m)),
            ),
            col("angle_deg", d.iter().map(|m| m.inputs.map(|i| i.angle_deg))),
            col(
                "planner_deviation_deg",
                d.iter().map(|m| m.outputs.deviation_deg),
            ),
            col("planner_accel_mps2", d.iter().map(|m| m.outputs.accel)),
            col(
                "correction_deg",
                d.iter().map(|m| m.avoidance.correction_deg),
            ),
            col(
                "correction_applied",
                d.iter().map(|m| m.avoidance.correction_applied),
            ),
            col("deviation_deg", d.iter().map(|m| m.final_deviation_deg)),
            col("final_heading_rad", d.iter().map(|m| m.final_heading)),
            col("accel_mps2", d.iter().map(|m| m.final_accel)),
            col("source", d.iter().map(|m| m.source.name().to_string())),
            col("fired_rules", d.iter().map(|m| m.fired_rules.len() as u64)),
            col("step_kind", d.iter().map(|m| name(&m.kind))),
            col("stall", d.iter().map(|m| stall(m.kind))),
            col("cpu_time_ns", d.iter().map(|m| m.cpu_time_ns)),
        ],
    }
}

/// `constraints`: one row per check of each executed (or rejected) step.
fn constraints(r: &Recording, run: &str) -> Table {
    let rows: Vec<_> = r
        .constraints
        .iter()
        .flat_map(|m| m.checks.iter().map(move |c| (m, c)))
        .collect();
    Table {
        name: "constraints",
        columns: vec![
            col("run", rows.iter().map(|_| run.to_string())),
            col("step", rows.iter().map(|(m, _)| m.step)),
            col("t_s", rows.iter().map(|(m, _)| m.t)),
            col("plan_rejected", rows.iter().map(|(m, _)| m.plan_rejected)),
            col("name", rows.iter().map(|(_, c)| c.name.to_string())),
            col("value", rows.iter().map(|(_, c)| c.value)),
            col("limit", rows.iter().map(|(_, c)| c.limit)),
            col("ok", rows.iter().map(|(_, c)| c.ok)),
        ],
    }
}

/// `events`: one row per event, in recorded order.
fn events(r: &Recording, run: &str) -> Table {
    let e = &r.events;
    Table {
        name: "events",
        columns: vec![
            col("run", e.iter().map(|_| run.to_string())),
            col("step", e.iter().map(|m| m.step)),
            col("t_s", e.iter().map(|m| m.t)),
            col("kind", e.iter().map(|m| m.kind.name().to_string())),
            col("x_m", e.iter().map(|m| m.x)),
            col("y_m", e.iter().map(|m| m.y)),
            col("obstacle", e.iter().map(|m| m.obstacle)),
            col("sentence", e.iter().map(|m| m.detail.clone())),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_name_only_what_differs_from_the_defaults() {
        let mut changed = Vec::new();
        let a = serde_json::json!({"x": 1, "w": {"y": 2.0, "z": "a"}});
        let b = serde_json::json!({"x": 1, "w": {"y": 2.5, "z": "a"}});
        changes("model", &a, &b, &mut changed);
        assert_eq!(changed, ["model.w.y=2.0"]);
    }
}
