//! The text of `navrec diff`: the runs, the first divergence aspect by aspect, later
//! divergences, differing messages, and the outcomes side by side.

use super::types::*;

/// The report as text.
pub fn render(r: &DiffReport) -> String {
    let mut t = runs_text(r);
    if r.same {
        t += &format!(
            "same: {} steps, every message equal within {}\n",
            r.aligned_steps, r.tolerance
        );
        return t;
    }
    t += &divergences_text(r);
    t += &outcomes_table(&r.consequences.a, &r.consequences.b);
    t += &format!("{}\n", r.explanation);
    t
}

/// The two runs, and how their scenarios and configurations differ.
fn runs_text(r: &DiffReport) -> String {
    let run = |x: &RunInfo| {
        format!(
            "{} ({}, N={}, seed {})",
            x.file,
            x.approach,
            x.obstacles,
            x.seed
                .map(|s| s.to_string())
                .unwrap_or_else(|| "custom".into())
        )
    };
    let mut t = format!("A: {}\nB: {}\n", run(&r.a), run(&r.b));
    if !r.scenario_differences.is_empty() {
        t += "different scenarios (compared with --force):\n";
        for d in &r.scenario_differences {
            t += &format!("  {d}\n");
        }
    }
    for d in &r.config_differences {
        t += &format!("config: {d}\n");
    }
    t
}

/// The first divergence aspect by aspect, the later ones by their aspects, the steps only
/// one run made, the topics whose messages differ.
fn divergences_text(r: &DiffReport) -> String {
    let mut t = String::new();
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
    t
}

/// The figures of both runs side by side.
fn outcomes_table(a: &RunFigures, b: &RunFigures) -> String {
    let row = |name: &str, x: String, y: String| format!("{name:<20} {x:>14} {y:>14}\n");
    let fixed = |x: f64| format!("{x:.3}");
    [
        row("", "A".into(), "B".into()),
        row("outcome", a.outcome.to_string(), b.outcome.to_string()),
        row(
            "travel time s",
            fixed(a.travel_time_s),
            fixed(b.travel_time_s),
        ),
        row("steps", a.steps.to_string(), b.steps.to_string()),
        row("stalls", a.stalls.to_string(), b.stalls.to_string()),
        row(
            "deadlocks",
            a.deadlocks.to_string(),
            b.deadlocks.to_string(),
        ),
        row(
            "collisions",
            a.collisions.to_string(),
            b.collisions.to_string(),
        ),
        row(
            "path length m",
            fixed(a.path_length_m),
            fixed(b.path_length_m),
        ),
        row(
            "to goal m",
            fixed(a.distance_to_goal_m),
            fixed(b.distance_to_goal_m),
        ),
    ]
    .concat()
}
