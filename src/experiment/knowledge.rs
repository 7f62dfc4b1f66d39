//! The knowledge-bases stage: every approach's controller for every case, the learned
//! approaches' knowledge bases trained into the output folder (`Knowledge::Retrain`) or
//! loaded (shipped, or from a folder).

use anyhow::Context;

use super::{Knowledge, Observer, Prepared, Retrain};
use crate::control::Approach;
use crate::interrupt::Interrupted;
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

/// Builds every controller of the plan, training first where the spec asks for it.
pub fn build(prepared: &Prepared, observer: &dyn Observer) -> anyhow::Result<Controllers> {
    let spec = prepared.spec;
    let robot = RobotParams::default();
    let mut out = Vec::new();
    let mut trained: Vec<String> = Vec::new();
    for &n in &spec.obstacles {
        for &ap in &spec.approaches {
            let kb = match &spec.knowledge {
                _ if !ap.is_learned() => None,
                Knowledge::Shipped => None,
                Knowledge::Dir(d) => Some(d.join(crate::train::kb::file_name(ap, n))),
                Knowledge::Retrain(r) => {
                    let kb = spec.out.join(crate::train::kb::file_name(ap, n));
                    train(r, ap, n, &spec.model, &kb, &trained, observer)?;
                    trained.push(format!("{ap} N={n}"));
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

/// Trains `ap` for N = `n` with the paper's budgets as changed by `r` into `kb` (and its
/// training recording beside it). A training cut short by Ctrl-C is an [`Interrupted`]
/// error naming the trainings finished before it (`trained`).
fn train(
    r: &Retrain,
    ap: Approach,
    n: usize,
    model: &ModelParams,
    kb: &std::path::Path,
    trained: &[String],
    observer: &dyn Observer,
) -> anyhow::Result<()> {
    let opts = TrainRequest {
        scenarios: usize::try_from(r.scenarios).context("too many training scenarios")?,
        model: model.clone(),
        fitness: r.fitness,
        early_end_penalty: r.early_end_penalty,
        search: r.search,
        ..TrainRequest::paper(ap, n, r.seed)
    }
    .options()?;
    observer.training(ap, n, r.scenarios);
    let files = crate::train::files::train_to_files(&opts, kb, None, |_| {})?;
    if files.trained.summary.interrupted || crate::interrupt::requested() {
        return Err(Interrupted(format!(
            "interrupted during the training of {ap} for N = {n}: no run was recorded (a knowledge base whose training was cut short is never used). Finished trainings: {}. The cut-short knowledge base {} is marked interrupted.",
            if trained.is_empty() { "none".to_string() } else { trained.join(", ") },
            kb.display()
        ))
        .into());
    }
    Ok(())
}
