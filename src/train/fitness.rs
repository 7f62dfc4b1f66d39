//! Evaluating candidate planners on the training scenarios: the per-run statistics, the
//! fitness of Eq. 20, the effective travel time used to pick the best epoch of Approach 3,
//! and parallel evaluation with an ordered reduction (docs/TRAINING.md).
//!
//! Evaluation of many candidates (a GA population) goes through a per-scenario
//! *decision tree*: a run is a deterministic function of the planner's outputs at the
//! decision points where it is consulted, and the first such observation is the same for
//! every planner. The tree stores, for each sequence of outputs seen so far, the next
//! observation or the run's final statistics, so that a candidate whose outputs repeat a
//! known sequence (bit for bit) is evaluated with a few planner calls instead of a
//! simulation. A candidate that leaves the known sequences at some node is simulated only
//! from there: the tree keeps, for a bounded number of its nodes, the run paused before the
//! node's step (a [`Checkpoint`]), and the run resumes from the deepest one on the
//! candidate's path. Results are exactly those of simulating; only the time differs.

use rayon::prelude::*;

use crate::control::{Approach, Controller, Observation};
use crate::frame::{NullSink, Outcome};
use crate::params::{ModelParams, RobotParams};
use crate::sim::{self, Checkpoint, Paused, RunResult, RunSetup};
use crate::world::{training_seed, ObstacleTrajectory, Scenario, MAX_TRAINING_SCENARIOS};

use super::{FitnessKind, TrainError, TrainingStats};

/// Deviation normaliser of the errors, deg (deviation / 90 deg).
pub const DEVIATION_SCALE_DEG: f64 = 90.0;
/// Eq. 20 penalty per step whose planned motion conflicts with the critical obstacle.
pub const CONFLICT_PENALTY: f64 = 200.0;
/// Eq. 20 penalty per kinematically infeasible step.
pub const INFEASIBLE_PENALTY: f64 = 2000.0;
/// Revision 2's early-end penalty per step a run did not complete because it ended before
/// G (collision or, for a run cut short, any end before the 20-step limit): the same as a
/// conflicting step, so that crashing early is never cheaper than going on.
pub const EARLY_END_PENALTY: f64 = 200.0;
/// Travel time added to the 20-step time limit for a failed run (collision or timeout) when
/// mean training travel times are compared, s (our choice: 100 s, about a third of the
/// limit, so one failure outweighs any plausible gain on the other runs of a 100-run set).
pub const FAILURE_PENALTY_S: f64 = 100.0;
/// Largest decision-tree size per scenario, nodes (about 0.6 MB). A tree that would grow
/// past it is cleared and restarted with the newest run, so it follows the population as
/// it converges; memory stays under about 60 MB per 100 scenarios.
pub const MAX_TREE_NODES: usize = 4096;
/// Largest number of checkpoints a decision tree keeps (each about 1 kB: memory stays under
/// about 100 MB per 100 scenarios); nodes past it resume from an ancestor's.
pub const MAX_TREE_CHECKPOINTS: usize = 1024;

/// One training scenario, ready to run.
pub struct TrainingScenario {
    pub seed: u64,
    pub scenario: Scenario,
    pub trajectory: ObstacleTrajectory,
}

/// The training scenarios of a case with the model they run under.
pub struct TrainingSet {
    pub case: usize,
    pub approach: Approach,
    pub fitness: FitnessKind,
    /// Penalty per step a run that ends before G did not complete (default:
    /// [`EARLY_END_PENALTY`]; 0 is revision 1's literal Eq. 20).
    pub early_end_penalty: f64,
    pub robot: RobotParams,
    pub model: ModelParams,
    pub scenarios: Vec<TrainingScenario>,
}

