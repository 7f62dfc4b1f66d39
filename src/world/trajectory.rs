//! Exact obstacle motion: straight lines at constant speed, elastic reflections off the
//! walls and off each other (equal masses), resolved event by event inside each fixed
//! sub-step and stored on the sub-step grid so that every query and replay is exact.

use super::Scenario;
use crate::math::Vec2;

/// One obstacle's state at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleSnapshot {
    pub id: u32,
    pub pos: Vec2,
    pub vel: Vec2,
    pub radius: f64,
}

#[derive(Debug, Clone, Copy)]
struct Body {
    p: Vec2,
    v: Vec2,
    r: f64,
}

/// Obstacle states on the sub-step grid, `t = k * dt` for `k = 0..=steps`.
#[derive(Debug, Clone)]
pub struct ObstacleTrajectory {
    ids: Vec<u32>,
    radii: Vec<f64>,
    dt: f64,
    field: f64,
    steps: usize,
    /// `(steps + 1) * n` positions, grid index by grid index.
    positions: Vec<Vec2>,
    /// The velocities (after the sub-step's events) the obstacles take, each once: an
    /// obstacle's velocity changes only at a bounce.
    velocities: Vec<Vec2>,
    /// Per grid point and obstacle (as `positions`), its velocity's index in `velocities`:
    /// 4 bytes a grid point instead of 16 (a training keeps a trajectory per scenario).
    velocity_at: Vec<u32>,
    /// Upper bound on any obstacle's speed (kinetic energy is conserved).
    speed_bound: f64,
    /// Per obstacle, the largest speed of its interpolated path (the largest sub-step
    /// displacement over the sub-step, or the speed it is extrapolated at past the horizon).
    path_speeds: Vec<f64>,
    /// Per obstacle, the grid indices where its interpolated path bends (the displacement
    /// of the sub-step changes, by a bounce), ascending: between two of them it is a
    /// straight line at constant speed (up to round-off, [`VERTEX_TOLERANCE_M`] a sub-step).
    vertices: Vec<Vec<u32>>,
}

/// Change of an obstacle's displacement over a sub-step, per axis, below which its path is
/// taken not to bend, m (round-off on positions of O(10) m is O(1e-15)).
pub const VERTEX_TOLERANCE_M: f64 = 1e-12;

impl ObstacleTrajectory {
    /// Integrates the scenario's obstacles from 0 to at least `horizon_secs`.
    pub fn new(scenario: &Scenario, field: f64, dt: f64, horizon_secs: f64) -> Self {
        let n = scenario.obstacles.len();
        let steps = (horizon_secs / dt).ceil().max(1.0) as usize;
        let mut bodies: Vec<Body> = scenario
            .obstacles
            .iter()
            .map(|o| Body {
                p: Vec2::new(o.x, o.y),
                v: Vec2::new(o.vx, o.vy),
                r: o.radius,
            })
            .collect();
        let speed_bound = bodies
            .iter()
            .map(|b| b.v.norm_squared())
            .sum::<f64>()
            .sqrt();
        let mut positions = Vec::with_capacity((steps + 1) * n);
        positions.extend(bodies.iter().map(|b| b.p));
        let mut velocities: Vec<Vec2> = bodies.iter().map(|b| b.v).collect();
        let mut velocity_at: Vec<u32> = Vec::with_capacity((steps + 1) * n);
        velocity_at.extend(0..n as u32);
        // Earliest time each pair can possibly touch (a conservative bound), to skip checks.
        let mut next_check = vec![0.0f64; n * n.saturating_sub(1) / 2];
        for k in 0..steps {
            let t0 = k as f64 * dt;
            advance(
                &mut bodies,
                dt,
                field,
                t0,
                &mut next_check,
                2.0 * speed_bound,
            );
            positions.extend(bodies.iter().map(|b| b.p));
            for (i, b) in bodies.iter().enumerate() {
                let last = velocity_at[k * n + i];
                let v = velocities[last as usize];
                // Bit for bit: an equal velocity of other bits (-0.0 for 0.0) is a new one.
                let same = v.x.to_bits() == b.v.x.to_bits() && v.y.to_bits() == b.v.y.to_bits();
                if same {
                    velocity_at.push(last);
                } else {
                    velocity_at.push(velocities.len() as u32);
                    velocities.push(b.v);
                }
            }
        }
        let vertices = vertices(&positions, n, steps);
        let path_speeds = (0..n)
            .map(|i| {
                let last = velocities[velocity_at[steps * n + i] as usize].norm();
                (0..steps)
                    .map(|k| (positions[(k + 1) * n + i] - positions[k * n + i]).norm() / dt)
                    .fold(last, f64::max)
            })
            .collect();
        Self {
            ids: scenario.obstacles.iter().map(|o| o.id).collect(),
            radii: scenario.obstacles.iter().map(|o| o.radius).collect(),
            dt,
            field,
            steps,
            positions,
            velocities,
            velocity_at,
            speed_bound,
            path_speeds,
            vertices,
        }
    }

