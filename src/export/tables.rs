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

    use crate::analysis::fixtures::{check, constraints as checks, decision, event, recording};
    use crate::frame::{EventKind, StepKind};

    /// Every row of column `name` of `t` as CSV text.
    fn texts(t: &Table, name: &str) -> Vec<String> {
        let c = t.columns.iter().find(|c| c.name == name).expect(name);
        (0..c.values.len()).map(|i| c.values.text(i)).collect()
    }

    fn names(t: &Table) -> Vec<&'static str> {
        t.columns.iter().map(|c| c.name).collect()
    }

    /// An ANFIS rule `DISTANCE&AL` fired at `strength`.
    fn fired(rule: usize, distance: &str, strength: f64) -> crate::control::trace::FiredRuleMsg {
        crate::control::trace::FiredRuleMsg {
            rule,
            label: format!("{distance}&AL"),
            antecedents: [distance.into(), "AL".into()],
            strength,
            consequents: None,
            deviation: None,
            accel: None,
            normalized: Some(strength),
            consequent_values: Some([10.0, 0.01]),
        }
    }

    /// Three decisions (the second a stall with obstacle 4 critical and two rules fired),
    /// three checks over two steps (the second step's plan rejected), two events.
    fn small() -> Recording {
        let mut d: Vec<_> = (0..3).map(decision).collect();
        d[1].kind = StepKind::StallInfeasible;
        d[1].critical = Some(4);
        d[1].fired_rules = vec![fired(0, "VN", 0.5), fired(1, "NR", 0.25)];
        d[2].x = 2.5;
        let mut rejected = checks(1, vec![check("sliding_mps2", 5.0, 4.9)]);
        rejected.plan_rejected = true;
        let c = vec![
            checks(
                0,
                vec![
                    check("speed_max_mps", 0.1, 1.0),
                    check("steering_rate_dps", 20.0, 30.0),
                ],
            ),
            rejected,
        ];
        let e = vec![
            event(EventKind::InfeasiblePlan, 1, None),
            event(EventKind::Timeout, 2, Some(4)),
        ];
        recording(d, e, c)
    }

    #[test]
    fn each_table_has_its_columns_in_order_and_a_row_per_message() {
        let t = Tables::of(&small());
        assert_eq!(
            t.all().map(|t| (t.name, t.rows())),
            [
                ("runs", 1),
                ("decisions", 3),
                ("constraints", 3),
                ("events", 2)
            ]
        );
        assert_eq!(
            names(&t.events),
            ["run", "step", "t_s", "kind", "x_m", "y_m", "obstacle", "sentence"]
        );
        assert_eq!(
            names(&t.constraints),
            [
                "run",
                "step",
                "t_s",
                "plan_rejected",
                "name",
                "value",
                "limit",
                "ok"
            ]
        );
        assert_eq!(names(&t.decisions).len(), 23);
        assert_eq!(names(&t.runs).len(), 36);
        for table in t.all() {
            assert_eq!(table.columns[0].name, "run");
            assert!(texts(table, "run").iter().all(|r| r == "run.mcap"));
        }
        // Decisions.
        assert_eq!(texts(&t.decisions, "step"), ["0", "1", "2"]);
        assert_eq!(texts(&t.decisions, "stall"), ["false", "true", "false"]);
        assert_eq!(
            texts(&t.decisions, "step_kind"),
            ["move", "stall_infeasible", "move"]
        );
        assert_eq!(texts(&t.decisions, "critical_obstacle"), ["", "4", ""]);
        assert_eq!(texts(&t.decisions, "fired_rules"), ["0", "2", "0"]);
        assert_eq!(texts(&t.decisions, "x_m"), ["1.0", "1.0", "2.5"]);
        assert_eq!(texts(&t.decisions, "source")[0], "no_critical_obstacle");
        // Constraints: one row per check, each with its step's time and rejection.
        assert_eq!(texts(&t.constraints, "step"), ["0", "0", "1"]);
        assert_eq!(texts(&t.constraints, "t_s"), ["4.0", "4.0", "20.0"]);
        assert_eq!(
            texts(&t.constraints, "plan_rejected"),
            ["false", "false", "true"]
        );
        assert_eq!(
            texts(&t.constraints, "name"),
            ["speed_max_mps", "steering_rate_dps", "sliding_mps2"]
        );
        assert_eq!(texts(&t.constraints, "ok"), ["true", "true", "false"]);
        assert_eq!(texts(&t.constraints, "limit"), ["1.0", "30.0", "4.9"]);
        // Events.
        assert_eq!(texts(&t.events, "kind"), ["infeasible_plan", "timeout"]);
        assert_eq!(texts(&t.events, "obstacle"), ["", "4"]);
        assert_eq!(
            texts(&t.events, "sentence"),
            ["infeasible_plan at 1", "timeout at 2"]
        );
        assert_eq!(texts(&t.events, "t_s"), ["20.0", "36.0"]);
        // The run.
        let r = &t.runs;
        assert_eq!(texts(r, "approach"), ["default"]);
        assert_eq!(texts(r, "obstacles"), ["4"]);
        assert_eq!(texts(r, "seed"), ["1"]);
        assert_eq!(texts(r, "avoidance"), ["single"]);
        assert_eq!(texts(r, "prediction"), ["walls"]);
        assert_eq!(texts(r, "contacts"), ["paper"]);
        assert_eq!(texts(r, "options"), [""]);
        assert_eq!(texts(r, "outcome"), ["timeout"]);
        assert_eq!(texts(r, "decisions"), ["3"]);
        assert_eq!(texts(r, "steps"), ["7"]);
        assert_eq!(texts(r, "time_limit_s"), ["324.0"]);
        assert_eq!(texts(r, "travel_time_s"), ["324.0"]);
        assert_eq!(texts(r, "distance_to_goal_m"), ["9.95"]);
        assert_eq!(texts(r, "collision_obstacle"), [""]);
    }

    #[test]
    fn tables_of_later_runs_append_their_rows_in_order() {
        let a = small();
        let mut b = small();
        b.path = "second.mcap".into();
        b.decisions.truncate(1);
        let mut t = Tables::of(&a);
        t.append(Tables::of(&b));
        assert_eq!(
            t.all().map(|t| (t.name, t.rows())),
            [
                ("runs", 2),
                ("decisions", 4),
                ("constraints", 6),
                ("events", 4)
            ]
        );
        assert_eq!(texts(&t.runs, "run"), ["run.mcap", "second.mcap"]);
        assert_eq!(texts(&t.runs, "decisions"), ["3", "1"]);
        assert_eq!(texts(&t.decisions, "run")[3], "second.mcap");
        assert_eq!(texts(&t.events, "run")[2], "second.mcap");
        assert_eq!(texts(&t.constraints, "run")[3], "second.mcap");
    }

    #[test]
    fn a_runs_options_are_the_model_and_robot_fields_off_their_defaults() {
        let mut r = small();
        r.config.model.avoidance = crate::params::AvoidanceMode::All;
        r.config.robot.dt_secs = 8.0;
        assert_eq!(
            options(&r.config),
            "model.avoidance=\"all\"; robot.dt_secs=8.0"
        );
        r.config.model.world.obstacle_gap_m = 0.2;
        assert_eq!(
            options(&r.config),
            "model.avoidance=\"all\"; model.world.obstacle_gap_m=0.2; robot.dt_secs=8.0"
        );
        // A value that is not a string is written as JSON.
        assert_eq!(name(&3u32), "3");
        assert_eq!(
            name(&StepKind::StallNoFreeDirection),
            "stall_no_free_direction"
        );
    }
}
