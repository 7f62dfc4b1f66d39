//! The 2D scene. Once per scenario, under `<scenario>/world`: field, start, goal and the
//! obstacles with ids and velocities (runs of one scenario share them). Per run, under
//! `<run>/scene`: the robot and its path so far (left at its final pose, marked ended, when
//! the run is over), its heading with the goal, planned and corrected directions, the
//! extended circle with the critical obstacle and the other candidates, the search cone,
//! event markers (labelled only at their step).
//!
//! Every entity is sent as columns with its style in the same chunk (one value a row), and
//! what is drawn together shares an entity (a batch with per-instance colors): the cost of
//! an .rrd is mostly per chunk.

use std::collections::BTreeMap;

use rerun::components::{Color, DrawOrder, Radius, Text};
use rerun::{Arrows2D, Ellipses2D, LineStrips2D, Points2D, RecordingStream, Transform3D};

use super::columns::{both, send, Times};
use super::path::{pose_at, PoseSample};
use super::{Palette, ReplayError, Run};
use crate::frame::{DecisionMsg, EventKind, EventMsg, ObstaclesMsg, RejectReason};
use crate::math::{apply_deviation, unit, Vec2};
use crate::record::Recording;

/// Length of the heading arrow, m.
const HEADING_ARROW_M: f64 = 0.8;
/// Length of the goal, planned and corrected direction arrows, m.
const DIRECTION_ARROW_M: f64 = 1.6;
/// How far below the final pose the `(ended: ...)` label sits, m.
const END_LABEL_OFFSET_M: f64 = 0.9;
/// Points on the arc of the search cone.
const CONE_ARC_POINTS: usize = 32;

const GREY: u32 = 0x8C8C8CFF;
const FIELD: u32 = 0xB4B4B4FF;
const START: u32 = 0x2CA02CFF;
const GOAL: u32 = 0xFFC800FF;
const OBSTACLE: u32 = 0x9E9E9EFF;
const CANDIDATE: u32 = 0xFF9F1CFF;
const SEARCH: u32 = 0x6FA8DC80;
const PLANNED: u32 = 0x3C78D8FF;
const CORRECTED: u32 = 0x00B050FF;
const VO_FREE: u32 = 0x00B05099;
const VO_BLOCKED: u32 = 0xE0303099;

