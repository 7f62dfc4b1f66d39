//! The Foxglove view of a run, built from its frames as they are recorded (the simulator
//! knows nothing of it): `/foxglove/tf` (`foxglove.FrameTransforms`, `world` -> `robot`) at
//! every decision point and phase boundary, `/foxglove/scene` (`foxglove.SceneUpdate`) and
//! `/foxglove/path` (`foxglove.PosesInFrame`, the path so far) at the start, at every
//! decision point and at the end, and `/foxglove/log` (`foxglove.Log`) for every event, with
//! the sentence of `/events`.
//!
//! The robot is drawn in its own frame, locked to it, so `/foxglove/tf` moves it; between
//! two recorded states, transforms are added every 10 deg of turning and every 2 s of
//! acceleration, so that Foxglove's interpolation between them follows the arcs and speeds.
//! What else the scene shows changes only at a decision, so a scene update comes with
//! each: the whole scene every time (after a seek Foxglove shows only the last message of a
//! topic), built from pieces serialized once (the field, S and G once a run). The obstacles
//! are drawn where the decision saw them, as `/world/obstacles` records them. The path so
//! far ends where the step's planned path begins: together they are the whole path.
//!
//! Each message's log time is that of the state it shows, as on navrec's own topics. A
//! step's scene update is written once the step's motion is known (its planned path ends
//! where the next recorded state starts), so it follows a few of the step's other messages
//! in the file; readers order by log time.

pub mod msg;
pub mod scene;
mod schemas;

pub use schemas::{minify, schema_data, FoxgloveSchema, SCHEMAS};

use serde::Serialize;

use self::msg::*;
use crate::frame::{DecisionMsg, EventKind, EventMsg, Frame, ObstacleRole, ObstaclesMsg};
use crate::frame::{ObstacleState, RobotStateMsg, RunConfig};
use crate::math::Vec2;
use crate::robot::{Phase, Segment};

/// The Foxglove topics.
pub mod topics {
    pub const SCENE: &str = "/foxglove/scene";
    pub const TF: &str = "/foxglove/tf";
    pub const PATH: &str = "/foxglove/path";
    pub const LOG: &str = "/foxglove/log";
    /// All of them, in channel order.
    pub const ALL: [&str; 4] = [SCENE, TF, PATH, LOG];
}

/// Whether `topic` is one of the Foxglove topics (which navrec's analyses never read).
pub fn is_foxglove_topic(topic: &str) -> bool {
    topic.starts_with("/foxglove/")
}

/// The level of an event in `/foxglove/log`: collisions and deadlocks are errors, stalls
/// warnings, the rest information.
pub fn log_level(kind: EventKind) -> LogLevel {
    match kind {
        EventKind::Collision | EventKind::Deadlock => LogLevel::Error,
        EventKind::Stall => LogLevel::Warning,
        _ => LogLevel::Info,
    }
}

/// Largest turn between two transforms or path poses, deg.
const SAMPLE_TURN_DEG: f64 = 10.0;
/// Longest time between two transforms while the speed changes, s.
const SAMPLE_ACCEL_SECS: f64 = 2.0;
/// Most samples of one segment (a hand-edited turn rate must not allocate without bound).
const MAX_SEGMENT_SAMPLES: usize = 64;

/// One Foxglove message to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    pub topic: &'static str,
    /// MCAP log time, ns (the simulated time of what it shows).
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// What a scene update shows besides the robot: the entities of one decision (or of the
/// start, before the first), serialized once.
#[derive(Debug, Default)]
struct Decided {
    /// The decision's step (none before the first decision).
    step: Option<u32>,
    t: f64,
    /// Comma-separated entities (obstacles, sensing circle, rejected direction).
    entities: Vec<u8>,
    rejected: bool,
}

/// The Foxglove messages of one run, fed its frames in recording order.
#[derive(Debug, Default)]
pub struct Foxglove {
    config: Option<Box<RunConfig>>,
    /// The field, S and G, comma-separated.
    fixed: Vec<u8>,
    /// The last `/world/obstacles` message (the decision after it reads it).
    obstacles: Option<ObstaclesMsg>,
    /// A decision whose first state has not been recorded yet.
    next: Option<Decided>,
    current: Decided,
    /// The recorded states of the current decision's step (its scene updates wait for the
    /// step's end).
    pending: Vec<RobotStateMsg>,
    last: Option<RobotStateMsg>,
    /// The path so far as comma-separated poses.
    path: Vec<u8>,
}

