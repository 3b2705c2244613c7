//! Kalman filter and UKF against hand-derived values, closed forms and each other.
use nalgebra::{Matrix1, Matrix2, Matrix4, SMatrix, SVector, Vector1, Vector2, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use veer_core::prediction::eq32;
use veer_core::prediction::kalman::{ConstantVelocityKf, transition};
use veer_core::prediction::ukf::{SigmaParams, SqrtRepair, Ukf, UkfError, robust_sqrt};

#[test]
fn one_kalman_step_matches_hand_derivation() {
    // x0 = [0,0,1,0], P0 = I, q = r = 1, T = 1, z = (2, 0).
    // Per axis: P⁻ = A Aᵀ + q·[[1/4, 1/2], [1/2, 1]] = [[2.25, 1.5], [1.5, 2]]; S = 3.25;
    // K = [2.25, 1.5]/3.25; residual 1 → x = 1 + 2.25/3.25, vx = 1 + 1.5/3.25.
    let mut kf =
        ConstantVelocityKf::new(Vector4::new(0., 0., 1., 0.), Matrix4::identity(), 1.0, 1.0);
    kf.predict(1.0);
    assert!((kf.x - Vector4::new(1., 0., 1., 0.)).norm() < 1e-15);
    assert!((kf.p[(0, 0)] - 2.25).abs() < 1e-15 && (kf.p[(0, 2)] - 1.5).abs() < 1e-15);
    assert!((kf.p[(2, 2)] - 2.0).abs() < 1e-15);
    let innov = kf.update(Vector2::new(2.0, 0.0)).unwrap();
    assert!((kf.x[0] - (1.0 + 2.25 / 3.25)).abs() < 1e-14);
    assert!((kf.x[2] - (1.0 + 1.5 / 3.25)).abs() < 1e-14);
    assert!(kf.x[1].abs() < 1e-15 && kf.x[3].abs() < 1e-15);
    assert!((kf.p[(0, 0)] - 2.25 / 3.25).abs() < 1e-14);
    assert!((kf.p[(0, 2)] - 1.5 / 3.25).abs() < 1e-14);
    assert!((kf.p[(2, 2)] - (2.0 - 2.25 / 3.25)).abs() < 1e-14);
    assert!((innov.nis - 1.0 / 3.25).abs() < 1e-14);
}

#[test]
fn steady_state_gain_matches_kalata_closed_form() {
    // For the discrete white-noise-acceleration model with T = 1, the steady-state gains are
    // α = −(λ² + 8λ − (λ+4)√(λ²+8λ))/8 and β = (λ² + 4λ − λ√(λ²+8λ))/4, λ = √q·T²/√r.
    let (q, r): (f64, f64) = (1.0, 4.0);
    let lambda: f64 = q.sqrt() / r.sqrt();
    let root = (lambda * lambda + 8.0 * lambda).sqrt();
    let alpha = -(lambda * lambda + 8.0 * lambda - (lambda + 4.0) * root) / 8.0;
    let beta = (lambda * lambda + 4.0 * lambda - lambda * root) / 4.0;
    let mut kf = ConstantVelocityKf::at_first_observation(Vector2::zeros(), q, r, 100.0);
    for _ in 0..500 {
        kf.predict(1.0);
        let _ = kf.update(Vector2::zeros());
    }
    let k = kf.gain_after(1.0).unwrap();
    assert!(
        (k[(0, 0)] - alpha).abs() < 1e-9,
        "α {} vs {alpha}",
        k[(0, 0)]
    );
    assert!((k[(2, 0)] - beta).abs() < 1e-9, "β {} vs {beta}", k[(2, 0)]);
    assert!(k[(1, 0)].abs() < 1e-12);
}

#[test]
fn irregular_steps_use_the_subdivided_noise_chain() {
    // One 2.5 s step equals three explicit 2.5/3 s steps of DESIGN §3.1's B Q Bᵀ.
    let q = 0.3;
    let (a_big, q_big) = transition(2.5, q);
    let h = 2.5 / 3.0;
    let (a_h, _) = transition(h, q);
    let b = nalgebra::Matrix4x2::new(h * h / 2., 0., 0., h * h / 2., h, 0., 0., h);
    let qh = b * b.transpose() * q;
    let mut chain = Matrix4::zeros();
    for _ in 0..3 {
        chain = a_h * chain * a_h.transpose() + qh;
    }
    assert!((q_big - chain).norm() < 1e-12, "{q_big} vs {chain}");
    assert!((a_big - a_h * a_h * a_h).norm() < 1e-12);
    // A step ≤ 1 s is exactly B Q Bᵀ.
    let (_, q_small) = transition(0.4, q);
    let b = nalgebra::Matrix4x2::new(0.08, 0., 0., 0.08, 0.4, 0., 0., 0.4);
    assert!((q_small - b * b.transpose() * q).norm() < 1e-15);
}

#[test]
fn irregular_track_converges_to_the_truth() {
    let times = [0.0, 0.3, 1.6, 1.8, 4.5, 4.6, 6.0, 9.5, 9.7, 12.0];
    let truth = |t: f64| Vector2::new(3.0 - 0.7 * t, 1.0 + 0.25 * t);
    let mut kf = ConstantVelocityKf::at_first_observation(truth(0.0), 1e-4, 1e-4, 4.0);
    for w in times.windows(2) {
        kf.predict(w[1] - w[0]);
        let innov = kf.update(truth(w[1])).unwrap();
        assert!(innov.nis.is_finite());
    }
    assert!((Vector2::new(kf.x[0], kf.x[1]) - truth(12.0)).norm() < 1e-3);
    assert!((Vector2::new(kf.x[2], kf.x[3]) - Vector2::new(-0.7, 0.25)).norm() < 1e-3);
}

fn cv_model(dt: f64) -> impl Fn(&SVector<f64, 4>) -> SVector<f64, 4> {
    move |s| Vector4::new(s[0] + dt * s[2], s[1] + dt * s[3], s[2], s[3])
}

#[test]
fn ukf_on_a_linear_model_equals_the_kalman_filter() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let noise = Normal::new(0.0, 0.3).unwrap();
    for params in [
        SigmaParams {
            alpha: 1.0,
            beta: 2.0,
            kappa: 0.0,
        },
        SigmaParams {
            alpha: 0.5,
            beta: 2.0,
            kappa: 1.0,
        },
    ] {
        let x0 = Vector4::new(1.0, -2.0, 0.5, 0.1);
        let p0 = Matrix4::from_diagonal(&Vector4::new(0.5, 0.5, 2.0, 2.0));
        // With process noise: the update redraws its sigma points from (x̄⁻, P⁻), so P_y
        // holds H Q Hᵀ and a UKF on a linear model is the Kalman filter (DESIGN §3.2).
        let (q, r) = (0.5, 0.09);
        let mut kf = ConstantVelocityKf::new(x0, p0, q, r);
        let mut ukf = Ukf::<4, 2>::new(x0, p0, params);
        let rm = Matrix2::identity() * r;
        let mut t = 0.0;
        for k in 0..60 {
            let dt = 0.2 + 0.1 * (k % 7) as f64;
            t += dt;
            let z = Vector2::new(
                1.0 + 0.5 * t + noise.sample(&mut rng),
                -2.0 + 0.1 * t + noise.sample(&mut rng),
            );
            kf.predict(dt);
            let (_, qm) = transition(dt, q);
            ukf.predict(cv_model(dt), &qm).unwrap();
            kf.update(z).unwrap();
            ukf.update(&z, |s| Vector2::new(s[0], s[1]), &rm).unwrap();
            assert!(
                (kf.x - ukf.x).norm() < 1e-9,
                "step {k}: {} vs {}",
                kf.x,
                ukf.x
            );
            assert!((kf.p - ukf.p).norm() < 1e-9, "step {k}");
        }
    }
}

