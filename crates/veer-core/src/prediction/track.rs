//! Observation histories.

use crate::math::{Metres, Real, Seconds, Vec2};

/// One observation of an obstacle's reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// When it was observed, on the caller's clock.
    pub t: Seconds,
    /// Where the reference point was.
    pub position: Vec2,
    /// The sensor's 1-σ position error of this fix, per axis, when the caller knows it.
    pub sigma: Option<Metres>,
    /// The velocity the source reported with the fix, and its 1-σ per axis (m/s).
    pub velocity: Option<(Vec2, Real)>,
}

impl Observation {
    /// A fix without its own noise figure.
    #[must_use]
    pub fn at(t: Seconds, position: Vec2) -> Self {
        Observation {
            t,
            position,
            sigma: None,
            velocity: None,
        }
    }
}

/// Why observations do not form a track.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// A time or coordinate is NaN or infinite.
    #[error("observation {0} is not finite")]
    NonFinite(usize),
    /// A per-observation sigma is not a positive finite number.
    #[error("observation {0} has a sigma that is not a positive finite number")]
    BadSigma(usize),
    /// A reported velocity or its σ is not finite, or the σ is not positive.
    #[error("observation {0} has a velocity that is not finite or a sigma that is not positive")]
    BadVelocity(usize),
    /// Times must strictly increase.
    #[error("observation {0} is not later than the one before it")]
    NotIncreasing(usize),
}

/// An observation history with finite values and strictly increasing times.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    observations: Vec<Observation>,
}

impl Track {
    /// Checks the invariants and wraps the observations.
    pub fn new(observations: Vec<Observation>) -> Result<Self, TrackError> {
        for (i, o) in observations.iter().enumerate() {
            if !(o.t.is_finite() && o.position.x.is_finite() && o.position.y.is_finite()) {
                return Err(TrackError::NonFinite(i));
            }
            if o.sigma.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
                return Err(TrackError::BadSigma(i));
            }
            if o.velocity.is_some_and(|(v, s)| {
                !(v.x.is_finite() && v.y.is_finite() && s.is_finite() && s > 0.0)
            }) {
                return Err(TrackError::BadVelocity(i));
            }
            if i > 0 && o.t <= observations[i - 1].t {
                return Err(TrackError::NotIncreasing(i));
            }
        }
        Ok(Track { observations })
    }

    /// The observations, oldest first.
    #[must_use]
    pub fn observations(&self) -> &[Observation] {
        &self.observations
    }

    /// Number of observations.
    #[must_use]
    pub fn len(&self) -> usize {
        self.observations.len()
    }

    /// Whether there are no observations.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.observations.is_empty()
    }

    /// The latest observation.
    #[must_use]
    pub fn last(&self) -> Option<&Observation> {
        self.observations.last()
    }
}