fn p32(p: Vec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

fn ui(points: f32) -> Radius {
    Radius::new_ui_points(points)
}

/// Rerun's 2D views draw y downwards and ignore view coordinates (rerun-io/rerun#1387): a
/// static flip on `entity` shows its subtree with y up (counter-clockwise = left, as in the
/// controller) while every logged position stays in world coordinates.
pub fn log_flip(rec: &RecordingStream, entity: &str) -> Result<usize, ReplayError> {
    rec.log_static(entity, &Transform3D::from_scale([1.0, -1.0, 1.0]))?;
    Ok(1)
}

/// `n` copies of `x` (one style value a row).
fn each<T: Clone>(x: T, n: usize) -> std::iter::RepeatN<T> {
    std::iter::repeat_n(x, n)
}

/// The world of one scenario under `<scenario>/world` (flipped y-up with everything under
/// the scenario), from every run of it: field, start, goal (static) and the obstacles at
/// each decision point any run recorded.
pub fn log_world(
    rec: &RecordingStream,
    scenario: &str,
    runs: &[&Recording],
) -> Result<usize, ReplayError> {
    let Some(first) = runs.first() else {
        return Ok(0);
    };
    let world = format!("{scenario}/world");
    let mut rows = log_flip(rec, scenario)?;
    let m = &first.config.model;
    let f = m.field_m as f32;
    let g = m.field_margin_m as f32;
    let square = |a: f32, b: f32| vec![[a, a], [b, a], [b, b], [a, b], [a, a]];
    rec.log_static(
        format!("{world}/field"),
        &LineStrips2D::new([square(0.0, f), square(g, f - g)])
            .with_colors([FIELD, GREY])
            .with_radii([ui(1.5), ui(0.5)])
            .with_draw_order(0.0),
    )?;
    for (name, at, label, color) in [("start", m.start, "S", START), ("goal", m.goal, "G", GOAL)] {
        rec.log_static(
            format!("{world}/{name}"),
            &Points2D::new([[at[0] as f32, at[1] as f32]])
                .with_radii([ui(6.0)])
                .with_colors([color])
                .with_labels([label])
                .with_draw_order(1.0),
        )?;
    }
    rows += 3;
    // One obstacle set per decision step: the runs of a scenario record the same obstacles
    // at the same steps; the longest run holds the most.
    let mut at: BTreeMap<u32, &ObstaclesMsg> = BTreeMap::new();
    for r in runs {
        for o in &r.obstacles {
            at.entry(o.step).or_insert(o);
        }
    }
    rows += log_obstacles(
        rec,
        &world,
        at.values().copied(),
        first.config.robot.dt_secs,
    )?;
    Ok(rows)
}

/// Obstacles at each decision point: circles, id labels and velocity arrows (displacement
/// over one time step dT).
fn log_obstacles<'a>(
    rec: &RecordingStream,
    world: &str,
    msgs: impl Iterator<Item = &'a ObstaclesMsg>,
    dt: f64,
) -> Result<usize, ReplayError> {
    let mut times = Times::stepped();
    let (mut lengths, mut centers, mut sizes, mut labels, mut vectors) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for m in msgs {
        times.push(m.step, m.t);
        lengths.push(m.obstacles.len());
        for o in &m.obstacles {
            centers.push([o.x as f32, o.y as f32]);
            sizes.push([o.radius as f32, o.radius as f32]);
            labels.push(format!("#{}", o.id));
            vectors.push([(o.vx * dt) as f32, (o.vy * dt) as f32]);
        }
    }
    let n = times.len();
    let l = || lengths.iter().copied();
    let mut rows = send(
        rec,
        &format!("{world}/obstacles"),
        &times,
        both(
            Ellipses2D::update_fields()
                .with_centers(centers.clone())
                .with_half_sizes(sizes)
                .columns(l()),
            Ellipses2D::update_fields()
                .with_colors(each(OBSTACLE, n))
                .with_line_radii(each(ui(1.0), n))
                .with_many_draw_order(each(10.0, n))
                .columns_of_unit_batches(),
        ),
    )?;
    // Ids as labelled centre points: labels of ellipses ignore the y-up transform.
    rows += send(
        rec,
        &format!("{world}/obstacles/ids"),
        &times,
        both(
            Points2D::update_fields()
                .with_positions(centers.clone())
                .with_labels(labels)
                .columns(l()),
            Points2D::update_fields()
                .with_colors(each(OBSTACLE, n))
                .with_radii(each(ui(1.5), n))
                .with_many_draw_order(each(13.0, n))
                .columns_of_unit_batches(),
        ),
    )?;
    rows += send(
        rec,
        &format!("{world}/obstacles/velocity"),
        &times,
        both(
            Arrows2D::update_fields()
                .with_vectors(vectors)
                .with_origins(centers)
                .columns(l()),
            Arrows2D::update_fields()
                .with_colors(each(OBSTACLE, n))
                .with_radii(each(ui(0.75), n))
                .with_many_draw_order(each(11.0, n))
                .columns_of_unit_batches(),
        ),
    )?;
    Ok(rows)
}

/// The rows of the robot: at every decision point and at the end (step = last step + 1) on
/// both timelines, and at every sample of its exact motion in between on `sim_time` alone.
pub struct Poses {
    pub stepped: Times,
    /// Per stepped row: the pose, the samples before it (its path so far), and the decision
    /// (none at the end).
    stepped_poses: Vec<(PoseSample, usize, Option<usize>)>,
    pub timed: Times,
    timed_poses: Vec<(PoseSample, usize)>,
}

