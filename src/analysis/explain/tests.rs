//! The analysis of `explain` on small hand-built steps and checks.

use super::*;
use crate::analysis::fixtures::{check, constraints, decision, event, recording};
use crate::analysis::words::explain::{stall_episode_text, step_text, why};
use crate::analysis::words::heading_words;
use crate::frame::{CandidateMsg, RejectReason};

#[test]
fn the_binding_constraint_is_a_violated_one_else_the_smallest_relative_margin() {
    let c = constraints(
        1,
        vec![
            check("steering_rate_dps", 27.0, 30.0),
            check("sliding_mps2", 0.095, 0.1),
            check("speed_max_mps", 0.1, 0.2),
        ],
    );
    let b = binding_constraint(&c).expect("checks");
    assert_eq!(b.name, "sliding_mps2");
    assert!((b.margin - 0.005).abs() < 1e-12);
    assert!((b.relative_margin - 0.05).abs() < 1e-12);
    let mut v = c.clone();
    v.checks.push(check("motor_accel_mps2", 0.3, 0.2));
    let b = binding_constraint(&v).expect("checks");
    assert_eq!((b.name.as_str(), b.ok), ("motor_accel_mps2", false));
    assert!(b.margin < 0.0);
    assert_eq!(binding_constraint(&constraints(1, vec![])), None);
}

#[test]
fn reasons_for_not_being_critical_are_worded_with_their_figures() {
    let c = CandidateMsg {
        id: 3,
        accepted: false,
        reason: Some(RejectReason::MovingAway),
        gap_m: 1.25,
        axis_angle_deg: 70.0,
        closing_mps: -0.02,
    };
    assert_eq!(
        why(&c, RejectReason::MovingAway, 3.2, 60.0),
        "moving away: closing speed -0.020 m/s at gap 1.25 m"
    );
    assert_eq!(
        why(&c, RejectReason::OutsideCone, 3.2, 60.0),
        "outside the cone: 70 deg off the main axis (limit +-60)"
    );
}

#[test]
fn a_quiet_step_reads_as_position_no_obstacle_outputs_and_execution() {
    let d = decision(2);
    let text = step_text(&d, &[], None, &[]);
    assert_eq!(
        text,
        [
            "step 2 t=36.0 s: at (1.00, 1.00) heading 0 deg, 10.00 m from G",
            "  no critical obstacle",
            "  outputs (no_critical_obstacle): deviation 0.00 deg, acceleration 0.0500 m/s^2",
            "  executed: move, deviation 0.00 deg, acceleration 0.0500 m/s^2",
        ]
    );
    assert_eq!(
        stall_episode_text(3, 5, false, &[6, 12]),
        "stall at steps 3-5: no free direction, blocked by obstacles [6, 12]"
    );
}

#[test]
fn heading_words_tell_a_kept_heading_from_a_turn() {
    let mut d = decision(1);
    assert_eq!(heading_words(&d), "kept its heading");
    // Turned back onto the goal line: 20 deg to the left (counter-clockwise).
    d.heading = -20f64.to_radians();
    assert_eq!(heading_words(&d), "turned 20 deg left toward G");
    d.final_deviation_deg = 31.4;
    d.final_heading = -31.4f64.to_radians();
    assert_eq!(heading_words(&d), "turned 31 deg right");
}

#[test]
fn a_contact_is_in_front_within_30_deg_else_on_its_side_or_from_behind() {
    use super::analyse::contact_side;
    let at = |angle: f64, from_behind: bool| {
        contact_side(&crate::frame::CollisionMsg {
            obstacle: 1,
            t: 10.0,
            x: 1.0,
            y: 1.0,
            robot_moving: true,
            contact_angle_deg: angle,
            from_behind,
            unforeseen_bounce: false,
        })
    };
    assert_eq!(at(0.0, false), "front");
    assert_eq!(at(30.0, false), "front");
    assert_eq!(at(-30.0, false), "front");
    assert_eq!(at(30.1, false), "right");
    assert_eq!(at(-30.1, false), "left");
    assert_eq!(at(-120.0, false), "left");
    assert_eq!(at(150.0, true), "behind-right");
    assert_eq!(at(-150.0, true), "behind-left");
    // From behind wins over the angle.
    assert_eq!(at(10.0, true), "behind-right");
    assert_eq!(at(-10.0, true), "behind-left");
}

fn blocked(correction_deg: f64, obstacles: Vec<u32>) -> crate::frame::BlockedDirection {
    crate::frame::BlockedDirection {
        correction_deg,
        obstacles,
        field: false,
        infeasible: false,
    }
}

