//! A sweep as Slurm job arrays: points packed into tasks of about `--task-minutes` of work,
//! the tasks split into arrays of at most `MaxArraySize` (each numbered from 0), one sbatch
//! script per array under `DIR/slurm/`, a log per task in `DIR/logs/%A_%a.out`, and a merge
//! job that runs the report once every array has ended (`afterany`). The scripts run only
//! navrec's own `sweep task` and `sweep report`: nothing from the sweep file reaches a shell.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

use super::{ArrayBlock, Job, JobSyntax, Manifest, OptValue};
use crate::control::Approach;

/// The arrays of `tasks` tasks: consecutive blocks of at most `max` tasks.
pub fn blocks(tasks: usize, max: usize) -> Vec<ArrayBlock> {
    let max = max.max(1);
    (0..tasks)
        .step_by(max)
        .map(|offset| ArrayBlock {
            offset,
            tasks: max.min(tasks - offset),
        })
        .collect()
}

/// How points are packed into tasks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Packing {
    /// Exactly K points per task.
    PointsPerTask(usize),
    /// About M minutes of estimated work per task (on one core of `cpus` per task).
    TaskMinutes { minutes: f64, cpus: usize },
}

/// Number of simulated runs of a point, a rough measure of its work: a training's
/// population x generations x scenarios (or epochs x scenarios), plus the experiment's runs.
/// The defaults are the paper's budgets (docs/TRAINING.md, What each method does).
pub fn estimated_runs(job: Job, options: &std::collections::BTreeMap<String, OptValue>) -> f64 {
    let num = |k: &str, d: f64| -> f64 {
        match options.get(k) {
            Some(OptValue::Text(t)) => t.parse().unwrap_or(d),
            _ => d,
        }
    };
    let list_len = |k: &str, d: usize| -> f64 {
        match options.get(k) {
            Some(OptValue::Text(t)) => t.split(',').filter(|s| !s.trim().is_empty()).count() as f64,
            _ => d as f64,
        }
    };
    let flag = |k: &str| matches!(options.get(k), Some(OptValue::Flag(true)));
    // Paper budgets: ga-flc 60 x 90, ga-anfis 180 x 190, nn-flc 50 epochs; 100 scenarios.
    let training = |approach: Option<Approach>, scenarios: f64| -> f64 {
        match approach {
            Some(Approach::GaFlc) => num("population", 60.0) * num("generations", 90.0) * scenarios,
            Some(Approach::GaAnfis) => {
                num("population", 180.0) * num("generations", 190.0) * scenarios
            }
            _ => num("epochs", 50.0) * scenarios,
        }
    };
    match job {
        Job::Train => {
            let a = match options.get("approach") {
                Some(OptValue::Text(t)) => Approach::parse(t),
                _ => Some(Approach::GaFlc),
            };
            training(a, num("scenarios", 100.0))
        }
        Job::Experiment => {
            let cases = list_len("obstacles", 4);
            let approaches = list_len("approaches", 7);
            let runs = cases * approaches * num("test", 20.0);
            let trainings = if flag("retrain") {
                let learned: Vec<Approach> = match options.get("approaches") {
                    Some(OptValue::Text(t)) => t.split(',').filter_map(Approach::parse).collect(),
                    _ => vec![Approach::NnFlc, Approach::GaFlc, Approach::GaAnfis],
                };
                cases
                    * learned
                        .into_iter()
                        .filter(|a| a.is_learned())
                        .map(|a| training(Some(a), num("train", 100.0)))
                        .sum::<f64>()
            } else {
                0.0
            };
            // A recorded run costs about as much as 100 unrecorded training runs.
            trainings + 100.0 * runs
        }
    }
}

/// Simulated runs per second on one core: a conservative figure for planning (`navrec
/// bench` measures about 10,000 per core here; clusters' cores are usually faster).
pub const RUNS_PER_CORE_S: f64 = 5_000.0;

/// Packs the points into tasks in their order.
pub fn pack(m: &Manifest, packing: Packing) -> Vec<Vec<usize>> {
    match packing {
        Packing::PointsPerTask(k) => (0..m.points.len())
            .collect::<Vec<_>>()
            .chunks(k.max(1))
            .map(<[usize]>::to_vec)
            .collect(),
        Packing::TaskMinutes { minutes, cpus } => {
            let budget = minutes * 60.0 * RUNS_PER_CORE_S * cpus.max(1) as f64;
            let mut tasks: Vec<Vec<usize>> = Vec::new();
            let mut load = 0.0;
            for (i, p) in m.points.iter().enumerate() {
                let cost = estimated_runs(m.spec.job, &p.options);
                match tasks.last_mut() {
                    Some(t) if load + cost <= budget => {
                        t.push(i);
                        load += cost;
                    }
                    _ => {
                        tasks.push(vec![i]);
                        load = cost;
                    }
                }
            }
            tasks
        }
    }
}