impl Poses {
    pub fn of(run: &Run) -> Self {
        let samples = &run.samples;
        let before = |t: f64| samples.partition_point(|p| p.t < t - 1e-9);
        let mut stepped = Times::stepped();
        let mut stepped_poses = Vec::new();
        for (i, d) in run.rec.decisions.iter().enumerate() {
            let pose = PoseSample {
                t: d.t,
                pos: Vec2::new(d.x, d.y),
                heading_rad: d.heading,
                speed_mps: pose_at(&run.segments, d.t).map_or(0.0, |p| p.speed_mps),
            };
            stepped.push(d.step, d.t);
            stepped_poses.push((pose, before(d.t), Some(i)));
        }
        let s = &run.rec.summary;
        let end = samples.last().copied().unwrap_or(PoseSample {
            t: s.travel_time_s,
            pos: Vec2::new(s.final_x, s.final_y),
            heading_rad: 0.0,
            speed_mps: 0.0,
        });
        stepped.push(run.end_step(), s.travel_time_s);
        stepped_poses.push((end, before(s.travel_time_s), None));
        let marks: Vec<f64> = run
            .rec
            .decisions
            .iter()
            .map(|d| d.t)
            .chain([s.travel_time_s])
            .collect();
        let mut timed = Times::timed();
        let mut timed_poses = Vec::new();
        for (i, p) in samples.iter().enumerate() {
            // Decision points and the end are drawn on both timelines already.
            let j = marks.partition_point(|m| *m < p.t - 1e-9);
            if marks.get(j).is_some_and(|m| (m - p.t).abs() < 1e-9) {
                continue;
            }
            timed.push(0, p.t);
            timed_poses.push((*p, i));
        }
        Self {
            stepped,
            stepped_poses,
            timed,
            timed_poses,
        }
    }

    /// Speeds of the stepped and the timed rows.
    pub fn speeds(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.stepped_poses.iter().map(|p| p.0.speed_mps).collect(),
            self.timed_poses.iter().map(|p| p.0.speed_mps).collect(),
        )
    }
}

/// Arrows at a pose: the heading; at a decision also the goal bearing, the planner's
/// direction and the corrected (final) one, labelled where the avoidance corrected; for
/// Approach 7 its evaluated candidate velocities, `full_speed` (the robot's top cruise
/// speed, m/s) drawn at the direction arrows' length.
fn pose_arrows(
    p: &PoseSample,
    d: Option<&DecisionMsg>,
    color: u32,
    full_speed: f64,
    out: &mut Arrows,
) -> usize {
    let at = p32(p.pos);
    out.push(
        p32(unit(p.heading_rad) * HEADING_ARROW_M),
        at,
        color,
        1.5,
        String::new(),
    );
    let Some(d) = d else {
        return 1;
    };
    let arrow = |a: f64| p32(unit(a) * DIRECTION_ARROW_M);
    let corrected = d.avoidance.correction_applied;
    // Approach 7: every candidate velocity it evaluated, scaled by its cruise speed (full
    // speed = the direction arrows' length), blocked ones red, free ones green.
    let mut extra = 0;
    if let Some(v) = &d.velocity_obstacle {
        for c in &v.candidates {
            let dir = apply_deviation(d.goal_bearing, c.deviation_deg);
            let scale = DIRECTION_ARROW_M * c.speed_mps / full_speed;
            let color = if c.free { VO_FREE } else { VO_BLOCKED };
            out.push(p32(unit(dir) * scale), at, color, 0.5, String::new());
            extra += 1;
        }
    }
    out.push(arrow(d.goal_bearing), at, GREY, 0.75, String::new());
    out.push(arrow(d.planned_heading()), at, PLANNED, 1.5, String::new());
    out.push(
        arrow(d.final_heading),
        at,
        CORRECTED,
        if corrected { 2.0 } else { 1.0 },
        if corrected {
            format!(
                "corrected {:+.0} -> {:+.1} deg",
                d.avoidance.correction_deg, d.final_deviation_deg
            )
        } else {
            String::new()
        },
    );
    4 + extra
}

