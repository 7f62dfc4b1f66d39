//! The analysis of `diff` on small hand-built steps.

use super::analyse::{comparable, consequences, scenario_differences, step_fields};
use super::*;
use crate::analysis::fixtures::{check, config, constraints, decision, summary};
use crate::analysis::words::diff::constraint_changes;
use crate::analysis::AnalysisError;
use crate::frame::Outcome;
use crate::frame::{CandidateMsg, RejectReason};

fn aspects(f: &[FieldDiff]) -> Vec<Aspect> {
    f.iter().map(|f| f.field).collect()
}

#[test]
fn equal_steps_have_no_differing_aspect() {
    let d = decision(3);
    let c = constraints(3, vec![check("steering_rate_dps", 1.0, 30.0)]);
    let f = step_fields(
        &d,
        &d,
        Some(&c),
        Some(&c),
        &[],
        &[],
        &DiffOptions::default(),
    );
    assert!(f.is_empty(), "{f:?}");
}

#[test]
fn each_edit_is_named_by_its_aspect_and_path() {
    let a = decision(3);
    let mut b = a.clone();
    b.critical = Some(7);
    b.final_accel = 0.02;
    let f = step_fields(&a, &b, None, None, &[], &[], &DiffOptions::default());
    assert_eq!(aspects(&f), [Aspect::Critical, Aspect::Final]);
    assert_eq!(f[0].path, ".critical");
    assert_eq!(f[0].text, "critical none vs obstacle 7");
    assert_eq!(f[1].path, ".final_accel");
    // Serialised under the same names as before the enum.
    let v = serde_json::to_value(&f[1]).expect("json");
    assert_eq!(v["field"], "final");
    // Within the tolerance: the same.
    let mut c = a.clone();
    c.final_accel += 1e-6;
    let opts = DiffOptions::default().tolerance(1e-3);
    assert!(step_fields(&a, &c, None, None, &[], &[], &opts).is_empty());
}

#[test]
fn a_differing_candidate_names_its_obstacle_and_verdicts() {
    let cand = |reason, gap_m| CandidateMsg {
        id: 4,
        accepted: false,
        reason: Some(reason),
        gap_m,
        axis_angle_deg: 10.0,
        closing_mps: 0.1,
    };
    let mut a = decision(1);
    a.candidates = vec![cand(RejectReason::TooFar, 2.5)];
    let mut b = a.clone();
    b.candidates = vec![cand(RejectReason::NotNearest, 1.5)];
    let f = step_fields(&a, &b, None, None, &[], &[], &DiffOptions::default());
    assert_eq!(aspects(&f), [Aspect::Candidates]);
    assert_eq!(
        f[0].text,
        "obstacle 4: too_far (gap 2.500 m) vs not_nearest (gap 1.500 m)"
    );
}

#[test]
fn constraint_checks_are_matched_by_name_not_position() {
    // A turning step (with the turn checks) against a straight one.
    let turning = constraints(
        2,
        vec![
            check("steering_rate_dps", 7.5, 30.0),
            check("turn_speed_mps", 0.1, 0.2),
            check("sliding_mps2", 0.05, 0.1),
            check("accel_min_mps2", 0.05, 0.1),
        ],
    );
    let straight = constraints(
        2,
        vec![
            check("steering_rate_dps", 0.0, 30.0),
            check("sliding_mps2", 0.012, 0.1),
            check("accel_min_mps2", 0.0185, 0.1),
        ],
    );
    assert_eq!(
        constraint_changes(&turning, &straight, 1e-9),
        [
            "steering_rate_dps 7.5000 vs 0.0000",
            "sliding_mps2 0.0500 vs 0.0120",
            "accel_min_mps2 0.0500 vs 0.0185",
            "only in A: turn_speed_mps 0.1000",
        ]
    );
    assert_eq!(
        constraint_changes(&straight, &turning, 1e-9)
            .last()
            .map(String::as_str),
        Some("only in B: turn_speed_mps 0.1000")
    );
    let a = decision(2);
    let f = step_fields(
        &a,
        &a,
        Some(&turning),
        Some(&straight),
        &[],
        &[],
        &DiffOptions::default(),
    );
    assert_eq!(aspects(&f), [Aspect::Constraints]);
    assert!(
        f[0].text.contains("only in A: turn_speed_mps"),
        "{}",
        f[0].text
    );
    // A violated check says so.
    let over = constraints(2, vec![check("sliding_mps2", 0.2, 0.1)]);
    let under = constraints(2, vec![check("sliding_mps2", 0.05, 0.1)]);
    assert_eq!(
        constraint_changes(&over, &under, 1e-9),
        ["sliding_mps2 0.2000 (violated) vs 0.0500"]
    );
}