impl TrainingSet {
    /// The first `count` training scenarios (seeds `world::training_seed(0..count)`) of case
    /// `case`, with one precomputed obstacle trajectory each.
    pub fn new(
        approach: Approach,
        case: usize,
        count: usize,
        model: ModelParams,
        fitness: FitnessKind,
    ) -> Result<Self, TrainError> {
        if count == 0 || count as u64 > MAX_TRAINING_SCENARIOS {
            return Err(TrainError::BadScenarioCount {
                count,
                max: MAX_TRAINING_SCENARIOS as usize,
            });
        }
        let robot = RobotParams::default();
        let scenarios = (0..count as u64)
            .into_par_iter()
            .map(|i| {
                let seed = training_seed(i);
                let scenario = Scenario::generate(case, seed, &model)?;
                let mut setup = RunSetup::new(approach, Controller::Default, scenario.clone());
                setup.model = model.clone();
                let trajectory = setup.trajectory();
                Ok(TrainingScenario {
                    seed,
                    scenario,
                    trajectory,
                })
            })
            .collect::<Result<Vec<_>, crate::world::ScenarioError>>()?;
        Ok(Self {
            case,
            approach,
            fitness,
            early_end_penalty: EARLY_END_PENALTY,
            robot,
            model,
            scenarios,
        })
    }

    /// The setup of one run of `controller` on scenario `i`.
    pub fn setup(&self, i: usize, controller: Controller) -> RunSetup {
        let mut s = RunSetup::new(
            self.approach,
            controller,
            self.scenarios[i].scenario.clone(),
        );
        s.robot = self.robot.clone();
        s.model = self.model.clone();
        s.cpu_timing = false;
        s
    }

    /// Simulates `controller` on scenario `i` (no recording).
    pub fn run(&self, i: usize, controller: &Controller) -> RunResult {
        let setup = self.setup(i, controller.clone());
        match sim::run(
            &setup,
            Some(&self.scenarios[i].trajectory),
            &mut NullSink,
            sim::RunMode::Unrecorded,
        ) {
            Ok(r) => r,
            Err(never) => match never {},
        }
    }

    /// Simulates `controller` on scenario `i` (no recording) from `from` (None: from the
    /// start), showing `at_consultation` the run paused before every consulted step
    /// ([`sim::run_unrecorded`]).
    pub fn run_from(
        &self,
        i: usize,
        controller: &Controller,
        from: Option<&Checkpoint>,
        at_consultation: impl FnMut(Paused<'_>),
    ) -> RunResult {
        // The candidate decides; the setup's own controller is a placeholder (no copy of
        // the candidate for every run).
        let setup = self.setup(i, Controller::Default);
        sim::run_unrecorded_with(
            &setup,
            controller,
            &self.scenarios[i].trajectory,
            from,
            at_consultation,
        )
    }

    /// Simulates `controller` on every scenario in parallel; results in scenario order.
    pub fn run_all(&self, controller: &Controller) -> Vec<RunResult> {
        (0..self.scenarios.len())
            .into_par_iter()
            .map(|i| self.run(i, controller))
            .collect()
    }

    /// The effective travel time of a run: its travel time if it reached G, else
    /// the 20-step time limit plus [`FAILURE_PENALTY_S`].
    pub fn effective_time(&self, stats: &RunStats) -> f64 {
        if stats.reached {
            stats.travel_time_s
        } else {
            self.model.time_limit(&self.robot) + FAILURE_PENALTY_S
        }
    }
}

/// What one run contributes to the training quantities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    pub reached: bool,
    pub travel_time_s: f64,
    /// Completed time steps U (Eq. 20).
    pub steps: u32,
    /// Steps at which the planner was consulted and answered.
    pub planned: u32,
    /// Sums over planned steps of |0 - deviation| / 90 and |a_max - a| / a_max.
    pub deviation_abs: f64,
    pub accel_abs: f64,
    /// Steps whose planned direction conflicted with the critical obstacle.
    pub conflicts: u32,
    /// Steps whose planned motion was kinematically infeasible.
    pub infeasible: u32,
}

