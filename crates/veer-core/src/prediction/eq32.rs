//! The article's scalar UKF benchmark (§3.4, eq. 32), shared by `veer reproduce`, the tests
//! and the filter comparisons:
//! x_{k+1} = 0.2 x_k + 0.01 x_k² + 8 cos(1.2 (k+1)) + w,  y_k = x_k² + v.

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
