//! The words of `explain`: why an obstacle was not critical, the per-step account, stalls,
//! deadlocks and their causes, collisions, and the outcome.

use super::*;
use crate::analysis::explain::{BindingConstraint, Blocker, DeadlockCause, RejectedObstacle};
use crate::frame::*;
use crate::math::norm;
use crate::params::{AvoidanceMode, ModelParams};
use std::collections::BTreeMap;

/// Why a candidate was not the critical obstacle.
pub(crate) fn why(c: &CandidateMsg, reason: RejectReason, extended_m: f64, cone: f64) -> String {
    match reason {
        RejectReason::TooFar => format!(
            "too far: gap {:.2} m, its circle does not reach the {:.1} m extended circle",
            c.gap_m, extended_m
        ),
        RejectReason::OutsideCone => format!(
            "outside the cone: {:.0} deg off the main axis (limit +-{cone:.0})",
            c.axis_angle_deg
        ),
        RejectReason::MovingAway => format!(
            "moving away: closing speed {:.3} m/s at gap {:.2} m",
            c.closing_mps, c.gap_m
        ),
        RejectReason::NotNearest => {
            format!("a candidate but not the nearest: gap {:.2} m", c.gap_m)
        }
    }
}

/// The per-step account in words, one line each: position, critical obstacle, the others
/// and why, fired rules or forces, outputs, avoidance, what was executed, the binding
/// constraint, events.
pub(crate) fn step_text(
    d: &DecisionMsg,
    others: &[RejectedObstacle],
    binding: Option<&BindingConstraint>,
    events: &[String],
) -> Vec<String> {
    let mut text = situation_lines(d, others);
    text.extend(planner_lines(d));
    text.extend(action_lines(d, binding));
    for e in events {
        text.push(format!("  event {e}"));
    }
    text
}

/// Where the robot was, its critical obstacle, the others by reason and why the near ones
/// were not critical.
fn situation_lines(d: &DecisionMsg, others: &[RejectedObstacle]) -> Vec<String> {
    let mut text = Vec::new();
    text.push(format!(
        "step {} t={:.1} s: at ({:.2}, {:.2}) heading {:.0} deg, {:.2} m from G",
        d.step,
        d.t,
        d.x,
        d.y,
        d.heading.to_degrees(),
        d.distance_to_goal_m
    ));
    match (d.critical, d.inputs) {
        (Some(id), Some(i)) => text.push(format!(
            "  critical obstacle {id}: gap {:.2} m, {:.1} deg from the goal line ({})",
            i.distance_m,
            i.angle_deg,
            situation_words(d).unwrap_or_default()
        )),
        _ => text.push("  no critical obstacle".into()),
    }
    let mut by_reason: BTreeMap<&str, Vec<u32>> = BTreeMap::new();
    for o in others {
        by_reason
            .entry(reason_name(o.reason))
            .or_default()
            .push(o.id);
    }
    if !by_reason.is_empty() {
        let parts: Vec<String> = by_reason
            .iter()
            .map(|(k, ids)| format!("{k} {ids:?}"))
            .collect();
        text.push(format!("  others: {}", parts.join("; ")));
    }
    for o in others.iter().filter(|o| {
        matches!(
            o.reason,
            RejectReason::NotNearest | RejectReason::MovingAway
        )
    }) {
        text.push(format!("    obstacle {}: {}", o.id, o.why));
    }
    text
}

/// What the planner did: the fired rules (or none), the forces, the velocity obstacles,
/// its outputs.
fn planner_lines(d: &DecisionMsg) -> Vec<String> {
    let mut text = Vec::new();
    if !d.fired_rules.is_empty() {
        text.push(format!("  fired: {}", rules_list(&d.fired_rules)));
    } else if d.no_rule_fired {
        text.push("  no rule fired: default deviation 0, maximum acceleration".into());
    }
    if let Some(p) = &d.potential {
        text.push(format!(
            "  forces: attractive {:.3}, repulsive {:.3}, total {:.3}",
            norm(p.attractive),
            norm(p.repulsive),
            norm(p.total)
        ));
    }
    if let Some(v) = &d.velocity_obstacle {
        text.push(format!(
            "  velocity obstacles of {:?} (within {:.1} m): {}",
            v.considered,
            v.range_m,
            vo_words(v)
        ));
    }
    text.push(format!(
        "  outputs ({}): deviation {:.2} deg, acceleration {:.4} m/s^2",
        d.source, d.outputs.deviation_deg, d.outputs.accel
    ));
    text
}