impl RunStats {
    /// Extracts the statistics from a simulated run.
    pub fn of(run: &RunResult, robot: &RobotParams) -> Self {
        let a_max = robot.accel_max_mps2;
        let mut s = RunStats {
            reached: run.summary.outcome == Outcome::Reached,
            travel_time_s: run.summary.travel_time_s,
            steps: run.summary.steps,
            ..Default::default()
        };
        for st in &run.steps {
            if let Some((dev, acc)) = st.outputs {
                s.planned += 1;
                s.deviation_abs += dev.abs() / DEVIATION_SCALE_DEG;
                s.accel_abs += (a_max - acc).abs() / a_max;
            }
            s.conflicts += u32::from(st.conflict_with_critical);
            s.infeasible += u32::from(st.infeasible);
        }
        s
    }

    /// The bracket of Eq. 20 for this run: mean over completed steps of the summed absolute
    /// normalised errors (steps where the planner was not consulted or no rule fired ran
    /// the targets, error 0), split into (deviation, acceleration).
    pub fn mean_errors(&self) -> (f64, f64) {
        if self.steps == 0 {
            (0.0, 0.0)
        } else {
            let u = f64::from(self.steps);
            (self.deviation_abs / u, self.accel_abs / u)
        }
    }
}

/// A candidate's result over the whole training set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Aggregate {
    /// Eq. 20: mean over scenarios of the per-run error, plus 200 per conflicting step and
    /// 2000 per infeasible step over all runs.
    pub fitness: f64,
    /// Mean over scenarios of the per-run mean deviation / acceleration error, the mean
    /// effective travel time (s) and the counts over all runs.
    pub stats: TrainingStats,
    /// Steps not completed by runs that ended before G (revision 2's early-end penalty).
    pub early_end_steps: u32,
}

impl Aggregate {
    /// Reduces per-scenario statistics in scenario order.
    pub fn of(set: &TrainingSet, runs: &[RunStats]) -> Self {
        let n = runs.len().max(1) as f64;
        let mut a = Aggregate::default();
        let mut time = 0.0;
        for r in runs {
            let (d, c) = r.mean_errors();
            a.stats.deviation_error += d;
            a.stats.accel_error += c;
            time += set.effective_time(r);
            a.stats.failures += u32::from(!r.reached);
            a.stats.conflicts += r.conflicts;
            a.stats.infeasible += r.infeasible;
        }
        a.stats.deviation_error /= n;
        a.stats.accel_error /= n;
        a.stats.mean_travel_time_s = time / n;
        let max_steps = set.model.max_steps;
        a.early_end_steps = runs
            .iter()
            .filter(|r| !r.reached)
            .map(|r| max_steps.saturating_sub(r.steps))
            .sum();
        a.fitness = match set.fitness {
            FitnessKind::Eq20 => {
                a.stats.deviation_error
                    + a.stats.accel_error
                    + CONFLICT_PENALTY * f64::from(a.stats.conflicts)
                    + INFEASIBLE_PENALTY * f64::from(a.stats.infeasible)
                    + set.early_end_penalty * f64::from(a.early_end_steps)
            }
            // Failures at the 20-step time, without the extra penalty of the epoch choice.
            FitnessKind::TravelTime => {
                let limit = set.model.time_limit(&set.robot);
                runs.iter()
                    .map(|r| if r.reached { r.travel_time_s } else { limit })
                    .sum::<f64>()
                    / n
            }
        };
        a
    }
}

type Key = Option<[u64; 2]>;

fn key(outputs: Option<(f64, f64)>) -> Key {
    outputs.map(|(d, a)| [d.to_bits(), a.to_bits()])
}

#[derive(Debug, Clone)]
enum Node {
    /// The run is waiting for the planner's answer to `obs`.
    Decision {
        obs: Observation,
        children: Vec<(Key, u32)>,
    },
    Done(RunStats),
}

/// The decision tree of one scenario (see the module docs).
#[derive(Debug, Clone, Default)]
struct DecisionTree {
    nodes: Vec<Node>,
    /// The run paused before each decision node's step, for at most
    /// [`MAX_TREE_CHECKPOINTS`] nodes (indexed like `nodes`).
    checkpoints: Vec<Option<Box<Checkpoint>>>,
    kept: usize,
}

