//! The filters' tuning: the request's tracking parameters and the calibrated defaults
//! (DESIGN §3.4), with the sigma points every unscented filter uses.

use super::ukf::SigmaParams;
use crate::math::Real;

/// Filter tuning shared by all obstacles of a request (DESIGN §3.1, §3.3, §3.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingParams {
    /// q: the caller's white-acceleration density for the constant-velocity model (m²/s³),
    /// also the jerk and yaw-acceleration densities of the CTRA model. `None`: the
    /// calibrated defaults ([`LINEAR_PROCESS_NOISE`], [`CTRA_JERK_NOISE`], [`CTRA_YAW_NOISE`]).
    pub process_noise: Option<Real>,
    /// r: the caller's position variance (m²) for every fix without its own `sigma`.
    /// `None`: estimated from each track (DESIGN §3.3).
    pub measurement_noise: Option<Real>,
    /// p_v: accepted for compatibility and ignored with a warning: velocity now starts from
    /// the data (two-point differencing), not from a prior.
    pub initial_velocity_variance: Option<Real>,
    /// k of the uncertainty margin k·σ(t) (DESIGN §3.5).
    pub confidence: Real,
}

impl Default for TrackingParams {
    fn default() -> Self {
        TrackingParams {
            process_noise: None,
            measurement_noise: None,
            initial_velocity_variance: None,
            confidence: DEFAULT_CONFIDENCE,
        }
    }
}

/// Default q of the constant-velocity model (m²/s³), calibrated on the truth battery
/// (BENCHMARKS.md §5): a steady target's residual wander. Acceleration the track cannot
/// rule out is covered separately ([`UNRESOLVED_ACCELERATION`]).
pub const LINEAR_PROCESS_NOISE: Real = 1e-3;
/// a₀² of the CTRA jerk density ((m/s²)²): the acceleration drift a target with none
/// measured still gets.
pub const CTRA_JERK_NOISE: Real = 0.01;
/// ω₀² of the CTRA yaw-acceleration density ((rad/s)²).
pub const CTRA_YAW_NOISE: Real = 4e-4;
/// τ (s): how long a maneuver takes to change by its own size (DESIGN §3.4: chosen on the
/// truth battery, whose maneuvers are constant).
pub const MANEUVER_MEMORY: Real = 300.0;
/// Prior 1-σ of a maneuvering target's turn rate (rad/s) before its track is seen.
pub const TURN_RATE_PRIOR: Real = 0.2;
/// Prior 1-σ of a maneuvering target's longitudinal acceleration (m/s²).
pub const ACCELERATION_PRIOR: Real = 1.0;
/// How much of the acceleration a constant-velocity track cannot rule out (the quadratic
/// fit's estimate and its standard error) enters the linear model's σ(t) (DESIGN §3.5).
pub const UNRESOLVED_ACCELERATION: Real = 1.0;
/// Prior 1-σ (per axis, m/s²) of the acceleration a target called linear may still have:
/// what keeps a short noisy track from implying an absurd one.
pub const LINEAR_ACCELERATION_PRIOR: Real = 1.0;
/// Default k: two standard deviations.
pub const DEFAULT_CONFIDENCE: Real = 2.0;

/// Sigma-point parameters for obstacle tracking: α = 1 keeps every weight non-negative
/// (except none), which is the most robust choice for a 6-state CTRA filter.
pub(super) const TRACKING_SIGMA: SigmaParams = SigmaParams {
    alpha: 1.0,
    beta: 2.0,
    kappa: 0.0,
};
