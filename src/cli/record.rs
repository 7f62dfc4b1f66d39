//! `navrec record`: simulate one run and write it to MCAP.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::options::ModelArgs;
use super::{out, Exit};
use crate::control::Approach;
use crate::params::ModelParams;
use crate::sim::RunSetup;
use crate::world::Scenario;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Approach: default, flc, nn-flc, ga-flc, ga-anfis, potential-field (or a1..a6), or
    /// velocity-obstacle (a7, not in the paper).
    #[arg(long, short = 'a')]
    pub approach: Approach,
    /// Number of obstacles N (0-64; the paper's cases are 4, 8, 12, 16).
    #[arg(long, short = 'n', default_value_t = 8)]
    pub obstacles: usize,
    /// Scenario seed.
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Load the scenario from a JSON file (as printed by `navrec scenario`) instead.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Knowledge base of a learned approach (default: the shipped one for N).
    #[arg(long)]
    pub kb: Option<PathBuf>,
    /// Output file, or - for standard output (default: recordings/<approach>-n<N>-s<seed>.mcap).
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
    /// Record decision CPU times as 0, so that equal runs give byte-identical files.
    #[arg(long)]
    pub no_cpu_time: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Loads and validates a scenario file.
pub fn load_scenario(
    path: &Path,
    model: &ModelParams,
    robot_radius: f64,
) -> anyhow::Result<Scenario> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read scenario file {}", path.display()))?;
    let s: Scenario = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a valid scenario JSON file", path.display()))?;
    s.validate(model, robot_radius)
        .with_context(|| format!("invalid scenario in {}", path.display()))?;
    Ok(s)
}

/// Builds the setup of a run from approach, scenario and options, printing the warning of a
/// knowledge base trained under other options.
pub fn make_setup(
    approach: Approach,
    scenario: Scenario,
    model: ModelParams,
    kb: Option<&Path>,
) -> anyhow::Result<RunSetup> {
    let (setup, warning) =
        crate::setup::run_setup(approach, scenario, model, kb).map_err(|e| match e {
            crate::setup::TemplateError::KbForBuiltin { approach } => anyhow::anyhow!(
                "--kb is only for the learned approaches (nn-flc, ga-flc, ga-anfis), not {approach}"
            ),
            e => e.into(),
        })?;
    if let Some(w) = warning {
        eprintln!("{w}");
    }
    Ok(setup)
}

/// Default output path of a run.
pub fn default_output(approach: Approach, n: usize, seed: Option<u64>) -> PathBuf {
    let name = match seed {
        Some(s) => crate::experiment::run_file_name(approach, n, s),
        None => format!("{}-n{n}-custom.mcap", approach.name()),
    };
    PathBuf::from("recordings").join(name)
}

/// One-line summary.
pub fn summary_line(
    approach: Approach,
    n: usize,
    seed: Option<u64>,
    s: &crate::frame::SummaryMsg,
    path: &Path,
) -> String {
    let seed = seed.map(|s| s.to_string()).unwrap_or_else(|| "-".into());
    format!(
        "{approach} N={n} seed={seed}: {} in {:.3} s, {} steps, {} stalls, {} deadlocks, path {:.2} m, {:.1} us/decision -> {}\n",
        s.outcome,
        s.travel_time_s,
        s.steps,
        s.stalls,
        s.deadlocks,
        s.path_length_m,
        s.cpu_time_ns_mean / 1000.0,
        path.display()
    )
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let model = a.model.model();
    let robot = crate::params::RobotParams::default();
    let scenario = match &a.scenario {
        Some(p) => load_scenario(p, &model, robot.radius_m)?,
        None => Scenario::generate(a.obstacles, a.seed, &model)
            .context("cannot generate the scenario")?,
    };
    let n = scenario.obstacles.len();
    let mut setup = make_setup(a.approach, scenario, model, a.kb.as_deref())?;
    setup.cpu_timing = !a.no_cpu_time;
    let path = match a.output {
        Some(p) => p,
        None => {
            let p = default_output(a.approach, n, setup.scenario.seed);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d)
                    .with_context(|| format!("cannot create {}", d.display()))?;
            }
            p
        }
    };
    let summary = crate::record::record_run(&setup, &path)
        .with_context(|| format!("cannot record {}", path.display()))?;
    // With `-o -` the recording is standard output: the summary goes to standard error.
    let to_stdout = path.as_os_str() == crate::atomic::STDOUT;
    let out = |text: &str| -> anyhow::Result<()> {
        if to_stdout {
            eprint!("{text}");
            Ok(())
        } else {
            out(text)
        }
    };
    if a.json {
        let v = serde_json::json!({
            "approach": a.approach.name(),
            "obstacles": n,
            "seed": setup.scenario.seed,
            "output": path,
            "summary": summary,
        });
        out(&(serde_json::to_string_pretty(&v)? + "\n"))?;
    } else {
        out(&summary_line(
            a.approach,
            n,
            setup.scenario.seed,
            &summary,
            &path,
        ))?;
    }
    Ok(Exit::Ok)
}
