//! The knowledge-bases stage: every approach's controller for every case, the learned
//! approaches' knowledge bases trained into the output folder (`Knowledge::Retrain`) or
//! loaded (shipped, or from a folder).

use anyhow::Context;

use super::{Knowledge, Observer, Prepared, Retrain};
use crate::control::Approach;
use crate::interrupt::{Interrupted, Stop};
use crate::params::{ModelParams, RobotParams};
use crate::setup::ApproachTemplate;
use crate::train::TrainRequest;

/// The controllers of an experiment: one per approach and N.
pub struct Controllers(Vec<(Approach, usize, ApproachTemplate)>);

impl Controllers {
    /// The controller of `approach` at N = `n`.
    pub fn get(&self, approach: Approach, n: usize) -> Option<&ApproachTemplate> {
        self.0
            .iter()
            .find(|(a, m, _)| *a == approach && *m == n)
            .map(|x| &x.2)
    }
}

/// Builds every controller of the plan, training first where the spec asks for it; `stop`
/// ends a training cleanly (an [`Interrupted`] error).
pub fn build(
    prepared: &Prepared,
    observer: &dyn Observer,
    stop: &Stop,
) -> anyhow::Result<Controllers> {
    let spec = prepared.spec;
    let robot = RobotParams::default();
    let mut out = Vec::new();
    let mut trainer = None;
    for &n in &spec.obstacles {
        for &ap in &spec.approaches {
            let kb = match &spec.knowledge {
                _ if !ap.is_learned() => None,
                Knowledge::Shipped => None,
                Knowledge::Dir(d) => Some(d.join(crate::train::kb::file_name(ap, n))),
                Knowledge::Retrain(retrain) => {
                    let kb = spec.out.join(crate::train::kb::file_name(ap, n));
                    trainer
                        .get_or_insert_with(|| Trainer {
                            retrain,
                            model: &spec.model,
                            observer,
                            stop,
                            trained: Vec::new(),
                        })
                        .train(ap, n, &kb)?;
                    Some(kb)
                }
            };
            let t = ApproachTemplate::load(ap, n, kb.as_deref(), &robot, &spec.model)?;
            if let Some(w) = t.mismatch_warning() {
                observer.warning(&w);
            }
            out.push((ap, n, t));
        }
    }
    Ok(Controllers(out))
}

/// The trainings of an experiment that retrains: the paper's budgets as changed by
/// `retrain`, on `model`; `trained` names those finished.
struct Trainer<'a> {
    retrain: &'a Retrain,
    model: &'a ModelParams,
    observer: &'a dyn Observer,
    stop: &'a Stop,
    trained: Vec<String>,
}

impl Trainer<'_> {
    /// Trains `ap` for N = `n` into `kb` (and its training recording beside it). A training
    /// cut short by the stop is an [`Interrupted`] error naming the trainings finished
    /// before it.
    fn train(&mut self, ap: Approach, n: usize, kb: &std::path::Path) -> anyhow::Result<()> {
        let r = self.retrain;
        let opts = TrainRequest {
            scenarios: usize::try_from(r.scenarios).context("too many training scenarios")?,
            model: self.model.clone(),
            fitness: r.fitness,
            early_end_penalty: r.early_end_penalty,
            search: r.search,
            ..TrainRequest::paper(ap, n, r.seed)
        }
        .options()?;
        self.observer.training(ap, n, r.scenarios);
        let files = crate::train::files::train_to_files(&opts, kb, None, |_| {}, self.stop)?;
        if files.trained.summary.interrupted || self.stop.requested() {
            let trained = &self.trained;
            return Err(Interrupted(format!(
                "interrupted during the training of {ap} for N = {n}: no run was recorded (a knowledge base whose training was cut short is never used). Finished trainings: {}. The cut-short knowledge base {} is marked interrupted.",
                if trained.is_empty() { "none".to_string() } else { trained.join(", ") },
                kb.display()
            ))
            .into());
        }
        self.trained.push(format!("{ap} N={n}"));
        Ok(())
    }
}
