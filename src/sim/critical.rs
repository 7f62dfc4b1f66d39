//! Critical-obstacle selection (paper section 2; docs/MODEL.md, Critical obstacle and
//! collision avoidance): candidates inside the extended circle, within the cone about the
//! main axis and closing in; the nearest one is critical.

use crate::frame::{CandidateMsg, RejectReason};
use crate::math::{bearing, controller_angle_deg, Vec2};
use crate::params::RunMode;
use crate::world::ObstacleSnapshot;

/// Result of the search: every obstacle with its verdict, and the critical one's index.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    pub candidates: Vec<CandidateMsg>,
    /// Index into the snapshot of the critical obstacle.
    pub critical: Option<usize>,
}

/// Parameters of the search.
#[derive(Debug, Clone, Copy)]
pub struct SearchParams {
    pub extended_radius_m: f64,
    pub cone_half_angle_deg: f64,
    pub robot_radius_m: f64,
}

/// Picks the critical obstacle for a robot at `pos` heading `heading_rad` with velocity `vel`.
/// In an unrecorded run the verdicts are not kept (`candidates` is empty)
/// and an obstacle too far away is rejected without its angle; the critical obstacle is the
/// same.
pub fn select(
    pos: Vec2,
    heading_rad: f64,
    vel: Vec2,
    obstacles: &[ObstacleSnapshot],
    p: &SearchParams,
    mode: RunMode,
) -> Selection {
    let trace = mode.is_recorded();
    let mut candidates = Vec::with_capacity(if trace { obstacles.len() } else { 0 });
    let mut best: Option<(usize, f64)> = None;
    for (i, o) in obstacles.iter().enumerate() {
        let rel = o.pos - pos;
        let gap = rel.norm() - o.radius - p.robot_radius_m;
        if !trace {
            // Unrecorded, only the critical obstacle counts: an obstacle that cannot be it
            // (too far, no nearer than the best so far, or, below, not closing in) is left
            // before its angle, the costly part (the same tests in a cheaper order).
            if gap >= p.extended_radius_m || !best.is_none_or(|(_, g)| gap < g) {
                continue;
            }
        }
        // (v_O - v_R) . (p_R - p_O) > 0: the obstacle closes in on the robot.
        let closing = if rel.norm() > 0.0 {
            (o.vel - vel).dot(&(-rel)) / rel.norm()
        } else {
            0.0
        };
        if !trace && closing <= 0.0 {
            continue;
        }
        let axis_angle = controller_angle_deg(heading_rad, bearing(rel));
        let reason = if gap >= p.extended_radius_m {
            Some(RejectReason::TooFar)
        } else if axis_angle.abs() > p.cone_half_angle_deg {
            Some(RejectReason::OutsideCone)
        } else if closing <= 0.0 {
            Some(RejectReason::MovingAway)
        } else {
            None
        };
        if reason.is_none() && best.is_none_or(|(_, g)| gap < g) {
            best = Some((i, gap));
        }
        if !trace {
            continue;
        }
        candidates.push(CandidateMsg {
            id: o.id,
            accepted: false,
            reason,
            gap_m: gap,
            axis_angle_deg: axis_angle,
            closing_mps: closing,
        });
    }
    for (i, c) in candidates.iter_mut().enumerate() {
        if c.reason.is_none() {
            if best.map(|b| b.0) == Some(i) {
                c.accepted = true;
            } else {
                c.reason = Some(RejectReason::NotNearest);
            }
        }
    }
    Selection {
        candidates,
        critical: best.map(|b| b.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(id: u32, x: f64, y: f64, vx: f64, vy: f64) -> ObstacleSnapshot {
        ObstacleSnapshot {
            id,
            pos: Vec2::new(x, y),
            vel: Vec2::new(vx, vy),
            radius: 0.3,
        }
    }

    const P: SearchParams = SearchParams {
        extended_radius_m: 3.2,
        cone_half_angle_deg: 60.0,
        robot_radius_m: 0.05,
    };

    #[test]
    fn outside_cone_moving_away_too_far_and_nearest() {
        let pos = Vec2::new(5.0, 5.0);
        let vel = Vec2::new(0.2, 0.0);
        let list = [
            obs(0, 5.0, 7.0, 0.0, -0.1), // 90 deg left: outside the cone
            obs(1, 7.0, 5.0, 0.3, 0.0),  // ahead but faster away than the robot
            obs(2, 9.5, 5.0, -0.1, 0.0), // ahead, closing, gap 4.15 m: too far
            obs(3, 7.0, 5.5, -0.1, 0.0), // ahead-left, closing
            obs(4, 6.5, 4.8, -0.1, 0.0), // ahead-right, closing, nearer
        ];
        let s = select(pos, 0.0, vel, &list, &P, RunMode::Recorded);
        let r: Vec<_> = s.candidates.iter().map(|c| c.reason).collect();
        assert_eq!(r[0], Some(RejectReason::OutsideCone));
        assert_eq!(r[1], Some(RejectReason::MovingAway));
        assert_eq!(r[2], Some(RejectReason::TooFar));
        assert_eq!(r[3], Some(RejectReason::NotNearest));
        assert_eq!(r[4], None);
        assert_eq!(s.critical, Some(4));
        let untraced = select(pos, 0.0, vel, &list, &P, RunMode::Unrecorded);
        assert_eq!(untraced.critical, Some(4));
        assert!(untraced.candidates.is_empty());
        assert!(s.candidates[4].accepted);
        assert!(s.candidates[3].axis_angle_deg < 0.0, "left is negative");
    }

    #[test]
    fn a_static_obstacle_ahead_of_a_moving_robot_is_closing() {
        let s = select(
            Vec2::new(0.0, 0.0),
            0.0,
            Vec2::new(0.2, 0.0),
            &[obs(0, 2.0, 0.0, 0.0, 0.0)],
            &P,
            RunMode::Recorded,
        );
        assert_eq!(s.critical, Some(0));
    }

    #[test]
    fn no_obstacles_no_critical() {
        assert_eq!(
            select(
                Vec2::zeros(),
                0.0,
                Vec2::zeros(),
                &[],
                &P,
                RunMode::Recorded
            )
            .critical,
            None
        );
    }
}
