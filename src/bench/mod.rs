//! `navrec bench`: what navrec's speed targets are measured with (docs/PERFORMANCE.md), on this
//! machine, in about a minute: fuzzy inference, the whole decision, one run unrecorded and
//! recorded, training throughput, replay throughput, the export of an experiment's 560
//! runs and the size of their report page. Each figure names the scenario and the
//! repetition count it used.
//! Wall-clock figures, so they vary from run to run and with the machine's load; never
//! asserted by a test. The sweep's own figures are in [`sweep`].

pub mod sweep;

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use rand::SeedableRng;
use serde::Serialize;

use crate::control::{Approach, Controller, ManualFlc, Observation};
use crate::frame::{Frame, NullSink};
use crate::math::Vec2;
use crate::params::{ModelParams, RobotParams};
use crate::record::McapSink;
use crate::sim::{self, RunSetup};
use crate::train::{self, ga::Genome, FitnessKind, TrainOptions};
use crate::world::{test_seed, Scenario};

/// One measured figure.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    pub what: String,
    pub value: f64,
    pub unit: String,
    /// What it ran on and how often.
    pub workload: String,
}

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("cannot build a benchmark scenario: {0}")]
    Scenario(#[from] crate::world::ScenarioError),
    #[error("cannot write a benchmark recording: {0}")]
    Recording(#[from] crate::record::RecordingError),
    #[error("cannot replay the benchmark recordings: {0}")]
    Replay(#[from] crate::replay::ReplayError),
    #[error("cannot train: {0}")]
    Train(#[from] crate::train::TrainError),
    #[error(transparent)]
    Builtin(#[from] crate::control::BuiltinError),
    #[error("cannot export the benchmark recordings: {0}")]
    Export(#[from] crate::export::ExportError),
    #[error("cannot build the report of the benchmark recordings: {0:#}")]
    Report(anyhow::Error),
    #[error("cannot use the temporary directory {dir}: {source}")]
    Io { dir: String, source: std::io::Error },
}

fn figure(what: &str, value: f64, unit: &str, workload: String) -> Figure {
    Figure {
        what: what.into(),
        value,
        unit: unit.into(),
        workload,
    }
}

fn setup(approach: Approach, n: usize, i: u64) -> Result<RunSetup, BenchError> {
    let model = ModelParams::default();
    let scenario = Scenario::generate(n, test_seed(i), &model)?;
    Ok(RunSetup::builtin(
        approach,
        scenario,
        RobotParams::default(),
        model,
    )?)
}

/// A fixed ANFIS (a seeded random 610-bit string), so the figure needs no knowledge base.
fn anfis() -> Controller {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    train::anfis_genome::controller(&Genome::random(train::anfis_genome::ANFIS_BITS, &mut rng))
}

/// ns per call of `f` over `reps` calls.
fn per_call_ns(reps: usize, mut f: impl FnMut(usize)) -> f64 {
    let t = Instant::now();
    for i in 0..reps {
        f(i);
    }
    t.elapsed().as_nanos() as f64 / reps as f64
}

fn inference(out: &mut Vec<Figure>) {
    let flc = ManualFlc::manual();
    let reps = 200_000;
    let input = |i: usize| (0.05 + (i % 97) as f64 * 0.03, -80.0 + (i % 89) as f64 * 1.8);
    let ns = per_call_ns(reps, |i| {
        let (d, a) = input(i);
        black_box(flc.infer(black_box(d), black_box(a)).outputs);
    });
    out.push(figure(
        "FLC inference (Mamdani, 20 rules)",
        ns,
        "ns",
        format!("{reps} inputs on a 97 x 89 grid"),
    ));
    let net = anfis();
    let ns = per_call_ns(reps, |i| {
        let (d, a) = input(i);
        let obs = Observation {
            distance_m: d,
            angle_deg: a,
            robot: Vec2::zeros(),
            goal: Vec2::new(18.0, 18.0),
            obstacle: Vec2::new(1.0, 1.0),
            obstacle_radius: 0.5,
            robot_radius: 0.05,
        };
        black_box(net.outputs(black_box(&obs), 0.05));
    });
    out.push(figure(
        "ANFIS inference (TSK, 20 rules)",
        ns,
        "ns",
        format!("{reps} inputs, a seeded random 610-bit string"),
    ));
}

fn median(v: &mut [u64]) -> f64 {
    v.sort_unstable();
    if v.is_empty() {
        0.0
    } else {
        v[v.len() / 2] as f64
    }
}

fn decisions(out: &mut Vec<Figure>) -> Result<(), BenchError> {
    let cases = [
        (Approach::Flc, 4),
        (Approach::Flc, 16),
        (Approach::VelocityObstacle, 16),
    ];
    for (approach, n) in cases {
        let scenarios = 10;
        let mut cpu = Vec::new();
        for i in 0..scenarios {
            let s = setup(approach, n, i)?;
            let mut frames: Vec<Frame> = Vec::new();
            let Ok(_) = sim::run(&s, None, &mut frames, sim::RunMode::Recorded);
            cpu.extend(frames.iter().filter_map(|f| match f {
                Frame::Decision(d) => Some(d.cpu_time_ns),
                _ => None,
            }));
        }
        let count = cpu.len();
        out.push(figure(
            &format!("whole decision at N = {n} ({approach}, median recorded CPU time)"),
            median(&mut cpu) / 1e3,
            "us",
            format!(
                "{count} decisions of {approach} on test scenarios 0-{}",
                scenarios - 1
            ),
        ));
    }
    Ok(())
}

fn runs(out: &mut Vec<Figure>, dir: &Path) -> Result<(), BenchError> {
    let mut s = setup(Approach::Flc, 16, 0)?;
    s.cpu_timing = false;
    let traj = s.trajectory();
    let reps = 200;
    let ns = per_call_ns(reps, |_| {
        let Ok(r) = sim::run(&s, Some(&traj), &mut NullSink, sim::RunMode::Unrecorded);
        black_box(r.summary.travel_time_s);
    });
    out.push(figure(
        "one run, not recorded (flc, N = 16, trajectory shared)",
        ns / 1e3,
        "us",
        format!("{reps} runs of test scenario 0"),
    ));
    let path = dir.join("bench-run.mcap");
    let reps = 30;
    let t = Instant::now();
    for _ in 0..reps {
        let mut sink = McapSink::create(&path)?;
        let r = sim::run(&s, None, &mut sink, sim::RunMode::Recorded)?;
        sink.finish()?;
        black_box(r.summary.travel_time_s);
    }
    out.push(figure(
        "one run, recorded to MCAP (flc, N = 16)",
        t.elapsed().as_nanos() as f64 / reps as f64 / 1e3,
        "us",
        format!("{reps} runs of test scenario 0, trajectory, simulation and zstd MCAP file"),
    ));
    Ok(())
}

fn training(out: &mut Vec<Figure>) -> Result<(), BenchError> {
    let mut o = TrainOptions::paper(Approach::GaFlc, 16, 1);
    o.ga.generations = 3;
    o.fitness = FitnessKind::Eq20;
    let stop = crate::interrupt::Stop::new();
    let t = Instant::now();
    let trained = train::train(&o, &stop, |_| true)?;
    let secs = t.elapsed().as_secs_f64();
    let s = &trained.summary;
    out.push(figure(
        "training throughput: simulated runs (ga-flc, N = 16)",
        s.simulated_runs as f64 / secs,
        "runs/s",
        format!(
            "population 60, 3 generations, 100 training scenarios: {} simulated + {} answered from the decision trees in {secs:.2} s",
            s.simulated_runs, s.reused_runs
        ),
    ));
    out.push(figure(
        "training throughput: evaluated runs (ga-flc, N = 16)",
        (s.simulated_runs + s.reused_runs) as f64 / secs,
        "runs/s",
        "the same training, simulated and reused runs together".into(),
    ));
    Ok(())
}

fn replay(out: &mut Vec<Figure>, dir: &Path) -> Result<(), BenchError> {
    let mut files = Vec::new();
    for (k, a) in [Approach::Default, Approach::Flc, Approach::PotentialField]
        .into_iter()
        .enumerate()
    {
        for n in [4, 8, 12, 16] {
            for i in 0..10 {
                let mut s = setup(a, n, i)?;
                s.cpu_timing = false;
                let path = dir.join(format!("bench-{k}-{n}-{i}.mcap"));
                let mut sink = McapSink::create(&path)?;
                sim::run(&s, None, &mut sink, sim::RunMode::Recorded)?;
                sink.finish()?;
                files.push(path);
            }
        }
    }
    let rrd = dir.join("bench.rrd");
    let t = Instant::now();
    let stats = crate::replay::replay_files(&files, &rrd)?;
    let secs = t.elapsed().as_secs_f64();
    out.push(figure(
        "replay --save throughput (messages, reading included)",
        stats.messages as f64 / secs,
        "msg/s",
        format!(
            "{} recordings (default, flc, potential-field x N 4-16 x 10 test scenarios), {} messages in {secs:.3} s",
            stats.files, stats.messages
        ),
    ));
    out.push(figure(
        "replay --save throughput (Rerun rows)",
        stats.rows as f64 / secs,
        "rows/s",
        format!("{} rows", stats.rows),
    ));
    Ok(())
}

/// Records `count` runs: the four approaches without a knowledge base x N 4-16 x test
/// scenarios 0.. (in parallel; CPU timing off).
fn record_runs(dir: &Path, count: usize) -> Result<Vec<std::path::PathBuf>, BenchError> {
    use rayon::prelude::*;
    let approaches = [
        Approach::Default,
        Approach::Flc,
        Approach::PotentialField,
        Approach::VelocityObstacle,
    ];
    let per_case = count.div_ceil(approaches.len() * 4) as u64;
    let mut runs = Vec::with_capacity(count);
    for a in approaches {
        for n in [4, 8, 12, 16] {
            runs.extend((0..per_case).map(|i| (a, n, i)));
        }
    }
    runs.truncate(count);
    runs.par_iter()
        .map(|&(a, n, i)| {
            let mut s = setup(a, n, i)?;
            s.cpu_timing = false;
            let path = dir.join(format!("{a}-n{n}-{i}.mcap"));
            crate::record::record_run(&s, &path)?;
            Ok(path)
        })
        .collect()
}

fn export(out: &mut Vec<Figure>, dir: &Path) -> Result<(), BenchError> {
    let runs = dir.join("export-runs");
    let io = |source| BenchError::Io {
        dir: runs.display().to_string(),
        source,
    };
    std::fs::create_dir_all(&runs).map_err(io)?;
    let count = 560;
    let files = record_runs(&runs, count)?;
    let bytes: u64 = files
        .iter()
        .filter_map(|f| std::fs::metadata(f).ok())
        .map(|m| m.len())
        .sum();
    report_page(out, &runs, count)?;
    for format in [crate::export::Format::Parquet, crate::export::Format::Csv] {
        let target = dir.join(format!("export-{}", format.extension()));
        let t = Instant::now();
        let e = crate::export::export(std::slice::from_ref(&runs), &target, format, true)?;
        let secs = t.elapsed().as_secs_f64();
        let rows: Vec<String> = e.rows.iter().map(|(t, n)| format!("{n} {t}")).collect();
        out.push(figure(
            &format!("export of {count} runs to {}", format.extension()),
            secs,
            "s",
            format!(
                "{count} recordings ({:.1} MB: default, flc, potential-field, velocity-obstacle x N 4-16 x 35 test scenarios), read, tabled and written: {} rows",
                bytes as f64 / 1e6,
                rows.join(", ")
            ),
        ));
    }
    Ok(())
}

/// The size of `report.html` of the `count` runs recorded in `runs` (the paper's experiment
/// has as many: 4 cases x 7 approaches x 20 scenarios), and the time to build it.
fn report_page(out: &mut Vec<Figure>, runs: &Path, count: usize) -> Result<(), BenchError> {
    let t = Instant::now();
    let (report, recs) = crate::experiment::report::build(runs).map_err(BenchError::Report)?;
    let page =
        crate::experiment::render::html::report_html(&report, &recs).map_err(BenchError::Report)?;
    let secs = t.elapsed().as_secs_f64();
    out.push(figure(
        &format!("report.html of {count} runs: size"),
        page.len() as f64 / 1e6,
        "MB",
        format!(
            "the runs of the export figure (4 approaches x N 4-16 x 35 test scenarios): Table 2, {} comparisons, every run's path and row inline (target: under 3 MB); report and page built in {secs:.2} s",
            report.comparisons.len()
        ),
    ));
    Ok(())
}

/// Runs every benchmark; `dir` holds the temporary files.
pub fn run_all(dir: &Path) -> Result<Vec<Figure>, BenchError> {
    let mut out = Vec::new();
    inference(&mut out);
    decisions(&mut out)?;
    runs(&mut out, dir)?;
    training(&mut out)?;
    replay(&mut out, dir)?;
    export(&mut out, dir)?;
    Ok(out)
}

/// The figures as a Markdown table.
pub fn table(figures: &[Figure]) -> String {
    let mut s = String::from("| what | value | unit | workload |\n|---|---|---|---|\n");
    for f in figures {
        let v = if f.value >= 100.0 {
            format!("{:.0}", f.value)
        } else {
            format!("{:.2}", f.value)
        };
        s += &format!("| {} | {v} | {} | {} |\n", f.what, f.unit, f.workload);
    }
    s
}
