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

mod events;
mod robot;
mod search;
mod world;

use rerun::components::Radius;
use rerun::{RecordingStream, Transform3D};

use super::ReplayError;
use crate::math::Vec2;

pub use events::log_events;
pub use robot::{log_robot, Poses};
pub use search::log_search;
pub use world::log_world;

const GREY: u32 = 0x8C8C8CFF;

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
