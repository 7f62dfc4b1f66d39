//! The analysis of `diff` on small hand-built steps.

use super::analyse::step_fields;
use super::*;
use crate::analysis::fixtures::{check, constraints, decision};
use crate::analysis::words::diff::constraint_changes;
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
