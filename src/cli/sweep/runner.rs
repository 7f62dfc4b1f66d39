//! The CLI's knowledge of a sweep's jobs: a point's options become the command-line words of
//! `navrec experiment` or `navrec train`, parsed by the same clap types as the command line,
//! in-process, and the job is run as that command runs it.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context};
use clap::{Args as _, Parser as _};

use crate::cli::{experiment, train};
use crate::sweep::{self, Job, JobRunner, OptValue};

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

/// The CLI's knowledge of the jobs.
pub struct CliRunner;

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

impl JobRunner for CliRunner {
    fn options(&self, job: Job) -> Vec<String> {
        option_kinds(job).keys().cloned().collect()
    }

    fn check(&self, job: Job, options: &BTreeMap<String, OptValue>) -> anyhow::Result<()> {
        match job {
            Job::Experiment => {
                let a = experiment_args(options)?;
                let model = a.model.model();
                for &n in &a.obstacles {
                    model.world.check(n, model.field_m)?;
                }
                Ok(())
            }
            Job::Train => {
                let a = train_args(options)?;
                let o = train::options(&a)?;
                o.model.world.check(o.case, o.model.field_m)?;
                Ok(())
            }
        }
    }

    fn run(
        &self,
        job: Job,
        options: &BTreeMap<String, OptValue>,
        dir: &Path,
        keep_recordings: bool,
    ) -> anyhow::Result<()> {
        match job {
            Job::Experiment => {
                let mut a = experiment_args(options)?;
                a.out = dir.to_path_buf();
                a.force = true;
                let (_, interrupted) = experiment::run(
                    &a,
                    crate::experiment::Existing::Refuse,
                    experiment::Show::WarningsOnly,
                )?;
                if interrupted {
                    bail!("interrupted");
                }
                if !keep_recordings {
                    sweep::remove_run_recordings(dir)?;
                }
                Ok(())
            }
            Job::Train => {
                let mut a = train_args(options)?;
                a.output = Some(dir.join("kb.json"));
                a.quiet = true;
                train::train_quietly(&a)
            }
        }
    }

    fn command(&self, job: Job, options: &BTreeMap<String, OptValue>, dir: &Path) -> String {
        let mut words = argv(job, options).unwrap_or_default();
        match job {
            Job::Experiment => words.push(format!("-o {}", dir.display())),
            Job::Train => words.push(format!("-o {}", dir.join("kb.json").display())),
        }
        words.join(" ")
    }
}
