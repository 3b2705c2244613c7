//! Obstacles that say where they will be (DESIGN §3.7): a cooperative aircraft's timed path,
//! as a fleet manager or a UTM operational intent gives it. Its prediction is the path
//! interpolated in time, held still before its first and after its last point, with a σ
//! that starts at the navigation accuracy and may grow with time, or that each point gives.

use crate::geometry::polyline::position_at_time;
use crate::math::{Metres, Real, Seconds, Vec2};

/// A timed path with its accuracy, validated: at least two points, times strictly
/// increasing, everything finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Intent {
    points: Vec<(Seconds, Vec2)>,
    sigma: IntentSigma,
}

/// How uncertain an intent's position is, 1-σ on both axes.
#[derive(Debug, Clone, PartialEq)]
pub enum IntentSigma {
    /// `sigma` metres at the first point, growing by `growth` m/s after it.
    Growing {
        /// At the first point, metres.
        sigma: Metres,
        /// After it, m/s.
        growth: Real,
    },
    /// One σ per point, interpolated linearly in time and held at the ends: a tracker's
    /// own prediction sent as an intent.
    PerPoint(Vec<Metres>),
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
    /// A per-point σ list whose length is not the number of points.
    #[error("a per-point σ needs one value per intent point")]
    SigmaCount,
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
        Intent::with_sigma(points, IntentSigma::Growing { sigma, growth })
    }

    /// The intent of `points` (time, position) with the uncertainty `sigma`.
    ///
    /// # Errors
    /// [`IntentError`] when the path is not a usable intent; a per-point σ list must have
    /// one value per point ([`IntentError::SigmaCount`]).
    pub fn with_sigma(
        points: Vec<(Seconds, Vec2)>,
        sigma: IntentSigma,
    ) -> Result<Self, IntentError> {
        if points.len() < 2 {
            return Err(IntentError::TooShort);
        }
        let finite = |v: Real| v.is_finite();
        let points_finite = points
            .iter()
            .all(|(t, p)| finite(*t) && finite(p.x) && finite(p.y));
        let usable = |v: Real| finite(v) && v >= 0.0;
        let sigma_ok = match &sigma {
            IntentSigma::Growing { sigma, growth } => usable(*sigma) && usable(*growth),
            IntentSigma::PerPoint(values) => {
                if values.len() != points.len() {
                    return Err(IntentError::SigmaCount);
                }
                values.iter().all(|v| usable(*v))
            }
        };
        if !(points_finite && sigma_ok) {
            return Err(IntentError::NotFinite);
        }
        if let Some(i) = (1..points.len()).find(|&i| points[i].0 <= points[i - 1].0) {
            return Err(IntentError::NotIncreasing(i));
        }
        Ok(Intent { points, sigma })
    }

    /// The time of the first point.
    #[must_use]
    pub fn start(&self) -> Seconds {
        self.points[0].0
    }

    /// The times of its points, in order.
    pub fn times(&self) -> impl Iterator<Item = Seconds> + '_ {
        self.points.iter().map(|(t, _)| *t)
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
    /// point on (not before it: an intent is no less accurate for being early); or the
    /// points' own σ, interpolated.
    #[must_use]
    pub fn sigma(&self, t: Seconds) -> Metres {
        match &self.sigma {
            IntentSigma::Growing { sigma, growth } => sigma + growth * (t - self.start()).max(0.0),
            IntentSigma::PerPoint(values) => {
                let last = self.points.len() - 1;
                if t <= self.points[0].0 {
                    return values[0];
                }
                if t >= self.points[last].0 {
                    return values[last];
                }
                let i = self
                    .points
                    .partition_point(|(ti, _)| *ti <= t)
                    .clamp(1, last);
                let (t0, t1) = (self.points[i - 1].0, self.points[i].0);
                let u = (t - t0) / (t1 - t0);
                values[i - 1] + (values[i] - values[i - 1]) * u
            }
        }
    }

    /// The largest σ between `t0` and `t1`: at an end, or at a point in between, since σ is
    /// piecewise linear in time either way.
    #[must_use]
    pub fn sigma_peak(&self, t0: Seconds, t1: Seconds) -> Metres {
        let ends = self.sigma(t0).max(self.sigma(t1));
        match &self.sigma {
            IntentSigma::Growing { .. } => ends,
            IntentSigma::PerPoint(values) => self
                .points
                .iter()
                .zip(values)
                .filter(|((t, _), _)| *t > t0 && *t < t1)
                .map(|(_, s)| *s)
                .fold(ends, Real::max),
        }
    }

    /// Whether the intent is exact: no σ anywhere.
    #[must_use]
    pub fn is_exact(&self) -> bool {
        match &self.sigma {
            IntentSigma::Growing { sigma, growth } => *sigma == 0.0 && *growth == 0.0,
            IntentSigma::PerPoint(values) => values.iter().all(|v| *v == 0.0),
        }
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