/// Arrow instances of a set of rows.
#[derive(Default)]
struct Arrows {
    vectors: Vec<[f32; 2]>,
    origins: Vec<[f32; 2]>,
    colors: Vec<Color>,
    radii: Vec<Radius>,
    labels: Vec<Text>,
    lengths: Vec<usize>,
}

impl Arrows {
    fn push(&mut self, v: [f32; 2], at: [f32; 2], color: u32, radius: f32, label: String) {
        self.vectors.push(v);
        self.origins.push(at);
        self.colors.push(Color::from_u32(color));
        self.radii.push(ui(radius));
        self.labels.push(Text::from(label));
    }

    fn send(
        self,
        rec: &RecordingStream,
        entity: &str,
        times: &Times,
    ) -> Result<usize, ReplayError> {
        let n = times.len();
        send(
            rec,
            entity,
            times,
            both(
                Arrows2D::update_fields()
                    .with_vectors(self.vectors)
                    .with_origins(self.origins)
                    .with_colors(self.colors)
                    .with_radii(self.radii)
                    .with_labels(self.labels)
                    .columns(self.lengths.iter().copied()),
                Arrows2D::update_fields()
                    .with_many_draw_order(each(DrawOrder::from(21.0), n))
                    .columns_of_unit_batches(),
            ),
        )
    }
}

/// The robot: its marker (labelled with the run's name, `(ended: <outcome>)` once over),
/// its path so far, and its heading with the decision's directions.
pub fn log_robot(rec: &RecordingStream, run: &Run, poses: &Poses) -> Result<usize, ReplayError> {
    let color = Palette::robot(run.index);
    let ended = format!("{} (ended: {})", run.label, run.rec.summary.outcome);
    let decisions = &run.rec.decisions;
    let robot = &run.rec.config.robot;
    let full_speed = robot.cruise_speed(robot.accel_max_mps2);
    let mut rows = 0;
    let stepped: Vec<(PoseSample, usize, Option<usize>)> = poses.stepped_poses.clone();
    let timed: Vec<(PoseSample, usize, Option<usize>)> = poses
        .timed_poses
        .iter()
        .map(|&(p, n)| (p, n, None))
        .collect();
    for (times, list, end) in [
        (
            &poses.stepped,
            &stepped,
            Some(stepped.len().saturating_sub(1)),
        ),
        (&poses.timed, &timed, None),
    ] {
        // At the end the marker stays and its label moves onto an invisible point below it,
        // clear of G where a run that reached the goal ends.
        let (mut at, mut labels, mut radii, mut lengths) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (i, (p, _, _)) in list.iter().enumerate() {
            at.push(p32(p.pos));
            radii.push(ui(4.0));
            if Some(i) == end {
                at.push(p32(p.pos - Vec2::new(0.0, END_LABEL_OFFSET_M)));
                radii.push(ui(0.0));
                labels.extend([Text::from(""), Text::from(ended.as_str())]);
                lengths.push(2);
            } else {
                labels.push(Text::from(run.label.as_str()));
                lengths.push(1);
            }
        }
        let n = times.len();
        rows += send(
            rec,
            &run.ent("scene/robot"),
            times,
            both(
                Points2D::update_fields()
                    .with_positions(at)
                    .with_labels(labels)
                    .with_radii(radii)
                    .columns(lengths.iter().copied()),
                Points2D::update_fields()
                    .with_colors(each(color, n))
                    .with_many_draw_order(each(30.0, n))
                    .columns_of_unit_batches(),
            ),
        )?;
        rows += send_path(rec, run, times, list, end.is_some(), &stepped)?;
        let mut arrows = Arrows::default();
        for (p, _, d) in list {
            let k = pose_arrows(p, d.map(|i| &decisions[i]), color, full_speed, &mut arrows);
            arrows.lengths.push(k);
        }
        rows += arrows.send(rec, &run.ent("scene/arrows"), times)?;
    }
    Ok(rows)
}

