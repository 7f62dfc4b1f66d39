//! The entity tree of a replay: recordings grouped by the scenario they ran
//! (`/n16/s1031337`), each run under its approach (`/n16/s1031337/ga-flc`), so that a
//! reader opens one scenario and finds every approach on it, and the world of a scenario
//! (field, S, G, obstacles) is drawn once however many runs share it.

use std::collections::BTreeSet;

use crate::record::Recording;

/// One scenario of a replay and the recordings that ran it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenarioGroup {
    /// Entity path of the scenario, e.g. `/n16/s1031337` (`/n16/custom` without a seed).
    pub path: String,
    /// Indices (into the replayed recordings) of its runs, in the order given.
    pub runs: Vec<usize>,
}

/// Where each recording of a replay goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tree {
    pub scenarios: Vec<ScenarioGroup>,
    /// Per recording: its root, e.g. `/n16/s1031337/ga-flc`.
    pub roots: Vec<String>,
    /// Per recording: the index of its scenario in `scenarios`.
    pub scenario_of: Vec<usize>,
}

impl Tree {
    /// Groups `recs` by scenario (equal obstacles, seed and model) and names each run by its
    /// approach, or by its file stem where an approach repeats on a scenario (numbered when
    /// those repeat too).
    pub fn of(recs: &[Recording]) -> Self {
        let keys: Vec<String> = recs.iter().map(scenario_key).collect();
        let mut scenarios: Vec<ScenarioGroup> = Vec::new();
        let mut group_keys: Vec<&str> = Vec::new();
        let mut scenario_of = Vec::with_capacity(recs.len());
        for (i, (r, key)) in recs.iter().zip(&keys).enumerate() {
            match group_keys.iter().position(|k| k == key) {
                Some(g) => {
                    scenarios[g].runs.push(i);
                    scenario_of.push(g);
                }
                None => {
                    let base = scenario_name(r);
                    let mut path = base.clone();
                    let mut n = 2;
                    while scenarios.iter().any(|s| s.path == path) {
                        path = format!("{base}_{n}");
                        n += 1;
                    }
                    scenario_of.push(scenarios.len());
                    group_keys.push(key);
                    scenarios.push(ScenarioGroup {
                        path,
                        runs: vec![i],
                    });
                }
            }
        }
        let mut roots = vec![String::new(); recs.len()];
        for g in &scenarios {
            let members: Vec<&Recording> = g.runs.iter().map(|&i| &recs[i]).collect();
            for (&i, name) in g.runs.iter().zip(run_names(&members)) {
                roots[i] = format!("{}/{name}", g.path);
            }
        }
        Self {
            scenarios,
            roots,
            scenario_of,
        }
    }

    /// How many distinct approaches the replay holds.
    pub fn approaches(recs: &[Recording]) -> usize {
        recs.iter()
            .map(|r| r.config.approach.as_str())
            .collect::<BTreeSet<_>>()
            .len()
    }
}

/// What makes two runs share a world: the scenario (obstacles and seed) and the model (the
/// field the obstacles bounce in, S and G). Both are plain data with string keys: writing
/// them as JSON cannot fail.
fn scenario_key(r: &Recording) -> String {
    serde_json::to_string(&(&r.config.scenario, &r.config.model)).unwrap_or_default()
}

fn scenario_name(r: &Recording) -> String {
    let n = r.config.obstacles;
    match r.config.seed {
        Some(s) => format!("/n{n}/s{s}"),
        None => format!("/n{n}/custom"),
    }
}

/// Entity path part: ASCII letters, digits, `-` and `_` kept, anything else `_`.
pub fn entity_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn distinct(names: &[String]) -> bool {
    names.iter().collect::<BTreeSet<_>>().len() == names.len()
}

/// Names of the runs of one scenario: approaches, else file stems, else numbered stems.
fn run_names(recs: &[&Recording]) -> Vec<String> {
    let approaches: Vec<String> = recs
        .iter()
        .map(|r| entity_name(&r.config.approach))
        .collect();
    if distinct(&approaches) {
        return approaches;
    }
    let stems: Vec<String> = recs
        .iter()
        .map(|r| {
            entity_name(
                &r.path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "recording".into()),
            )
        })
        .collect();
    if distinct(&stems) {
        return stems;
    }
    stems
        .iter()
        .enumerate()
        .map(|(i, s)| format!("{s}_{}", i + 1))
        .collect()
}
