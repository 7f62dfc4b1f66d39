//! The readable decision table of each step of a replay (a markdown document next to the
//! plots): critical obstacle, inputs, memberships, fired rules with strengths (or Approach
//! 7's candidates), outputs, avoidance, constraints.

use std::fmt::Write as _;

use super::Run;
use crate::frame::{ConstraintsMsg, DecisionMsg, VoTraceMsg};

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
    critical_markdown(&mut s, d);
    planner_markdown(&mut s, d);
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
        constraints_markdown(&mut s, c);
    }
    s
}

/// The critical obstacle with the inputs, and the memberships.
fn critical_markdown(s: &mut String, d: &DecisionMsg) {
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
}

/// What the planner weighed: Approach 7's candidates, or the fired rules.
fn planner_markdown(s: &mut String, d: &DecisionMsg) {
    if let Some(v) = &d.velocity_obstacle {
        vo_markdown(s, v);
    } else if d.fired_rules.is_empty() {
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
}

/// The constraint checks of a step as a table, and whether the plan was rejected.
fn constraints_markdown(s: &mut String, c: &ConstraintsMsg) {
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

/// The number of Approach 7's candidates the decision panel lists (with the chosen one).
pub const VO_LISTED: usize = 6;

/// Approach 7's decision as a table: the cheapest candidates it evaluated, and the chosen
/// one if it is not among them.
fn vo_markdown(s: &mut String, v: &VoTraceMsg) {
    let _ = writeln!(
        s,
        "velocity obstacles of {:?} (within {:.1} m): {} of {} candidates evaluated{}\n",
        v.considered,
        v.range_m,
        v.candidates.len(),
        v.candidate_count,
        if v.no_free_candidate {
            ", **none free**: the latest conflict"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "| | deviation | speed | cost | verdict |\n|---|---|---|---|---|"
    );
    let listed =
        (0..v.candidates.len().min(VO_LISTED)).chain((v.chosen >= VO_LISTED).then_some(v.chosen));
    for k in listed {
        let Some(c) = v.candidates.get(k) else {
            continue;
        };
        let verdict = match (c.free, c.conflict, c.feasible, c.inside_field) {
            (true, _, _, _) => "free".to_string(),
            (_, _, false, _) => "infeasible".to_string(),
            (_, _, _, false) => "leaves the field".to_string(),
            (_, Some(k), _, _) => {
                format!("obstacle #{} in {:.1} s", k.obstacle, k.time_to_conflict_s)
            }
            _ => "blocked".to_string(),
        };
        let _ = writeln!(
            s,
            "| {} | {:+.0} deg | {:.3} m/s | {:.3} | {verdict} |",
            if k == v.chosen { "**chosen**" } else { "" },
            c.deviation_deg,
            c.speed_mps,
            c.cost
        );
    }
    s.push('\n');
}
