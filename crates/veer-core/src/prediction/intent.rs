//! Obstacles that say where they will be (DESIGN §3.7): a cooperative aircraft's timed path,
//! as a fleet manager or a UTM operational intent gives it. Its prediction is the path
//! interpolated in time, held still before its first and after its last point, with a σ
//! that starts at the navigation accuracy and may grow with time.

use crate::geometry::polyline::position_at_time;
use crate::math::{Metres, Real, Seconds, Vec2};

/// A timed path with its accuracy, validated: at least two points, times strictly
/// increasing, everything finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Intent {
    points: Vec<(Seconds, Vec2)>,
    /// 1-σ of the position about the path at its first point, metres.
    sigma: Metres,
    /// How fast σ grows after the first point, m/s.
    growth: Real,
}

/// Why a timed path is not an intent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum IntentError {
    /// Fewer than two points.
    #[error("an intent needs at least 2 points")]
    TooShort,
    /// A time not after the one before it, at this index.
    #[error("intent times must strictly increase (point {0})")]
    NotIncreasing(usize),
    /// A coordinate, time or σ that is not a finite number (σ and growth also ≥ 0).
    #[error("intent values must be finite, σ and its growth ≥ 0")]
    NotFinite,
}

impl Intent {
    /// The intent of `points` (time, position), σ `sigma` at the first point growing by
    /// `growth` m/s.
    ///
    /// # Errors
    /// [`IntentError`] when the path is not a usable intent.
    pub fn new(
        points: Vec<(Seconds, Vec2)>,
        sigma: Metres,
        growth: Real,
    ) -> Result<Self, IntentError> {
        if points.len() < 2 {
            return Err(IntentError::TooShort);
        }
        let finite = |v: Real| v.is_finite();
        let points_finite = points
            .iter()
            .all(|(t, p)| finite(*t) && finite(p.x) && finite(p.y));
        let sigma_ok = finite(sigma) && sigma >= 0.0 && finite(growth) && growth >= 0.0;
        if !(points_finite && sigma_ok) {
            return Err(IntentError::NotFinite);
        }
        if let Some(i) = (1..points.len()).find(|&i| points[i].0 <= points[i - 1].0) {
            return Err(IntentError::NotIncreasing(i));
        }
        Ok(Intent {
            points,
            sigma,
            growth,
        })
    }

    /// The time of the first point.
    #[must_use]
    pub fn start(&self) -> Seconds {
        self.points[0].0
    }

    /// The position at `t`: the path interpolated linearly in time, held at its ends.
    #[must_use]
    pub fn position(&self, t: Seconds) -> Vec2 {
        // An intent has at least two points, so there is always a position.
        position_at_time(&self.points, t, |p| p.0, |p| p.1).unwrap_or_else(Vec2::zeros)
    }

    /// The velocity at `t` (0 before the first and after the last point).
    #[must_use]
    pub fn velocity(&self, t: Seconds) -> Vec2 {
        let last = self.points.len() - 1;
        if t < self.points[0].0 || t >= self.points[last].0 {
            return Vec2::zeros();
        }
        let i = self
            .points
            .partition_point(|(ti, _)| *ti <= t)
            .clamp(1, last);
        let ((t0, p0), (t1, p1)) = (self.points[i - 1], self.points[i]);
        (p1 - p0) / (t1 - t0)
    }

    /// 1-σ of the position at `t`: the given accuracy, growing linearly from the first
    /// point on (not before it: an intent is no less accurate for being early).
    #[must_use]
    pub fn sigma(&self, t: Seconds) -> Metres {
        self.sigma + self.growth * (t - self.start()).max(0.0)
    }

    /// The largest distance, between `t0` and `t1`, of the path from the straight line that
    /// joins its positions at those times, moved along it at constant speed: what a
    /// prediction sampled only at `t0` and `t1` misses. Both are piecewise linear in time, so
    /// the largest gap is at one of the path's points in between.
    #[must_use]
    pub fn chord_error(&self, t0: Seconds, t1: Seconds) -> Metres {
        if t1 <= t0 {
            return 0.0;
        }
        let (a, b) = (self.position(t0), self.position(t1));
        self.points
            .iter()
            .filter(|(t, _)| *t > t0 && *t < t1)
            .map(|(t, p)| (a + (b - a) * ((t - t0) / (t1 - t0)) - p).norm())
            .fold(0.0, Real::max)
    }
}
