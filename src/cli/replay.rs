//! `navrec replay`: stream recordings to a Rerun viewer or save them as an .rrd.

use std::path::PathBuf;

use anyhow::Context;

use super::Exit;
use crate::replay::{self, Target};

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("target").args(["spawn", "connect", "save"])))]
pub struct Args {
    /// Recordings (.mcap) to replay; each goes under `/n<N>/s<seed>/<approach>` (the file
    /// stem when an approach repeats on a scenario), the world of a scenario once.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Spawn a Rerun viewer from PATH, bound to 127.0.0.1 (the default when one is installed).
    #[arg(long)]
    pub spawn: bool,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL")]
    pub connect: Option<String>,
    /// Write an .rrd file instead (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "OUT.rrd")]
    pub save: Option<PathBuf>,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let started = std::time::Instant::now();
    let recs = replay::read_all(&a.files)?;
    recs.iter().for_each(super::print_warnings);
    let target = match (a.connect, a.save) {
        (Some(url), _) => Target::Connect(url),
        (_, Some(p)) => Target::Save(p),
        _ => Target::Spawn,
    };
    let stats = match &target {
        Target::Save(p) => replay::save(&recs, p).context("replay failed"),
        t => replay::replay(&recs, t).context("replay failed"),
    }?;
    let to = match &target {
        Target::Spawn => "the spawned viewer".to_string(),
        Target::Connect(u) => u.clone(),
        Target::Save(p) => p.display().to_string(),
    };
    eprintln!(
        "{} in {:.2} s",
        stats.summary(&to),
        started.elapsed().as_secs_f64()
    );
    Ok(Exit::Ok)
}
