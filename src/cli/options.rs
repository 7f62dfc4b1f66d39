//! The model options shared by `record`, `train` and `experiment` (docs/MODEL.md), as clap
//! types, and the knowledge-base check of a learned approach's options.

use crate::params::{
    parse_accel_rules, AccelAnchor, AccelRules, AvoidanceMode, ConflictTest, ContactPolicy,
    DistanceInput, ModelParams, Prediction, VoParams, WorldParams, SAME_POINT_TOLERANCE_S,
};

/// The collision-avoidance scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AvoidanceArg {
    /// The paper's: one correction against the critical obstacle, checked against every
    /// sensed obstacle; a remaining conflict stops the robot for the step.
    Single,
    /// The correction against the critical obstacle only.
    Critical,
    /// The smallest correction clearing every obstacle (the scheme of docs/MODEL.md's first
    /// model).
    All,
    /// The paper's one correction computed: the rotation making the path tangent to the
    /// critical obstacle's enlarged circle, behind its motion, checked against every sensed
    /// obstacle; no other direction is tried.
    Tangent,
    /// No correction: a predicted conflict of the planned direction with any sensed
    /// obstacle makes the robot wait for the step.
    None,
}

/// What the avoidance calls a conflict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ConflictArg {
    /// The circles closer than r_R + r_O + 0.05 m at the same time, over the whole step.
    Clearance,
    /// The paper's words: the centre paths cross at a point both reach within
    /// --same-point-tolerance seconds.
    SamePoint,
}

/// The planners' distance input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DistanceArg {
    /// The surface gap between the robot's circle and the obstacle's.
    Gap,
    /// The distance between the centres (the paper's "Euclidian distance").
    Centre,
}

/// How the avoidance predicts obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PredictionArg {
    /// Straight, reflected off the field walls.
    Walls,
    /// Straight, walls ignored.
    Straight,
}

/// Which contacts end a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ContactsArg {
    /// The paper's: an obstacle hitting a stationary robot or from behind is recorded and
    /// ignored; the robot running into an obstacle ends the run.
    Paper,
    /// Every contact, from behind or while standing too, ends the run.
    All,
}

/// Anchoring of the FLC's acceleration terms when W2 is tuned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AnchorArg {
    /// VH at a_max, the other terms W2 steps below it.
    Top,
    /// VL at a_min, the other terms W2 steps above it (VH can pass a_max).
    Bottom,
}

/// The model options of a run or a training.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// Collision-avoidance scheme.
    #[arg(long, value_enum, default_value_t = AvoidanceArg::Single)]
    pub avoidance: AvoidanceArg,
    /// Obstacle prediction of the avoidance.
    #[arg(long, value_enum, default_value_t = PredictionArg::Walls)]
    pub prediction: PredictionArg,
    /// Which contacts end a run.
    #[arg(long, value_enum, default_value_t = ContactsArg::Paper)]
    pub contacts: ContactsArg,
    /// Anchoring of the acceleration terms of a trained FLC (training only; a knowledge
    /// base carries its own).
    #[arg(long, value_enum, default_value_t = AnchorArg::Top)]
    pub accel_anchor: AnchorArg,
    /// The manual FLC's acceleration rule table: a preset (ours, max, deviation, cautious;
    /// docs/MODEL.md) or a JSON file of the rows VN NR FR VF, e.g. {"VN": "H H H H H", ...}.
    #[arg(long, value_name = "PRESET|FILE", default_value = "ours", value_parser = parse_accel_rules)]
    pub accel_rules: AccelRules,
    /// The avoidance's conflict test.
    #[arg(long, value_enum, default_value_t = ConflictArg::Clearance)]
    pub conflict: ConflictArg,
    /// The same-point test's tolerance between the robot's and the obstacle's arrival at
    /// the crossing, s.
    #[arg(long, value_name = "S", default_value_t = SAME_POINT_TOLERANCE_S, value_parser = positive_f64)]
    pub same_point_tolerance: f64,
    /// The distance the planners get: the surface gap or the centre distance.
    #[arg(long, value_enum, default_value_t = DistanceArg::Gap)]
    pub distance_input: DistanceArg,
    /// Approach 7's sensing range in m (default: the extended circle R_ext, 3.2 m).
    #[arg(long, value_name = "M", value_parser = positive_f64)]
    pub vo_range: Option<f64>,
    /// Approach 7's spacing of candidate deviations in deg (within +-90).
    #[arg(long, value_name = "DEG", default_value_t = VoParams::default().deviation_step_deg, value_parser = positive_f64)]
    pub vo_step_deg: f64,
    /// Approach 7's number of candidate accelerations (1-100; 1 = a_max only).
    #[arg(long, value_name = "K", default_value_t = VoParams::default().accel_levels, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub vo_accels: u32,
    #[command(flatten)]
    pub world: WorldArgs,
}