/// Steps 1-5 at 10, 9.98, 9.97, 9.97 and 9.96 m from G (the run ends 9.95 m from it):
/// obstacle 7 critical at 2 and 3, step 4 a stall blocked by obstacle 3 in two directions,
/// its plan rejected for sliding.
fn deadlocked() -> Vec<crate::frame::DecisionMsg> {
    use crate::frame::StepKind;
    let mut d: Vec<_> = (1..=5).map(decision).collect();
    for (k, g) in [10.0, 9.98, 9.97, 9.97, 9.96].into_iter().enumerate() {
        d[k].distance_to_goal_m = g;
    }
    d[1].critical = Some(7);
    d[2].critical = Some(7);
    d[3].kind = StepKind::StallNoFreeDirection;
    d[3].avoidance.blocked = vec![blocked(-5.0, vec![3]), blocked(5.0, vec![3])];
    d
}

#[test]
fn a_deadlock_covers_its_window_with_the_progress_and_the_obstacle_most_often_in_it() {
    use crate::frame::{EventKind, StepKind};
    let mut rejected = constraints(
        4,
        vec![
            check("sliding_mps2", 5.0, 4.9),
            check("speed_max_mps", 0.1, 1.0),
        ],
    );
    rejected.plan_rejected = true;
    // Step 3's plan was not rejected: its failing check is not a cause.
    let kept = constraints(3, vec![check("steering_rate_dps", 40.0, 30.0)]);
    let r = recording(
        deadlocked(),
        vec![event(EventKind::Deadlock, 4, Some(9))],
        vec![rejected, kept],
    );
    let e = explain(&r, None).unwrap();
    let dl = &e.outcome.deadlock_episodes[0];
    // deadlock_steps = 3: steps 2-4; the progress of each is the next step's distance less.
    assert_eq!((dl.first_step, dl.last_step), (2, 4));
    let want = [0.01, 0.0, 0.01];
    assert_eq!(dl.progress_m.len(), 3);
    for (p, w) in dl.progress_m.iter().zip(want) {
        assert!((p - w).abs() < 1e-9, "{:?}", dl.progress_m);
    }
    // Obstacle 7 critical twice, obstacle 3 blocking twice: a tie goes to the lower id.
    assert_eq!(dl.obstacle, Some(3));
    assert_eq!(
        dl.causes,
        [
            DeadlockCause::SameCritical {
                obstacle: 7,
                steps: vec![2, 3],
            },
            DeadlockCause::Stalls {
                steps: vec![4],
                obstacles: vec![3],
                violated: vec!["sliding_mps2".into()],
            },
        ]
    );
    assert!(
        dl.text.starts_with(
            "deadlock at steps 2-4 (progress toward G 0.010, 0.000, 0.010 m), held by obstacle 3: "
        ),
        "{}",
        dl.text
    );
    // Critical in the stall too: obstacle 7, three times, against the blocker's two.
    let mut d = deadlocked();
    d[3].critical = Some(7);
    let r = recording(d, vec![event(EventKind::Deadlock, 4, Some(9))], vec![]);
    let dl = &explain(&r, None).unwrap().outcome.deadlock_episodes[0];
    assert_eq!(dl.obstacle, Some(7));
    // Critical once more: obstacle 7 holds it.
    let mut d = deadlocked();
    d[3].critical = Some(7);
    d[3].kind = StepKind::Move;
    d[4].critical = Some(3);
    let r = recording(d, vec![event(EventKind::Deadlock, 5, Some(9))], vec![]);
    let dl = &explain(&r, None).unwrap().outcome.deadlock_episodes[0];
    assert_eq!((dl.first_step, dl.last_step), (3, 5));
    assert_eq!(dl.obstacle, Some(7));
    // The last step's progress is measured to where the run ended.
    assert!(
        (dl.progress_m[2] - 0.01).abs() < 1e-9,
        "{:?}",
        dl.progress_m
    );
    // Nothing critical or blocking: the obstacle the event named; none named: none.
    let quiet: Vec<_> = (1..=5).map(decision).collect();
    let r = recording(
        quiet.clone(),
        vec![event(EventKind::Deadlock, 5, Some(9))],
        vec![],
    );
    assert_eq!(
        explain(&r, None).unwrap().outcome.deadlock_episodes[0].obstacle,
        Some(9)
    );
    // A deadlock at step 1 has a window from step 0.
    let r = recording(quiet, vec![event(EventKind::Deadlock, 1, None)], vec![]);
    let dl = &explain(&r, None).unwrap().outcome.deadlock_episodes[0];
    assert_eq!((dl.first_step, dl.last_step, dl.obstacle), (0, 1, None));
    assert!(
        dl.text.ends_with(": no single cause recorded"),
        "{}",
        dl.text
    );
}