    /// Times strictly between `ta` and `tb` at which obstacle `i`'s path bends: on every
    /// interval between them (and `ta`, `tb`) [`ObstacleTrajectory::position`] is linear in
    /// time, within [`VERTEX_TOLERANCE_M`] per sub-step (times up to the horizon).
    pub fn bends_between(&self, i: usize, ta: f64, tb: f64) -> impl Iterator<Item = f64> + '_ {
        let v = &self.vertices[i];
        let first = v.partition_point(|&k| k as f64 * self.dt <= ta);
        v[first..]
            .iter()
            .map(|&k| k as f64 * self.dt)
            .take_while(move |&t| t < tb)
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether there are no obstacles.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Last time covered.
    pub fn horizon(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Upper bound on any obstacle's speed, m/s.
    pub fn speed_bound(&self) -> f64 {
        self.speed_bound
    }

    /// The largest speed along obstacle `i`'s path ([`ObstacleTrajectory::position`]), m/s:
    /// it moves no farther than this times the time (up to round-off) over any interval.
    pub fn path_speed(&self, i: usize) -> f64 {
        self.path_speeds[i]
    }

    /// Field side the walls are at.
    pub fn field(&self) -> f64 {
        self.field
    }

    /// Obstacle radius by index.
    pub fn radius(&self, i: usize) -> f64 {
        self.radii[i]
    }

    /// Obstacle id by index.
    pub fn id(&self, i: usize) -> u32 {
        self.ids[i]
    }

    fn grid(&self, t: f64) -> (usize, f64) {
        let x = (t / self.dt).max(0.0);
        let k = x.floor();
        let frac = x - k;
        let k = k as usize;
        if k >= self.steps {
            (self.steps, 0.0)
        } else if frac > 1.0 - 1e-9 {
            (k + 1, 0.0)
        } else {
            (k, frac)
        }
    }

    /// Position of obstacle `i` at time `t` (linear between grid points; times past the
    /// horizon are extrapolated along the last velocity).
    pub fn position(&self, i: usize, t: f64) -> Vec2 {
        self.position_on_grid(i, t, self.grid(t))
    }

    /// The position of every obstacle at time `t`, in order (those of
    /// [`ObstacleTrajectory::position`], with the grid point found once).
    pub fn positions(&self, t: f64) -> impl Iterator<Item = Vec2> + '_ {
        let grid = self.grid(t);
        (0..self.len()).map(move |i| self.position_on_grid(i, t, grid))
    }

    /// [`ObstacleTrajectory::position`] with `t`'s grid point `(k, frac)` given.
    fn position_on_grid(&self, i: usize, t: f64, (k, frac): (usize, f64)) -> Vec2 {
        let n = self.len();
        let p0 = self.positions[k * n + i];
        if k >= self.steps {
            return p0 + self.velocity_on_grid(i, k) * (t - self.horizon()).max(0.0);
        }
        if frac == 0.0 {
            return p0;
        }
        let p1 = self.positions[(k + 1) * n + i];
        p0 + (p1 - p0) * frac
    }