/// The path so far, without sending it whole at every sample: on the stepped rows
/// `scene/robot/path` holds the path up to the decision point (and `.../trail` nothing);
/// on the sample rows between them only `scene/robot/path/trail` changes, with the path
/// since the last decision point. Together they draw the path so far at any time.
fn send_path(
    rec: &RecordingStream,
    run: &Run,
    times: &Times,
    list: &[(PoseSample, usize, Option<usize>)],
    stepped_rows: bool,
    stepped: &[(PoseSample, usize, Option<usize>)],
) -> Result<usize, ReplayError> {
    let color = Palette::robot(run.index);
    let n = times.len();
    let strip = |from: usize, (p, k, _): &(PoseSample, usize, Option<usize>)| {
        let mut s: Vec<[f32; 2]> = run.samples[from.min(*k)..*k]
            .iter()
            .map(|s| p32(s.pos))
            .collect();
        s.push(p32(p.pos));
        s
    };
    let style = || {
        LineStrips2D::update_fields()
            .with_colors(each(color, n))
            .with_radii(each(ui(1.25), n))
            .with_many_draw_order(each(25.0, n))
            .columns_of_unit_batches()
    };
    if stepped_rows {
        let whole = LineStrips2D::update_fields()
            .with_strips(list.iter().map(|x| strip(0, x)))
            .columns_of_unit_batches();
        let none = LineStrips2D::update_fields()
            .with_strips(Vec::<Vec<[f32; 2]>>::new())
            .columns(std::iter::repeat_n(0, n));
        return Ok(send(
            rec,
            &run.ent("scene/robot/path"),
            times,
            both(whole, style()),
        )? + send(
            rec,
            &run.ent("scene/robot/path/trail"),
            times,
            both(none, style()),
        )?);
    }
    // Each sample's trail starts at the last decision point before it.
    let trails = list.iter().map(|x| {
        let from = stepped
            .iter()
            .take_while(|s| s.0.t <= x.0.t + 1e-9)
            .last()
            .map_or(0, |s| s.1);
        strip(from, x)
    });
    send(
        rec,
        &run.ent("scene/robot/path/trail"),
        times,
        both(
            LineStrips2D::update_fields()
                .with_strips(trails)
                .columns_of_unit_batches(),
            style(),
        ),
    )
}

