//! `navrec explain` on recorded runs: a stall and a deadlock whose explanation names the
//! blocking obstacle and the cause, a collision, and bad input. The runs are goldens
//! (`recordings/golden/manifest.json`, `extra`), so a behaviour change shows up in the
//! golden test as well.

use crate::common;

use std::path::PathBuf;

use common::*;
use navrec::analysis::explain;
use navrec::analysis::explain::DeadlockCause;
use navrec::frame::StepKind;
use navrec::record::Recording;
use serde_json::Value;

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("recordings/golden")
        .join(name)
}

/// A recording of format 1 (revision 1's model: avoidance `all`, contacts `all`), kept as a
/// fixture: the explanations of its deadlock and collision must still be given.
fn format1(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/format1")
        .join(name)
}

/// default, N=16, seed 25: at step 8 obstacle 5 and the field boundary block every direction.
#[test]
fn stall_names_the_blocking_obstacle_and_why_no_direction_was_free() {
    let r = Recording::read(&golden("default-n16-s25.mcap")).unwrap();
    let e = explain(&r, None).unwrap();
    let ep = e
        .outcome
        .stall_episodes
        .iter()
        .find(|s| s.first_step == 8)
        .expect("a stall at step 8");
    let st = &ep.steps[0];
    assert_eq!(st.kind, StepKind::StallNoFreeDirection);
    assert!(st.blockers.iter().any(|b| b.obstacle == 5), "{st:?}");
    assert_eq!((st.tried, st.allowed), (37, 37));
    assert!(st.text.contains("obstacle 5 blocked"), "{}", st.text);
    assert!(
        st.text.contains("every direction within +-90 deg"),
        "{}",
        st.text
    );
    assert!(ep.text.contains("blocked by obstacles [5]"), "{}", ep.text);
    // The claim "every direction was blocked" holds in the raw recording: each correction
    // from -90 to +90 deg in 5 deg steps is blocked by an obstacle, the field or feasibility.
    let d = r.decisions.iter().find(|d| d.step == 8).unwrap();
    assert!(d.avoidance.no_free_direction);
    for k in -18..=18 {
        let c = k as f64 * 5.0;
        let b = d
            .avoidance
            .blocked
            .iter()
            .find(|b| (b.correction_deg - c).abs() < 1e-9)
            .unwrap_or_else(|| panic!("correction {c} not tried"));
        assert!(!b.obstacles.is_empty() || b.field || b.infeasible);
        let named = st
            .blockers
            .iter()
            .any(|x| x.corrections_deg.contains(&c) && b.obstacles.contains(&x.obstacle))
            || (b.field && st.field_blocked_deg.contains(&c))
            || (b.infeasible && st.infeasible_deg.contains(&c));
        assert!(named, "correction {c} unexplained");
    }
}

#[test]
fn deadlock_after_a_stall_names_the_obstacle_and_the_causes() {
    let r = Recording::read(&golden("default-n16-s25.mcap")).unwrap();
    let e = explain(&r, None).unwrap();
    let dl = &e.outcome.deadlock_episodes[0];
    assert_eq!((dl.first_step, dl.last_step), (8, 10));
    assert_eq!(dl.obstacle, Some(5));
    assert!(dl
        .causes
        .iter()
        .any(|c| matches!(c, DeadlockCause::SameCritical { obstacle: 5, .. })));
    assert!(dl
        .causes
        .iter()
        .any(|c| matches!(c, DeadlockCause::Stalls { obstacles, .. } if obstacles.contains(&5))));
    assert!(
        dl.progress_m.iter().all(|p| *p < 0.05),
        "{:?}",
        dl.progress_m
    );
    let o = navrec(&["explain", &golden("default-n16-s25.mcap").to_string_lossy()]);
    assert_eq!(code(&o), 0);
    let t = stdout(&o);
    assert!(t.contains("deadlock at steps 8-10"), "{t}");
    assert!(t.contains("held by obstacle 5"), "{t}");
}

/// potential-field, N=16, seed 83: obstacle 9's repulsion outweighs the attraction to G,
/// the planner asks for -90 deg, the plans are infeasible and the robot stands still.
#[test]
fn potential_field_deadlock_is_explained_by_its_recorded_forces() {
    let r = Recording::read(&format1("potential-field-n16-s83.mcap")).unwrap();
    assert_eq!(r.config.format_version, 1);
    let e = explain(&r, None).unwrap();
    let dl = &e.outcome.deadlock_episodes[0];
    assert_eq!((dl.first_step, dl.last_step), (14, 16));
    assert_eq!(dl.obstacle, Some(9));
    let forces = dl
        .causes
        .iter()
        .find_map(|c| match c {
            DeadlockCause::RepulsionDominates {
                step,
                obstacle,
                attractive,
                repulsive,
                ..
            } => Some((*step, *obstacle, *attractive, *repulsive)),
            _ => None,
        })
        .expect("a force cause");
    assert_eq!(forces.1, Some(9));
    // The figures are the recorded forces of that step.
    let d = r.decisions.iter().find(|d| d.step == forces.0).unwrap();
    let p = d.potential.unwrap();
    assert_eq!(forces.2, p.attractive[0].hypot(p.attractive[1]));
    assert_eq!(forces.3, p.repulsive[0].hypot(p.repulsive[1]));
    assert!(forces.3 > forces.2);
    assert!(dl.causes.iter().any(|c| matches!(
        c,
        DeadlockCause::Stalls { violated, .. } if violated.iter().any(|v| v == "curvature_speed_mps")
    )));
    assert!(dl.text.contains("repulsion of obstacle 9"), "{}", dl.text);
}

