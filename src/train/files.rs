//! Training into files: the knowledge base and its training recording (`X.json` and
//! `X.train.mcap`, written one iteration per chunk so that a killed training can be
//! recovered). What `navrec train` and `navrec experiment --retrain` both run.

use crate::interrupt::Stop;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use super::{kb, topics, TrainConfigMsg, TrainOptions, TrainProgressMsg, TrainResultMsg, Trained};
use crate::record::{McapWriter, TopicSpec};

/// How a training recording's name ends.
const TRAINING_SUFFIX: &str = ".train.mcap";

/// Whether `path` names a training recording (`*.train.mcap`), not a run's recording.
pub fn is_training_recording(path: &Path) -> bool {
    path.to_string_lossy().ends_with(TRAINING_SUFFIX)
}

/// Whether `path` names a run's recording: `*.mcap` but not a training recording.
pub fn is_run_recording(path: &Path) -> bool {
    path.extension().is_some_and(|x| x == "mcap") && !is_training_recording(path)
}

/// The training recording's path for a knowledge-base path: `X.json` -> `X.train.mcap`.
pub fn recording_path(kb: &Path) -> PathBuf {
    let stem = match kb.extension() {
        Some(e) if e == "json" => kb.with_extension(""),
        _ => kb.to_path_buf(),
    };
    let mut s = stem.into_os_string();
    s.push(TRAINING_SUFFIX);
    PathBuf::from(s)
}

/// What a training wrote.
pub struct TrainedFiles {
    pub trained: Trained,
    pub kb_path: PathBuf,
    pub recording_path: PathBuf,
    /// SHA-256 of the knowledge-base file.
    pub digest: String,
}

/// Trains `opts` and writes the knowledge base to `kb_path` and the training recording
/// beside it. `threads` sets the worker threads (default: all); `on_progress` sees every
/// iteration. `stop` (the command line's Ctrl-C) stops between iterations; the best
/// knowledge base so far is written, marked interrupted.
pub fn train_to_files(
    opts: &TrainOptions,
    kb_path: &Path,
    threads: Option<usize>,
    mut on_progress: impl FnMut(&TrainProgressMsg) + Send,
    stop: &Stop,
) -> anyhow::Result<TrainedFiles> {
    if kb_path.is_dir() {
        bail!("output {} is a directory", kb_path.display());
    }
    let rec_path = recording_path(kb_path);
    // Created first, so that an unwritable output fails before any training.
    let mut writer = open_recording(&rec_path, opts)?;
    // A scope opened by an experiment around it is shared: its Ctrl-C stops both.
    let _scope = stop.scope();
    let mut write_error: Option<anyhow::Error> = None;
    let mut last = 0usize;
    let mut progress = |m: &TrainProgressMsg| -> bool {
        last = m.iteration;
        on_progress(m);
        // Each iteration goes to the file at once (its own chunk), so a killed training
        // leaves its progress for `navrec recover`.
        let r = serde_json::to_vec(m)
            .map_err(anyhow::Error::from)
            .and_then(|b| {
                writer.write(topics::PROGRESS, m.iteration as f64, &b)?;
                Ok(writer.flush()?)
            });
        match r {
            Ok(()) => true,
            Err(e) => {
                write_error = Some(e);
                false
            }
        }
    };
    let trained = match threads {
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .context("cannot start the worker threads")?;
            pool.install(|| super::train(opts, stop, &mut progress))
        }
        None => super::train(opts, stop, &mut progress),
    };
    let trained = trained?;
    if let Some(e) = write_error {
        return Err(e.context(format!("cannot write {}", rec_path.display())));
    }
    let digest = write_result(&mut writer, &trained, kb_path, last)?;
    writer.finish()?;
    Ok(TrainedFiles {
        trained,
        kb_path: kb_path.to_path_buf(),
        recording_path: rec_path,
        digest,
    })
}

/// Creates the training recording at `path` with its topics and writes the configuration.
fn open_recording(path: &Path, opts: &TrainOptions) -> anyhow::Result<McapWriter> {
    let specs: Vec<TopicSpec> = super::schemas()
        .into_iter()
        .map(|(topic, name, schema)| TopicSpec {
            topic: topic.into(),
            schema_name: name.into(),
            schema,
        })
        .collect();
    let mut writer = McapWriter::create(path, &specs)
        .with_context(|| format!("cannot create training recording {}", path.display()))?;
    let config = opts.config();
    writer.write(topics::CONFIG, 0.0, &serde_json::to_vec(&config)?)?;
    writer.flush()?;
    Ok(writer)
}

/// Writes the knowledge base to `kb_path` (atomically) and its result message and copy as
/// an attachment into the training recording; returns the file's digest.
fn write_result(
    writer: &mut McapWriter,
    trained: &Trained,
    kb_path: &Path,
    last: usize,
) -> anyhow::Result<String> {
    let text = trained.kb.to_json()?;
    crate::atomic::write(kb_path, text.as_bytes())?;
    let digest = kb::digest(text.as_bytes());
    let result = TrainResultMsg {
        kb_id: trained.kb.id.clone(),
        kb_digest: digest.clone(),
        summary: trained.summary.clone(),
    };
    writer.write(
        topics::RESULT,
        (last + 1) as f64,
        &serde_json::to_vec(&result)?,
    )?;
    let attach_name = kb_path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "kb.json".into());
    writer.attach(&attach_name, "application/json", text.as_bytes())?;
    Ok(digest)
}

/// A training recording read back: its configuration, every progress message and the kept
/// knowledge base's result (digest and summary).
#[derive(Debug, Clone)]
pub struct TrainingRecording {
    pub path: PathBuf,
    pub config: TrainConfigMsg,
    pub result: TrainResultMsg,
    pub progress: Vec<TrainProgressMsg>,
}

/// Every readable training recording (`*.train.mcap` with a config and a result) that may
/// belong to the runs in `dir`: those in `dir` (written by `experiment --retrain`), then the
/// shipped ones (compiled into the binary: [`kb::shipped`]). Callers match them to runs by the
/// `kb_digest` of `/run/config`.
pub fn training_recordings_for(dir: &Path) -> Vec<TrainingRecording> {
    // A folder that cannot be listed holds no training recording this can read (the report
    // that asks says why the folder cannot be read).
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| is_training_recording(p))
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    let in_dir = paths.into_iter().filter_map(|path| {
        let raw = crate::record::read_mcap_messages(&path, "training").ok()?;
        training_of(raw)
    });
    let shipped = kb::shipped::all().filter_map(|s| {
        let raw = crate::record::mcap_messages_of(s.training, &s.training_path(), "training");
        training_of(raw.ok()?)
    });
    in_dir.chain(shipped).collect()
}

/// A training recording's config, result and progress, if it has a config and a result.
fn training_of(raw: crate::record::RawMcap) -> Option<TrainingRecording> {
    let on = |t: &'static str| raw.messages.iter().filter(move |m| m.topic == t);
    let config: TrainConfigMsg =
        on(topics::CONFIG).find_map(|m| serde_json::from_slice(&m.data).ok())?;
    let result: TrainResultMsg =
        on(topics::RESULT).find_map(|m| serde_json::from_slice(&m.data).ok())?;
    let progress = on(topics::PROGRESS)
        .filter_map(|m| serde_json::from_slice(&m.data).ok())
        .collect();
    Some(TrainingRecording {
        path: raw.path.clone(),
        config,
        result,
        progress,
    })
}