/// The search of every step: the extended circle, the critical obstacle (a thick ring in
/// the run's color) and the other candidates (thin orange rings), and the cone about the
/// heading; cleared at the end of the run.
pub fn log_search(rec: &RecordingStream, run: &Run, poses: &Poses) -> Result<usize, ReplayError> {
    let c = &run.rec.config;
    let r_ext = c.model.extended_radius(&c.robot) as f32;
    let half = c.model.cone_half_angle_deg.to_radians();
    let color = Palette::robot(run.index);
    let times = &poses.stepped;
    let n = times.len();
    let obstacles: BTreeMap<u32, &ObstaclesMsg> =
        run.rec.obstacles.iter().map(|o| (o.step, o)).collect();
    let (mut lengths, mut centers, mut sizes, mut colors, mut widths) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut ring = |at: [f32; 2], r: f32, col: u32, w: f32| {
        centers.push(at);
        sizes.push([r, r]);
        colors.push(Color::from_u32(col));
        widths.push(ui(w));
    };
    let mut wedges = Vec::new();
    for d in &run.rec.decisions {
        let at = Vec2::new(d.x, d.y);
        ring(p32(at), r_ext, SEARCH, 1.0);
        let mut k = 1;
        let obs = obstacles.get(&d.step).map_or(&[][..], |m| &m.obstacles[..]);
        let candidate = |id: u32| {
            d.candidates
                .iter()
                .any(|c| c.id == id && c.reason == Some(RejectReason::NotNearest))
        };
        for o in obs {
            let centre = [o.x as f32, o.y as f32];
            if Some(o.id) == d.critical {
                ring(centre, o.radius as f32, color, 3.0);
                k += 1;
            } else if candidate(o.id) {
                ring(centre, o.radius as f32, CANDIDATE, 1.5);
                k += 1;
            }
        }
        lengths.push(k);
        // Cone: apex at the robot, +-half about the heading (negative = left = ccw).
        let mut w = vec![p32(at)];
        for j in 0..=CONE_ARC_POINTS {
            let a = d.heading - half + 2.0 * half * j as f64 / CONE_ARC_POINTS as f64;
            w.push(p32(at + unit(a) * f64::from(r_ext)));
        }
        w.push(p32(at));
        wedges.push(w);
    }
    lengths.push(0);
    let mut rows = send(
        rec,
        &run.ent("scene/search"),
        times,
        both(
            Ellipses2D::update_fields()
                .with_centers(centers)
                .with_half_sizes(sizes)
                .with_colors(colors)
                .with_line_radii(widths)
                .columns(lengths.iter().copied()),
            Ellipses2D::update_fields()
                .with_many_draw_order(each(12.0, n))
                .columns_of_unit_batches(),
        ),
    )?;
    let ones: Vec<usize> = (0..n).map(|i| usize::from(i + 1 < n)).collect();
    rows += send(
        rec,
        &run.ent("scene/search/cone"),
        times,
        both(
            LineStrips2D::update_fields()
                .with_strips(wedges)
                .columns(ones.iter().copied()),
            LineStrips2D::update_fields()
                .with_colors(each(SEARCH, n))
                .with_radii(each(ui(1.0), n))
                .with_many_draw_order(each(5.0, n))
                .columns_of_unit_batches(),
        ),
    )?;
    Ok(rows)
}

/// Event markers: every event so far where it happened (red error, orange warning, blue
/// info), only the events of the current step labelled, so that labels near G do not pile
/// up. Rows at every decision point, event and the end of the run.
pub fn log_events(rec: &RecordingStream, run: &Run) -> Result<usize, ReplayError> {
    let events = &run.rec.events;
    // Row times: (step, t) of decisions, events and the end, in order.
    let mut at: Vec<(u32, f64)> = run
        .rec
        .decisions
        .iter()
        .map(|d| (d.step, d.t))
        .chain(events.iter().map(|e| (e.step, e.t)))
        .chain([(run.end_step(), run.rec.summary.travel_time_s)])
        .collect();
    at.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    at.dedup_by(|a, b| a.0 == b.0 && (a.1 - b.1).abs() < 1e-9);
    let mut times = Times::stepped();
    let (mut lengths, mut pos, mut colors, mut radii, mut labels) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for &(k, t) in &at {
        times.push(k, t);
        let seen = events
            .iter()
            .filter(|e| e.step < k || (e.step == k && e.t <= t + 1e-9));
        let mut n = 0;
        for e in seen {
            pos.push([e.x as f32, e.y as f32]);
            colors.push(Color::from_u32(event_color(e.kind)));
            radii.push(ui(event_radius(e.kind)));
            labels.push(Text::from(if e.step == k {
                event_label(e)
            } else {
                String::new()
            }));
            n += 1;
        }
        lengths.push(n);
    }
    let n = times.len();
    send(
        rec,
        &run.ent("scene/events"),
        &times,
        both(
            Points2D::update_fields()
                .with_positions(pos)
                .with_colors(colors)
                .with_radii(radii)
                .with_labels(labels)
                .columns(lengths.iter().copied()),
            Points2D::update_fields()
                .with_many_draw_order(each(40.0, n))
                .columns_of_unit_batches(),
        ),
    )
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

/// The label of an event in the scene (empty for frequent ones, or ones always next to a
/// stall: the text log has their details).
fn event_label(e: &EventMsg) -> String {
    match e.kind {
        EventKind::AvoidanceCorrection | EventKind::InfeasiblePlan | EventKind::NoRuleFired => {
            String::new()
        }
        k => super::plots::event_name(k).to_string(),
    }
}