#[test]
fn aspects_cover_every_decision_key_once() {
    // With every optional trace present (Approach 7's is left out when absent).
    let mut d = decision(0);
    d.velocity_obstacle = Some(crate::frame::VoTraceMsg {
        range_m: 3.2,
        considered: vec![],
        candidate_count: 1,
        candidates: vec![],
        chosen: 0,
        chosen_cost: 0.0,
        no_free_candidate: false,
    });
    let v = serde_json::to_value(d).expect("json");
    let mut keys: Vec<&str> = Aspect::DECISION
        .iter()
        .flat_map(|a| a.keys())
        .copied()
        .collect();
    keys.push("step");
    keys.push("cpu_time_ns");
    keys.sort_unstable();
    let mut all: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect();
    all.sort_unstable();
    assert_eq!(keys, all);
    for a in Aspect::DECISION {
        assert_eq!(serde_json::to_value(a).expect("json"), a.name());
    }
}

/// Which run `consequences` says did better.
fn better(a: (Outcome, f64, f64), b: (Outcome, f64, f64)) -> Option<String> {
    consequences(&summary(a.0, a.1, a.2), &summary(b.0, b.1, b.2)).better
}

#[test]
fn reaching_g_beats_a_timeout_which_beats_a_collision_then_time_or_distance_decides() {
    use Outcome::*;
    let (a, b) = (Some("a".to_string()), Some("b".to_string()));
    // Reaching G wins however long it took; a timeout beats a collision however near it got.
    assert_eq!(better((Reached, 900.0, 0.0), (Timeout, 324.0, 0.1)), a);
    assert_eq!(better((Timeout, 324.0, 9.0), (Reached, 900.0, 0.0)), b);
    assert_eq!(better((Timeout, 324.0, 9.0), (Collision, 50.0, 0.5)), a);
    assert_eq!(better((Collision, 50.0, 0.5), (Timeout, 324.0, 9.0)), b);
    assert_eq!(better((Reached, 900.0, 0.0), (Collision, 50.0, 0.5)), a);
    // Both reached: the shorter travel time (the distance left does not count).
    assert_eq!(better((Reached, 100.0, 0.3), (Reached, 120.0, 0.0)), a);
    assert_eq!(better((Reached, 120.0, 0.0), (Reached, 100.0, 0.3)), b);
    // Neither reached: the smaller distance to G (the time does not count).
    assert_eq!(better((Timeout, 324.0, 2.0), (Timeout, 300.0, 3.0)), a);
    assert_eq!(better((Timeout, 300.0, 3.0), (Timeout, 324.0, 2.0)), b);
    assert_eq!(better((Collision, 90.0, 1.0), (Collision, 30.0, 4.0)), a);
    assert_eq!(better((Collision, 30.0, 4.0), (Collision, 90.0, 1.0)), b);
    // Within 1e-6: neither; just beyond it: the smaller.
    assert_eq!(
        better((Reached, 100.0, 0.0), (Reached, 100.0 + 5e-7, 0.0)),
        None
    );
    assert_eq!(better((Reached, 100.0, 0.0), (Reached, 100.0, 0.0)), None);
    assert_eq!(better((Timeout, 324.0, 2.0), (Timeout, 324.0, 2.0)), None);
    assert_eq!(
        better((Reached, 100.0 + 2e-6, 0.0), (Reached, 100.0, 0.0)),
        b
    );
    // Exactly 1e-6 apart is still a tie.
    assert_eq!(better((Reached, 0.0, 0.0), (Reached, 1e-6, 0.0)), None);
    // The figures are the summaries'.
    let c = consequences(
        &summary(Reached, 100.0, 0.0),
        &summary(Collision, 40.0, 3.5),
    );
    let f = &c.b;
    assert_eq!(
        (f.outcome, f.travel_time_s, f.distance_to_goal_m),
        (Collision, 40.0, 3.5)
    );
    assert_eq!((f.steps, f.stalls, f.deadlocks, f.collisions), (7, 2, 1, 1));
    assert_eq!(f.path_length_m, 13.5);
    assert_eq!((c.a.outcome, c.a.collisions), (Reached, 0));
}