/// Appends `v` as JSON, after a comma if `buf` holds something.
fn push_json<T: Serialize>(buf: &mut Vec<u8>, v: &T) -> serde_json::Result<()> {
    if !buf.is_empty() {
        buf.push(b',');
    }
    serde_json::to_writer(buf, v)
}

fn time(t_secs: f64) -> Time {
    Time::from_ns(super::log_time_ns(t_secs))
}

/// Samples of a segment for the scene's path (turns) or for the transforms (turns and
/// changes of speed): how many pieces to cut it into.
fn pieces(s: &Segment, timed: bool) -> usize {
    let turn = (s.turn_rate_rps * s.duration).abs().to_degrees() / SAMPLE_TURN_DEG;
    let accel = if timed && s.accel_mps2 != 0.0 {
        s.duration / SAMPLE_ACCEL_SECS
    } else {
        0.0
    };
    let n = turn.max(accel).ceil();
    if n.is_finite() && n >= 1.0 {
        (n as usize).min(MAX_SEGMENT_SAMPLES)
    } else {
        1
    }
}

/// The segment from recorded state `s` to the next one at `next_t`, if the robot moves on it.
fn segment(s: &RobotStateMsg, next_t: f64) -> Option<Segment> {
    (s.phase != Phase::Stopped && next_t > s.t).then(|| s.segment(next_t - s.t))
}

impl Foxglove {
    pub fn new() -> Self {
        Self::default()
    }

    /// The messages that `frame` completes, appended to `out`.
    pub fn on_frame(&mut self, frame: &Frame, out: &mut Vec<Message>) -> serde_json::Result<()> {
        match frame {
            Frame::Config(c) => self.start(c)?,
            Frame::Obstacles(m) => self.obstacles = Some(m.clone()),
            Frame::Decision(d) => self.next = Some(self.decided(d)?),
            Frame::RobotState(s) => self.state(s, out)?,
            Frame::Event(e) => out.push(log(e)?),
            Frame::Summary(_) => self.flush(None, out)?,
            Frame::Constraints(_) => {}
        }
        Ok(())
    }

    /// The scene updates still waiting for the end of their step (a run cut short).
    pub fn finish(&mut self, out: &mut Vec<Message>) -> serde_json::Result<()> {
        self.flush(None, out)
    }

    fn start(&mut self, c: &RunConfig) -> serde_json::Result<()> {
        self.fixed.clear();
        for e in scene::static_entities(c) {
            push_json(&mut self.fixed, &e)?;
        }
        // Before the first decision: the obstacles where the scenario puts them at t = 0.
        let at_start: Vec<ObstacleState> = c
            .scenario
            .obstacles
            .iter()
            .map(|o| ObstacleState {
                id: o.id,
                x: o.x,
                y: o.y,
                vx: o.vx,
                vy: o.vy,
                radius: o.radius,
            })
            .collect();
        let mut entities = Vec::new();
        let role = |_| ObstacleRole::Other;
        for e in scene::obstacles(&at_start, role, c.robot.dt_secs, time(0.0)) {
            push_json(&mut entities, &e)?;
        }
        self.current = Decided {
            entities,
            ..Decided::default()
        };
        self.config = Some(Box::new(c.clone()));
        Ok(())
    }

