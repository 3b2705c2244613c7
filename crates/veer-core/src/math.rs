//! Scalar and vector aliases, tolerances, and the one bridge to parry's glam types.
//!
//! The domain works in nalgebra's `Vector2<f64>` (metres, east/north); parry 0.31 speaks
//! glam (`DVec2`). Every conversion goes through [`to_parry`] so the two never mix elsewhere.

use nalgebra::Vector2;

/// Metres, seconds and every other physical scalar are `f64` (DESIGN §2).
pub type Real = f64;
/// A time on the caller's clock, in seconds.
pub type Seconds = f64;
/// A length in metres.
pub type Metres = f64;
/// A point or a displacement in the local frame: x east, y north, metres.
pub type Vec2 = Vector2<Real>;

/// Coordinates must stay within this distance of the origin so that squared distances
/// (≈ 4·10¹⁴) keep far more precision than any safety distance needs (DESIGN §6.3).
pub const COORD_LIMIT: Metres = 1.0e7;

/// Extra clearance the planner demands beyond the required margin, so that an independent
/// check with different round-off still finds a planned path safe.
pub const SAFETY_SLACK: Metres = 1.0e-6;

/// Lengths below this are treated as zero (duplicate points, degenerate segments).
pub const LENGTH_EPS: Metres = 1.0e-9;

/// When something exists: from `start` to `end` on the caller's clock (DESIGN §3.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeWindow {
    /// From, seconds.
    pub start: Seconds,
    /// Until, seconds (not before `start`).
    pub end: Seconds,
}

impl TimeWindow {
    /// Whether `t` falls within the window, its ends included.
    #[must_use]
    pub fn contains(&self, t: Seconds) -> bool {
        (self.start..=self.end).contains(&t)
    }

    /// The part of the segment flown from `a` at `ta` to `b` at `tb` (at a constant speed)
    /// that falls within the window, `None` when none does.
    #[must_use]
    pub fn clip(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
    ) -> Option<(Vec2, Seconds, Vec2, Seconds)> {
        let (from, to) = (ta.max(self.start), tb.min(self.end));
        // Also `None` for a time that is not a number.
        if from.partial_cmp(&to).is_none_or(std::cmp::Ordering::is_gt) {
            return None;
        }
        if tb <= ta {
            return Some((a, ta, b, tb));
        }
        let at = |t: Seconds| a + (b - a) * ((t - ta) / (tb - ta));
        Some((at(from), from, at(to), to))
    }
}

/// Converts a domain vector into parry's vector type.
#[inline]
#[must_use]
pub fn to_parry(p: Vec2) -> parry2d_f64::math::Vector {
    parry2d_f64::math::Vector::new(p.x, p.y)
}

/// The z component of the 2-D cross product `a × b`.
#[inline]
#[must_use]
pub fn cross(a: Vec2, b: Vec2) -> Real {
    a.x * b.y - a.y * b.x
}

/// Wraps an angle to (−π, π].
#[inline]
#[must_use]
pub fn wrap_angle(a: Real) -> Real {
    let two_pi = std::f64::consts::TAU;
    let mut w = a % two_pi;
    if w > std::f64::consts::PI {
        w -= two_pi;
    } else if w <= -std::f64::consts::PI {
        w += two_pi;
    }
    w
}

/// The `p` quantile (0 to 1) of values sorted ascending, by the nearest rank; NaN when there
/// are none. Simulations, tests and benches report their percentiles with this one rule.
#[must_use]
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p.clamp(0.0, 1.0)).round() as usize]
}

/// The `p` quantile of χ² with `dof` degrees of freedom (statrs), `None` where it is not a
/// finite positive number (dof ≤ 0, p at 0 or 1).
#[must_use]
pub fn chi2_quantile(dof: Real, p: Real) -> Option<Real> {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    ChiSquared::new(dof)
        .ok()
        .map(|d| d.inverse_cdf(p))
        .filter(|q| q.is_finite() && *q > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_stays_in_range() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_angle(7.0) - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn percentile_is_the_nearest_rank() {
        let v = [1.0, 2.0, 3.0, 4.0];
        // Ranks (n − 1)·p rounded half away from zero: 0, 1.5 → 2, 2.97 → 3, 3.
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 0.99), 4.0);
        assert_eq!(percentile(&v, 1.0), 4.0);
        assert_eq!(percentile(&[7.0], 0.3), 7.0);
        assert!(percentile(&[], 0.5).is_nan());
    }

    #[test]
    fn chi2_quantile_matches_tables() {
        // Tabulated χ²₀.₉₅: dof 2 → 5.991, dof 10 → 18.307; the median of dof 2 is 2 ln 2.
        assert!((chi2_quantile(2.0, 0.95).unwrap() - 5.991_464_547_107_979).abs() < 1e-9);
        assert!((chi2_quantile(10.0, 0.95).unwrap() - 18.307).abs() < 1e-3);
        assert!((chi2_quantile(2.0, 0.5).unwrap() - 2.0 * std::f64::consts::LN_2).abs() < 1e-12);
        assert_eq!(chi2_quantile(0.0, 0.5), None);
        assert_eq!(chi2_quantile(2.0, 1.0), None);
    }
}