/// What was executed: the avoidance's correction, the step, its binding constraint.
fn action_lines(d: &DecisionMsg, binding: Option<&BindingConstraint>) -> Vec<String> {
    let mut text = Vec::new();
    let a = &d.avoidance;
    if a.no_free_direction {
        text.push(format!(
            "  avoidance: conflicts {:?}; no free direction among {} tried",
            a.conflicts,
            a.blocked.len()
        ));
    } else if a.correction_applied {
        text.push(format!(
            "  avoidance: conflicts {:?}, corrected {:+.0} deg -> deviation {:.2} deg",
            a.conflicts, a.correction_deg, d.final_deviation_deg
        ));
    }
    text.push(format!(
        "  executed: {}, deviation {:.2} deg, acceleration {:.4} m/s^2",
        kind_name_step(d.kind),
        unsigned_zero(d.final_deviation_deg),
        d.final_accel
    ));
    if let Some(b) = binding {
        text.push(format!(
            "  binding constraint{}: {} = {:.4} against {:.4} (margin {:.4}{})",
            if b.plan_rejected {
                " of the rejected plan"
            } else {
                ""
            },
            b.name,
            b.value,
            b.limit,
            b.margin,
            if b.ok { "" } else { ", violated" }
        ));
    }
    text
}

/// Why one step was stationary, in words.
pub(crate) fn stall_step_text(
    d: &DecisionMsg,
    m: &ModelParams,
    blockers: &[Blocker],
    field: &[f64],
    infeasible: &[f64],
    violated: &[String],
    allowed: usize,
) -> String {
    match d.kind {
        StepKind::StallInfeasible => format!(
            "step {}: the planned motion (deviation {:.1} deg, acceleration {:.4} m/s^2) violates {}; the robot stood still",
            d.step,
            d.outputs.deviation_deg,
            d.outputs.accel,
            if violated.is_empty() { "a constraint".to_string() } else { violated.join(", ") }
        ),
        _ => {
            let mut parts: Vec<String> = blockers
                .iter()
                .map(|b| {
                    format!(
                        "obstacle {} blocked {}",
                        b.obstacle,
                        correction_ranges(b.corrections_deg.clone(), m.avoidance_step_deg)
                    )
                })
                .collect();
            if !field.is_empty() {
                parts.push(format!(
                    "the field boundary blocked {}",
                    correction_ranges(field.to_vec(), m.avoidance_step_deg)
                ));
            }
            if !infeasible.is_empty() {
                parts.push(format!(
                    "{} infeasible (turn limits)",
                    correction_ranges(infeasible.to_vec(), m.avoidance_step_deg)
                ));
            }
            format!(
                "step {}: every direction within +-{:.0} deg of the planned deviation {:.1} deg was blocked ({} of {} tried): {}",
                d.step,
                m.largest_correction_deg(),
                d.outputs.deviation_deg,
                d.avoidance.blocked.len(),
                allowed,
                parts.join("; ")
            )
        }
    }
}

/// A run of stationary steps, in words.
pub(crate) fn stall_episode_text(first: u32, last: u32, infeasible: bool, ids: &[u32]) -> String {
    format!(
        "stall at {}: {}",
        step_range(first, last),
        if infeasible && ids.is_empty() {
            "the planned motion was infeasible".to_string()
        } else {
            format!("no free direction, blocked by obstacles {ids:?}")
        }
    )
}

/// A deadlock, in words: where, the progress made, the obstacle, the causes.
pub(crate) fn deadlock_text(
    first: u32,
    last: u32,
    progress_m: &[f64],
    obstacle: Option<u32>,
    causes: &[DeadlockCause],
) -> String {
    let parts: Vec<String> = causes.iter().map(cause_words).collect();
    format!(
        "deadlock at {} (progress toward G {} m){}: {}",
        step_range(first, last),
        progress_m
            .iter()
            .map(|p| format!("{p:.3}"))
            .collect::<Vec<_>>()
            .join(", "),
        obstacle
            .map(|o| format!(", held by obstacle {o}"))
            .unwrap_or_default(),
        if parts.is_empty() {
            "no single cause recorded".to_string()
        } else {
            parts.join("; ")
        }
    )
}

/// A collision, in words: who, from which side, and whether the avoidance saw it coming
/// (`seen`: checked, conflict predicted, was critical).
pub(crate) fn collision_text(
    c: &CollisionMsg,
    step: Option<u32>,
    d: Option<&DecisionMsg>,
    avoidance: &AvoidanceMode,
    seen: (bool, bool, bool),
    reason: Option<RejectReason>,
) -> String {
    let (checked, conflict_predicted, was_critical) = seen;
    let prediction = match d {
        None => "no decision preceded it (during the initial alignment)".to_string(),
        Some(d) if !checked => format!(
            "the avoidance did not check it (mode {}, critical obstacle {})",
            avoidance,
            d.critical
                .map_or("none".to_string(), |c| c.to_string())
        ),
        Some(d) if conflict_predicted && d.avoidance.no_free_direction => {
            "the avoidance predicted the conflict but found no free direction, so the robot stood still".to_string()
        }
        Some(d) if conflict_predicted => format!(
            "the avoidance predicted a conflict for the planned direction and corrected by {:+.0} deg, which was not enough",
            d.avoidance.correction_deg
        ),
        Some(d) => format!(
            "the avoidance checked it and predicted no conflict (smallest predicted clearance {}); the straight-line prediction missed it{}",
            d.avoidance
                .min_clearance_m
                .map(|m| format!("{m:.3} m"))
                .unwrap_or_else(|| "n/a".into()),
            if d.final_deviation_deg.abs() > 0.5 || d.avoidance.correction_applied { " (the robot turned, or the obstacle bounced)" } else { " (the obstacle changed course by bouncing)" }
        ),
    };
    format!(
        "collision with obstacle {} at t={:.1} s{}: contact {:.0} deg {} ({}), robot {}; {}{}; {}",
        c.obstacle,
        c.t,
        step.map(|s| format!(" in step {s}")).unwrap_or_default(),
        c.contact_angle_deg.abs(),
        crate::event_text::side(c.contact_angle_deg),
        crate::event_text::contact_direction(c),
        crate::event_text::robot_motion(c),
        if was_critical {
            "it was the critical obstacle".to_string()
        } else {
            "it was not the critical obstacle".to_string()
        },
        reason
            .map(|r| format!(" ({})", reason_name(r)))
            .unwrap_or_default(),
        prediction
    )
}

