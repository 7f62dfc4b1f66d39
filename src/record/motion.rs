//! The robot's motion between recorded states, rebuilt exactly from the recorded phase
//! boundaries (straight with constant acceleration, arc at constant speed, rotation in place)
//! and sampled densely enough that arcs look like arcs.
//! It sits below replay and the report, which both sample recorded paths.

use crate::frame::RobotStateMsg;
use crate::math::Vec2;
use crate::robot::{Phase, Segment};

/// Longest time between two samples on any segment, s (default for [`sample_path`]).
pub const MAX_SAMPLE_SECS: f64 = 1.0;
/// Largest heading change between two samples on an arc or a rotation, deg.
pub const MAX_SAMPLE_TURN_DEG: f64 = 2.0;
/// Most samples of one segment (a recorded run needs a few hundred at most; a hand-edited
/// huge `turn_rate` or `t` must not allocate without bound).
pub const MAX_SEGMENT_SAMPLES: usize = 10_000;
/// Most samples of a whole path: above it every segment gets proportionally fewer.
pub const MAX_PATH_SAMPLES: usize = 1_000_000;

/// One sampled pose of the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Simulated time, s.
    pub t: f64,
    pub pos: Vec2,
    pub heading_rad: f64,
    pub speed_mps: f64,
}

/// The exact motion segments between successive recorded states, cut at `t_end` (the end
/// of the run: a collision ends it inside the last executed step).
pub fn segments(states: &[RobotStateMsg], t_end: f64) -> Vec<Segment> {
    states
        .windows(2)
        .filter_map(|w| {
            let (s, next) = (&w[0], &w[1]);
            let duration = next.t.min(t_end) - s.t;
            (duration > 0.0 && s.phase != Phase::Stopped).then(|| s.segment(duration))
        })
        .collect()
}

/// Samples every segment at most `max_dt` apart in time and at most
/// [`MAX_SAMPLE_TURN_DEG`] apart in heading, plus the end of the last segment. Samples are
/// in time order; a segment's first sample is its recorded start state.
pub fn sample_path(segments: &[Segment], max_dt: f64) -> Vec<PoseSample> {
    let counts: Vec<usize> = segments
        .iter()
        .map(|s| {
            let mut dt = max_dt.max(1e-3);
            if s.turn_rate_rps != 0.0 {
                dt = dt.min(MAX_SAMPLE_TURN_DEG.to_radians() / s.turn_rate_rps.abs());
            }
            // NaN and infinity end up as 1 and MAX_SEGMENT_SAMPLES.
            ((s.duration / dt).ceil().max(1.0) as usize).min(MAX_SEGMENT_SAMPLES)
        })
        .collect();
    let total = counts.iter().fold(0usize, |a, &n| a.saturating_add(n));
    let scale = |n: usize| {
        if total <= MAX_PATH_SAMPLES {
            n
        } else {
            (n as f64 * MAX_PATH_SAMPLES as f64 / total as f64).max(1.0) as usize
        }
    };
    let mut out = Vec::with_capacity(total.min(MAX_PATH_SAMPLES) + 1);
    for (s, &n) in segments.iter().zip(&counts) {
        let n = scale(n);
        for k in 0..n {
            let tau = s.duration * k as f64 / n as f64;
            out.push(sample(s, tau));
        }
    }
    if let Some(last) = segments.last() {
        out.push(sample(last, last.duration));
    }
    out
}

fn sample(s: &Segment, tau: f64) -> PoseSample {
    let (pos, heading_rad, speed_mps) = s.at(tau);
    PoseSample {
        t: s.t0 + tau,
        pos,
        heading_rad,
        speed_mps,
    }
}

/// Pose at time `t` on the sampled motion: exact on the segment that contains `t`.
pub fn pose_at(segments: &[Segment], t: f64) -> Option<PoseSample> {
    let s = segments
        .iter()
        .rev()
        .find(|s| s.t0 <= t + 1e-9)
        .or(segments.first())?;
    Some(sample(s, (t - s.t0).clamp(0.0, s.duration)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A recorded state: time, pose `[x, y, theta]`, motion `[speed, accel, turn_rate]`.
    fn state(t: f64, pose: [f64; 3], motion: [f64; 3], phase: Phase) -> RobotStateMsg {
        RobotStateMsg {
            step: 0,
            t,
            x: pose[0],
            y: pose[1],
            theta: pose[2],
            speed: motion[0],
            accel: motion[1],
            turn_rate: motion[2],
            phase,
        }
    }

    #[test]
    fn arc_samples_lie_on_the_circle() {
        // Quarter circle of radius 2 at 0.5 m/s, turning left from heading 0.
        let v = 0.5;
        let w = v / 2.0;
        let dur = std::f64::consts::FRAC_PI_2 / w;
        let st = [
            state(0.0, [0.0, 0.0, 0.0], [v, 0.0, w], Phase::Turn),
            state(
                dur,
                [2.0, 2.0, std::f64::consts::FRAC_PI_2],
                [v, 0.0, 0.0],
                Phase::Stopped,
            ),
        ];
        let segs = segments(&st, dur);
        let p = sample_path(&segs, MAX_SAMPLE_SECS);
        assert!(p.len() >= 45, "{} samples for a 90 deg arc", p.len());
        for s in &p {
            let r = (s.pos - Vec2::new(0.0, 2.0)).norm();
            assert!((r - 2.0).abs() < 1e-9, "off the circle: {r}");
        }
        let end = p.last().map(|s| s.pos).unwrap_or_default();
        assert!((end - Vec2::new(2.0, 2.0)).norm() < 1e-9, "{end:?}");
    }

    #[test]
    fn huge_turn_rates_and_times_are_sampled_boundedly() {
        let st = [
            state(0.0, [0.0, 0.0, 0.0], [0.5, 0.0, 1e300], Phase::Turn),
            state(1e300, [1.0, 1.0, 0.0], [0.5, 0.0, f64::NAN], Phase::Turn),
            state(
                f64::INFINITY,
                [1.0, 1.0, 0.0],
                [0.5, 0.0, 0.0],
                Phase::Stopped,
            ),
        ];
        let segs = segments(&st, f64::INFINITY);
        let p = sample_path(&segs, MAX_SAMPLE_SECS);
        assert!(
            p.len() <= 2 * MAX_SEGMENT_SAMPLES + 1,
            "{} samples",
            p.len()
        );
        let many = vec![segs[0]; 1000];
        assert!(sample_path(&many, MAX_SAMPLE_SECS).len() <= MAX_PATH_SAMPLES + 1001);
    }

    #[test]
    fn collision_cuts_the_motion() {
        let st = [
            state(0.0, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], Phase::Cruise),
            state(10.0, [10.0, 0.0, 0.0], [1.0, 0.0, 0.0], Phase::Cruise),
            state(4.0, [4.0, 0.0, 0.0], [1.0, 0.0, 0.0], Phase::Stopped),
        ];
        let segs = segments(&st, 4.0);
        assert_eq!(segs.len(), 1);
        let p = sample_path(&segs, MAX_SAMPLE_SECS);
        assert!((p.last().map(|s| s.t).unwrap_or(0.0) - 4.0).abs() < 1e-12);
        let at = pose_at(&segs, 2.5).map(|s| s.pos.x).unwrap_or(-1.0);
        assert!((at - 2.5).abs() < 1e-12);
    }
}