/// Where a candidate's path through a tree ends.
enum Lookup<'t> {
    /// The run is known.
    Known(RunStats),
    /// The run leaves the tree: simulate it, from the deepest checkpoint on its path if any.
    Miss(Option<&'t Checkpoint>),
}

impl DecisionTree {
    /// Follows the planner's answers from the root.
    fn lookup(&self, controller: &Controller, accel_max: f64) -> Lookup<'_> {
        let mut i = 0usize;
        let mut resume = None;
        loop {
            match self.nodes.get(i) {
                None => return Lookup::Miss(resume),
                Some(Node::Done(s)) => return Lookup::Known(*s),
                Some(Node::Decision { obs, children }) => {
                    if let Some(c) = self.checkpoints[i].as_deref() {
                        resume = Some(c);
                    }
                    let k = key(controller.outputs(obs, accel_max));
                    match children.iter().find(|c| c.0 == k) {
                        Some(c) => i = c.1 as usize,
                        None => return Lookup::Miss(resume),
                    }
                }
            }
        }
    }

    /// Whether [`DecisionTree::insert`] may keep a checkpoint of a run whose path has at most
    /// `max_path` consultations: it has room for one, or the run may clear the tree (which
    /// then keeps the run's own).
    fn keeps_checkpoints(&self, max_path: usize) -> bool {
        self.kept < MAX_TREE_CHECKPOINTS || self.nodes.len() + max_path + 1 > MAX_TREE_NODES
    }

    /// Adds a simulated run's path (its consultations in order) and the checkpoints taken
    /// before its last `checkpoints.len()` consultations (None where none was taken, which
    /// [`DecisionTree::keeps_checkpoints`] says is never one it would keep).
    fn insert(&mut self, run: &RunResult, stats: RunStats, checkpoints: Vec<Option<Checkpoint>>) {
        let path: Vec<(Observation, Key)> = run
            .steps
            .iter()
            .filter_map(|s| s.observation.map(|o| (o, key(s.outputs))))
            .collect();
        let node_at = |k: usize| match path.get(k) {
            Some((obs, _)) => Node::Decision {
                obs: *obs,
                children: Vec::new(),
            },
            None => Node::Done(stats),
        };
        if self.nodes.len() + path.len() + 1 > MAX_TREE_NODES {
            self.nodes.clear();
            self.checkpoints.clear();
            self.kept = 0;
        }
        if self.nodes.is_empty() {
            self.nodes.push(node_at(0));
            self.checkpoints.push(None);
        }
        // Path index of the first checkpoint (the run resumed after the earlier ones).
        let first = path.len().saturating_sub(checkpoints.len());
        let mut checkpoints = checkpoints.into_iter();
        let mut i = 0usize;
        for (k, (_, kk)) in path.iter().enumerate() {
            if k >= first {
                if let Some(Some(c)) = checkpoints.next() {
                    if self.checkpoints[i].is_none() && self.kept < MAX_TREE_CHECKPOINTS {
                        self.checkpoints[i] = Some(Box::new(c));
                        self.kept += 1;
                    }
                }
            }
            let next = self.nodes.len() as u32;
            let Node::Decision { children, .. } = &mut self.nodes[i] else {
                return; // inconsistent with the tree: cannot happen for a deterministic sim
            };
            match children.iter().find(|c| c.0 == *kk) {
                Some(c) => i = c.1 as usize,
                None => {
                    children.push((*kk, next));
                    self.nodes.push(node_at(k + 1));
                    self.checkpoints.push(None);
                    i = next as usize;
                }
            }
        }
    }
}

/// Evaluates populations of candidates, remembering every run in per-scenario trees.
pub struct Evaluator<'a> {
    pub set: &'a TrainingSet,
    trees: Vec<DecisionTree>,
    /// Runs simulated so far.
    pub simulated: u64,
    /// Runs answered from the trees so far.
    pub reused: u64,
}

