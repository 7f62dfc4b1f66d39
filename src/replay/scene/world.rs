//! The world of a scenario, once under `<scenario>/world`: field, start and goal (static),
//! and the obstacles with their ids and velocities at every decision point any run recorded.

use std::collections::BTreeMap;

use rerun::{Arrows2D, Ellipses2D, LineStrips2D, Points2D, RecordingStream};

use super::{each, log_flip, ui, GREY};
use crate::frame::ObstaclesMsg;
use crate::record::Recording;
use crate::replay::columns::{both, send, Times};
use crate::replay::ReplayError;

const FIELD: u32 = 0xB4B4B4FF;
const START: u32 = 0x2CA02CFF;
const GOAL: u32 = 0xFFC800FF;
const OBSTACLE: u32 = 0x9E9E9EFF;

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