#[test]
fn scenario_differences_name_the_seed_the_obstacles_the_model_and_the_robot() {
    let a = config(4, 1);
    assert!(scenario_differences(&a, &a).is_empty());
    // Another seed, as many obstacles: the seed, and that the obstacles differ.
    let b = config(4, 2);
    assert_eq!(
        scenario_differences(&a, &b),
        ["scenario.seed: 1 vs 2", "scenario.obstacles: different"]
    );
    // Another seed and another count: both, and not "different" on top.
    let c = config(8, 2);
    assert_eq!(
        scenario_differences(&a, &c),
        [
            "scenario.seed: 1 vs 2",
            "scenario.obstacles: 4 vs 8 obstacles"
        ]
    );
    // The same obstacles under another seed (a hand-made copy): only the seed.
    let mut d = a.clone();
    d.scenario.seed = None;
    assert_eq!(scenario_differences(&a, &d), ["scenario.seed: 1 vs custom"]);
    // Same seed and count, one obstacle moved: the obstacle's field, by path.
    let mut e = a.clone();
    e.scenario.obstacles[2].x += 0.5;
    let diff = scenario_differences(&a, &e);
    assert_eq!(diff.len(), 1, "{diff:?}");
    assert!(diff[0].starts_with("scenario.obstacles[2].x: "), "{diff:?}");
    // The model and the robot, by path.
    let mut f = a.clone();
    f.model.field_m = 30.0;
    f.robot.radius_m += 0.1;
    let diff = scenario_differences(&a, &f);
    assert_eq!(diff.len(), 2, "{diff:?}");
    assert!(diff[0].starts_with("model.field_m: 20"), "{diff:?}");
    assert!(diff[1].starts_with("robot.radius_m: "), "{diff:?}");
}

#[test]
fn recordings_compare_across_formats_2_and_later_and_in_one_scenario_unless_forced() {
    let opts = DiffOptions::default();
    let at = |v: u32| {
        let mut c = config(4, 1);
        c.format_version = v;
        c
    };
    for (va, vb) in [(1, 1), (2, 2), (2, 3), (3, 2), (3, 3)] {
        let r = comparable(&at(va), &at(vb), &opts);
        assert!(matches!(&r, Ok(d) if d.is_empty()), "{va} {vb}: {r:?}");
    }
    for (va, vb) in [(1, 2), (2, 1), (1, 3), (3, 1)] {
        match comparable(&at(va), &at(vb), &opts) {
            Err(AnalysisError::DifferentFormat { a, b }) => assert_eq!((a, b), (va, vb)),
            other => panic!("{va} {vb}: {other:?}"),
        }
    }
    let (a, b) = (config(4, 1), config(4, 2));
    match comparable(&a, &b, &opts) {
        Err(AnalysisError::DifferentScenario { differences }) => {
            assert_eq!(differences, scenario_differences(&a, &b))
        }
        other => panic!("{other:?}"),
    }
    let forced = comparable(&a, &b, &DiffOptions::default().force(true)).expect("forced");
    assert_eq!(forced, scenario_differences(&a, &b));
}

