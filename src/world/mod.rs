//! The world (docs/MODEL.md, World): scenarios (seeded generation, JSON loading and
//! validation) and the exact motion of the moving obstacles, which reflect off the walls
//! and off each other.

mod trajectory;

pub mod predict;
pub use trajectory::{ObstacleSnapshot, ObstacleTrajectory};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::params::ModelParams;

/// Largest number of obstacles a scenario may have.
pub const MAX_OBSTACLES: usize = 64;
/// First seed of the test range; training seeds are `0..TEST_SEED_BASE`.
pub const TEST_SEED_BASE: u64 = 1_000_000;
/// Number of training scenarios per case (paper: 100).
pub const TRAINING_SCENARIOS: u64 = 100;
/// Most training scenarios a training may use (seeds 0..MAX, far below the test seeds).
pub const MAX_TRAINING_SCENARIOS: u64 = 10_000;
/// Number of test scenarios per case (paper: 20).
pub const TEST_SCENARIOS: u64 = 20;

/// Seed of training scenario `i` (0-based) of a case.
pub fn training_seed(i: u64) -> u64 {
    i
}

/// Seed of test scenario `i` (0-based) of a case; disjoint from every training seed.
pub fn test_seed(i: u64) -> u64 {
    TEST_SEED_BASE + i
}

/// [`test_seed`] of `offset + i`, or `None` where that would overflow (and wrap into the
/// training seeds).
pub fn checked_test_seed(offset: u64, i: u64) -> Option<u64> {
    offset.checked_add(i)?.checked_add(TEST_SEED_BASE)
}

/// One moving obstacle at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub radius: f64,
}

/// A scenario: the obstacles at t = 0 (start, goal and field are in [`ModelParams`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Number of obstacles N (the case).
    pub case: usize,
    /// Seed the scenario was generated from (None for a hand-made scenario).
    pub seed: Option<u64>,
    pub obstacles: Vec<Obstacle>,
}

/// Parameters of the random obstacle generator (our choice), part of the model
/// options ([`ModelParams::world`]).
pub type GeneratorParams = crate::params::WorldParams;

