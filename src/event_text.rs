//! The words navrec records about a run: the `detail` sentence of every event, rendered from
//! the event's data ([`EventData`]). The simulator emits data; this is the one place its
//! sentences are written (the analysis layer's explanations are in `analysis::words`).

use crate::frame::{CollisionMsg, EventData};

/// The recorded `detail` sentence of an event.
pub fn event_detail(e: &EventData) -> String {
    match e {
        EventData::NoRuleFired {
            distance_m,
            angle_deg,
        } => format!(
            "no rule fired for distance {distance_m:.3} m, angle {angle_deg:.1} deg; default: deviation 0, maximum acceleration"
        ),
        EventData::InfeasiblePlan {
            deviation_deg,
            accel_mps2,
            violation,
        } => {
            let v = violation
                .as_ref()
                .map(|c| format!("{} = {:.4} against limit {:.4}", c.name, c.value, c.limit))
                .unwrap_or_default();
            format!(
                "planned deviation {deviation_deg:.1} deg, acceleration {accel_mps2:.4} m/s^2 violates {v}; robot stopped for the step"
            )
        }
        EventData::StallInfeasible { constraint } => format!(
            "stationary: infeasible plan ({})",
            constraint.as_deref().unwrap_or("?")
        ),
        EventData::StallNoFreeDirection {
            max_correction_deg,
            deviation_deg,
            blocked_by,
            field,
        } if *max_correction_deg == 0.0 => format!(
            "stationary: the planned direction {deviation_deg:.1} deg is blocked and no correction is tried (avoidance none); blocked by obstacles {blocked_by:?}{}",
            if *field { " and the field boundary" } else { "" }
        ),
        EventData::StallNoFreeDirection {
            max_correction_deg,
            deviation_deg,
            blocked_by,
            field,
        } => format!(
            "stationary: no free direction within +-{max_correction_deg:.0} deg of the planned {deviation_deg:.1} deg; blocked by obstacles {blocked_by:?}{}",
            if *field { " and the field boundary" } else { "" }
        ),
        EventData::AvoidanceCorrection {
            correction_deg,
            from_deg,
            to_deg,
            conflicts,
        } => format!(
            "direction corrected by {correction_deg:+.0} deg (deviation {from_deg:.1} -> {to_deg:.1} deg) to clear obstacles {conflicts:?}"
        ),
        EventData::Contact { contact: c, ignored } => contact_detail(c, *ignored),
        EventData::GoalReached { t, steps } => {
            format!("goal reached at t = {t:.3} s after {steps} steps")
        }
        EventData::Deadlock {
            steps,
            first_step,
            last_step,
            progress_m,
            critical,
        } => format!(
            "{steps} consecutive steps ({first_step}-{last_step}) with less than {progress_m:.2} m progress toward G; critical obstacle by step: {}",
            critical_by_step(critical)
        ),
        EventData::Timeout {
            max_steps,
            remaining_m,
        } => format!("goal not reached in {max_steps} time steps; {remaining_m:.3} m to go"),
    }
}

/// A contact (a collision, or one the contact policy ignored) in words.
fn contact_detail(c: &CollisionMsg, ignored: bool) -> String {
    let what = if ignored {
        "contact ignored by the paper's contact policy"
    } else {
        "collision"
    };
    format!(
        "{what}: obstacle {} at t = {:.3} s, contact {:.0} deg {} of the heading ({}), robot {}{}",
        c.obstacle,
        c.t,
        c.contact_angle_deg.abs(),
        side(c.contact_angle_deg),
        contact_direction(c),
        robot_motion(c),
        if c.unforeseen_bounce {
            ", after a bounce the avoidance did not foresee"
        } else {
            ""
        }
    )
}

/// The critical obstacle of each step of a deadlock window: `3, 3, none`.
fn critical_by_step(critical: &[Option<u32>]) -> String {
    critical
        .iter()
        .map(|c| c.map_or("none".to_string(), |id| id.to_string()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `from behind` or `frontal`: how the obstacle met the robot.
pub fn contact_direction(c: &CollisionMsg) -> &'static str {
    if c.from_behind {
        "from behind"
    } else {
        "frontal"
    }
}

/// `moving` or `stationary`: the robot at the contact.
pub fn robot_motion(c: &CollisionMsg) -> &'static str {
    if c.robot_moving {
        "moving"
    } else {
        "stationary"
    }
}

/// `left` for a negative controller angle, `right` otherwise (docs/MODEL.md, Units, frames
/// and signs).
pub fn side(angle_deg: f64) -> &'static str {
    if angle_deg < 0.0 {
        "left"
    } else {
        "right"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::CollisionMsg;

    #[test]
    fn sentences_keep_their_recorded_form() {
        let c = CollisionMsg {
            obstacle: 3,
            t: 12.5,
            x: 1.0,
            y: 2.0,
            robot_moving: true,
            contact_angle_deg: -20.4,
            from_behind: false,
            unforeseen_bounce: false,
        };
        assert_eq!(
            event_detail(&EventData::Contact {
                contact: c,
                ignored: false
            }),
            "collision: obstacle 3 at t = 12.500 s, contact 20 deg left of the heading (frontal), robot moving"
        );
        assert_eq!(
            event_detail(&EventData::Deadlock {
                steps: 3,
                first_step: 4,
                last_step: 6,
                progress_m: 0.05,
                critical: vec![Some(1), None, Some(2)],
            }),
            "3 consecutive steps (4-6) with less than 0.05 m progress toward G; critical obstacle by step: 1, none, 2"
        );
        assert_eq!(
            event_detail(&EventData::StallNoFreeDirection {
                max_correction_deg: 90.0,
                deviation_deg: -12.26,
                blocked_by: vec![1, 4],
                field: true,
            }),
            "stationary: no free direction within +-90 deg of the planned -12.3 deg; blocked by obstacles [1, 4] and the field boundary"
        );
    }
}
