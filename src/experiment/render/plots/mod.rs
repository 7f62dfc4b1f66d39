//! The report's plots as PNG and SVG (plotters, with an embedded DejaVu Sans font so that
//! no system font is needed): travel time per test scenario (the paper's Figs. 19, 21, 23,
//! 25), the paths of one scenario under every approach (Figs. 20, 22, 24, 26), CPU time per
//! decision against N (Fig. 27) and training curves (Figs. 16-18) when training recordings
//! are present.

mod paths;

pub(crate) use paths::robot_path;

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::control::Approach;
use crate::experiment::report::Report;
use crate::frame::Outcome;
use crate::record::Recording;
use crate::train::files::TrainingRecording;
use crate::train::TrainProgressMsg;

static FONT: Once = Once::new();

/// Registers the embedded font (once per process).
pub(crate) fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../../../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

const COLORS: [RGBColor; 7] = [
    RGBColor(120, 120, 120),
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

fn color(approach_number: u8) -> RGBColor {
    COLORS[(approach_number.max(1) as usize - 1) % COLORS.len()]
}

type PResult = Result<(), String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Renders `draw` into `<stem>.png` and `<stem>.svg` (each written atomically); returns the
/// PNG file name.
fn both(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    draw: &dyn Fn(DrawingArea<SVGBackend, Shift>) -> PResult,
    draw_png: &dyn Fn(DrawingArea<BitMapBackend, Shift>) -> PResult,
) -> anyhow::Result<String> {
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    crate::atomic::write_with(&png, |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        draw_png(root).map_err(|e| anyhow::anyhow!("plot {stem}.png: {e}"))
    })?;
    crate::atomic::write_with(&svg, |tmp| {
        let root = SVGBackend::new(tmp, size).into_drawing_area();
        draw(root).map_err(|e| anyhow::anyhow!("plot {stem}.svg: {e}"))
    })?;
    Ok(format!("{stem}.png"))
}

macro_rules! plot_both {
    ($dir:expr, $stem:expr, $size:expr, $f:expr) => {
        both($dir, $stem, $size, &|root| $f(root), &|root| $f(root))
    };
}

/// Writes every plot; returns the PNG file names.
pub fn write_all(dir: &Path, report: &Report, recs: &[Recording]) -> anyhow::Result<Vec<String>> {
    register_font();
    let mut out = Vec::new();
    let mut ns: Vec<usize> = report.table.iter().map(|c| c.obstacles).collect();
    ns.dedup();
    for &n in &ns {
        out.push(plot_both!(
            dir,
            &format!("travel_time_n{n}"),
            (900, 560),
            |root| travel_time(root, report, n)
        )?);
        if let Some(seed) = most_varied_scenario(report, n) {
            let runs: Vec<&Recording> = recs
                .iter()
                .filter(|r| r.config.obstacles == n && r.config.seed == Some(seed))
                .collect();
            out.push(plot_both!(
                dir,
                &format!("paths_n{n}_s{seed}"),
                (820, 820),
                |root| paths::paths(root, &runs, n, seed)
            )?);
        }
    }
    out.push(plot_both!(
        dir,
        "cpu_per_decision",
        (760, 520),
        |root| cpu(root, report)
    )?);
    for &n in &ns {
        for a in LEARNED {
            if let Some(t) = training_of(report, recs, a, n) {
                let stem = format!("training_{}_n{n}", a.name());
                let source = t.path.display().to_string();
                out.push(plot_both!(dir, &stem, (820, 760), |root| training(
                    root,
                    a,
                    n,
                    &source,
                    &t.progress
                ))?);
            }
        }
    }
    Ok(out)
}

/// The approaches that learn, whose training curves are shown.
pub(crate) const LEARNED: [Approach; 3] = [Approach::NnFlc, Approach::GaFlc, Approach::GaAnfis];

/// The training (with its progress) of the knowledge base that approach `a`'s runs at N =
/// `n` used; without runs of the approach, of the shipped one.
pub(crate) fn training_of<'a>(
    report: &'a Report,
    recs: &[Recording],
    a: Approach,
    n: usize,
) -> Option<&'a TrainingRecording> {
    let digest = recs
        .iter()
        .filter(|r| r.approach == a && r.config.obstacles == n)
        .find_map(|r| r.config.kb_digest.clone())
        .or_else(|| {
            let kb = crate::train::kb::shipped::default_for(a, n)?;
            Some(crate::train::kb::digest(kb.json))
        })?;
    report
        .trainings
        .iter()
        .find(|t| t.result.kb_digest == digest && !t.progress.is_empty())
}

/// The test scenarios' seeds at N, once each, in order.
fn seeds_at(report: &Report, n: usize) -> Vec<u64> {
    let mut seeds: Vec<u64> = report
        .runs
        .iter()
        .filter(|r| r.obstacles == n)
        .filter_map(|r| r.seed)
        .collect();
    seeds.sort_unstable();
    seeds.dedup();
    seeds
}

/// The seed of the scenario at N whose travel times differ most between approaches (the
/// one whose paths are drawn).
pub(crate) fn most_varied_scenario(report: &Report, n: usize) -> Option<u64> {
    let seeds = seeds_at(report, n);
    seeds.into_iter().max_by(|a, b| {
        let spread = |s: u64| {
            let t: Vec<f64> = report
                .runs
                .iter()
                .filter(|r| r.obstacles == n && r.seed == Some(s))
                .map(|r| r.time_with_failures_s)
                .collect();
            t.iter().cloned().fold(f64::MIN, f64::max) - t.iter().cloned().fold(f64::MAX, f64::min)
        };
        spread(*a).total_cmp(&spread(*b)).then(b.cmp(a))
    })
}

