//! `navrec bench`: the performance figures of this machine (see `crate::bench`).

use anyhow::Context;

use super::{out, Exit};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print the figures as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let dir = std::env::temp_dir().join(format!("navrec-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    eprintln!("measuring (about a minute) ...");
    let result = crate::bench::run_all(&dir)
        .map_err(anyhow::Error::from)
        .and_then(|mut f| {
            f.extend(crate::bench::sweep::figures(
                &dir.join("sweep"),
                &super::sweep::CliSyntax,
            )?);
            Ok(f)
        });
    let _ = std::fs::remove_dir_all(&dir);
    let figures = result?;
    if a.json {
        out(&(serde_json::to_string_pretty(&figures)? + "\n"))?;
    } else {
        out(&crate::bench::table(&figures))?;
    }
    Ok(Exit::Ok)
}
