//! The article's scalar UKF benchmark (§3.4, eq. 32), shared by `veer reproduce`, the tests
//! and the filter comparisons:
//! x_{k+1} = 0.2 x_k + 0.01 x_k² + 8 cos(1.2 (k+1)) + w,  y_k = x_k² + v.

use nalgebra::{Matrix1, Vector1};
use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::ukf::{SigmaParams, Ukf, UkfError};
use crate::math::Real;

/// True initial state.
pub const X0: Real = 1.0;
/// Initial estimate.
pub const X_HAT0: Real = 0.5;
/// Initial estimate variance.
pub const P0: Real = 1000.0;
/// Process noise variance.
pub const Q: Real = 10.0;
/// Measurement noise variance.
pub const R: Real = 0.01;

/// The deterministic part of the process model at index `k`.
#[must_use]
pub fn transition(k: usize, x: Real) -> Real {
    0.2 * x + 0.01 * x * x + 8.0 * (1.2 * (k as Real + 1.0)).cos()
}

/// The measurement model.
#[must_use]
pub fn measure(x: Real) -> Real {
    x * x
}

/// The article's filter for the series: x̂₀ and P₀ as above, the sigma points of `params`.
#[must_use]
pub fn filter(params: SigmaParams) -> Ukf<1, 1> {
    Ukf::new(Vector1::new(X_HAT0), Matrix1::new(P0), params)
}

/// One step of the series through the filter: predict from index `k` with the process
/// model, then update with the measurement `y`.
///
/// # Errors
/// The filter's own, when a step leaves it without a finite estimate.
pub fn step(ukf: &mut Ukf<1, 1>, k: usize, y: Real) -> Result<(), UkfError> {
    ukf.predict(|s| Vector1::new(transition(k, s[0])), &Matrix1::new(Q))?;
    ukf.update(
        &Vector1::new(y),
        |s| Vector1::new(measure(s[0])),
        &Matrix1::new(R),
    )?;
    Ok(())
}

/// `steps` true states and their measurements `(x_k, y_k)`, k = 0, 1, …, drawn from `rng`
/// (the process noise, then the measurement noise, at each step).
#[must_use]
pub fn series(rng: &mut impl Rng, steps: usize) -> Vec<(Real, Real)> {
    // Q and R are positive constants, so both distributions exist.
    let (Ok(w), Ok(v)) = (Normal::new(0.0, Q.sqrt()), Normal::new(0.0, R.sqrt())) else {
        return Vec::new();
    };
    let mut x = X0;
    (0..steps)
        .map(|k| {
            x = transition(k, x) + w.sample(rng);
            (x, measure(x) + v.sample(rng))
        })
        .collect()
}