#[test]
fn a_stall_lists_what_blocked_each_correction_and_the_checks_its_plan_violated() {
    use crate::frame::StepKind;
    let mut d: Vec<_> = (1..=6).map(decision).collect();
    d[1].kind = StepKind::StallNoFreeDirection;
    d[1].avoidance.blocked = vec![
        blocked(-5.0, vec![3, 8]),
        blocked(0.0, vec![8]),
        crate::frame::BlockedDirection {
            correction_deg: 5.0,
            obstacles: vec![],
            field: true,
            infeasible: true,
        },
    ];
    d[2].kind = StepKind::StallInfeasible;
    d[4].kind = StepKind::StallInfeasible;
    let mut rejected = constraints(
        3,
        vec![
            check("sliding_mps2", 5.0, 4.9),
            check("speed_max_mps", 0.1, 1.0),
        ],
    );
    rejected.plan_rejected = true;
    // Step 5's failing check belongs to a plan that was not rejected.
    let kept = constraints(5, vec![check("steering_rate_dps", 40.0, 30.0)]);
    let r = recording(d, vec![], vec![rejected, kept]);
    let e = explain(&r, None).unwrap();
    let eps = &e.outcome.stall_episodes;
    assert_eq!(
        eps.iter()
            .map(|e| (e.first_step, e.last_step))
            .collect::<Vec<_>>(),
        [(2, 3), (5, 5)]
    );
    let s = &eps[0].steps[0];
    assert_eq!(s.step, 2);
    assert_eq!(
        s.blockers,
        [
            Blocker {
                obstacle: 3,
                corrections_deg: vec![-5.0],
            },
            Blocker {
                obstacle: 8,
                corrections_deg: vec![-5.0, 0.0],
            },
        ]
    );
    assert_eq!(
        (s.field_blocked_deg.clone(), s.infeasible_deg.clone()),
        (vec![5.0], vec![5.0])
    );
    // 2 x 90 / 5 + 1 directions could be tried; 3 were.
    assert_eq!((s.tried, s.allowed), (3, 37));
    assert!(s.violated.is_empty());
    assert_eq!(
        eps[0].steps[1].violated,
        ["sliding_mps2 = 5.0000 against 4.9000"]
    );
    assert!(eps[1].steps[0].violated.is_empty());
    assert_eq!(
        eps[0].text,
        "stall at steps 2-3: no free direction, blocked by obstacles [3, 8]"
    );
    assert_eq!(
        eps[1].text,
        "stall at step 5: the planned motion was infeasible"
    );
    // The outcome's text: its line, each episode, their steps indented.
    let t = &e.outcome.text;
    assert!(
        t[0].starts_with("timeout: G not reached in 7 steps"),
        "{t:?}"
    );
    assert_eq!(t[1], eps[0].text);
    assert_eq!(t[2], eps[1].text);
    assert_eq!(t[3], format!("  {}", eps[0].steps[0].text));
    assert_eq!(t.len(), 6, "{t:?}");
    // Without corrections to try, one direction is allowed.
    let mut none = r.clone();
    none.config.model.avoidance = crate::params::AvoidanceMode::NoCorrection;
    let e = explain(&none, None).unwrap();
    assert_eq!(e.outcome.stall_episodes[0].steps[0].allowed, 1);
}

