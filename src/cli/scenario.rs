//! `navrec scenario`: print a generated scenario as JSON.

use anyhow::Context;

use super::{out, Exit};
use crate::params::ModelParams;
use crate::world::Scenario;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of obstacles N (0-64).
    #[arg(long, short = 'n', default_value_t = 8)]
    pub obstacles: usize,
    /// Scenario seed.
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub world: super::options::WorldArgs,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let model = ModelParams {
        world: a.world.world(),
        ..ModelParams::default()
    };
    let s =
        Scenario::generate(a.obstacles, a.seed, &model).context("cannot generate the scenario")?;
    out(&(serde_json::to_string_pretty(&s)? + "\n"))?;
    Ok(Exit::Ok)
}
