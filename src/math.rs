//! Small geometry helpers: 2D vectors, angle wrapping and signed angles.

pub use nalgebra::Vector2;

/// A 2D vector in metres (world frame).
pub type Vec2 = Vector2<f64>;

/// Length of a plane vector given as `[x, y]` (as recorded).
pub fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Wraps an angle in radians into (-pi, pi].
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// Direction of a vector in radians, counter-clockwise from +x.
pub fn bearing(v: Vec2) -> f64 {
    v.y.atan2(v.x)
}

/// Unit vector of a heading in radians.
pub fn unit(heading_rad: f64) -> Vec2 {
    Vec2::new(heading_rad.cos(), heading_rad.sin())
}

/// Signed angle in degrees from reference direction `from_rad` to `to_rad`, in the fuzzy
/// controller's convention: negative = left (counter-clockwise), positive = right.
pub fn controller_angle_deg(from_rad: f64, to_rad: f64) -> f64 {
    -wrap_pi(to_rad - from_rad).to_degrees()
}

/// Inverse of [`controller_angle_deg`]: the heading reached by deviating `deviation_deg`
/// (negative = left) from the reference direction `reference_rad`.
pub fn apply_deviation(reference_rad: f64, deviation_deg: f64) -> f64 {
    wrap_pi(reference_rad - deviation_deg.to_radians())
}

/// Minimum distance over `s in [0, 1]` between two points moving linearly from `a0` to `a1`
/// and from `b0` to `b1` over the same interval; returns (distance, s).
pub fn min_distance_linear(a0: Vec2, a1: Vec2, b0: Vec2, b1: Vec2) -> (f64, f64) {
    let d0 = a0 - b0;
    let dd = (a1 - a0) - (b1 - b0);
    let denom = dd.norm_squared();
    let s = if denom < 1e-18 {
        0.0
    } else {
        (-d0.dot(&dd) / denom).clamp(0.0, 1.0)
    };
    ((d0 + dd * s).norm(), s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_stays_in_range() {
        for k in -20..20 {
            let a = k as f64 * 0.7;
            let w = wrap_pi(a);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
            // a - w is a whole number of turns (compared by magnitude: a one-sided `< 1e-9`
            // passed for any w below the right one).
            let turns = (a - w) / std::f64::consts::TAU;
            assert!((turns.round() - turns).abs() < 1e-9, "{a} -> {w}");
        }
    }

    #[test]
    fn left_is_negative() {
        // Goal along +x, obstacle at +y (counter-clockwise = left): negative angle.
        let a = controller_angle_deg(0.0, std::f64::consts::FRAC_PI_2);
        assert!((a + 90.0).abs() < 1e-9);
        // Deviating +30 (right) from +x heads clockwise.
        let h = apply_deviation(0.0, 30.0);
        assert!((h + 30f64.to_radians()).abs() < 1e-12);
        assert!((controller_angle_deg(0.0, h) - 30.0).abs() < 1e-9);
    }

    #[test]
    fn linear_min_distance() {
        let (d, s) = min_distance_linear(
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(0.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-12);
        assert!((s - 0.5).abs() < 1e-12);
    }
}
