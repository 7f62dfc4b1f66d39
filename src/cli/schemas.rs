//! `navrec schemas`: write (or print) the JSON Schemas of every recorded message.

use std::path::PathBuf;

use anyhow::Context;

use super::{out, Exit};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory to write the schema files to (prints them if absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// File name of a topic's schema, e.g. `/run/config` -> `run.config.schema.json`.
pub fn file_name(topic: &str) -> String {
    format!(
        "{}.schema.json",
        topic.trim_start_matches('/').replace('/', ".")
    )
}

/// Every schema navrec writes: run topics and any others registered by later layers.
pub fn all() -> Vec<(String, serde_json::Value)> {
    let mut all: Vec<(String, serde_json::Value)> = crate::frame::schemas()
        .into_iter()
        .chain(crate::train::schemas())
        .map(|(topic, _, s)| (file_name(topic), s))
        .chain([("kb.schema.json".to_string(), crate::train::kb_schema())])
        .collect();
    all.extend(crate::analysis::schemas());
    all
}

pub fn run(a: Args) -> anyhow::Result<Exit> {
    let schemas = all();
    match a.out {
        Some(dir) => {
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            for (name, s) in schemas {
                let p = dir.join(&name);
                crate::atomic::write(&p, (serde_json::to_string_pretty(&s)? + "\n").as_bytes())?;
            }
        }
        None => {
            for (name, s) in schemas {
                out(&format!(
                    "// {name}\n{}\n",
                    serde_json::to_string_pretty(&s)?
                ))?;
            }
        }
    }
    Ok(Exit::Ok)
}