#[test]
fn collision_names_obstacle_side_motion_and_prediction() {
    let r = Recording::read(&format1("default-n16-s1000001.mcap")).unwrap();
    let c = r
        .summary
        .collision
        .clone()
        .expect("this recording collides");
    let e = explain(&r, None).unwrap();
    let a = e.outcome.collision.expect("collision account");
    assert_eq!(a.obstacle, c.obstacle);
    assert_eq!(a.robot_moving, c.robot_moving);
    assert_eq!(a.from_behind, c.from_behind);
    let side = if c.contact_angle_deg < 0.0 {
        "left"
    } else {
        "right"
    };
    assert!(
        a.text.contains(&format!("obstacle {}", c.obstacle)),
        "{}",
        a.text
    );
    assert!(a.text.contains(side), "{}", a.text);
    assert!(
        a.text.contains(if c.robot_moving {
            "robot moving"
        } else {
            "robot stationary"
        }),
        "{}",
        a.text
    );
    // Whether avoidance predicted it agrees with the decision of that step.
    let d = r.decisions.iter().find(|d| Some(d.step) == a.step).unwrap();
    assert_eq!(
        a.conflict_predicted,
        d.avoidance.conflicts.contains(&c.obstacle)
    );
    assert_prediction_words(&a, d);
}

/// The words on the avoidance's prediction say what the step's recorded decision holds
/// ("predicted" alone is in both "predicted the conflict" and "predicted no conflict",
/// so a word match cannot tell them): exactly one of the four accounts, chosen from the decision, not the account.
fn assert_prediction_words(a: &explain::CollisionAccount, d: &navrec::frame::DecisionMsg) {
    let checked = d.avoidance.checked.contains(&a.obstacle);
    let predicted = d.avoidance.conflicts.contains(&a.obstacle);
    let phrases = [
        "did not check it",
        "predicted the conflict but found no free direction",
        "predicted a conflict for the planned direction",
        "predicted no conflict",
    ];
    let expected = match (checked, predicted, d.avoidance.no_free_direction) {
        (false, _, _) => 0,
        (true, true, true) => 1,
        (true, true, false) => 2,
        (true, false, _) => 3,
    };
    for (i, p) in phrases.iter().enumerate() {
        assert_eq!(a.text.contains(p), i == expected, "'{p}' in: {}", a.text);
    }
}

#[test]
fn collision_accounts_say_whether_the_conflict_was_predicted() {
    // Every golden and format-1 fixture that ends in a collision: its account's words follow
    // its decision, and both a predicted (the fixtures) and an unpredicted collision are
    // among them.
    let (mut predicted, mut missed) = (0, 0);
    let mut names: Vec<PathBuf> = [golden(""), format1("")]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    names.sort();
    for p in names {
        let r = Recording::read(&p).unwrap();
        if r.summary.collision.is_none() {
            continue;
        }
        let a = explain(&r, None)
            .unwrap()
            .outcome
            .collision
            .expect("account");
        let Some(d) = r.decisions.iter().find(|d| Some(d.step) == a.step) else {
            continue;
        };
        assert_prediction_words(&a, d);
        if a.conflict_predicted {
            predicted += 1;
        } else {
            missed += 1;
        }
    }
    assert!(
        predicted > 0 && missed > 0,
        "{predicted} predicted, {missed} missed"
    );
}

#[test]
fn step_option_and_bad_input() {
    let f = golden("default-n16-s25.mcap");
    let f = f.to_string_lossy();
    let o = navrec(&["explain", &f, "--step", "8"]);
    assert_eq!(code(&o), 0);
    let t = stdout(&o);
    assert!(t.contains("step 8 t="), "{t}");
    assert!(!t.contains("step 7 t="), "{t}");
    assert!(t.contains("no free direction among 37 tried"), "{t}");
    let o = navrec(&["explain", &f, "--step", "99"]);
    assert_eq!(code(&o), 2);
    assert!(
        stderr(&o).contains("step 99 is out of range"),
        "{}",
        stderr(&o)
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("cut.mcap");
    let bytes = std::fs::read(golden("default-n16-s25.mcap")).unwrap();
    std::fs::write(&bad, &bytes[..1000]).unwrap();
    let o = navrec(&["explain", &bad.to_string_lossy()]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("truncated"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
}

#[test]
fn explain_json_matches_its_schema() {
    let dir = tempfile::tempdir().unwrap();
    let o = navrec(&["schemas", "--out", &dir.path().to_string_lossy()]);
    assert_eq!(code(&o), 0);
    let schema: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("explain.schema.json")).unwrap(),
    )
    .unwrap();
    let validator = jsonschema::validator_for(&schema).expect("valid schema");
    for name in ["potential-field-n16-s83.mcap", "default-n16-s1000001.mcap"] {
        let o = navrec(&["explain", &golden(name).to_string_lossy(), "--json"]);
        assert_eq!(code(&o), 0);
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        let errors: Vec<String> = validator.iter_errors(&v).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{name}: {errors:?}");
    }
}
