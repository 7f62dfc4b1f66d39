//! The 2D scene of one recording under its root: field, start, goal, the robot with its
//! heading and path so far, obstacles with ids and velocities, the critical obstacle, the
//! extended circle and the search cone, the planned and corrected directions, event markers.

use rerun::{
    Arrows2D, Clear, Ellipses2D, LineStrips2D, Points2D, Radius, RecordingStream, Transform3D,
};

use super::path::{pose_at, PoseSample};
use super::{at_sim_time, at_step, Palette, ReplayError, Run};
use crate::frame::{DecisionMsg, EventKind, EventMsg, ObstaclesMsg, RejectReason};
use crate::math::{apply_deviation, unit, Vec2};

/// Length of the heading arrow, m.
const HEADING_ARROW_M: f64 = 0.8;
/// Length of the goal, planned and corrected direction arrows, m.
const DIRECTION_ARROW_M: f64 = 1.6;
/// Points on the arc of the search cone.
const CONE_ARC_POINTS: usize = 32;

const GREY: u32 = 0x8C8C8CFF;
const FIELD: u32 = 0xB4B4B4FF;
const START: u32 = 0x2CA02CFF;
const GOAL: u32 = 0xFFC800FF;
const OBSTACLE: u32 = 0x9E9E9EFF;
const CANDIDATE: u32 = 0xFF9F1CFF;
const CRITICAL: u32 = 0xE0201BFF;
const SEARCH: u32 = 0x6FA8DC80;
const PLANNED: u32 = 0x3C78D8FF;
const CORRECTED: u32 = 0x00B050FF;

