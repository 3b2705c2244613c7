//! Filter micro-benchmarks (targets: a Kalman predict+update under 200 ns, a CTRA
//! UKF step under 3 µs). Run with `cargo bench --bench filters`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2, Vector4};
use veer_core::prediction::classify::classify;
use veer_core::prediction::kalman::ConstantVelocityKf;
use veer_core::prediction::ukf::{SigmaParams, Ukf};
use veer_core::prediction::{Observation, Track, ctra, noise};

fn kalman_step(c: &mut Criterion) {
    let mut kf = ConstantVelocityKf::at_first_observation(Vector2::new(0.0, 0.0), 1e-4, 1e-4, 4.0);
    let mut k = 0.0_f64;
    c.bench_function("kalman predict+update (dt = 1 s)", |b| {
        b.iter(|| {
            k += 1.0;
            kf.predict(black_box(1.0));
            black_box(kf.update(black_box(Vector2::new(0.5 * k, 0.1 * k))))
        });
    });
    let mut kf = ConstantVelocityKf::new(
        Vector4::new(0.0, 0.0, 0.5, 0.1),
        Matrix4x4::identity(),
        1e-4,
        1e-4,
    );
    c.bench_function("kalman predict only (dt = 1 s)", |b| {
        b.iter(|| kf.predict(black_box(1.0)));
    });
}

type Matrix4x4 = nalgebra::Matrix4<f64>;

fn ukf_step(c: &mut Criterion) {
    let x0 = SVector::<f64, 6>::from([0.0, 0.0, 0.3, 1.0, 0.05, 0.1]);
    let p0 =
        SMatrix::<f64, 6, 6>::from_diagonal(&SVector::from([1e-4, 1e-4, 0.25, 4.0, 0.25, 1.0]));
    let params = SigmaParams {
        alpha: 1.0,
        beta: 2.0,
        kappa: 0.0,
    };
    let mut ukf = Ukf::<6, 2>::new(x0, p0, params).with_angles(ctra::ANGLES, [false, false]);
    let r = Matrix2::identity() * 1e-4;
    let mut truth = x0;
    c.bench_function("ctra ukf predict+update (dt = 1 s)", |b| {
        b.iter(|| {
            truth = ctra::transition(&truth, 1.0);
            let noise = ctra::process_noise(&ukf.x, 1.0, 1e-4, 1e-4);
            let _ = ukf.predict(|s| ctra::transition(s, 1.0), &noise);
            black_box(ukf.update(&ctra::measure(&truth), ctra::measure, &r)).ok();
            // Keep the state bounded over millions of iterations.
            if truth[0].abs() > 1e6 {
                truth = x0;
                ukf = Ukf::<6, 2>::new(x0, p0, params).with_angles(ctra::ANGLES, [false, false]);
            }
        });
    });
}

fn classification(c: &mut Criterion) {
    let obs: Vec<Observation> = (0..50)
        .map(|i| {
            let t = f64::from(i) - 49.0;
            Observation::at(
                t,
                Vector2::new(12.0 - 0.2 * t + 0.01 * (i % 3) as f64, -1.5 + 0.005 * t * t),
            )
        })
        .collect();
    let track = Track::new(obs).expect("valid track");
    let (noise, _) = noise::resolve(track.observations(), None);
    c.bench_function("classify a 50-point track", |b| {
        b.iter(|| black_box(classify(black_box(&track), &noise)));
    });
}

criterion_group!(benches, kalman_step, ukf_step, classification);
criterion_main!(benches);