    /// State of every obstacle at time `t`; the velocity is the one in force at `t`.
    pub fn snapshot(&self, t: f64) -> Vec<ObstacleSnapshot> {
        let grid = self.grid(t);
        (0..self.len())
            .map(|i| self.snapshot_on_grid(i, t, grid))
            .collect()
    }

    /// Obstacle `i`'s entry of [`ObstacleTrajectory::snapshot`] alone.
    pub fn snapshot_of(&self, i: usize, t: f64) -> ObstacleSnapshot {
        self.snapshot_on_grid(i, t, self.grid(t))
    }

    fn snapshot_on_grid(&self, i: usize, t: f64, grid: (usize, f64)) -> ObstacleSnapshot {
        ObstacleSnapshot {
            id: self.ids[i],
            pos: self.position_on_grid(i, t, grid),
            vel: self.velocity_on_grid(i, grid.0),
            radius: self.radii[i],
        }
    }

    /// Obstacle `i`'s velocity at grid index `k` (after that sub-step's events).
    #[inline]
    fn velocity_on_grid(&self, i: usize, k: usize) -> Vec2 {
        self.velocities[self.velocity_at[k * self.len() + i] as usize]
    }

    /// State of every obstacle at grid index `k`.
    pub fn grid_states(&self, k: usize) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let n = self.len();
        let k = k.min(self.steps);
        (0..n).map(move |i| (self.positions[k * n + i], self.velocity_on_grid(i, k)))
    }

    /// Number of grid intervals.
    pub fn grid_len(&self) -> usize {
        self.steps
    }

    /// The sub-step.
    pub fn dt(&self) -> f64 {
        self.dt
    }
}

/// Per obstacle, the grid indices where its displacement per sub-step leaves the one at its
/// last bend by more than [`VERTEX_TOLERANCE_M`] on an axis (one pass over the grid, in the
/// order the states are stored).
fn vertices(positions: &[Vec2], n: usize, steps: usize) -> Vec<Vec<u32>> {
    let mut out = vec![Vec::new(); n];
    if steps == 0 {
        return out;
    }
    let disp = |k: usize, i: usize| positions[(k + 1) * n + i] - positions[k * n + i];
    let mut anchors: Vec<Vec2> = (0..n).map(|i| disp(0, i)).collect();
    for k in 1..steps {
        for (i, (anchor, bends)) in anchors.iter_mut().zip(out.iter_mut()).enumerate() {
            let d = disp(k, i);
            let dd = d - *anchor;
            if dd.x.abs() > VERTEX_TOLERANCE_M || dd.y.abs() > VERTEX_TOLERANCE_M {
                bends.push(k as u32);
                *anchor = d;
            }
        }
    }
    out
}

const MAX_EVENTS_PER_SUBSTEP: usize = 10_000;

/// Advances all bodies by `dt`, resolving wall and pair contacts in time order.
fn advance(
    bodies: &mut [Body],
    dt: f64,
    field: f64,
    t0: f64,
    next_check: &mut [f64],
    rel_bound: f64,
) {
    let mut remaining = dt;
    let mut now = t0;
    for _ in 0..MAX_EVENTS_PER_SUBSTEP {
        let mut next = NextEvent {
            remaining,
            best: None,
        };
        next.walls(bodies, field);
        next.pairs(bodies, now, next_check, rel_bound);
        let Some((t, event)) = next.best else {
            for b in bodies.iter_mut() {
                b.p += b.v * remaining;
            }
            return;
        };
        for b in bodies.iter_mut() {
            b.p += b.v * t;
        }
        remaining -= t;
        now += t;
        resolve(bodies, event, field);
    }
    // Pathological cluster: move on without further events (never seen in practice).
    for b in bodies.iter_mut() {
        b.p += b.v * remaining;
    }
}

/// The search for the earliest event within the `remaining` time of a sub-step: the first
/// one seen wins a tie (the walls before the pairs, in body order).
struct NextEvent {
    remaining: f64,
    best: Option<(f64, Event)>,
}