/// The chart type of every plot: f64 on both axes.
type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The approaches among `approaches`, once each, in the paper's order.
fn distinct(approaches: impl Iterator<Item = Approach>) -> Vec<Approach> {
    let mut v: Vec<Approach> = approaches.collect();
    v.sort();
    v.dedup();
    v
}

/// A legend line of `color` for a series.
fn legend_line(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
}

/// Draws the legend of the series at `position`.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
) -> PResult {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

fn travel_time<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    report: &Report,
    n: usize,
) -> PResult {
    root.fill(&WHITE).map_err(err)?;
    let seeds = seeds_at(report, n);
    let ymax = report.time_limit_s + 10.0;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Travel time per test scenario, {n} obstacles (failures at {:.0} s, crossed)",
                report.time_limit_s
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.5f64..(seeds.len() as f64 + 0.5), 100f64..ymax)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("test scenario")
        .y_desc("travel time (s)")
        .x_labels(seeds.len().min(20))
        .draw()
        .map_err(err)?;
    let approaches = distinct(
        report
            .runs
            .iter()
            .filter(|r| r.obstacles == n)
            .map(|r| r.approach),
    );
    for approach in approaches {
        draw_travel_times(&mut chart, report, n, &seeds, approach)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(err)
}

/// One approach's travel times per test scenario: a line, a dot where G was reached and a
/// cross where the run failed.
fn draw_travel_times<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    report: &Report,
    n: usize,
    seeds: &[u64],
    approach: Approach,
) -> PResult {
    let c = color(approach.number());
    let pts: Vec<(f64, f64, bool)> = seeds
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            report
                .runs
                .iter()
                .find(|r| r.obstacles == n && r.seed == Some(*s) && r.approach == approach)
                .map(|r| {
                    (
                        i as f64 + 1.0,
                        r.time_with_failures_s,
                        r.outcome != Outcome::Reached,
                    )
                })
        })
        .collect();
    chart
        .draw_series(LineSeries::new(
            pts.iter().map(|p| (p.0, p.1)),
            c.stroke_width(2),
        ))
        .map_err(err)?
        .label(super::approach_label(approach))
        .legend(legend_line(c));
    chart
        .draw_series(
            pts.iter()
                .filter(|p| !p.2)
                .map(|p| Circle::new((p.0, p.1), 3, c.filled())),
        )
        .map_err(err)?;
    chart
        .draw_series(
            pts.iter()
                .filter(|p| p.2)
                .map(|p| Cross::new((p.0, p.1), 6, c.stroke_width(2))),
        )
        .map_err(err)?;
    Ok(())
}

fn cpu<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, report: &Report) -> PResult {
    root.fill(&WHITE).map_err(err)?;
    let ymax = report
        .table
        .iter()
        .map(|c| c.cpu_median_us)
        .fold(1.0, f64::max)
        * 1.2;
    let nmax = report.table.iter().map(|c| c.obstacles).max().unwrap_or(16) as f64 + 2.0;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "CPU time per decision (median) against N",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0f64..nmax, 0f64..ymax)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("obstacles N")
        .y_desc("CPU per decision (us)")
        .draw()
        .map_err(err)?;
    for approach in distinct(report.table.iter().map(|c| c.approach)) {
        let num = approach.number();
        let c = color(num);
        let pts: Vec<(f64, f64)> = report
            .table
            .iter()
            .filter(|x| x.approach_number == num)
            .map(|x| (x.obstacles as f64, x.cpu_median_us))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(err)?
            .label(super::approach_label(approach))
            .legend(legend_line(c));
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 3, c.filled())))
            .map_err(err)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(err)
}

/// The paper's Figs. 16-18 for one training run: deviation error, acceleration error and
/// mean training travel time against the epoch or generation.
fn training<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    a: Approach,
    n: usize,
    source: &str,
    p: &[TrainProgressMsg],
) -> PResult {
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((3, 1));
    let unit = if a == Approach::NnFlc {
        "epoch"
    } else {
        "generation"
    };
    /// A panel's title and the value it plots.
    type Series = (&'static str, fn(&TrainProgressMsg) -> f64);
    let series: [Series; 3] = [
        ("average deviation error", |m| m.stats.deviation_error),
        ("average acceleration error", |m| m.stats.accel_error),
        ("mean training travel time (s)", |m| {
            m.stats.mean_travel_time_s
        }),
    ];
    let xmax = p.iter().map(|m| m.iteration).max().unwrap_or(1) as f64;
    for (k, (panel, (name, f))) in panels.iter().zip(series.iter()).enumerate() {
        let ys: Vec<f64> = p.iter().map(f).collect();
        let lo = ys.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let pad = ((hi - lo) * 0.1).max(1e-9);
        let caption = if k == 0 {
            format!("Training of {a} for N = {n} (best candidate per {unit}; {source})")
        } else {
            String::new()
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..xmax + 1.0, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(unit)
            .y_desc(*name)
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(err)?;
        let c = color(a.number());
        chart
            .draw_series(LineSeries::new(
                p.iter().map(|m| (m.iteration as f64, f(m))),
                c.stroke_width(2),
            ))
            .map_err(err)?;
    }
    root.present().map_err(err)
}