/// The world options: the obstacle generator's parameters (docs/MODEL.md, World).
#[derive(Debug, Clone, clap::Args)]
pub struct WorldArgs {
    /// Obstacle radius range MIN,MAX in m (uniform).
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true, default_value = "0.25,0.75", value_parser = radius_range)]
    pub obstacle_radius: Range,
    /// Obstacle speed range MIN,MAX in m/s (uniform).
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true, default_value = "0.05,0.2", value_parser = range)]
    pub obstacle_speed: Range,
    /// Smallest gap between two obstacles at t = 0, m.
    #[arg(long, value_name = "M", allow_hyphen_values = true, default_value_t = WorldParams::default().obstacle_gap_m, value_parser = non_negative_f64)]
    pub obstacle_gap: f64,
    /// Smallest clearance between an obstacle and the start or goal at t = 0, m.
    #[arg(long, value_name = "M", allow_hyphen_values = true, default_value_t = WorldParams::default().endpoint_clearance_m, value_parser = non_negative_f64)]
    pub endpoint_clearance: f64,
}

/// A `MIN,MAX` range of the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range(pub [f64; 2]);

/// `MIN,MAX` with finite numbers, 0 <= MIN <= MAX.
fn range(s: &str) -> Result<Range, String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [lo, hi] = parts[..] else {
        return Err(format!(
            "'{s}' is not a range MIN,MAX (two numbers and a comma)"
        ));
    };
    let num = |t: &str| -> Result<f64, String> {
        let v: f64 = t
            .trim()
            .parse()
            .map_err(|_| format!("'{t}' in '{s}' is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("'{t}' in '{s}' is not a finite number"))
        }
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if lo < 0.0 {
        return Err(format!("MIN {lo} must not be negative"));
    }
    if lo > hi {
        return Err(format!("MIN {lo} is above MAX {hi}"));
    }
    Ok(Range([lo, hi]))
}

fn radius_range(s: &str) -> Result<Range, String> {
    let r = range(s)?;
    if r.0[0] <= 0.0 {
        return Err(format!("MIN {} must be above 0 m", r.0[0]));
    }
    Ok(r)
}

/// A finite number >= 0.
fn non_negative_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} must be a finite number >= 0"))
    }
}

impl Default for WorldArgs {
    fn default() -> Self {
        Self::from_world(&WorldParams::default())
    }
}

impl WorldArgs {
    /// The world of these options.
    pub fn world(&self) -> WorldParams {
        WorldParams {
            obstacle_radius_m: self.obstacle_radius.0,
            obstacle_speed_mps: self.obstacle_speed.0,
            obstacle_gap_m: self.obstacle_gap,
            endpoint_clearance_m: self.endpoint_clearance,
        }
    }

    /// The options of a world.
    pub fn from_world(w: &WorldParams) -> Self {
        Self {
            obstacle_radius: Range(w.obstacle_radius_m),
            obstacle_speed: Range(w.obstacle_speed_mps),
            obstacle_gap: w.obstacle_gap_m,
            endpoint_clearance: w.endpoint_clearance_m,
        }
    }
}

/// A finite number above zero.
fn positive_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} must be a finite number above zero"))
    }
}

impl Default for ModelArgs {
    fn default() -> Self {
        Self::from_model(&ModelParams::default())
    }
}

impl ModelArgs {
    /// The model parameters: the defaults with these options.
    pub fn model(&self) -> ModelParams {
        ModelParams {
            avoidance: match self.avoidance {
                AvoidanceArg::Single => AvoidanceMode::Single,
                AvoidanceArg::Critical => AvoidanceMode::Critical,
                AvoidanceArg::All => AvoidanceMode::All,
                AvoidanceArg::Tangent => AvoidanceMode::Tangent,
                AvoidanceArg::None => AvoidanceMode::NoCorrection,
            },
            accel_rules: self.accel_rules,
            conflict: match self.conflict {
                ConflictArg::Clearance => ConflictTest::Clearance,
                ConflictArg::SamePoint => ConflictTest::SamePoint,
            },
            same_point_tolerance_s: self.same_point_tolerance,
            distance_input: match self.distance_input {
                DistanceArg::Gap => DistanceInput::Gap,
                DistanceArg::Centre => DistanceInput::Centre,
            },
            prediction: match self.prediction {
                PredictionArg::Walls => Prediction::Walls,
                PredictionArg::Straight => Prediction::Straight,
            },
            contacts: match self.contacts {
                ContactsArg::Paper => ContactPolicy::Paper,
                ContactsArg::All => ContactPolicy::All,
            },
            accel_anchor: match self.accel_anchor {
                AnchorArg::Top => AccelAnchor::Top,
                AnchorArg::Bottom => AccelAnchor::Bottom,
            },
            velocity_obstacle: VoParams {
                range_m: self.vo_range,
                deviation_step_deg: self.vo_step_deg,
                accel_levels: self.vo_accels,
            },
            world: self.world.world(),
            ..ModelParams::default()
        }
    }