/// What is wrong with a scenario.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ScenarioError {
    #[error("{n} obstacles requested; N must be between 0 and {MAX_OBSTACLES}")]
    TooManyObstacles { n: usize },
    #[error("obstacle {id}: {field} is not a finite number")]
    NonFinite { id: u32, field: &'static str },
    #[error("obstacle {id}: radius {radius} m must be positive")]
    BadRadius { id: u32, radius: f64 },
    #[error("obstacle {id} at ({x:.3}, {y:.3}) with radius {radius:.3} m is not inside the {field} m field")]
    OutsideField {
        id: u32,
        x: f64,
        y: f64,
        radius: f64,
        field: f64,
    },
    #[error("obstacles {a} and {b} overlap (centre distance {distance:.3} m < {sum:.3} m)")]
    Overlap {
        a: u32,
        b: u32,
        distance: f64,
        sum: f64,
    },
    #[error("obstacle {id} overlaps the robot's start or goal position")]
    OnEndpoint { id: u32 },
    #[error("duplicate obstacle id {id}")]
    DuplicateId { id: u32 },
    #[error("scenario says case {case} but lists {n} obstacles")]
    CaseMismatch { case: usize, n: usize },
    #[error("could not place {n} obstacles without overlap after {attempts} attempts (--obstacle-radius {radius}, --obstacle-gap {gap}, --endpoint-clearance {clearance}: use smaller obstacles, a smaller gap or clearance, or fewer obstacles)")]
    CannotPlace {
        n: usize,
        attempts: usize,
        radius: String,
        gap: f64,
        clearance: f64,
    },
    #[error(transparent)]
    World(#[from] crate::params::WorldError),
}

/// A uniform draw from `[lo, hi)`, or `lo` for an empty range (a fixed value: `MIN,MAX`
/// with MIN = MAX), which still consumes one draw so that the stream stays aligned.
fn draw(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if lo < hi {
        rng.random_range(lo..hi)
    } else {
        let _: f64 = rng.random();
        lo
    }
}

impl Scenario {
    /// Generates the scenario (N, seed) of the model's world deterministically on every
    /// platform.
    pub fn generate(n: usize, seed: u64, model: &ModelParams) -> Result<Self, ScenarioError> {
        if n > MAX_OBSTACLES {
            return Err(ScenarioError::TooManyObstacles { n });
        }
        let gen = &model.world;
        gen.check(n, model.field_m)?;
        // Mix N into the stream so that the cases are independent for the same seed.
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ ((n as u64) << 56) ^ 0x6e61_7672_6563);
        let field = model.field_m;
        let start = model.start;
        let goal = model.goal;
        let mut obstacles: Vec<Obstacle> = Vec::with_capacity(n);
        let max_attempts = 100_000;
        let mut attempts = 0;
        while obstacles.len() < n {
            attempts += 1;
            if attempts > max_attempts {
                return Err(ScenarioError::CannotPlace {
                    n,
                    attempts: max_attempts,
                    radius: GeneratorParams::range_text(gen.obstacle_radius_m),
                    gap: gen.obstacle_gap_m,
                    clearance: gen.endpoint_clearance_m,
                });
            }
            let radius = draw(&mut rng, gen.obstacle_radius_m);
            let speed = draw(&mut rng, gen.obstacle_speed_mps);
            let dir = rng.random_range(0.0..std::f64::consts::TAU);
            let x = rng.random_range(radius..field - radius);
            let y = rng.random_range(radius..field - radius);
            let clear =
                |p: [f64; 2]| (x - p[0]).hypot(y - p[1]) >= gen.endpoint_clearance_m + radius;
            if !clear(start) || !clear(goal) {
                continue;
            }
            if obstacles
                .iter()
                .any(|o| (o.x - x).hypot(o.y - y) < o.radius + radius + gen.obstacle_gap_m)
            {
                continue;
            }
            obstacles.push(Obstacle {
                id: obstacles.len() as u32,
                x,
                y,
                vx: speed * dir.cos(),
                vy: speed * dir.sin(),
                radius,
            });
        }
        Ok(Self {
            case: n,
            seed: Some(seed),
            obstacles,
        })
    }

    /// Checks a (loaded) scenario: finite numbers, positive radii, inside the field, no
    /// overlaps, clear of start and goal, unique ids.
    pub fn validate(&self, model: &ModelParams, robot_radius: f64) -> Result<(), ScenarioError> {
        let n = self.obstacles.len();
        if n > MAX_OBSTACLES {
            return Err(ScenarioError::TooManyObstacles { n });
        }
        if self.case != n {
            return Err(ScenarioError::CaseMismatch { case: self.case, n });
        }
        let field = model.field_m;
        for (i, o) in self.obstacles.iter().enumerate() {
            for (name, v) in [
                ("x", o.x),
                ("y", o.y),
                ("vx", o.vx),
                ("vy", o.vy),
                ("radius", o.radius),
            ] {
                if !v.is_finite() {
                    return Err(ScenarioError::NonFinite {
                        id: o.id,
                        field: name,
                    });
                }
            }
            if o.radius <= 0.0 {
                return Err(ScenarioError::BadRadius {
                    id: o.id,
                    radius: o.radius,
                });
            }
            if o.x - o.radius < 0.0
                || o.y - o.radius < 0.0
                || o.x + o.radius > field
                || o.y + o.radius > field
            {
                return Err(ScenarioError::OutsideField {
                    id: o.id,
                    x: o.x,
                    y: o.y,
                    radius: o.radius,
                    field,
                });
            }
            for p in [model.start, model.goal] {
                if (o.x - p[0]).hypot(o.y - p[1]) <= o.radius + robot_radius {
                    return Err(ScenarioError::OnEndpoint { id: o.id });
                }
            }
            for q in &self.obstacles[..i] {
                if q.id == o.id {
                    return Err(ScenarioError::DuplicateId { id: o.id });
                }
                let d = (o.x - q.x).hypot(o.y - q.y);
                if d < o.radius + q.radius {
                    return Err(ScenarioError::Overlap {
                        a: q.id,
                        b: o.id,
                        distance: d,
                        sum: o.radius + q.radius,
                    });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generation_is_deterministic_and_valid() {
        let m = ModelParams::default();
        for n in [0, 4, 8, 12, 16, 64] {
            let a = Scenario::generate(n, 7, &m).unwrap();
            let b = Scenario::generate(n, 7, &m).unwrap();
            assert_eq!(a, b);
            assert_eq!(a.obstacles.len(), n);
            a.validate(&m, 0.0501).unwrap();
        }
        assert_ne!(
            Scenario::generate(8, 1, &m).unwrap(),
            Scenario::generate(8, 2, &m).unwrap()
        );
    }

    #[test]
    fn too_many_obstacles_is_an_error() {
        let m = ModelParams::default();
        assert!(matches!(
            Scenario::generate(65, 0, &m),
            Err(ScenarioError::TooManyObstacles { n: 65 })
        ));
    }

    #[test]
    fn validation_catches_overlap_and_outside() {
        let m = ModelParams::default();
        let mut s = Scenario::generate(2, 3, &m).unwrap();
        s.obstacles[1].x = s.obstacles[0].x;
        s.obstacles[1].y = s.obstacles[0].y;
        assert!(matches!(
            s.validate(&m, 0.05),
            Err(ScenarioError::Overlap { .. })
        ));
        let mut s = Scenario::generate(1, 3, &m).unwrap();
        s.obstacles[0].x = 19.9;
        assert!(matches!(
            s.validate(&m, 0.05),
            Err(ScenarioError::OutsideField { .. })
        ));
        let mut s = Scenario::generate(1, 3, &m).unwrap();
        s.obstacles[0].vx = f64::NAN;
        assert!(matches!(
            s.validate(&m, 0.05),
            Err(ScenarioError::NonFinite { .. })
        ));
    }

    #[test]
    fn seed_ranges_are_disjoint() {
        let train: Vec<u64> = (0..TRAINING_SCENARIOS).map(training_seed).collect();
        assert!((0..TEST_SCENARIOS)
            .map(test_seed)
            .all(|s| !train.contains(&s)));
    }
}
