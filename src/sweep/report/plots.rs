//! The merged report's plots: a metric for every (N, approach), and every comparison's mean
//! difference coloured by its verdict, as heatmaps over the first two axes with more than
//! one value (a line over one), one plot per value of the axes after those; SVG and PNG.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::model::{AxisSummary, CompRow, Row, SweepReport};
use crate::experiment::stats::Verdict;

/// One heatmap (two axes) or line (one axis): the values at (x index, y index), each with
/// a verdict colour for comparisons (None: coloured by value).
struct Grid<'a> {
    stem: String,
    title: String,
    x: &'a AxisSummary,
    y: Option<&'a AxisSummary>,
    cells: BTreeMap<(usize, usize), (f64, Option<Verdict>)>,
}

/// The facet of a row: the labels of the varied axes after the first two (empty if none).
fn facet(row_axes: &BTreeMap<String, String>, varied: &[&AxisSummary]) -> String {
    varied
        .iter()
        .skip(2)
        .map(|a| {
            format!(
                "{}={}",
                a.name,
                row_axes.get(&a.name).map(String::as_str).unwrap_or("")
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The grid position of a row's axes.
fn position(
    row_axes: &BTreeMap<String, String>,
    varied: &[&AxisSummary],
) -> Option<(usize, usize)> {
    let at = |a: &AxisSummary| {
        a.values
            .iter()
            .position(|l| row_axes.get(&a.name) == Some(l))
    };
    let xi = at(varied[0])?;
    let yi = match varied.get(1) {
        Some(y) => at(y)?,
        None => 0,
    };
    Some((xi, yi))
}

/// `s` as a file-name stem (every character but ASCII letters, digits, `.` and `-` as `_`).
fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A plotting backend's error as the plot's error.
fn plot_error(stem: &str, e: &dyn std::fmt::Debug) -> anyhow::Error {
    anyhow::anyhow!("plot {stem}: {e:?}")
}

/// A heatmap cell's colour: its verdict's (green: the first faster, red: the second, grey:
/// cannot tell), or without one a blue-to-red scale of `v` from `lo` to `hi`.
fn cell_colour(v: f64, verdict: Option<Verdict>, lo: f64, hi: f64) -> RGBColor {
    match verdict {
        Some(Verdict::FirstFaster) => RGBColor(110, 190, 110),
        Some(Verdict::SecondFaster) => RGBColor(225, 110, 100),
        Some(Verdict::CannotTell) => RGBColor(200, 200, 200),
        None => {
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            RGBColor(
                (255.0 * t) as u8,
                (80.0 + 100.0 * (1.0 - t)) as u8,
                (255.0 * (1.0 - t)) as u8,
            )
        }
    }
}

/// Draws a grid over two axes as a heatmap of labelled cells.
fn heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
    y: &AxisSummary,
    (lo, hi): (f64, f64),
) -> anyhow::Result<()> {
    let (x, e) = (g.x, |x: &dyn std::fmt::Debug| plot_error(&g.stem, x));
    let mut c = ChartBuilder::on(root)
        .caption(&g.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(110)
        .build_cartesian_2d(
            // A segmented range 0..k has the k + 1 segments 0..=k.
            (0..x.values.len() - 1).into_segmented(),
            (0..y.values.len() - 1).into_segmented(),
        )
        .map_err(|x| e(&x))?;
    let label = |values: &'_ [String], v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) => values.get(*i).cloned().unwrap_or_default(),
        _ => String::new(),
    };
    c.configure_mesh()
        .disable_mesh()
        .x_desc(&x.name)
        .y_desc(&y.name)
        .x_labels(x.values.len() + 1)
        .y_labels(y.values.len() + 1)
        .x_label_formatter(&|v| label(&x.values, v))
        .y_label_formatter(&|v| label(&y.values, v))
        .draw()
        .map_err(|x| e(&x))?;
    for (&(xi, yi), &(v, verdict)) in &g.cells {
        let (x0, x1) = (SegmentValue::Exact(xi), SegmentValue::Exact(xi + 1));
        let (y0, y1) = (SegmentValue::Exact(yi), SegmentValue::Exact(yi + 1));
        c.draw_series(std::iter::once(Rectangle::new(
            [(x0, y0), (x1, y1)],
            cell_colour(v, verdict, lo, hi).filled(),
        )))
        .map_err(|x| e(&x))?;
        let style = ("sans-serif", 16)
            .into_font()
            .into_text_style(root)
            .pos(Pos::new(HPos::Center, VPos::Center));
        c.draw_series(std::iter::once(Text::new(
            format!("{v:+.1}"),
            (SegmentValue::CenterOf(xi), SegmentValue::CenterOf(yi)),
            style,
        )))
        .map_err(|x| e(&x))?;
    }
    Ok(())
}

/// Draws a grid over one axis as a line with markers.
fn line<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
    (lo, hi): (f64, f64),
) -> anyhow::Result<()> {
    let (x, e) = (g.x, |x: &dyn std::fmt::Debug| plot_error(&g.stem, x));
    let pad = ((hi - lo).abs() * 0.1).max(1e-9);
    let mut c = ChartBuilder::on(root)
        .caption(&g.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(0..x.values.len(), (lo - pad)..(hi + pad))
        .map_err(|x| e(&x))?;
    c.configure_mesh()
        .x_desc(&x.name)
        .x_labels(x.values.len())
        .x_label_formatter(&|i| x.values.get(*i).cloned().unwrap_or_default())
        .draw()
        .map_err(|x| e(&x))?;
    let pts: Vec<(usize, f64)> = g.cells.iter().map(|(&(xi, _), &(v, _))| (xi, v)).collect();
    c.draw_series(LineSeries::new(pts.clone(), &BLUE))
        .map_err(|x| e(&x))?;
    c.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))
        .map_err(|x| e(&x))?;
    Ok(())
}

/// Draws a grid onto a drawing area (SVG or PNG).
fn draw_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    g: &Grid,
) -> anyhow::Result<()> {
    let values: Vec<f64> = g.cells.values().map(|c| c.0).collect();
    let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let e = |x: &dyn std::fmt::Debug| plot_error(&g.stem, x);
    root.fill(&WHITE).map_err(|x| e(&x))?;
    match g.y {
        Some(y) => heatmap(&root, g, y, (lo, hi))?,
        None => line(&root, g, (lo, hi))?,
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Draws a grid into `<stem>.svg` and `<stem>.png` in `out` (each written atomically).
fn draw(out: &Path, g: &Grid) -> anyhow::Result<()> {
    let size = (820, 540);
    crate::atomic::write_with(&out.join(format!("{}.svg", g.stem)), |tmp| {
        draw_on(SVGBackend::new(tmp, size).into_drawing_area(), g)
    })?;
    crate::atomic::write_with(&out.join(format!("{}.png", g.stem)), |tmp| {
        draw_on(BitMapBackend::new(tmp, size).into_drawing_area(), g)
    })
}

/// The grids of a report, by stem, over its varied axes (at least one).
struct Grids<'a> {
    varied: Vec<&'a AxisSummary>,
    by_stem: BTreeMap<String, Grid<'a>>,
}

impl<'a> Grids<'a> {
    /// Puts value `v` at `pos` of the grid `stem` (made with `title` on first use).
    fn put(
        &mut self,
        stem: String,
        title: String,
        pos: (usize, usize),
        v: f64,
        verdict: Option<Verdict>,
    ) {
        let (x, y) = (self.varied[0], self.varied.get(1).copied());
        self.by_stem
            .entry(stem.clone())
            .or_insert_with(|| Grid {
                stem,
                title,
                x,
                y,
                cells: BTreeMap::new(),
            })
            .cells
            .insert(pos, (v, verdict));
    }

    /// `metric` of every row, in a grid per (N, approach) and facet.
    fn add_rows(&mut self, rows: &[Row], metric: &str) {
        for row in rows {
            let (Some(v), Some(pos)) = (
                row.values.get(metric).and_then(|v| v.as_f64()),
                position(&row.axes, &self.varied),
            ) else {
                continue;
            };
            let f = facet(&row.axes, &self.varied);
            let stem = slug(&format!(
                "{metric}_n{}_{}{}{f}",
                row.obstacles,
                row.approach,
                if f.is_empty() { "" } else { "_" }
            ));
            let title = format!("{}, N = {}: {metric} {f}", row.approach, row.obstacles);
            self.put(stem, title, pos, v, None);
        }
    }

    /// Every comparison's mean difference with its verdict, in a grid per (N, pair) and
    /// facet.
    fn add_comparisons(&mut self, comparisons: &[CompRow]) {
        for c in comparisons {
            let Some(pos) = position(&c.axes, &self.varied) else {
                continue;
            };
            let f = facet(&c.axes, &self.varied);
            let stem = slug(&format!(
                "diff_n{}_A{}-A{}{}{f}",
                c.obstacles,
                c.first_number,
                c.second_number,
                if f.is_empty() { "" } else { "_" }
            ));
            let title = format!(
                "N = {}: A{} {} - A{} {}, s (green: A{} faster) {f}",
                c.obstacles, c.first_number, c.first, c.second_number, c.second, c.first_number
            );
            self.put(stem, title, pos, c.mean_s, Some(c.verdict));
        }
    }
}

/// Writes the plots of `metric` and of the comparisons into `out`. Returns the PNG names.
pub fn write(out: &Path, r: &SweepReport, metric: &str) -> anyhow::Result<Vec<String>> {
    crate::experiment::render::plots::register_font();
    let varied: Vec<&AxisSummary> = r.axes.iter().filter(|a| a.values.len() > 1).collect();
    if varied.is_empty() {
        return Ok(Vec::new());
    }
    let mut grids = Grids {
        varied,
        by_stem: BTreeMap::new(),
    };
    grids.add_rows(&r.rows, metric);
    grids.add_comparisons(&r.comparisons);
    let mut names = Vec::new();
    for g in grids.by_stem.values() {
        draw(out, g)?;
        names.push(format!("{}.png", g.stem));
    }
    Ok(names)
}
