//! The analysis of `explain` on small hand-built steps and checks.

use super::*;
use crate::analysis::fixtures::{check, constraints, decision};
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
