//! The CLI's knowledge of a sweep's jobs: a point's options are the command-line words of
//! `navrec experiment` or `navrec train`, parsed once by the same clap types as the command
//! line into the library's job (an experiment's spec or a training's options), which the
//! sweep runs itself; and a point as the command a person would type.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context};
use clap::{Args as _, Parser as _};

use crate::cli::{experiment, train};
use crate::experiment::Existing;
use crate::sweep::{Job, JobSyntax, OptValue, PointJob, TRAINED_KB};

/// The experiment's arguments as a parser of their own.
#[derive(Debug, clap::Parser)]
#[command(name = "navrec experiment")]
struct ExperimentCli {
    #[command(flatten)]
    args: experiment::ExperimentArgs,
}

/// The train command's arguments as a parser of their own.
#[derive(Debug, clap::Parser)]
#[command(name = "navrec train")]
struct TrainCli {
    #[command(flatten)]
    args: train::Args,
}

/// The clap command of a job (its arguments only).
fn job_command(job: Job) -> clap::Command {
    let c = clap::Command::new(job.name());
    match job {
        Job::Experiment => experiment::ExperimentArgs::augment_args(c),
        Job::Train => train::Args::augment_args(c),
    }
}

/// The CLI's knowledge of the jobs' text.
pub struct CliSyntax;

/// The options the sweep sets itself (each point writes into its own folder, quietly, on the
/// sweep's threads), which a sweep file may not.
const RESERVED: [&str; 6] = ["out", "output", "force", "quiet", "threads", "help"];

/// A job's long options and whether each is a flag (read from its clap command once).
fn option_kinds(job: Job) -> &'static BTreeMap<String, bool> {
    static KINDS: [std::sync::OnceLock<BTreeMap<String, bool>>; 2] =
        [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
    KINDS[job as usize].get_or_init(|| {
        job_command(job)
            .get_arguments()
            .filter_map(|a| {
                let flag = matches!(a.get_action(), clap::ArgAction::SetTrue);
                a.get_long().map(|l| (l.to_string(), flag))
            })
            .collect()
    })
}

/// The command-line words of a point's options (`--key=value`, a flag as `--key`).
fn argv(job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<Vec<String>> {
    let kinds = option_kinds(job);
    let mut v = vec![format!("navrec {}", job.name())];
    for (k, val) in options {
        let flag = *kinds
            .get(k)
            .with_context(|| format!("unknown option `{k}` for {}", job.name()))?;
        match (val, flag) {
            (OptValue::Flag(true), true) => v.push(format!("--{k}")),
            (OptValue::Flag(false), true) => {}
            (OptValue::Text(t), false) => v.push(format!("--{k}={t}")),
            (OptValue::Flag(b), false) => {
                bail!("`{k}` takes a value, not {b}")
            }
            (OptValue::Text(t), true) => {
                bail!("`{k}` is a flag: give it true or false, not \"{t}\"")
            }
        }
    }
    Ok(v)
}

fn experiment_args(
    options: &BTreeMap<String, OptValue>,
) -> anyhow::Result<experiment::ExperimentArgs> {
    let words = argv(Job::Experiment, options)?;
    let cli =
        ExperimentCli::try_parse_from(&words).map_err(|e| anyhow::anyhow!("{}", first_line(&e)))?;
    Ok(cli.args)
}

fn train_args(options: &BTreeMap<String, OptValue>) -> anyhow::Result<train::Args> {
    let words = argv(Job::Train, options)?;
    let cli =
        TrainCli::try_parse_from(&words).map_err(|e| anyhow::anyhow!("{}", first_line(&e)))?;
    Ok(cli.args)
}

/// A clap error's message without its usage lines.
fn first_line(e: &clap::Error) -> String {
    e.to_string()
        .lines()
        .next()
        .unwrap_or("")
        .trim_start_matches("error: ")
        .to_string()
}

impl JobSyntax for CliSyntax {
    fn options(&self, job: Job) -> Vec<String> {
        option_kinds(job).keys().cloned().collect()
    }

    fn reserved(&self, _job: Job) -> Vec<String> {
        RESERVED.map(String::from).to_vec()
    }

    fn parse(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<PointJob> {
        Ok(match job {
            // The spec's output folder is the point's, given when it runs.
            Job::Experiment => {
                PointJob::Experiment(Box::new(experiment_args(options)?.spec(Existing::Refuse)?))
            }
            Job::Train => PointJob::Train(Box::new(train::options(&train_args(options)?)?)),
        })
    }

    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String {
        // A planned point's options were parsed by these words: they cannot fail here.
        let mut words = argv(job, options).unwrap_or_default();
        match job {
            Job::Experiment => words.push(format!("-o {}", dir.display())),
            Job::Train => words.push(format!("-o {}", dir.join(TRAINED_KB).display())),
        }
        words.join(" ")
    }
}