    /// The entities of a decision.
    fn decided(&self, d: &DecisionMsg) -> serde_json::Result<Decided> {
        let t = time(d.t);
        let at = Vec2::new(d.x, d.y);
        let mut entities = Vec::new();
        let seen = self.obstacles.as_ref().filter(|m| m.step == d.step);
        let seen = seen.map_or(&[][..], |m| &m.obstacles[..]);
        let c = self.config.as_deref();
        let dt = c.map_or(0.0, |c| c.robot.dt_secs);
        for e in scene::obstacles(seen, |id| d.obstacle_role(id), dt, t) {
            push_json(&mut entities, &e)?;
        }
        if let Some(c) = c {
            let r_ext = c.model.extended_radius(&c.robot);
            push_json(&mut entities, &scene::sensing(at, r_ext, t))?;
        }
        let rejected = d.rejected_heading();
        if let Some(h) = rejected {
            let e = scene::rejected(at, h, d.avoidance.correction_deg, t);
            push_json(&mut entities, &e)?;
        }
        Ok(Decided {
            step: Some(d.step),
            t: d.t,
            entities,
            rejected: rejected.is_some(),
        })
    }

    /// A recorded state: its transforms and path now, its scene update once its step ends.
    fn state(&mut self, s: &RobotStateMsg, out: &mut Vec<Message>) -> serde_json::Result<()> {
        let first = self.last.is_none();
        self.motion(s, out)?;
        // A decision's step starts at the first state recorded after it (the simulator
        // records a step's states after its decision, the first at the decision's time).
        let starts_next = self.next.as_ref().is_some_and(|d| d.step == Some(s.step));
        if first || starts_next || s.phase == Phase::Stopped {
            out.push(self.path_message(s.t)?);
        }
        if starts_next {
            self.flush(Some(s), out)?;
            if let Some(next) = self.next.take() {
                self.current = next;
            }
        }
        self.pending.push(s.clone());
        if s.phase == Phase::Stopped {
            self.flush(None, out)?;
        }
        Ok(())
    }

    /// `/foxglove/tf` along the motion that ends at `s` and at `s`, and the path up to `s`.
    fn motion(&mut self, s: &RobotStateMsg, out: &mut Vec<Message>) -> serde_json::Result<()> {
        if let Some(seg) = self.last.as_ref().and_then(|p| segment(p, s.t)) {
            let n = pieces(&seg, true);
            let m = pieces(&seg, false);
            for k in 1..n {
                let tau = seg.duration * k as f64 / n as f64;
                let (p, heading, _) = seg.at(tau);
                out.push(transform(seg.t0 + tau, p, heading)?);
            }
            for k in 1..m {
                let (p, heading, _) = seg.at(seg.duration * k as f64 / m as f64);
                push_json(&mut self.path, &Pose::planar(p.x, p.y, 0.0, heading))?;
            }
        }
        let p = Vec2::new(s.x, s.y);
        out.push(transform(s.t, p, s.theta)?);
        push_json(&mut self.path, &Pose::planar(s.x, s.y, 0.0, s.theta))?;
        self.last = Some(s.clone());
        Ok(())
    }