#[test]
fn the_outcome_counts_corrections_against_the_straight_line_and_names_the_collision() {
    use crate::frame::{CollisionMsg, EventKind, RejectReason};
    let mut d: Vec<_> = (1..=4).map(decision).collect();
    d[0].avoidance.correction_applied = true;
    d[2].avoidance.correction_applied = true;
    d[3].avoidance.checked = vec![4, 6];
    d[3].avoidance.conflicts = vec![4];
    d[3].critical = Some(6);
    d[3].candidates = vec![
        CandidateMsg {
            id: 6,
            accepted: true,
            reason: None,
            gap_m: 1.0,
            axis_angle_deg: 0.0,
            closing_mps: 0.1,
        },
        CandidateMsg {
            id: 4,
            accepted: false,
            reason: Some(RejectReason::NotNearest),
            gap_m: 2.0,
            axis_angle_deg: 10.0,
            closing_mps: 0.1,
        },
    ];
    let mut r = recording(d, vec![event(EventKind::Collision, 4, Some(4))], vec![]);
    let c = CollisionMsg {
        obstacle: 4,
        t: 60.0,
        x: 1.0,
        y: 1.0,
        robot_moving: true,
        contact_angle_deg: -50.0,
        from_behind: false,
        unforeseen_bounce: false,
    };
    r.summary.collision = Some(c.clone());
    let o = explain(&r, None).unwrap().outcome;
    assert_eq!(o.corrections, 2);
    // From (1, 1) to (19, 19).
    assert!((o.straight_line_m - 18.0 * 2f64.sqrt()).abs() < 1e-12);
    let a = o.collision.as_ref().expect("a collision");
    assert_eq!((a.obstacle, a.step, a.t), (4, Some(4), 60.0));
    assert_eq!(a.side, "left");
    assert_eq!(
        (a.checked, a.conflict_predicted, a.was_critical, a.reason),
        (true, true, false, Some(RejectReason::NotNearest))
    );
    assert_eq!(o.text.last(), Some(&a.text));
    // The critical obstacle, not checked and with no conflict predicted.
    r.summary.collision = Some(CollisionMsg {
        obstacle: 6,
        ..c.clone()
    });
    let a = explain(&r, None).unwrap().outcome.collision.unwrap();
    assert_eq!(
        (a.checked, a.conflict_predicted, a.was_critical, a.reason),
        (true, false, true, None)
    );
    r.summary.collision = Some(CollisionMsg {
        obstacle: 9,
        ..c.clone()
    });
    let a = explain(&r, None).unwrap().outcome.collision.unwrap();
    assert_eq!(
        (a.checked, a.conflict_predicted, a.was_critical),
        (false, false, false)
    );
    // No collision event (during the alignment): no step, nothing seen.
    r.events.clear();
    r.summary.collision = Some(c);
    let a = explain(&r, None).unwrap().outcome.collision.unwrap();
    assert_eq!((a.step, a.checked, a.was_critical), (None, false, false));
    r.summary.collision = None;
    assert_eq!(explain(&r, None).unwrap().outcome.collision, None);
}

#[test]
fn a_steps_account_lists_the_rejected_obstacles_its_events_collision_last_and_its_binding_check() {
    use crate::frame::{EventKind, RejectReason};
    let mut d: Vec<_> = (1..=3).map(decision).collect();
    let cand = |id: u32, accepted: bool, reason: Option<RejectReason>| CandidateMsg {
        id,
        accepted,
        reason,
        gap_m: 1.0,
        axis_angle_deg: 70.0,
        closing_mps: 0.1,
    };
    d[1].candidates = vec![
        cand(1, true, None),
        cand(2, false, Some(RejectReason::OutsideCone)),
        // Not accepted, but with no reason recorded: not listed.
        cand(3, false, None),
    ];
    d[1].heading = std::f64::consts::FRAC_PI_2;
    let events = vec![
        event(EventKind::Collision, 2, Some(1)),
        event(EventKind::AvoidanceCorrection, 2, None),
        event(EventKind::Stall, 3, None),
    ];
    let checks = vec![
        constraints(2, vec![check("sliding_mps2", 0.095, 0.1)]),
        constraints(3, vec![check("speed_max_mps", 0.1, 0.2)]),
    ];
    let r = recording(d, events, checks);
    let e = explain(&r, Some(2)).unwrap();
    assert_eq!(e.steps.len(), 1);
    let s = &e.steps[0];
    assert_eq!(s.step, 2);
    assert_eq!(s.heading_deg, 90.0);
    assert_eq!(s.others.len(), 1);
    assert_eq!(
        (s.others[0].id, s.others[0].reason),
        (2, RejectReason::OutsideCone)
    );
    assert_eq!(
        s.others[0].why,
        "outside the cone: 70 deg off the main axis (limit +-60)"
    );
    assert_eq!(
        s.events,
        [
            "avoidance_correction: avoidance_correction at 2",
            "collision: collision at 2"
        ]
    );
    assert_eq!(
        s.binding_constraint.as_ref().map(|b| b.name.as_str()),
        Some("sliding_mps2")
    );
    // Every step without `only`; a step that is not there is refused.
    assert_eq!(explain(&r, None).unwrap().steps.len(), 3);
    assert!(matches!(
        explain(&r, Some(9)),
        Err(crate::analysis::AnalysisError::StepOutOfRange { step: 9, steps: 3 })
    ));
    // The text: the header, each step's lines, the outcome indented.
    let text = render(&e);
    let mut want = String::from("run.mcap: default N=4 seed 1\n");
    for l in &s.text {
        want += &format!("{l}\n");
    }
    want += "outcome:\n";
    for l in &e.outcome.text {
        want += &format!("  {l}\n");
    }
    assert_eq!(text, want);
    let custom = Explanation {
        seed: None,
        ..e.clone()
    };
    assert!(render(&custom).starts_with("run.mcap: default N=4 seed custom\n"));
}
