//! The execute stage: every planned run recorded into the output folder, in parallel.

use crate::interrupt::Stop;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::{Controllers, Plan, PlannedRun, MANIFEST};
use crate::params::RobotParams;
use crate::record::McapSink;
use crate::sim::RunSetup;
use crate::world::{ObstacleTrajectory, Scenario};

/// What a setup's obstacle trajectory depends on ([`RunSetup::trajectory`]'s inputs).
fn trajectory_key(s: &RunSetup) -> (Scenario, [u64; 3]) {
    let (field, substep, horizon) = s.trajectory_params();
    (
        s.scenario.clone(),
        [field, substep, horizon].map(f64::to_bits),
    )
}

/// Result of running a plan.
#[derive(Debug, Clone)]
pub struct Recorded {
    pub written: Vec<PathBuf>,
    pub interrupted: bool,
}

/// Runs every planned recording into `dir` in parallel (each file is written atomically),
/// calling `progress` after each run. Stops early (keeping what was written) when `stop`
/// becomes true. The controllers come from `controllers` (one per approach and N).
pub fn execute(
    plan: &Plan,
    dir: &Path,
    controllers: &Controllers,
    stop: &Stop,
    progress: &(dyn Fn(&PlannedRun) + Sync),
) -> anyhow::Result<Recorded> {
    crate::atomic::write(
        &dir.join(MANIFEST),
        (serde_json::to_string_pretty(plan)? + "\n").as_bytes(),
    )?;
    let results: Vec<anyhow::Result<Option<PathBuf>>> = scenario_groups(&plan.runs)
        .par_iter()
        .flat_map_iter(|group| {
            // The runs of one scenario share its obstacle trajectory: it depends on the
            // scenario and the model only, and computing it was a fifth of the time.
            let mut shared: Option<Shared> = None;
            group
                .iter()
                .map(|r| {
                    if stop.requested() {
                        return Ok(None);
                    }
                    let path = record(plan, dir, controllers, r, &mut shared)?;
                    progress(r);
                    Ok(Some(path))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let mut written = Vec::new();
    for r in results {
        if let Some(p) = r? {
            written.push(p);
        }
    }
    Ok(Recorded {
        interrupted: written.len() < plan.runs.len(),
        written,
    })
}

/// An obstacle trajectory with what it was computed from.
type Shared = ((Scenario, [u64; 3]), ObstacleTrajectory);

/// The plan's runs cut into the groups of one scenario each (consecutive in the plan).
fn scenario_groups(runs: &[PlannedRun]) -> Vec<&[PlannedRun]> {
    let mut groups: Vec<&[PlannedRun]> = Vec::new();
    let mut rest = runs;
    while let Some(first) = rest.first() {
        let len = rest
            .iter()
            .take_while(|r| r.obstacles == first.obstacles && r.seed == first.seed)
            .count();
        let (group, tail) = rest.split_at(len);
        groups.push(group);
        rest = tail;
    }
    groups
}

/// Records the run `r` into `dir`, reusing the scenario's obstacle trajectory in `shared`
/// when the run's setup has the same inputs; returns the recording's path.
fn record(
    plan: &Plan,
    dir: &Path,
    controllers: &Controllers,
    r: &PlannedRun,
    shared: &mut Option<Shared>,
) -> anyhow::Result<PathBuf> {
    let robot = RobotParams::default();
    let t = controllers.get(r.approach, r.obstacles).ok_or_else(|| {
        anyhow::anyhow!("no controller for {} at N = {}", r.approach, r.obstacles)
    })?;
    let sc = Scenario::generate(r.obstacles, r.seed, &plan.model)?;
    let setup = t.setup(sc, &robot, &plan.model);
    let key = trajectory_key(&setup);
    if !shared.as_ref().is_some_and(|(k, _)| *k == key) {
        *shared = Some((key, setup.trajectory()));
    }
    let traj = shared.as_ref().map(|(_, traj)| traj);
    let path = dir.join(&r.file);
    let mut sink = McapSink::create(&path)?;
    crate::sim::run(&setup, traj, &mut sink, crate::sim::RunMode::Recorded)?;
    sink.finish()?;
    Ok(path)
}