/// A report of two hand-made runs: the same, or differing in every part the text shows.
fn report(same: bool) -> DiffReport {
    let info = |file: &str, approach: &str, seed| RunInfo {
        file: file.into(),
        approach: approach.into(),
        kb_id: None,
        seed,
        obstacles: 8,
        format_version: 3,
    };
    let field = |field, text: &str| FieldDiff {
        field,
        path: String::new(),
        a: serde_json::Value::Null,
        b: serde_json::Value::Null,
        text: text.into(),
    };
    let step = |step, fields| StepDiff {
        step,
        t_a: 4.0 + 16.0 * f64::from(step),
        t_b: 4.0 + 16.0 * f64::from(step),
        fields,
    };
    let topic = |topic: &str, count_a, count_b, differing| TopicDiff {
        topic: topic.into(),
        count_a,
        count_b,
        differing,
        first: None,
    };
    let figures = |outcome, travel_time_s, steps| RunFigures {
        outcome,
        travel_time_s,
        steps,
        stalls: steps / 4,
        deadlocks: steps / 8,
        collisions: u32::from(outcome == Outcome::Collision),
        path_length_m: 2.0 * travel_time_s / 10.0,
        distance_to_goal_m: if outcome == Outcome::Reached {
            0.0
        } else {
            3.25
        },
    };
    let divergences = vec![
        step(
            2,
            vec![
                field(Aspect::Critical, "critical none vs obstacle 7"),
                field(Aspect::Final, "accel 0.050 vs 0.020"),
            ],
        ),
        step(
            5,
            vec![field(Aspect::Outputs, "-"), field(Aspect::Events, "-")],
        ),
        step(11, vec![field(Aspect::Constraints, "-")]),
    ];
    DiffReport {
        a: info("a.mcap", "default", Some(17)),
        b: info("b.mcap", "flc", None),
        tolerance: 1e-9,
        same,
        scenario_differences: if same {
            Vec::new()
        } else {
            vec![
                "scenario.seed: 17 vs custom".into(),
                "obstacles: 8 vs 8".into(),
            ]
        },
        config_differences: if same {
            Vec::new()
        } else {
            vec!["approach: default vs flc".into()]
        },
        aligned_steps: 12,
        first_divergence: (!same).then(|| divergences[0].clone()),
        divergences: if same { Vec::new() } else { divergences },
        only_in_a: if same { Vec::new() } else { vec![12, 13] },
        only_in_b: if same { Vec::new() } else { vec![14] },
        topics: vec![
            topic("/run/decision", 14, 13, if same { 0 } else { 3 }),
            topic("/run/events", 2, 5, if same { 0 } else { 1 }),
            topic("/robot/state", 15, 14, 0),
        ],
        consequences: Consequences {
            a: figures(Outcome::Reached, 150.125, 14),
            b: figures(Outcome::Timeout, 324.0, 20),
            better: Some("A".into()),
        },
        explanation: "A reached G 173.9 s sooner.".into(),
    }
}

#[test]
fn the_text_of_a_diff_shows_the_runs_divergences_messages_and_outcomes() {
    assert_eq!(
        render(&report(true)),
        "A: a.mcap (default, N=8, seed 17)\n\
         B: b.mcap (flc, N=8, seed custom)\n\
         same: 12 steps, every message equal within 0.000000001\n"
    );
    let expected = [
        "A: a.mcap (default, N=8, seed 17)",
        "B: b.mcap (flc, N=8, seed custom)",
        "different scenarios (compared with --force):",
        "  scenario.seed: 17 vs custom",
        "  obstacles: 8 vs 8",
        "config: approach: default vs flc",
        "first divergence at step 2 (t=36.0 s):",
        "  critical     critical none vs obstacle 7",
        "  final        accel 0.050 vs 0.020",
        "later divergences:",
        "  step  5: outputs, events",
        "  step 11: constraints",
        "steps only in A: [12, 13]",
        "steps only in B: [14]",
        "differing messages: /run/decision 3/14, /run/events 1/5",
        "                                  A              B",
        "outcome                     reached        timeout",
        "travel time s               150.125        324.000",
        "steps                            14             20",
        "stalls                            3              5",
        "deadlocks                         1              2",
        "collisions                        0              0",
        "path length m                30.025         64.800",
        "to goal m                     0.000          3.250",
        "A reached G 173.9 s sooner.",
    ];
    let text = render(&report(false));
    assert_eq!(text.lines().collect::<Vec<_>>(), expected, "{text}");
    assert!(text.ends_with(".\n"));
    // Without a divergent decision, and nothing else to list.
    let mut r = report(false);
    r.first_divergence = None;
    r.divergences.clear();
    r.only_in_a.clear();
    r.only_in_b.clear();
    r.scenario_differences.clear();
    r.config_differences.clear();
    for t in &mut r.topics {
        t.differing = 0;
    }
    let text = render(&r);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[2], "no decision differs");
    assert_eq!(lines[3], expected[15], "then the outcomes: {text}");
    assert_eq!(lines.len(), 2 + 1 + 9 + 1, "{text}");
}
