//! The paths of every scenario for the page: the robot's path under each approach (from
//! the recordings, sampled along the exact motion as the plots are, then thinned to what
//! the eye can tell apart) and every obstacle's start and recorded positions.

use std::collections::BTreeMap;

use serde::Serialize;

use super::rounded;
use crate::experiment::render::plots::robot_path;
use crate::experiment::report::{Failure, Report, RunRow};
use crate::record::Recording;

/// How far a thinned path may stray from the sampled one, m (a pixel of the page's 600-px
/// field is 3 cm).
const PATH_TOLERANCE_M: f64 = 0.02;
/// Decimals of the positions in the page (1 cm).
const DECIMALS: i32 = 2;

/// One scenario (N, seed) with every approach's run on it.
#[derive(Debug, Serialize)]
pub(super) struct Scenario {
    pub n: usize,
    pub seed: Option<u64>,
    pub obstacles: Vec<Track>,
    pub runs: Vec<PathRun>,
}

/// An obstacle: its radius and its positions (x0, y0, x1, y1, ...), the first its start.
#[derive(Debug, Serialize)]
pub(super) struct Track {
    pub id: u32,
    pub r: f64,
    pub xy: Vec<Option<f64>>,
}

/// One run's robot path (x0, y0, x1, y1, ...) and how it ended.
#[derive(Debug, Serialize)]
pub(super) struct PathRun {
    pub approach_number: u8,
    pub approach: String,
    pub file: String,
    /// `reached` or how the run failed.
    pub outcome: &'static str,
    pub travel_time_s: Option<f64>,
    pub xy: Vec<Option<f64>>,
    /// Where it collided.
    pub collision: Option<[Option<f64>; 2]>,
}

/// Flattened, rounded coordinates.
fn flat(points: &[(f64, f64)]) -> Vec<Option<f64>> {
    points
        .iter()
        .flat_map(|&(x, y)| [rounded(x, DECIMALS), rounded(y, DECIMALS)])
        .collect()
}

/// Distance of `p` from the segment `a`-`b`.
fn off_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// The points of `path` that keep it within `tol` of itself (Ramer-Douglas-Peucker, with
/// an explicit stack so a long path cannot overflow the call stack).
pub(super) fn thin(path: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    if path.len() < 3 {
        return path.to_vec();
    }
    let mut keep = vec![false; path.len()];
    keep[0] = true;
    keep[path.len() - 1] = true;
    let mut stack = vec![(0, path.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        let far = (i + 1..j)
            .map(|k| (k, off_segment(path[k], path[i], path[j])))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, d)) = far {
            if d > tol {
                keep[k] = true;
                stack.push((i, k));
                stack.push((k, j));
            }
        }
    }
    path.iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(p, _)| *p)
        .collect()
}

/// A run's path as the page draws it.
fn path_run(rec: &Recording, row: &RunRow) -> PathRun {
    PathRun {
        approach_number: row.approach_number,
        approach: row.approach.name().to_string(),
        file: row.file.clone(),
        outcome: row.failure.map_or("reached", Failure::name),
        travel_time_s: rounded(row.travel_time_s, 3),
        xy: flat(&thin(&robot_path(rec), PATH_TOLERANCE_M)),
        collision: rec
            .summary
            .collision
            .as_ref()
            .map(|c| [rounded(c.x, DECIMALS), rounded(c.y, DECIMALS)]),
    }
}

/// The obstacles of a scenario: each one's start, then its positions at the decision
/// points of the longest of `runs` (the plots' choice: it saw the obstacles longest).
fn tracks(runs: &[&Recording]) -> Vec<Track> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    let longest = runs
        .iter()
        .max_by_key(|r| r.obstacles.len())
        .copied()
        .unwrap_or(first);
    first
        .config
        .scenario
        .obstacles
        .iter()
        .map(|o| {
            let mut pts = vec![(o.x, o.y)];
            pts.extend(longest.obstacles.iter().filter_map(|m| {
                m.obstacles
                    .iter()
                    .find(|s| s.id == o.id)
                    .map(|s| (s.x, s.y))
            }));
            Track {
                id: o.id,
                r: rounded(o.radius, 3).unwrap_or(0.0),
                xy: flat(&thin(&pts, PATH_TOLERANCE_M)),
            }
        })
        .collect()
}

/// A scenario's N and seed.
type ScenarioKey = (usize, Option<u64>);

/// Every scenario of the report, in (N, seed) order. `recs` are the recordings the
/// report's runs were computed from, in the same order.
pub(super) fn scenarios(report: &Report, recs: &[Recording]) -> Vec<Scenario> {
    let mut by: BTreeMap<ScenarioKey, Vec<(&Recording, &RunRow)>> = BTreeMap::new();
    for (rec, row) in recs.iter().zip(&report.runs) {
        by.entry((row.obstacles, row.seed))
            .or_default()
            .push((rec, row));
    }
    by.into_iter()
        .map(|((n, seed), mut runs)| {
            runs.sort_by_key(|(_, row)| row.approach_number);
            let recs: Vec<&Recording> = runs.iter().map(|(r, _)| *r).collect();
            Scenario {
                n,
                seed,
                obstacles: tracks(&recs),
                runs: runs.iter().map(|(rec, row)| path_run(rec, row)).collect(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_corners_and_drops_the_straight() {
        let mut path: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, 0.0)).collect();
        path.extend((1..=10).map(|i| (10.0, i as f64)));
        assert_eq!(
            thin(&path, 0.01),
            vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]
        );
        // A circle keeps enough points to stay within the tolerance.
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|d| {
                let a = (d as f64).to_radians();
                (5.0 * a.cos(), 5.0 * a.sin())
            })
            .collect();
        let t = thin(&circle, 0.02);
        assert!(t.len() > 10 && t.len() < 100, "{}", t.len());
    }
}
