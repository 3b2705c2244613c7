//! A predicted position with its uncertainty, and a filter's estimate as reported.

use nalgebra::Matrix2;

use crate::math::{Real, Seconds, Vec2};

/// A predicted reference-point position with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictedPosition {
    /// Time of the prediction.
    pub t: Seconds,
    /// Predicted reference-point position.
    pub position: Vec2,
    /// Position covariance.
    pub covariance: Matrix2<Real>,
    /// √(largest eigenvalue of the covariance) (DESIGN §3.5).
    pub sigma: Real,
    /// Predicted heading change since the last observation (rad, counter-clockwise): the
    /// polygon turns by it (maneuvering model; 0 otherwise, DESIGN §3.4).
    pub rotation: Real,
    /// 1-σ of that heading change (rad).
    pub rotation_sigma: Real,
}

/// The filter's current estimate, for the `predict` endpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Time of the estimate (the last observation, or none for a static obstacle).
    pub t: Option<Seconds>,
    /// Names of the state components.
    pub labels: &'static [&'static str],
    /// State vector.
    pub state: Vec<Real>,
    /// Covariance, row-major.
    pub covariance: Vec<Vec<Real>>,
}