#[test]
fn ukf_on_eq32_beats_the_prior_by_far() {
    // Article §3.4: x0 = 1, x̂0 = 0.5, P0 = 1000 (prior σ ≈ 31.6), Q = 10, R = 0.01, 100 steps.
    let mut worst_rmse: f64 = 0.0;
    let mut worst_unsigned: f64 = 0.0;
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let params = SigmaParams {
            alpha: 1.0,
            beta: 2.0,
            kappa: 0.0,
        };
        let mut ukf = eq32::filter(params);
        let (mut se, mut se_unsigned) = (0.0, 0.0);
        for (k, (x, y)) in eq32::series(&mut rng, 100).into_iter().enumerate() {
            eq32::step(&mut ukf, k, y).unwrap();
            se += (ukf.x[0] - x).powi(2);
            se_unsigned += (ukf.x[0].abs() - x.abs()).powi(2);
        }
        worst_rmse = worst_rmse.max((se / 100.0).sqrt());
        worst_unsigned = worst_unsigned.max((se_unsigned / 100.0).sqrt());
    }
    // Measured over seeds 0–19: RMSE at most 5.8 against the prior's σ of 31.6 (a bound of
    // σ₀/4 = 7.9 leaves room for other seeds' sign lock-ins). y = x² hides the sign and carries
    // little information near x = 0, so even |x̂| is off by up to 4.4 RMSE (DESIGN §3.2).
    eprintln!("eq. 32: worst RMSE {worst_rmse:.3}, worst RMSE of |x| {worst_unsigned:.3}");
    assert!(worst_rmse < eq32::P0.sqrt() / 4.0, "RMSE {worst_rmse}");
}