/// The submission options of `navrec sweep slurm`.
#[derive(Debug, Clone)]
pub struct SubmitOptions {
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus_per_task: usize,
    /// `%K`: at most K tasks of an array at once.
    pub max_parallel: Option<usize>,
    pub dry_run: bool,
    /// The navrec binary the tasks run.
    pub navrec: PathBuf,
    /// The working directory of the tasks (relative paths in the sweep file resolve there).
    pub chdir: PathBuf,
    /// The tasks keep their points' per-run recordings.
    pub keep_recordings: bool,
}

/// One submitted (or, with `--dry-run`, planned) sbatch call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    pub script: String,
    pub array: Option<String>,
    pub job_id: Option<String>,
    pub args: Vec<String>,
}

/// Quotes a word for a POSIX shell script.
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@%".contains(c))
    {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The array list of `tasks` (sorted global task numbers) inside one block: `0-3` or
/// `1,3,5`, with `%K` when throttled.
pub fn array_list(indices: &[usize], max_parallel: Option<usize>) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", indices[i], indices[j])
        } else {
            indices[i].to_string()
        });
        i = j + 1;
    }
    let mut s = parts.join(",");
    if let Some(k) = max_parallel {
        s += &format!("%{k}");
    }
    s
}

/// The `#SBATCH` lines every script shares.
fn directives(o: &SubmitOptions, name: &str, log: &Path) -> String {
    let mut s = String::new();
    s += &format!("#SBATCH --job-name={}\n", shell_quote(name));
    s += &format!("#SBATCH --output={}\n", shell_quote(&log.to_string_lossy()));
    s += &format!(
        "#SBATCH --chdir={}\n",
        shell_quote(&o.chdir.to_string_lossy())
    );
    s += &format!("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={}\n", shell_quote(p));
    }
    if let Some(t) = &o.time {
        s += &format!("#SBATCH --time={}\n", shell_quote(t));
    }
    s
}

/// The script of array `k` (tasks `offset..offset + tasks`).
pub fn array_script(dir: &Path, k: usize, block: &ArrayBlock, o: &SubmitOptions) -> String {
    let mut s = String::from("#!/bin/sh\n");
    s += &directives(
        o,
        &format!("navrec-sweep-{k}"),
        &dir.join("logs").join("%A_%a.out"),
    );
    s += &format!(
        "# Array {k}: tasks {} to {} of the manifest (array index + {}).\n",
        block.offset,
        block.offset + block.tasks - 1,
        block.offset
    );
    s += &format!(
        "exec {} sweep task {} --offset {}{}\n",
        shell_quote(&o.navrec.to_string_lossy()),
        shell_quote(&dir.to_string_lossy()),
        block.offset,
        if o.keep_recordings {
            " --keep-recordings"
        } else {
            ""
        }
    );
    s
}

/// The merge job's script: the merged report.
pub fn merge_script(dir: &Path, o: &SubmitOptions) -> String {
    let mut s = String::from("#!/bin/sh\n");
    let merge = SubmitOptions {
        cpus_per_task: 1,
        ..o.clone()
    };
    s += &directives(
        &merge,
        "navrec-sweep-merge",
        &dir.join("logs").join("merge_%j.out"),
    );
    s += &format!(
        "exec {} sweep report {}\n",
        shell_quote(&o.navrec.to_string_lossy()),
        shell_quote(&dir.to_string_lossy())
    );
    s
}

/// `MaxArraySize` from `scontrol show config` (the largest array index is one less).
pub fn max_array_size() -> anyhow::Result<usize> {
    let out = Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .context("cannot run `scontrol show config` (navrec sweep slurm needs Slurm's scontrol and sbatch on the PATH)")?;
    if !out.status.success() {
        bail!(
            "`scontrol show config` failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    parse_max_array_size(&String::from_utf8_lossy(&out.stdout))
        .context("`scontrol show config` does not say MaxArraySize")
}

/// The `MaxArraySize = N` line of `scontrol show config`.
pub fn parse_max_array_size(text: &str) -> Option<usize> {
    text.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
    })
}

/// Runs `sbatch --parsable ARGS SCRIPT` and returns the job id; a failure is loud.
fn sbatch(args: &[String], script: &Path) -> anyhow::Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .context("cannot run sbatch (navrec sweep slurm needs Slurm's sbatch on the PATH; use --dry-run to only write the scripts)")?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "sbatch {} {} failed ({}): {}",
            args.join(" "),
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    // `--parsable` prints `jobid` or `jobid;cluster`.
    let id = stdout.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch {} printed no job id ({:?}): the sweep was not submitted",
            script.display(),
            stdout.trim()
        );
    }
    Ok(id)
}

