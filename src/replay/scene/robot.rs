//! The robot of a run, under `<run>/scene`: its marker (left at its final pose, marked
//! ended, when the run is over), its path so far, its heading with the goal bearing and the
//! planned and corrected directions (and Approach 7's candidate velocities).

use rerun::components::{Color, DrawOrder, Radius, Text};
use rerun::{Arrows2D, LineStrips2D, Points2D, RecordingStream};

use super::{each, p32, ui, GREY};
use crate::frame::DecisionMsg;
use crate::math::{apply_deviation, unit, Vec2};
use crate::replay::columns::{both, send, Times};
use crate::replay::motion::{pose_at, PoseSample};
use crate::replay::{Palette, ReplayError, Run};

/// Length of the heading arrow, m.
const HEADING_ARROW_M: f64 = 0.8;
/// Length of the goal, planned and corrected direction arrows, m.
const DIRECTION_ARROW_M: f64 = 1.6;
/// How far below the final pose the `(ended: ...)` label sits, m.
const END_LABEL_OFFSET_M: f64 = 0.9;
const PLANNED: u32 = 0x3C78D8FF;
const CORRECTED: u32 = 0x00B050FF;
const VO_FREE: u32 = 0x00B05099;
const VO_BLOCKED: u32 = 0xE0303099;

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