    /// `/foxglove/path`: the path so far, at `t`.
    fn path_message(&self, t: f64) -> serde_json::Result<Message> {
        let mut data = Vec::with_capacity(self.path.len() + 64);
        data.extend_from_slice(br#"{"timestamp":"#);
        serde_json::to_writer(&mut data, &time(t))?;
        data.extend_from_slice(br#","frame_id":"world","poses":["#);
        data.extend_from_slice(&self.path);
        data.extend_from_slice(b"]}");
        Ok(Message {
            topic: topics::PATH,
            log_time: super::log_time_ns(t),
            data,
        })
    }

    /// The scene updates of the pending states, whose step's motion ends at `end` (or at
    /// the last of them).
    fn flush(
        &mut self,
        end: Option<&RobotStateMsg>,
        out: &mut Vec<Message>,
    ) -> serde_json::Result<()> {
        let Some(c) = self.config.as_deref() else {
            self.pending.clear();
            return Ok(());
        };
        let mut decided = self.current.entities.clone();
        if self.current.step.is_some() {
            let path = planned_path(&self.pending, end);
            push_json(&mut decided, &scene::plan(&path, time(self.current.t)))?;
        }
        let mut deletions = Vec::new();
        // The first state of a step is its decision point (of the run: its start); a
        // `stopped` state ends the run.
        let shown = self
            .pending
            .iter()
            .enumerate()
            .filter(|(i, s)| *i == 0 || s.phase == Phase::Stopped);
        for (_, s) in shown {
            deletions.clear();
            if !self.current.rejected {
                let d = SceneEntityDeletion {
                    timestamp: time(s.t),
                    deletion_type: 0,
                    id: scene::ids::REJECTED,
                };
                push_json(&mut deletions, &d)?;
            }
            let mut data = Vec::with_capacity(self.fixed.len() + decided.len() + 1024);
            data.extend_from_slice(br#"{"deletions":["#);
            data.extend_from_slice(&deletions);
            data.extend_from_slice(br#"],"entities":["#);
            data.extend_from_slice(&self.fixed);
            push_json(&mut data, &scene::robot(c, time(s.t)))?;
            if !decided.is_empty() {
                data.push(b',');
                data.extend_from_slice(&decided);
            }
            data.extend_from_slice(b"]}");
            out.push(Message {
                topic: topics::SCENE,
                log_time: super::log_time_ns(s.t),
                data,
            });
        }
        self.pending.clear();
        Ok(())
    }
}

/// The points of a step's motion through its recorded states, sampled along its turns,
/// ending at `end` (or at the last state).
fn planned_path(states: &[RobotStateMsg], end: Option<&RobotStateMsg>) -> Vec<Vec2> {
    let mut points = Vec::new();
    for (i, s) in states.iter().enumerate() {
        points.push(Vec2::new(s.x, s.y));
        let Some(next) = states.get(i + 1).or(end) else {
            continue;
        };
        if let Some(seg) = segment(s, next.t) {
            let n = pieces(&seg, false);
            points.extend((1..n).map(|k| seg.pos_at(seg.duration * k as f64 / n as f64)));
        }
    }
    if let Some(e) = end.filter(|e| states.last().is_none_or(|l| l.t < e.t)) {
        points.push(Vec2::new(e.x, e.y));
    }
    points
}

/// `/foxglove/tf`: the robot's frame at time `t`.
fn transform(t: f64, p: Vec2, heading_rad: f64) -> serde_json::Result<Message> {
    let tf = FrameTransforms {
        transforms: [FrameTransform {
            timestamp: time(t),
            parent_frame_id: scene::WORLD,
            child_frame_id: scene::ROBOT,
            translation: Vector3::at(p.x, p.y, 0.0),
            rotation: Quaternion::yaw(heading_rad),
        }],
    };
    Ok(Message {
        topic: topics::TF,
        log_time: super::log_time_ns(t),
        data: serde_json::to_vec(&tf)?,
    })
}

/// `/foxglove/log`: an event with its level and its `/events` sentence.
fn log(e: &EventMsg) -> serde_json::Result<Message> {
    let m = Log {
        timestamp: time(e.t),
        level: log_level(e.kind),
        message: &e.detail,
        name: e.kind.name(),
        file: "",
        line: 0,
    };
    Ok(Message {
        topic: topics::LOG,
        log_time: super::log_time_ns(e.t),
        data: serde_json::to_vec(&m)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A recorded state at `t` s at `(x, 0)` heading +x at 1 m/s, starting `phase` with
    /// `accel` m/s^2 and `turn_rate` rad/s.
    fn state(t: f64, x: f64, phase: Phase, accel: f64, turn_rate: f64) -> RobotStateMsg {
        RobotStateMsg {
            step: 0,
            t,
            x,
            y: 0.0,
            theta: 0.0,
            speed: 1.0,
            accel,
            turn_rate,
            phase,
        }
    }

    fn seg(duration: f64, accel: f64, turn_rate: f64) -> Segment {
        state(0.0, 0.0, Phase::Turn, accel, turn_rate).segment(duration)
    }

    #[test]
    fn a_segment_is_cut_every_10_deg_of_turning_and_every_2_s_of_changing_speed() {
        // 0.5 rad/s for 1 s: 28.6 deg, 3 pieces, on the path and for the transforms.
        assert_eq!(pieces(&seg(1.0, 0.0, 0.5), false), 3);
        assert_eq!(pieces(&seg(1.0, 0.0, -0.5), true), 3, "either way round");
        // Speeding up for 5 s: 3 transforms' pieces, one path piece (a straight line).
        assert_eq!(pieces(&seg(5.0, 0.1, 0.0), true), 3);
        assert_eq!(pieces(&seg(5.0, -0.1, 0.0), true), 3);
        assert_eq!(pieces(&seg(5.0, 0.1, 0.0), false), 1);
        // At constant speed, straight: one piece, however long.
        assert_eq!(pieces(&seg(9.0, 0.0, 0.0), true), 1);
        // Turning and speeding up: the finer of the two cuts (15 deg: 2; 5 s: 3).
        let both = seg(5.0, 0.1, 3f64.to_radians());
        assert_eq!((pieces(&both, true), pieces(&both, false)), (3, 2));
        let both = seg(2.0, 0.1, 25f64.to_radians());
        assert_eq!((pieces(&both, true), pieces(&both, false)), (5, 5));
        // At most 64, and one for what cannot be cut.
        assert_eq!(pieces(&seg(1.0, 0.0, 1e6), true), MAX_SEGMENT_SAMPLES);
        assert_eq!(pieces(&seg(1.0, 0.0, f64::NAN), true), 1);
        assert_eq!(pieces(&seg(0.0, 0.1, 0.5), true), 1);
    }

    #[test]
    fn the_robot_moves_from_a_state_until_the_next_one_unless_it_has_stopped() {
        let s = state(4.0, 1.0, Phase::Cruise, 0.0, 0.0);
        let g = segment(&s, 6.5).expect("moving");
        assert_eq!((g.t0, g.duration, g.p0.x), (4.0, 2.5, 1.0));
        assert!(segment(&s, 4.0).is_none(), "no time to move");
        assert!(segment(&s, 3.0).is_none(), "a next state before it");
        let stopped = state(4.0, 1.0, Phase::Stopped, 0.0, 0.0);
        assert!(segment(&stopped, 6.5).is_none());
    }

    #[test]
    fn a_steps_planned_path_runs_through_its_states_along_their_turns_to_its_end() {
        let straight = state(0.0, 0.0, Phase::Cruise, 0.0, 0.0);
        // 2 s at 1 m/s to x = 2, then a turn of 25 deg a second for 1 s (3 pieces).
        let turning = state(2.0, 2.0, Phase::Turn, 0.0, 25f64.to_radians());
        let mut end = state(3.0, 2.9, Phase::Cruise, 0.0, 0.0);
        end.y = 0.4;
        let states = [straight.clone(), turning.clone()];
        let path = planned_path(&states, Some(&end));
        let seg = turning.segment(1.0);
        let expected = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            seg.pos_at(1.0 / 3.0),
            seg.pos_at(2.0 / 3.0),
            Vec2::new(2.9, 0.4),
        ];
        assert_eq!(path, expected);
        // Without its end, the path stops at the last state.
        assert_eq!(
            planned_path(&states, None),
            [Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0)]
        );
        // An end at the last state's time is that state: not added twice.
        let mut at_last = turning.clone();
        at_last.x = 7.0;
        assert_eq!(
            planned_path(&states, Some(&at_last)),
            [Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0)]
        );
        // No recorded state: the end alone.
        assert_eq!(planned_path(&[], Some(&end)), [Vec2::new(2.9, 0.4)]);
    }

    #[test]
    fn the_transforms_and_the_path_so_far_follow_a_turn_between_two_states() {
        // 25 deg a second for 2 s from (2, 0) at 1 m/s: 50 deg, 5 pieces, then stopped.
        let turning = state(2.0, 2.0, Phase::Turn, 0.0, 25f64.to_radians());
        let seg = turning.segment(2.0);
        let (end, end_heading, _) = seg.at(2.0);
        let mut stopped = state(4.0, end.x, Phase::Stopped, 0.0, 0.0);
        (stopped.y, stopped.theta, stopped.speed) = (end.y, end_heading, 0.0);
        let mut fox = Foxglove::new();
        let mut out = Vec::new();
        for s in [&turning, &stopped] {
            fox.on_frame(&Frame::RobotState(s.clone()), &mut out)
                .expect("messages");
        }
        let along: Vec<(f64, Vec2, f64)> = (0..=5)
            .map(|k| {
                let tau = 2.0 * f64::from(k) / 5.0;
                let (p, heading, _) = seg.at(tau);
                (2.0 + tau, p, heading)
            })
            .collect();
        let json =
            |m: &Message| -> serde_json::Value { serde_json::from_slice(&m.data).expect("JSON") };
        // The path so far, when the robot stops: its start, 4 poses along the turn, its end.
        let path = out.iter().rfind(|m| m.topic == topics::PATH);
        let poses: Vec<Pose> = along
            .iter()
            .map(|(_, p, h)| Pose::planar(p.x, p.y, 0.0, *h))
            .collect();
        let expected = serde_json::to_value(&poses).expect("JSON");
        assert_eq!(json(path.expect("a path")).get("poses"), Some(&expected));
        // A transform at each: its time and where the robot is.
        let tf: Vec<(u64, serde_json::Value)> = out
            .iter()
            .filter(|m| m.topic == topics::TF)
            .map(|m| (m.log_time, json(m)["transforms"][0]["translation"].clone()))
            .collect();
        let expected: Vec<(u64, serde_json::Value)> = along
            .iter()
            .map(|(t, p, _)| {
                let at = serde_json::to_value(Vector3::at(p.x, p.y, 0.0)).expect("JSON");
                (crate::record::log_time_ns(*t), at)
            })
            .collect();
        assert_eq!(tf, expected);
    }

    /// The frames of the default run among 4 obstacles of scenario 1.
    fn run_frames() -> Vec<Frame> {
        let setup = crate::analysis::fixtures::setup(4, 1);
        let mut frames = Vec::new();
        crate::sim::run(&setup, None, &mut frames, crate::sim::RunMode::Recorded).expect("run");
        frames
    }

    /// The log times of the scene updates among `messages`.
    fn scene_times(messages: &[Message]) -> Vec<u64> {
        let scene = messages.iter().filter(|m| m.topic == topics::SCENE);
        scene.map(|m| m.log_time).collect()
    }

    #[test]
    fn a_run_cut_short_gets_the_scene_update_of_its_last_step_when_it_is_finished() {
        let frames = run_frames();
        // Cut after the first recorded state of the third decision's step (its decision
        // point), which is pending: its update waits for the step's end.
        let third = (0..frames.len())
            .filter(|&i| matches!(frames[i], Frame::Decision(_)))
            .nth(2)
            .expect("three decisions");
        let (cut, pending_t) = (third..frames.len())
            .find_map(|i| match &frames[i] {
                Frame::RobotState(s) => Some((i + 1, s.t)),
                _ => None,
            })
            .expect("a state after the third decision");
        let mut fox = Foxglove::new();
        let mut out = Vec::new();
        for f in &frames[..cut] {
            fox.on_frame(f, &mut out).expect("messages");
        }
        let before = scene_times(&out);
        assert!(!before.contains(&crate::record::log_time_ns(pending_t)));
        fox.finish(&mut out).expect("finish");
        let after = scene_times(&out);
        assert_eq!(after.len(), before.len() + 1, "one update more: {after:?}");
        assert_eq!(after.last(), Some(&crate::record::log_time_ns(pending_t)));
        // A whole run has nothing left to finish.
        let mut fox = Foxglove::new();
        let mut out = Vec::new();
        for f in &frames {
            fox.on_frame(f, &mut out).expect("messages");
        }
        let n = out.len();
        fox.finish(&mut out).expect("finish");
        assert_eq!(out.len(), n);
    }

    #[test]
    fn collisions_and_deadlocks_are_errors_stalls_warnings_and_the_rest_information() {
        use crate::frame::EventKind::*;
        assert_eq!(log_level(Collision), LogLevel::Error);
        assert_eq!(log_level(Deadlock), LogLevel::Error);
        assert_eq!(log_level(Stall), LogLevel::Warning);
        assert_eq!(log_level(IgnoredContact), LogLevel::Info);
        assert!(topics::ALL.iter().all(|t| is_foxglove_topic(t)));
        assert!(!is_foxglove_topic("/run/decision"));
        assert!(!is_foxglove_topic("/foxglove"));
    }
}