impl NextEvent {
    #[inline]
    fn consider(&mut self, t: f64, e: Event) {
        if t <= self.remaining && self.best.is_none_or(|(bt, _)| t < bt) {
            self.best = Some((t, e));
        }
    }

    /// Every body's next contact with a wall.
    #[inline]
    fn walls(&mut self, bodies: &[Body], field: f64) {
        for (i, b) in bodies.iter().enumerate() {
            for axis in 0..2 {
                let (p, v) = (b.p[axis], b.v[axis]);
                // Skip the division when the wall is clearly out of reach this sub-step.
                let reach = p + v * self.remaining;
                if v > 0.0 && reach >= field - b.r - 1e-9 {
                    self.consider(((field - b.r - p) / v).max(0.0), Event::Wall(i, axis));
                } else if v < 0.0 && reach <= b.r + 1e-9 {
                    self.consider(((b.r - p) / v).max(0.0), Event::Wall(i, axis));
                }
            }
        }
    }

    /// Every pair's next contact, skipping the pairs that cannot touch before their
    /// `next_check` time (and setting it for those found far apart, `rel_bound` the bound on
    /// any relative speed).
    #[inline]
    fn pairs(&mut self, bodies: &[Body], now: f64, next_check: &mut [f64], rel_bound: f64) {
        let n = bodies.len();
        let remaining = self.remaining;
        let mut pair = 0;
        for i in 0..n {
            for j in (i + 1)..n {
                let idx = pair;
                pair += 1;
                if next_check[idx] > now + remaining {
                    continue;
                }
                let dp = bodies[j].p - bodies[i].p;
                let dv = bodies[j].v - bodies[i].v;
                let rsum = bodies[i].r + bodies[j].r;
                let dist = dp.norm();
                let gap = dist - rsum;
                if rel_bound > 0.0 && gap > rel_bound * remaining {
                    next_check[idx] = now + gap / rel_bound;
                    continue;
                }
                if let Some(t) = pair_contact_time(dp, dv, rsum) {
                    self.consider(t, Event::Pair(i, j));
                }
            }
        }
    }
}

