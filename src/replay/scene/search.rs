//! The search of every step of a run, under `<run>/scene/search`: the extended circle, the
//! critical obstacle and the other candidates, and the cone about the heading.

use std::collections::BTreeMap;

use rerun::components::{Color, Radius};
use rerun::{Ellipses2D, LineStrips2D, RecordingStream};

use super::{each, p32, ui};
use crate::frame::{DecisionMsg, ObstacleState, ObstaclesMsg, RejectReason};
use crate::math::{unit, Vec2};
use crate::replay::columns::{both, send};
use crate::replay::{Palette, ReplayError, Run};

use super::Poses;

/// Points on the arc of the search cone.
const CONE_ARC_POINTS: usize = 32;
const CANDIDATE: u32 = 0xFF9F1CFF;
const SEARCH: u32 = 0x6FA8DC80;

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
    let mut rings = Rings::default();
    let mut wedges = Vec::new();
    for d in &run.rec.decisions {
        let obs = obstacles.get(&d.step).map_or(&[][..], |m| &m.obstacles[..]);
        let k = rings.push_step(d, obs, r_ext, color);
        rings.lengths.push(k);
        wedges.push(cone(Vec2::new(d.x, d.y), d.heading, half, r_ext));
    }
    rings.lengths.push(0);
    let mut rows = send(
        rec,
        &run.ent("scene/search"),
        times,
        both(
            Ellipses2D::update_fields()
                .with_centers(rings.centers)
                .with_half_sizes(rings.sizes)
                .with_colors(rings.colors)
                .with_line_radii(rings.widths)
                .columns(rings.lengths.iter().copied()),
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

/// The rings of the search rows.
#[derive(Default)]
struct Rings {
    lengths: Vec<usize>,
    centers: Vec<[f32; 2]>,
    sizes: Vec<[f32; 2]>,
    colors: Vec<Color>,
    widths: Vec<Radius>,
}

impl Rings {
    fn push(&mut self, at: [f32; 2], r: f32, col: u32, w: f32) {
        self.centers.push(at);
        self.sizes.push([r, r]);
        self.colors.push(Color::from_u32(col));
        self.widths.push(ui(w));
    }

    /// The rings of decision `d` among the obstacles `obs` of its step: the extended circle
    /// (radius `r_ext`), the critical obstacle in `color`, the other candidates; how many.
    fn push_step(
        &mut self,
        d: &DecisionMsg,
        obs: &[ObstacleState],
        r_ext: f32,
        color: u32,
    ) -> usize {
        self.push(p32(Vec2::new(d.x, d.y)), r_ext, SEARCH, 1.0);
        let mut k = 1;
        let candidate = |id: u32| {
            d.candidates
                .iter()
                .any(|c| c.id == id && c.reason == Some(RejectReason::NotNearest))
        };
        for o in obs {
            let centre = [o.x as f32, o.y as f32];
            if Some(o.id) == d.critical {
                self.push(centre, o.radius as f32, color, 3.0);
                k += 1;
            } else if candidate(o.id) {
                self.push(centre, o.radius as f32, CANDIDATE, 1.5);
                k += 1;
            }
        }
        k
    }
}

/// The search cone: apex at the robot `at`, +-`half` about the heading (negative = left =
/// ccw), reaching the extended circle (radius `r_ext`).
fn cone(at: Vec2, heading: f64, half: f64, r_ext: f32) -> Vec<[f32; 2]> {
    let mut w = vec![p32(at)];
    for j in 0..=CONE_ARC_POINTS {
        let a = heading - half + 2.0 * half * j as f64 / CONE_ARC_POINTS as f64;
        w.push(p32(at + unit(a) * f64::from(r_ext)));
    }
    w.push(p32(at));
    w
}