    /// The options of a model.
    pub fn from_model(m: &ModelParams) -> Self {
        Self {
            avoidance: match m.avoidance {
                AvoidanceMode::Single => AvoidanceArg::Single,
                AvoidanceMode::Critical => AvoidanceArg::Critical,
                AvoidanceMode::All => AvoidanceArg::All,
                AvoidanceMode::Tangent => AvoidanceArg::Tangent,
                AvoidanceMode::NoCorrection => AvoidanceArg::None,
            },
            accel_rules: m.accel_rules,
            conflict: match m.conflict {
                ConflictTest::Clearance => ConflictArg::Clearance,
                ConflictTest::SamePoint => ConflictArg::SamePoint,
            },
            same_point_tolerance: m.same_point_tolerance_s,
            distance_input: match m.distance_input {
                DistanceInput::Gap => DistanceArg::Gap,
                DistanceInput::Centre => DistanceArg::Centre,
            },
            prediction: match m.prediction {
                Prediction::Walls => PredictionArg::Walls,
                Prediction::Straight => PredictionArg::Straight,
            },
            contacts: match m.contacts {
                ContactPolicy::Paper => ContactsArg::Paper,
                ContactPolicy::All => ContactsArg::All,
            },
            accel_anchor: match m.accel_anchor {
                AccelAnchor::Top => AnchorArg::Top,
                AccelAnchor::Bottom => AnchorArg::Bottom,
            },
            vo_range: m.velocity_obstacle.range_m,
            vo_step_deg: m.velocity_obstacle.deviation_step_deg,
            vo_accels: m.velocity_obstacle.accel_levels,
            world: WorldArgs::from_world(&m.world),
        }
    }
}

/// The GA's objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FitnessArg {
    Eq20,
    TravelTime,
}

impl From<FitnessArg> for crate::train::FitnessKind {
    fn from(f: FitnessArg) -> Self {
        match f {
            FitnessArg::Eq20 => crate::train::FitnessKind::Eq20,
            FitnessArg::TravelTime => crate::train::FitnessKind::TravelTime,
        }
    }
}

/// How the GA-tuned approaches search: the start, the optimiser, the budget.
#[derive(Debug, Clone, clap::Args)]
pub struct SearchArgs {
    /// Where the search of ga-flc and ga-anfis starts: random (the paper's) or manual (the
    /// manual FLC, as a string and its mutants for the GA, as the mean for CMA-ES); nn-flc's
    /// back-propagation always starts at the manual FLC.
    #[arg(long, value_enum, default_value_t = InitArg::Random)]
    pub init: InitArg,
    /// Optimiser of ga-flc and ga-anfis: ga (the paper's binary GA) or cmaes (CMA-ES over
    /// the decoded real-valued parameters, the learning study's reference; ga-flc: its four
    /// widths with every rule present).
    #[arg(long, value_enum, default_value_t = OptimizerArg::Ga)]
    pub optimizer: OptimizerArg,
    /// Multiplies the training budget: GA generations, back-propagation epochs, CMA-ES
    /// evaluations (whose base is the GA's population x generations).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub budget: u32,
}

impl Default for SearchArgs {
    fn default() -> Self {
        Self {
            init: InitArg::Random,
            optimizer: OptimizerArg::Ga,
            budget: 1,
        }
    }
}

impl SearchArgs {
    /// The search these arguments ask for.
    pub fn search(&self) -> crate::train::Search {
        crate::train::Search {
            init: self.init.into(),
            optimizer: self.optimizer.into(),
            budget: self.budget,
        }
    }
}

/// Where a search starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InitArg {
    Random,
    Manual,
}

impl From<InitArg> for crate::train::Init {
    fn from(i: InitArg) -> Self {
        match i {
            InitArg::Random => crate::train::Init::Random,
            InitArg::Manual => crate::train::Init::Manual,
        }
    }
}

/// The optimiser of the GA-tuned approaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OptimizerArg {
    Ga,
    Cmaes,
}

impl From<OptimizerArg> for crate::train::Optimizer {
    fn from(o: OptimizerArg) -> Self {
        match o {
            OptimizerArg::Ga => crate::train::Optimizer::Ga,
            OptimizerArg::Cmaes => crate::train::Optimizer::Cmaes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_world_options_defaults_are_the_default_world() {
        #[derive(clap::Parser)]
        struct T {
            #[command(flatten)]
            w: WorldArgs,
        }
        let t = <T as clap::Parser>::parse_from(["t"]);
        assert_eq!(t.w.world(), WorldParams::default());
    }
}