/// When two circles at relative position `dp` and velocity `dv` (radii summing to `rsum`)
/// touch, from now (0 when they already overlap and approach); None when they separate or
/// miss.
#[inline]
fn pair_contact_time(dp: Vec2, dv: Vec2, rsum: f64) -> Option<f64> {
    let b = dp.dot(&dv);
    if b >= 0.0 {
        return None; // separating
    }
    let a = dv.norm_squared();
    let c = dp.norm_squared() - rsum * rsum;
    if c <= 0.0 {
        return Some(0.0);
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    Some(t.max(0.0))
}

/// The bounce of an event: a wall reflects one velocity component, a pair of equal masses
/// exchanges the normal components.
#[inline]
fn resolve(bodies: &mut [Body], event: Event, field: f64) {
    match event {
        Event::Wall(i, axis) => {
            let b = &mut bodies[i];
            b.v[axis] = -b.v[axis];
            // Remove round-off penetration.
            b.p[axis] = b.p[axis].clamp(b.r, field - b.r);
        }
        Event::Pair(i, j) => {
            let normal = (bodies[j].p - bodies[i].p).normalize();
            let vi = bodies[i].v.dot(&normal);
            let vj = bodies[j].v.dot(&normal);
            // Equal masses: exchange the normal components.
            bodies[i].v += normal * (vj - vi);
            bodies[j].v += normal * (vi - vj);
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Event {
    Wall(usize, usize),
    Pair(usize, usize),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ModelParams;
    use crate::world::Obstacle;

    fn one(x: f64, y: f64, vx: f64, vy: f64, r: f64, id: u32) -> Obstacle {
        Obstacle {
            id,
            x,
            y,
            vx,
            vy,
            radius: r,
        }
    }

    #[test]
    fn no_obstacle_outruns_its_path_speed() {
        let m = ModelParams::default();
        let mut pairs = 0;
        for seed in 0..6 {
            let s = Scenario::generate(16, 1_000_000 + seed, &m).unwrap();
            let tr = ObstacleTrajectory::new(&s, 20.0, 0.05, 330.0);
            for i in 0..tr.len() {
                assert!(tr.path_speed(i) <= tr.speed_bound() * (1.0 + 1e-12));
                // The bound is the obstacle's real top speed, not a loose one: its fastest
                // sub-step (or its drift past the horizon).
                let dt = 0.05;
                let h = tr.horizon();
                let fastest = (0..tr.grid_len())
                    .map(|k| {
                        let t = k as f64 * dt;
                        (tr.position(i, t + dt) - tr.position(i, t)).norm() / dt
                    })
                    .fold(
                        (tr.position(i, h + 10.0) - tr.position(i, h)).norm() / 10.0,
                        f64::max,
                    );
                assert!(
                    (fastest - tr.path_speed(i)).abs() < 1e-9,
                    "obstacle {i}: {fastest} vs {}",
                    tr.path_speed(i)
                );
                for k in 0..200 {
                    let ta = (k as f64 * 1.618) % 320.0;
                    let tb = ta + [0.013, 0.4, 4.0, 16.0][k % 4];
                    let moved = (tr.position(i, tb) - tr.position(i, ta)).norm();
                    let bound = tr.path_speed(i) * (tb - ta);
                    assert!(moved <= bound + 1e-12, "obstacle {i}: {moved} > {bound}");
                    pairs += 1;
                }
            }
        }
        assert_eq!(pairs, 19_200);
    }

    #[test]
    fn wall_reflection_is_mirror() {
        let s = Scenario {
            case: 1,
            seed: None,
            obstacles: vec![one(19.0, 10.0, 0.2, 0.1, 0.5, 0)],
        };
        let tr = ObstacleTrajectory::new(&s, 20.0, 0.05, 10.0);
        // Hits x = 19.5 after 2.5 s, then comes back: at t = 5 s, x = 19.5 - 0.5 = 19.0.
        let p = tr.position(0, 5.0);
        assert!((p.x - 19.0).abs() < 1e-9, "{p:?}");
        assert!((p.y - 10.5).abs() < 1e-9);
        let snap = tr.snapshot(5.0);
        assert!(snap[0].vel.x < 0.0);
    }

    #[test]
    fn head_on_pair_exchanges_velocities() {
        let s = Scenario {
            case: 2,
            seed: None,
            obstacles: vec![
                one(5.0, 10.0, 0.1, 0.0, 0.5, 0),
                one(8.0, 10.0, -0.1, 0.0, 0.5, 1),
            ],
        };
        let tr = ObstacleTrajectory::new(&s, 20.0, 0.05, 20.0);
        // Contact after 10 s (gap 2 m closing at 0.2 m/s); then they separate.
        let snap = tr.snapshot(15.0);
        assert!(snap[0].vel.x < 0.0 && snap[1].vel.x > 0.0);
        assert!((snap[0].pos.x - 5.5).abs() < 1e-9, "{:?}", snap[0].pos);
    }

    #[test]
    fn generated_obstacles_never_overlap() {
        let m = ModelParams::default();
        for seed in 0..10 {
            let s = Scenario::generate(16, seed, &m).unwrap();
            let tr = ObstacleTrajectory::new(&s, 20.0, 0.05, 330.0);
            for k in 0..=tr.grid_len() {
                let st: Vec<_> = tr.grid_states(k).collect();
                for i in 0..st.len() {
                    let r = tr.radius(i);
                    assert!(st[i].0.x >= r - 1e-9 && st[i].0.x <= 20.0 - r + 1e-9);
                    assert!(st[i].0.y >= r - 1e-9 && st[i].0.y <= 20.0 - r + 1e-9);
                    for j in 0..i {
                        let d = (st[i].0 - st[j].0).norm();
                        assert!(
                            d >= r + tr.radius(j) - 1e-7,
                            "seed {seed} k {k}: {i} {j} overlap {d}"
                        );
                    }
                }
            }
        }
    }
}