/// The first line of the outcome: how the run ended, with its figures.
pub(crate) fn outcome_line(
    s: &SummaryMsg,
    straight: f64,
    corrections: u32,
    dt_secs: f64,
) -> String {
    match s.outcome {
        Outcome::Reached => format!(
            "reached G in {:.3} s after {} steps: path {:.2} m against {:.2} m straight ({:+.1}%), {} avoidance corrections, {} stationary steps ({:.0} s standing)",
            s.travel_time_s,
            s.steps,
            s.path_length_m,
            straight,
            100.0 * (s.path_length_m / straight - 1.0),
            corrections,
            s.stalls,
            s.stalls as f64 * dt_secs
        ),
        Outcome::Collision => format!(
            "collision after {:.3} s in {} steps, {:.2} m from G",
            s.travel_time_s, s.steps, s.distance_to_goal_m
        ),
        Outcome::Timeout => format!(
            "timeout: G not reached in {} steps ({:.1} s), {:.2} m to go; {} stationary steps, {} deadlocks, {} corrections",
            s.steps, s.travel_time_s, s.distance_to_goal_m, s.stalls, s.deadlocks, corrections
        ),
    }
}

/// `x`, with values that print as -0.00 printed as 0.00.
pub(crate) fn unsigned_zero(x: f64) -> f64 {
    if x.abs() < 5e-3 {
        0.0
    } else {
        x
    }
}

pub(crate) fn reason_name(r: RejectReason) -> &'static str {
    match r {
        RejectReason::TooFar => "too far",
        RejectReason::OutsideCone => "outside the cone",
        RejectReason::MovingAway => "moving away",
        RejectReason::NotNearest => "not nearest",
    }
}

pub(crate) fn kind_name_step(k: StepKind) -> &'static str {
    match k {
        StepKind::Move => "move",
        StepKind::FinalApproach => "final approach",
        StepKind::StallNoFreeDirection => "stationary (no free direction)",
        StepKind::StallInfeasible => "stationary (infeasible plan)",
    }
}

pub(crate) fn cause_words(c: &DeadlockCause) -> String {
    match c {
        DeadlockCause::ForcesCancel {
            step,
            attractive,
            repulsive,
            total,
        } => format!(
            "at step {step} the potential forces cancelled (attractive {attractive:.3}, repulsive {repulsive:.3}, total {total:.3} = {:.0}% of the attraction)",
            100.0 * total / attractive
        ),
        DeadlockCause::RepulsionDominates {
            step,
            obstacle,
            attractive,
            repulsive,
            deviation_deg,
        } => format!(
            "at step {step} the repulsion of {} ({repulsive:.3}) outweighed the attraction to G ({attractive:.3}) and asked for a {deviation_deg:.0} deg deviation",
            obstacle.map(|o| format!("obstacle {o}")).unwrap_or_else(|| "the obstacle".into())
        ),
        DeadlockCause::NoFreeVelocity { steps, obstacles } => format!(
            "the velocity-obstacle planner found no free candidate in steps {steps:?} (velocity obstacles of {obstacles:?})"
        ),
        DeadlockCause::SameCritical { obstacle, steps } => format!(
            "obstacle {obstacle} was critical in successive steps {steps:?}"
        ),
        DeadlockCause::Stalls {
            steps,
            obstacles,
            violated,
        } => {
            let mut why = Vec::new();
            if !obstacles.is_empty() {
                why.push(format!("no free direction past obstacles {obstacles:?}"));
            }
            if !violated.is_empty() {
                why.push(format!("infeasible plans violating {}", violated.join(", ")));
            }
            format!(
                "the robot stood still in steps {steps:?} ({})",
                why.join("; ")
            )
        }
        DeadlockCause::TurnedAway {
            steps,
            deviations_deg,
        } => format!(
            "it moved far off the goal line in steps {steps:?} (deviations {})",
            deviations_deg
                .iter()
                .map(|d| format!("{d:.0}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        DeadlockCause::Creeping { steps, accel } => format!(
            "it crept at near-minimum acceleration in steps {steps:?} ({})",
            accel
                .iter()
                .map(|a| format!("{a:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