impl<'a> Evaluator<'a> {
    pub fn new(set: &'a TrainingSet) -> Self {
        Self {
            set,
            trees: vec![DecisionTree::default(); set.scenarios.len()],
            simulated: 0,
            reused: 0,
        }
    }

    /// Per-scenario statistics of every candidate, `[candidate][scenario]`. Scenarios are
    /// processed in parallel, candidates in order within a scenario, so the results and the
    /// trees are the same whatever the number of threads.
    pub fn evaluate(&mut self, candidates: &[Controller]) -> Vec<Vec<RunStats>> {
        let set = self.set;
        let accel_max = set.robot.accel_max_mps2;
        // A run consults its planner at most once a step.
        let max_path = set.model.max_steps as usize;
        let per_scenario: Vec<(Vec<RunStats>, u64)> = self
            .trees
            .par_iter_mut()
            .enumerate()
            .map(|(i, tree)| {
                let mut sims = 0u64;
                let stats = candidates
                    .iter()
                    .map(|c| {
                        let from = match tree.lookup(c, accel_max) {
                            Lookup::Known(s) => return s,
                            Lookup::Miss(from) => from,
                        };
                        sims += 1;
                        // A checkpoint the tree would not keep is not copied.
                        let wanted = tree.keeps_checkpoints(max_path);
                        let mut checkpoints = Vec::new();
                        let run = set.run_from(i, c, from, |p| {
                            checkpoints.push(wanted.then(|| p.checkpoint()))
                        });
                        let s = RunStats::of(&run, &set.robot);
                        tree.insert(&run, s, checkpoints);
                        s
                    })
                    .collect();
                (stats, sims)
            })
            .collect();
        let total = (candidates.len() * per_scenario.len()) as u64;
        let sims: u64 = per_scenario.iter().map(|p| p.1).sum();
        self.simulated += sims;
        self.reused += total - sims;
        (0..candidates.len())
            .map(|c| per_scenario.iter().map(|p| p.0[c]).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{FlcParams, ManualFlc};

    fn flc(scale: f64, drop: usize) -> Controller {
        let mut present = [true; 20];
        present[drop] = false;
        Controller::Flc(Box::new(ManualFlc::new(
            FlcParams {
                w1_deviation_deg: 40.0 * scale,
                ..FlcParams::default()
            },
            present,
        )))
    }

    /// `scenarios` training scenarios of N = 12 and `count` FLC candidates.
    fn set_and_candidates(scenarios: usize, count: usize) -> (TrainingSet, Vec<Controller>) {
        let set = TrainingSet::new(
            Approach::GaFlc,
            12,
            scenarios,
            ModelParams::default(),
            FitnessKind::Eq20,
        )
        .unwrap();
        let cands = (0..count)
            .map(|k| flc(1.0 + 0.1 * (k % 3) as f64, k % 2))
            .collect();
        (set, cands)
    }

    /// Every evaluated candidate's statistics equal a plain simulation's.
    fn assert_simulated(set: &TrainingSet, cands: &[Controller], got: &[Vec<RunStats>]) {
        for (c, cand) in cands.iter().enumerate() {
            assert_eq!(got[c].len(), set.scenarios.len(), "candidate {c}");
            for (i, got) in got[c].iter().enumerate() {
                let direct = RunStats::of(&set.run(i, cand), &set.robot);
                assert_eq!(*got, direct, "candidate {c} scenario {i}");
            }
        }
    }

    #[test]
    fn tree_answers_are_those_of_simulation() {
        let (set, cands) = set_and_candidates(6, 8);
        let mut ev = Evaluator::new(&set);
        let first = ev.evaluate(&cands);
        let again = ev.evaluate(&cands);
        assert_eq!(first, again);
        assert!(ev.reused >= (cands.len() * set.scenarios.len()) as u64);
        assert_simulated(&set, &cands, &first);
    }

    #[test]
    fn a_tree_without_room_for_checkpoints_copies_none_and_answers_the_same() {
        let (set, cands) = set_and_candidates(4, 6);
        let mut ev = Evaluator::new(&set);
        for t in ev.trees.iter_mut() {
            t.kept = MAX_TREE_CHECKPOINTS;
        }
        let max_path = set.model.max_steps as usize;
        assert!(ev.trees.iter().all(|t| !t.keeps_checkpoints(max_path)));
        let got = ev.evaluate(&cands);
        assert!(ev.trees.iter().any(|t| t.nodes.len() > 2));
        for t in &ev.trees {
            assert!(t.checkpoints.iter().all(Option::is_none));
        }
        assert_simulated(&set, &cands, &got);
        // A tree about to be cleared keeps the clearing run's checkpoints: it copies them.
        let mut full = DecisionTree {
            kept: MAX_TREE_CHECKPOINTS,
            ..Default::default()
        };
        full.nodes = vec![Node::Done(RunStats::default()); MAX_TREE_NODES - max_path];
        assert!(full.keeps_checkpoints(max_path));
    }

    #[test]
    fn crashing_early_is_never_cheaper_than_going_on_without_conflicts() {
        let set = TrainingSet::new(
            Approach::GaFlc,
            4,
            1,
            ModelParams::default(),
            FitnessKind::Eq20,
        )
        .unwrap();
        let max_steps = set.model.max_steps;
        // The worst run that completes its steps without conflicts: every step at the
        // largest errors (|deviation| 90 deg and zero acceleration: 1 + 1 per step), timing
        // out after all 20 steps.
        let worst_clean = RunStats {
            reached: false,
            travel_time_s: 324.0,
            steps: max_steps,
            planned: max_steps,
            deviation_abs: f64::from(max_steps),
            accel_abs: f64::from(max_steps),
            ..Default::default()
        };
        let clean = Aggregate::of(&set, &[worst_clean]).fitness;
        for k in 1..max_steps {
            let crash = RunStats {
                reached: false,
                travel_time_s: 16.0 * f64::from(k),
                steps: k,
                ..Default::default()
            };
            let f = Aggregate::of(&set, &[crash]).fitness;
            assert!(f >= clean, "crash after {k} steps: {f} < {clean}");
        }
        // Without the penalty (revision 1's literal Eq. 20) crashing at once was cheapest.
        let mut literal = TrainingSet::new(
            Approach::GaFlc,
            4,
            1,
            ModelParams::default(),
            FitnessKind::Eq20,
        )
        .unwrap();
        literal.early_end_penalty = 0.0;
        let crash = RunStats {
            reached: false,
            steps: 1,
            ..Default::default()
        };
        assert!(
            Aggregate::of(&literal, &[crash]).fitness
                < Aggregate::of(&literal, &[worst_clean]).fitness
        );
    }

    #[test]
    fn fitness_adds_the_penalties_of_eq_20() {
        let set = TrainingSet::new(
            Approach::GaFlc,
            4,
            1,
            ModelParams::default(),
            FitnessKind::Eq20,
        )
        .unwrap();
        let r = RunStats {
            reached: false,
            travel_time_s: 100.0,
            steps: 4,
            planned: 2,
            deviation_abs: 0.4,
            accel_abs: 0.2,
            conflicts: 1,
            infeasible: 2,
        };
        let ok = RunStats {
            reached: true,
            travel_time_s: 150.0,
            steps: 10,
            ..Default::default()
        };
        let a = Aggregate::of(&set, &[r, ok]);
        assert!((a.stats.deviation_error - 0.05).abs() < 1e-12);
        assert!((a.stats.accel_error - 0.025).abs() < 1e-12);
        // 200 per conflict, 2000 per infeasible step, 200 per step the failed run (ended
        // after 4 of 20 steps) did not complete.
        assert!((a.fitness - (0.075 + 200.0 + 4000.0 + 16.0 * 200.0)).abs() < 1e-9);
        assert_eq!(a.early_end_steps, 16);
        assert_eq!(a.stats.failures, 1);
        assert!(
            (a.stats.mean_travel_time_s - (324.0 + FAILURE_PENALTY_S + 150.0) / 2.0).abs() < 1e-9
        );
    }
}