fn p32(p: Vec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

fn ui(points: f32) -> Radius {
    Radius::new_ui_points(points)
}

/// Entities that never change: the y-up flip of the scene, field boundary, start, goal.
pub fn log_static(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    // Rerun's 2D views draw y downwards and ignore view coordinates (rerun-io/rerun#1387);
    // this transform shows the field with y up (counter-clockwise = left, as in the
    // controller) while every logged position stays in world coordinates.
    rec.log_static(run.ent("scene"), &Transform3D::from_scale([1.0, -1.0, 1.0]))?;
    let m = &run.rec.config.model;
    let f = m.field_m as f32;
    let g = m.field_margin_m as f32;
    let square = |a: f32, b: f32| vec![[a, a], [b, a], [b, b], [a, b], [a, a]];
    rec.log_static(
        run.ent("scene/field"),
        &LineStrips2D::new([square(0.0, f), square(g, f - g)])
            .with_colors([FIELD, GREY])
            .with_radii([ui(1.5), ui(0.5)])
            .with_draw_order(0.0),
    )?;
    for (name, at, label, color) in [("start", m.start, "S", START), ("goal", m.goal, "G", GOAL)] {
        rec.log_static(
            run.ent(&format!("scene/{name}")),
            &Points2D::new([[at[0] as f32, at[1] as f32]])
                .with_radii([ui(6.0)])
                .with_colors([color])
                .with_labels([label])
                .with_draw_order(1.0),
        )?;
    }
    Ok(4)
}

/// Obstacles at one decision point: circles with id labels (critical red, other candidates
/// orange), velocity arrows (displacement over one time step dT) and the critical highlight.
pub fn log_obstacles(
    rec: &RecordingStream,
    run: &Run,
    msg: &ObstaclesMsg,
    decision: Option<&DecisionMsg>,
) -> Result<usize, ReplayError> {
    at_step(rec, msg.step, msg.t);
    let dt = run.rec.config.robot.dt_secs;
    let critical = decision.and_then(|d| d.critical);
    let candidate = |id: u32| {
        decision.is_some_and(|d| {
            d.candidates
                .iter()
                .any(|c| c.id == id && c.reason == Some(RejectReason::NotNearest))
        })
    };
    let color = |id: u32| {
        if Some(id) == critical {
            CRITICAL
        } else if candidate(id) {
            CANDIDATE
        } else {
            OBSTACLE
        }
    };
    let obs = &msg.obstacles;
    rec.log(
        run.ent("scene/obstacles"),
        &Ellipses2D::from_centers_and_half_sizes(
            obs.iter().map(|o| [o.x as f32, o.y as f32]),
            obs.iter().map(|o| [o.radius as f32, o.radius as f32]),
        )
        .with_colors(obs.iter().map(|o| color(o.id)))
        .with_line_radii([ui(1.0)])
        .with_draw_order(10.0),
    )?;
    // Ids as labelled centre points: labels of ellipses ignore the y-up transform.
    rec.log(
        run.ent("scene/obstacles/ids"),
        &Points2D::new(obs.iter().map(|o| [o.x as f32, o.y as f32]))
            .with_labels(obs.iter().map(|o| {
                if Some(o.id) == critical {
                    format!("#{} critical", o.id)
                } else {
                    format!("#{}", o.id)
                }
            }))
            .with_colors(obs.iter().map(|o| color(o.id)))
            .with_radii([ui(1.5)])
            .with_draw_order(13.0),
    )?;
    rec.log(
        run.ent("scene/obstacles/velocity"),
        &Arrows2D::from_vectors(obs.iter().map(|o| [(o.vx * dt) as f32, (o.vy * dt) as f32]))
            .with_origins(obs.iter().map(|o| [o.x as f32, o.y as f32]))
            .with_colors(obs.iter().map(|o| color(o.id)))
            .with_radii([ui(0.75)])
            .with_draw_order(11.0),
    )?;
    match critical.and_then(|id| obs.iter().find(|o| o.id == id)) {
        Some(o) => rec.log(
            run.ent("scene/critical"),
            &Ellipses2D::from_centers_and_half_sizes(
                [[o.x as f32, o.y as f32]],
                [[o.radius as f32, o.radius as f32]],
            )
            .with_colors([CRITICAL])
            .with_line_radii([ui(3.0)])
            .with_draw_order(12.0),
        )?,
        None => rec.log(run.ent("scene/critical"), &Clear::flat())?,
    }
    Ok(4)
}

/// The search and the decision at one decision point: extended circle, the cone about the
/// heading, goal, planned and corrected direction arrows.
pub fn log_decision(
    rec: &RecordingStream,
    run: &Run,
    d: &DecisionMsg,
) -> Result<usize, ReplayError> {
    at_step(rec, d.step, d.t);
    let c = &run.rec.config;
    let r_ext = c.model.extended_radius(&c.robot);
    let half = c.model.cone_half_angle_deg.to_radians();
    let pos = Vec2::new(d.x, d.y);
    rec.log(
        run.ent("scene/search/extended"),
        &Ellipses2D::from_centers_and_half_sizes([p32(pos)], [[r_ext as f32, r_ext as f32]])
            .with_colors([SEARCH])
            .with_line_radii([ui(1.0)])
            .with_draw_order(5.0),
    )?;
    // Cone: apex at the robot, +-half about the heading (negative = left = counter-clockwise).
    let mut wedge = vec![p32(pos)];
    for k in 0..=CONE_ARC_POINTS {
        let a = d.heading - half + 2.0 * half * k as f64 / CONE_ARC_POINTS as f64;
        wedge.push(p32(pos + unit(a) * r_ext));
    }
    wedge.push(p32(pos));
    rec.log(
        run.ent("scene/search/cone"),
        &LineStrips2D::new([wedge])
            .with_colors([SEARCH])
            .with_radii([ui(1.0)])
            .with_labels([format!("+-{:.0} deg", c.model.cone_half_angle_deg)])
            .with_draw_order(5.0),
    )?;
    let planned = apply_deviation(d.goal_bearing, d.outputs.deviation_deg);
    let arrow = |a: f64| p32(unit(a) * DIRECTION_ARROW_M);
    let corrected = d.avoidance.correction_applied;
    rec.log(
        run.ent("scene/decision/goal"),
        &Arrows2D::from_vectors([arrow(d.goal_bearing)])
            .with_origins([p32(pos)])
            .with_colors([GREY])
            .with_radii([ui(0.75)])
            .with_draw_order(20.0),
    )?;
    rec.log(
        run.ent("scene/decision/planned"),
        &Arrows2D::from_vectors([arrow(planned)])
            .with_origins([p32(pos)])
            .with_colors([PLANNED])
            .with_radii([ui(1.5)])
            .with_labels([format!("planned {:+.1} deg", d.outputs.deviation_deg)])
            .with_draw_order(21.0),
    )?;
    rec.log(
        run.ent("scene/decision/corrected"),
        &Arrows2D::from_vectors([arrow(d.final_heading)])
            .with_origins([p32(pos)])
            .with_colors([CORRECTED])
            .with_radii([ui(if corrected { 2.0 } else { 1.0 })])
            .with_labels([if corrected {
                format!(
                    "corrected {:+.0} -> {:+.1} deg",
                    d.avoidance.correction_deg, d.final_deviation_deg
                )
            } else {
                String::new()
            }])
            .with_draw_order(22.0),
    )?;
    Ok(5)
}

/// The robot's circle, heading arrow and path so far at `pose`; `path` holds the samples
/// up to (not including) the pose.
pub fn log_robot(
    rec: &RecordingStream,
    run: &Run,
    pose: &PoseSample,
    path: &[PoseSample],
) -> Result<usize, ReplayError> {
    let radius = run.rec.config.robot.radius_m as f32;
    let color = Palette::robot(run.index);
    // A labelled marker (the 0.05 m robot is a dot on a 20 m field) and its true circle.
    rec.log(
        run.ent("scene/robot"),
        &Points2D::new([p32(pose.pos)])
            .with_colors([color])
            .with_radii([ui(4.0)])
            .with_labels([run.label.clone()])
            .with_draw_order(30.0),
    )?;
    rec.log(
        run.ent("scene/robot/body"),
        &Ellipses2D::from_centers_and_half_sizes([p32(pose.pos)], [[radius, radius]])
            .with_colors([color])
            .with_line_radii([ui(1.0)])
            .with_draw_order(30.5),
    )?;
    rec.log(
        run.ent("scene/robot/heading"),
        &Arrows2D::from_vectors([p32(unit(pose.heading_rad) * HEADING_ARROW_M)])
            .with_origins([p32(pose.pos)])
            .with_colors([color])
            .with_radii([ui(1.5)])
            .with_draw_order(31.0),
    )?;
    let mut strip: Vec<[f32; 2]> = path.iter().map(|s| p32(s.pos)).collect();
    strip.push(p32(pose.pos));
    rec.log(
        run.ent("scene/robot/path"),
        &LineStrips2D::new([strip])
            .with_colors([color])
            .with_radii([ui(1.25)])
            .with_draw_order(25.0),
    )?;
    Ok(4)
}

/// The robot on both timelines at every decision point and at the end of the run (step =
/// last step + 1), and on `sim_time` alone at every sample of its exact motion in between.
pub fn log_motion(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let mut rows = 0;
    let samples = &run.samples;
    // Decision points, each with the index of the first sample at or after it.
    let mut marks: Vec<(u32, f64, PoseSample)> = run
        .rec
        .decisions
        .iter()
        .map(|d| {
            let pose = PoseSample {
                t: d.t,
                pos: Vec2::new(d.x, d.y),
                heading_rad: d.heading,
                speed_mps: pose_at(&run.segments, d.t).map_or(0.0, |p| p.speed_mps),
            };
            (d.step, d.t, pose)
        })
        .collect();
    let s = &run.rec.summary;
    let end_step = run.rec.decisions.last().map_or(0, |d| d.step + 1);
    let end_pose = samples.last().copied().unwrap_or(PoseSample {
        t: s.travel_time_s,
        pos: Vec2::new(s.final_x, s.final_y),
        heading_rad: 0.0,
        speed_mps: 0.0,
    });
    marks.push((end_step, s.travel_time_s, end_pose));
    let before = |t: f64| samples.partition_point(|p| p.t < t - 1e-9);
    for (step, t, pose) in &marks {
        at_step(rec, *step, *t);
        rows += log_robot(rec, run, pose, &samples[..before(*t)])?;
        rows += super::plots::log_speed(rec, run, pose.speed_mps)?;
    }
    for (i, p) in samples.iter().enumerate() {
        if marks.iter().any(|m| (m.1 - p.t).abs() < 1e-9) {
            continue;
        }
        at_sim_time(rec, p.t);
        rows += log_robot(rec, run, p, &samples[..i])?;
        rows += super::plots::log_speed(rec, run, p.speed_mps)?;
    }
    Ok(rows)
}

/// Markers of every event so far, logged at each event (the scene keeps them).
pub fn log_event_markers(
    rec: &RecordingStream,
    run: &Run,
    events: &[EventMsg],
) -> Result<usize, ReplayError> {
    let mut rows = 0;
    for (i, e) in events.iter().enumerate() {
        at_step(rec, e.step, e.t);
        let so_far = &events[..=i];
        rec.log(
            run.ent("scene/events"),
            &Points2D::new(so_far.iter().map(|e| [e.x as f32, e.y as f32]))
                .with_colors(so_far.iter().map(|e| event_color(e.kind)))
                .with_radii(so_far.iter().map(|e| ui(event_radius(e.kind))))
                .with_labels(so_far.iter().map(event_label))
                .with_draw_order(40.0),
        )?;
        rows += 1;
    }
    Ok(rows)
}

fn event_color(kind: EventKind) -> u32 {
    match super::plots::event_level(kind) {
        rerun::TextLogLevel::ERROR => 0xE0201BFF,
        rerun::TextLogLevel::WARN => 0xFF9F1CFF,
        _ => 0x3C78D8FF,
    }
}

fn event_radius(kind: EventKind) -> f32 {
    match kind {
        EventKind::AvoidanceCorrection => 3.0,
        _ => 5.0,
    }
}

fn event_label(e: &EventMsg) -> String {
    match e.kind {
        // Frequent, or always next to a stall: the text log has the details.
        EventKind::AvoidanceCorrection | EventKind::InfeasiblePlan | EventKind::NoRuleFired => {
            String::new()
        }
        k => super::plots::event_name(k).to_string(),
    }
}