/// Writes the scripts and submits the arrays holding `tasks` (every task, or with
/// `--resume` those with a failed or missing point), then the merge job.
pub fn submit(
    dir: &Path,
    m: &Manifest,
    tasks: &[usize],
    o: &SubmitOptions,
) -> anyhow::Result<Vec<Submission>> {
    let sdir = dir.join("slurm");
    std::fs::create_dir_all(&sdir).with_context(|| format!("cannot create {}", sdir.display()))?;
    std::fs::create_dir_all(dir.join("logs"))
        .with_context(|| format!("cannot create {}", dir.join("logs").display()))?;
    let mut subs = Vec::new();
    for (k, block) in m.arrays.iter().enumerate() {
        let script = sdir.join(format!("array-{k}.sbatch"));
        crate::atomic::write(&script, array_script(dir, k, block, o).as_bytes())?;
        let local: Vec<usize> = tasks
            .iter()
            .filter(|&&t| t >= block.offset && t < block.offset + block.tasks)
            .map(|t| t - block.offset)
            .collect();
        if local.is_empty() {
            continue;
        }
        let array = array_list(&local, o.max_parallel);
        let args = vec![format!("--array={array}")];
        let job_id = if o.dry_run {
            None
        } else {
            Some(sbatch(&args, &script)?)
        };
        subs.push(Submission {
            script: script.to_string_lossy().into(),
            array: Some(array),
            job_id,
            args,
        });
    }
    let merge = sdir.join("merge.sbatch");
    crate::atomic::write(&merge, merge_script(dir, o).as_bytes())?;
    let deps: Vec<String> = subs.iter().filter_map(|s| s.job_id.clone()).collect();
    let args = if o.dry_run {
        vec!["--dependency=afterany:<array job ids>".to_string()]
    } else if deps.is_empty() {
        Vec::new()
    } else {
        vec![format!("--dependency=afterany:{}", deps.join(":"))]
    };
    let job_id = if o.dry_run {
        None
    } else {
        Some(sbatch(&args, &merge)?)
    };
    subs.push(Submission {
        script: merge.to_string_lossy().into(),
        array: None,
        job_id,
        args,
    });
    let log = sdir.join("submissions.json");
    // The log of earlier submissions is kept: a log that cannot be read is an error, not
    // replaced by this submission alone.
    let mut all: Vec<Vec<Submission>> = match std::fs::read_to_string(&log) {
        Ok(t) => serde_json::from_str(&t)
            .with_context(|| format!("{} is not a submissions log", log.display()))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => bail!("cannot read {}: {e}", log.display()),
    };
    all.push(subs.clone());
    crate::atomic::write(
        &log,
        (serde_json::to_string_pretty(&all)? + "\n").as_bytes(),
    )?;
    Ok(subs)
}

/// A sweep as submitted (or, with `--dry-run`, planned) by [`submit_file`] or [`resubmit`].
#[derive(Debug, Clone)]
pub struct Submitted {
    pub manifest: Manifest,
    /// `MaxArraySize` (with `--dry-run` where Slurm cannot tell: 1001, its default).
    pub max_array: usize,
    pub submissions: Vec<Submission>,
}

/// `MaxArraySize` of the cluster; for a dry run Slurm's default 1001 where it cannot be
/// asked.
fn array_limit(o: &SubmitOptions) -> anyhow::Result<usize> {
    if o.dry_run {
        Ok(max_array_size().unwrap_or(1001))
    } else {
        max_array_size()
    }
}

/// `dir` as an absolute path (the scripts run elsewhere).
fn absolute(dir: &Path) -> anyhow::Result<PathBuf> {
    Ok(if dir.is_absolute() {
        dir.to_path_buf()
    } else {
        std::env::current_dir()?.join(dir)
    })
}

/// Plans the sweep file `file` into the folder `dir` as arrays of tasks packed by
/// `packing`, writes its manifest (into a folder of another sweep only with `force`) and
/// submits every task, then the merge job.
pub fn submit_file(
    file: &Path,
    dir: &Path,
    syntax: &dyn JobSyntax,
    packing: Packing,
    force: bool,
    o: &SubmitOptions,
) -> anyhow::Result<Submitted> {
    let mut m = super::plan_file(file, syntax)?.manifest;
    m.tasks = pack(&m, packing);
    let max_array = array_limit(o)?;
    m.arrays = blocks(m.tasks.len(), max_array);
    super::write_manifest(dir, &m, force)?;
    let tasks: Vec<usize> = (0..m.tasks.len()).collect();
    let submissions = submit(&absolute(dir)?, &m, &tasks, o)?;
    Ok(Submitted {
        manifest: m,
        max_array,
        submissions,
    })
}

/// Submits the tasks of the sweep folder `dir` that hold a failed or missing point, then
/// the merge job; None when every point is done.
pub fn resubmit(dir: &Path, o: &SubmitOptions) -> anyhow::Result<Option<Submitted>> {
    let m = super::read_manifest(dir)?;
    let tasks = super::status(dir, &m).tasks_to_rerun;
    if tasks.is_empty() {
        return Ok(None);
    }
    let max_array = array_limit(o)?;
    if m.arrays.iter().any(|b| b.tasks > max_array) {
        bail!("the sweep's arrays were planned for a larger MaxArraySize than this cluster's {max_array}");
    }
    let submissions = submit(&absolute(dir)?, &m, &tasks, o)?;
    Ok(Some(Submitted {
        manifest: m,
        max_array,
        submissions,
    }))
}
