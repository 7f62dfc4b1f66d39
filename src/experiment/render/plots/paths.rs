//! The paths of one scenario under every approach (the paper's Figs. 20, 22, 24, 26).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{color, draw_legend, err, legend_line, Chart, PResult};
use crate::record::Recording;

/// Robot path of a recording, sampled along its exact segments (the replay's sampling).
pub fn robot_path(r: &Recording) -> Vec<(f64, f64)> {
    let segments = crate::record::motion::segments(&r.states, r.summary.travel_time_s);
    crate::record::motion::sample_path(&segments, crate::record::motion::MAX_SAMPLE_SECS)
        .iter()
        .map(|p| (p.pos.x, p.pos.y))
        .collect()
}

pub(super) fn paths<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    runs: &[&Recording],
    n: usize,
    seed: u64,
) -> PResult {
    root.fill(&WHITE).map_err(err)?;
    let Some(first) = runs.first() else {
        return Ok(());
    };
    let field = first.config.model.field_m;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Robot and obstacle paths, {n} obstacles, scenario seed {seed}"),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(40)
        .build_cartesian_2d(0f64..field, 0f64..field)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(err)?;
    // Obstacles: recorded positions at the decision points of the longest run, initial circles.
    let longest = runs
        .iter()
        .max_by_key(|r| r.obstacles.len())
        .copied()
        .unwrap_or(first);
    draw_obstacles(&mut chart, first, longest)?;
    let mut sorted: Vec<&&Recording> = runs.iter().collect();
    sorted.sort_by_key(|r| r.config.approach_number);
    for r in sorted {
        draw_robot_path(&mut chart, r)?;
    }
    draw_start_and_goal(&mut chart, &first.config.model)?;
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(err)
}

/// Every obstacle of the scenario: its initial circle, its id, and its path through the
/// positions recorded at the decision points of `longest`.
fn draw_obstacles<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    first: &Recording,
    longest: &Recording,
) -> PResult {
    let gray = RGBColor(170, 170, 170);
    for o in &first.config.scenario.obstacles {
        let mut pts: Vec<(f64, f64)> = vec![(o.x, o.y)];
        for m in &longest.obstacles {
            if let Some(s) = m.obstacles.iter().find(|s| s.id == o.id) {
                pts.push((s.x, s.y));
            }
        }
        chart
            .draw_series(LineSeries::new(pts.clone(), gray.stroke_width(1)))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Polygon::new(
                (0..36)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 36.0;
                        (o.x + o.radius * a.cos(), o.y + o.radius * a.sin())
                    })
                    .collect::<Vec<_>>(),
                gray.mix(0.25).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{}", o.id),
                (o.x, o.y),
                ("sans-serif", 12),
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// One run's robot path in its approach's colour, with a cross where it collided.
fn draw_robot_path<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    r: &Recording,
) -> PResult {
    let c = color(r.config.approach_number);
    let label = format!(
        "{} ({}, {:.1} s)",
        super::super::approach_label(r.approach),
        r.summary.outcome,
        r.summary.travel_time_s
    );
    chart
        .draw_series(LineSeries::new(robot_path(r), c.stroke_width(2)))
        .map_err(err)?
        .label(label)
        .legend(legend_line(c));
    if let Some(col) = &r.summary.collision {
        chart
            .draw_series(std::iter::once(Cross::new(
                (col.x, col.y),
                8,
                c.stroke_width(3),
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// The start S and the goal G.
fn draw_start_and_goal<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    model: &crate::params::ModelParams,
) -> PResult {
    let (s, g) = (model.start, model.goal);
    chart
        .draw_series([
            Circle::new((s[0], s[1]), 5, BLACK.filled()),
            Circle::new((g[0], g[1]), 5, BLACK.filled()),
        ])
        .map_err(err)?;
    chart
        .draw_series([
            Text::new("S", (s[0] + 0.3, s[1]), ("sans-serif", 16)),
            Text::new("G", (g[0] - 0.8, g[1]), ("sans-serif", 16)),
        ])
        .map_err(err)?;
    Ok(())
}