#[test]
fn non_positive_definite_covariance_is_repaired_not_fatal() {
    // Indefinite: eigenvalues 3 and −1.
    let bad = Matrix2::new(1.0, 2.0, 2.0, 1.0);
    let (s, repair) = robust_sqrt(&bad).unwrap();
    assert_eq!(repair, SqrtRepair::EigenClamp);
    assert!(s.iter().all(|v| v.is_finite()));
    // Semi-definite (rank 1): jitter suffices.
    let (_, repair) = robust_sqrt(&Matrix2::new(1.0, 1.0, 1.0, 1.0)).unwrap();
    assert!(matches!(
        repair,
        SqrtRepair::Jitter(_) | SqrtRepair::EigenClamp
    ));
    let mut ukf = Ukf::<2, 1>::new(Vector2::new(1.0, 2.0), bad, SigmaParams::default());
    ukf.predict(|x| *x, &Matrix2::identity()).unwrap();
    assert!(ukf.x.iter().chain(ukf.p.iter()).all(|v| v.is_finite()));
    assert!(ukf.repairs >= 1);
    // NaN is refused with an error, never propagated.
    let nan = SMatrix::<f64, 2, 2>::new(f64::NAN, 0.0, 0.0, 1.0);
    let mut ukf = Ukf::<2, 1>::new(Vector2::zeros(), nan, SigmaParams::default());
    assert_eq!(
        ukf.predict(|x| *x, &Matrix2::identity()),
        Err(UkfError::NonFinite)
    );
    assert_eq!(
        ukf.update(
            &Vector1::new(1.0),
            |s| Vector1::new(s[0]),
            &Matrix1::new(1.0)
        )
        .unwrap_err(),
        UkfError::NoPrediction
    );
}

/// A maneuvering target tracked to 1 cm (the noise given): `position(t)` for t ≤ 0 gives
/// ten fixes 0.5 s apart, the last at t = 0. Returns the error of the prediction at `h`
/// and its σ.
fn precise_maneuver(position: impl Fn(f64) -> Vector2<f64>, h: f64) -> (f64, f64) {
    use veer_core::prediction::{Motion, Observation, Prediction, Track, TrackingParams};
    let track = Track::new(
        (0..10)
            .map(|i| {
                let t = -0.5 * (9 - i) as f64;
                // Deterministic ±1 cm residuals.
                let j = if i % 2 == 0 { 0.01 } else { -0.01 };
                Observation::at(t, position(t) + Vector2::new(j, -j))
            })
            .collect(),
    )
    .expect("a valid track");
    let params = TrackingParams {
        measurement_noise: Some(1e-4),
        ..TrackingParams::default()
    };
    let at = Prediction::from_track(&track, Motion::Maneuvering, &params).at(h);
    ((at.position - position(h)).norm(), at.sigma)
}

#[test]
fn a_precise_accelerating_track_stays_inside_its_margin() {
    // 8 m/s east, 1 m/s² north (across the heading). The two-point start must carry the
    // acceleration's effect on the first velocity (DESIGN §3.3): without it the filter
    // began 0.25 m/s off with a velocity σ of 2 cm/s, and its prediction fell outside 2σ.
    for h in [5.0, 10.0] {
        let (err, sigma) = precise_maneuver(|t| Vector2::new(8.0 * t, 0.5 * t * t), h);
        assert!(err <= 2.0 * sigma, "at {h} s: error {err} m, σ {sigma} m");
        assert!(sigma < 0.1 * h * h, "at {h} s: σ {sigma} m");
    }
}

#[test]
fn a_precise_turning_track_stays_inside_its_margin() {
    // 8 m/s turning at 10°/s: the constant-acceleration model alone is metres off at 10 s;
    // the mixture has to follow the turn or widen to cover it (DESIGN §3.2).
    let w = 10f64.to_radians();
    let r = 8.0 / w;
    for h in [5.0, 10.0] {
        let (err, sigma) = precise_maneuver(
            |t| Vector2::new(r * (w * t).sin(), r * (1.0 - (w * t).cos())),
            h,
        );
        assert!(err <= 2.0 * sigma, "at {h} s: error {err} m, σ {sigma} m");
        assert!(sigma < 0.1 * h * h, "at {h} s: σ {sigma} m");
    }
}

/// A noise estimated from 4 fixes has 2 degrees of freedom: it is the residual sum over
/// χ²₂(0.05) = −2 ln 0.95, not over the median (DESIGN §3.3). Four fixes 1 s apart on a
/// straight line, ±e across it alternately: the quadratic fit leaves the part of
/// (1, −1, 1, −1) along the cubic (−1, 3, −3, 1), 8²/20 = 3.2 e².
#[test]
fn a_noise_estimated_from_four_fixes_is_read_conservatively() {
    use veer_core::prediction::{Observation, Track};
    let e = 0.1;
    let track = Track::new(
        (0..4)
            .map(|i| {
                let s = if i % 2 == 0 { e } else { -e };
                Observation::at(i as f64, Vector2::new(2.0 * i as f64, s))
            })
            .collect(),
    )
    .expect("a valid track");
    let (noise, warning) = veer_core::prediction::noise::resolve(track.observations(), None);
    let expected = (3.2 * e * e / (-2.0 * 0.95f64.ln())).sqrt();
    assert!(warning.is_none());
    assert_eq!(noise.dof, Some(2));
    assert!(
        (noise.sigma - expected).abs() < 1e-9,
        "σ {} against {expected}",
        noise.sigma
    );
}
