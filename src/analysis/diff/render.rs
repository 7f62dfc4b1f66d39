//! The text of `navrec diff`: the runs, the first divergence aspect by aspect, later
//! divergences, differing messages, and the outcomes side by side.

use super::types::*;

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
                t += &format!("  {:<12} {}\n", x.field.name(), x.text);
            }
        }
        None => t += "no decision differs\n",
    }
    let later: Vec<&StepDiff> = r.divergences.iter().skip(1).collect();
    if !later.is_empty() {
        t += "later divergences:\n";
        for d in later {
            let f: Vec<&str> = d.fields.iter().map(|f| f.field.name()).collect();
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
