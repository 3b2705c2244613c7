//! The filter figures: §3.2's Kalman example and §3.4's eq. 32 UKF example.

use std::path::Path;

use nalgebra::{Matrix4, Vector2, Vector4};
use plotters::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use veer_core::prediction::eq32;
use veer_core::prediction::kalman::ConstantVelocityKf;
use veer_core::prediction::ukf::SigmaParams;

use super::chart::{Fallible, draw_err, line_chart};

/// §3.2: T = 1 s, q = r = 5, P₀ = 5·I, x₀ = (0, 0) with velocity (40, 20), 50 steps.
pub(super) fn kalman_figures(out: &Path) -> Fallible<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let noise = Normal::new(0.0, 5f64.sqrt()).map_err(draw_err)?;
    let (u, v) = (40.0, 20.0);
    let mut kf = ConstantVelocityKf::new(
        Vector4::new(0.0, 0.0, 40.0, 20.0),
        Matrix4::identity() * 5.0,
        5.0,
        5.0,
    );
    let mut truth = Vec::new();
    let mut predicted = Vec::new();
    let mut errors = Vec::new();
    for k in 1..=50 {
        let t = f64::from(k);
        let actual = (u * t, v * t);
        kf.predict(1.0);
        predicted.push((kf.x[0], kf.x[1]));
        errors.push((
            t,
            ((kf.x[0] - actual.0).powi(2) + (kf.x[1] - actual.1).powi(2)).sqrt(),
        ));
        let z = Vector2::new(
            actual.0 + noise.sample(&mut rng),
            actual.1 + noise.sample(&mut rng),
        );
        let _ = kf.update(z);
        truth.push(actual);
    }
    line_chart(
        &out.join("fig03-kalman-positions.svg"),
        "Fig. 3: actual and predicted positions (Kalman, §3.2)",
        ("x (m)", "y (m)"),
        &[("actual", &truth, BLUE), ("predicted", &predicted, RED)],
    )?;
    line_chart(
        &out.join("fig04-kalman-error.svg"),
        "Fig. 4: prediction error (Kalman, §3.2)",
        ("step", "position error (m)"),
        &[("error", &errors, RED)],
    )
}

/// §3.4, eq. 32: x₀ = 1, x̂₀ = 0.5, P₀ = 1000, Q = 10, R = 0.01, 100 steps.
pub(super) fn ukf_figures(out: &Path) -> Fallible<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let params = SigmaParams {
        alpha: 1.0,
        beta: 2.0,
        kappa: 0.0,
    };
    let mut ukf = eq32::filter(params);
    let (mut truth, mut estimate, mut error) = (Vec::new(), Vec::new(), Vec::new());
    for (k, (x, y)) in eq32::series(&mut rng, 100).into_iter().enumerate() {
        eq32::step(&mut ukf, k, y).map_err(|e| e.to_string())?;
        let kk = (k + 1) as f64;
        truth.push((kk, x));
        estimate.push((kk, ukf.x[0]));
        error.push((kk, ukf.x[0] - x));
    }
    line_chart(
        &out.join("fig05-ukf-estimate.svg"),
        "Fig. 5: true value and UKF estimate (eq. 32)",
        ("k", "x"),
        &[("truth", &truth, BLUE), ("UKF estimate", &estimate, RED)],
    )?;
    line_chart(
        &out.join("fig06-ukf-error.svg"),
        "Fig. 6: UKF estimation error (eq. 32; y = x² hides the sign)",
        ("k", "estimate − truth"),
        &[("error", &error, RED)],
    )
}
