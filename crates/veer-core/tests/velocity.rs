//! Fixes that report their velocity, as ADS-B does (DESIGN §3.1): the constant-velocity
//! filter and its acceleration allowance take it, the prediction narrows, and its σ still
//! covers the true position of straight, accelerating and turning targets, judged by the
//! tests' own kinematics.

use veer_judge as support;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde_json::json;
use support::truth::{COVERAGE_K, Coverage, nominal};
use veer_core::engine::{self, Control};
use veer_core::error::Error;
use veer_core::model::{MotionClassMsg, PredictRequest, PredictResponse};
use veer_core::validate::Limits;

fn predict(v: serde_json::Value) -> Result<PredictResponse, Error> {
    let req: PredictRequest = serde_json::from_value(v).expect("a request");
    engine::predict(&req, &Limits::default(), Control::none())
}

/// A target's true motion: position and velocity at t, written out here in closed form.
#[derive(Debug, Clone, Copy)]
enum Motion {
    /// Constant velocity (vx, vy).
    Straight(f64, f64),
    /// Speed s along heading h, accelerating by a along it.
    Accelerating { s: f64, h: f64, a: f64 },
    /// Speed s from heading h, turning at w rad/s.
    Turning { s: f64, h: f64, w: f64 },
}

impl Motion {
    fn at(self, t: f64) -> ((f64, f64), (f64, f64)) {
        match self {
            Motion::Straight(vx, vy) => ((vx * t, vy * t), (vx, vy)),
            Motion::Accelerating { s, h, a } => {
                let d = s * t + 0.5 * a * t * t;
                let v = s + a * t;
                ((d * h.cos(), d * h.sin()), (v * h.cos(), v * h.sin()))
            }
            Motion::Turning { s, h, w } => {
                let p = (
                    s / w * ((h + w * t).sin() - h.sin()),
                    -s / w * ((h + w * t).cos() - h.cos()),
                );
                (p, (s * (h + w * t).cos(), s * (h + w * t).sin()))
            }
        }
    }
}

/// Ten fixes a second apart up to t = 0, position noise `sigma`, velocity noise
/// `v_sigma` when given.
fn track(m: Motion, sigma: f64, v_sigma: Option<f64>, rng: &mut ChaCha8Rng) -> serde_json::Value {
    let pos = Normal::new(0.0, sigma).expect("σ");
    let vel = Normal::new(0.0, v_sigma.unwrap_or(1.0)).expect("σ");
    let fixes: Vec<serde_json::Value> = (-9..=0)
        .map(|k| {
            let t = f64::from(k);
            let ((x, y), (vx, vy)) = m.at(t);
            let mut fix = json!({"t": t, "x": x + pos.sample(rng), "y": y + pos.sample(rng),
                "sigma": sigma});
            if let Some(s) = v_sigma {
                fix["velocity"] = json!({"x": vx + vel.sample(rng), "y": vy + vel.sample(rng),
                    "sigma": s});
            }
            fix
        })
        .collect();
    json!(fixes)
}

const HORIZONS: [f64; 4] = [1.0, 3.0, 5.0, 10.0];

/// Coverage of the 2σ circle at each horizon over `n` random targets of `kind`, and the
/// median σ at 3 s.
fn coverage(kind: usize, sigma: f64, v_sigma: Option<f64>, n: u64) -> (Vec<Coverage>, f64) {
    let mut cells = vec![Coverage::default(); HORIZONS.len()];
    let mut sigma_3s = Vec::new();
    for seed in 0..n {
        let mut rng = ChaCha8Rng::seed_from_u64(seed * 7 + kind as u64);
        let u = |rng: &mut ChaCha8Rng| rand::RngExt::random::<f64>(rng);
        let h = u(&mut rng) * std::f64::consts::TAU;
        let s = 5.0 + 15.0 * u(&mut rng);
        let m = match kind {
            0 => Motion::Straight(s * h.cos(), s * h.sin()),
            1 => Motion::Accelerating {
                s,
                h,
                a: 0.2 + 0.8 * u(&mut rng),
            },
            _ => Motion::Turning {
                s,
                h,
                w: (3.0 + 6.0 * u(&mut rng)).to_radians()
                    * if u(&mut rng) < 0.5 { 1.0 } else { -1.0 },
            },
        };
        let resp = predict(json!({
            "obstacles": [{"id": "t", "polygon": [{"x": -1, "y": -1}, {"x": 1, "y": -1}, {"x": 0, "y": 1}],
                "track": track(m, sigma, v_sigma, &mut rng)}],
            "times": HORIZONS
        }))
        .expect("valid");
        for (cell, p) in cells.iter_mut().zip(&resp.obstacles[0].predicted) {
            let ((x, y), _) = m.at(p.t);
            cell.add((p.x - x).hypot(p.y - y), p.sigma, COVERAGE_K);
            if p.t == 3.0 {
                sigma_3s.push(p.sigma);
            }
        }
    }
    sigma_3s.sort_by(f64::total_cmp);
    (cells, sigma_3s[sigma_3s.len() / 2])
}

#[test]
fn reported_velocities_narrow_the_prediction_and_it_still_covers_the_truth() {
    // ADS-B-class: 10 m of position noise, velocity to NACv 2 (σ 1.23 m/s).
    let floor = nominal(COVERAGE_K) - 0.05;
    for (kind, name) in ["straight", "accelerating", "turning"].iter().enumerate() {
        let (with, sigma_with) = coverage(kind, 10.0, Some(1.23), 200);
        let (_, sigma_without) = coverage(kind, 10.0, None, 200);
        for (h, c) in HORIZONS.iter().zip(&with) {
            assert!(
                c.fraction() >= floor,
                "{name} at {h} s: {:.3} within 2σ",
                c.fraction()
            );
        }
        // The accelerations a 10 m track cannot rule out dominate its σ; the velocities
        // measure them to a tenth of a m/s² (at 3 s, 2026-12-25: straight 5.6 against
        // 20.7 m, accelerating 9.5 against 21.3, turning 13.1 against 22.9).
        let narrower = [0.35, 0.6, 0.75][kind];
        assert!(
            sigma_with < narrower * sigma_without,
            "{name}: σ at 3 s {sigma_with:.1} m with velocities, {sigma_without:.1} m without"
        );
    }
}

#[test]
fn a_slow_mover_the_positions_cannot_tell_from_still_moves_by_its_velocity() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let m = Motion::Straight(0.5, 0.0);
    let class = |v_sigma: Option<f64>, rng: &mut ChaCha8Rng| {
        let resp = predict(json!({
            "obstacles": [{"id": "t", "polygon": [{"x": -1, "y": -1}, {"x": 1, "y": -1}, {"x": 0, "y": 1}],
                "track": track(m, 10.0, v_sigma, rng)}],
            "times": [5]
        }))
        .expect("valid");
        resp.obstacles[0].motion
    };
    assert_eq!(class(None, &mut rng), MotionClassMsg::Static);
    assert_eq!(class(Some(0.1), &mut rng), MotionClassMsg::Linear);
}

#[test]
fn a_bad_velocity_is_refused_naming_the_field() {
    let fields = |velocity: serde_json::Value| -> Vec<String> {
        let req = json!({
            "obstacles": [{"id": "t", "polygon": [{"x": -1, "y": -1}, {"x": 1, "y": -1}, {"x": 0, "y": 1}],
                "track": [{"t": 0, "x": 0, "y": 0}, {"t": 1, "x": 1, "y": 0, "velocity": velocity}]}],
            "times": [1]
        });
        match predict(req) {
            Err(Error::Invalid(e)) => e.violations.into_iter().map(|v| v.field).collect(),
            other => panic!("not refused: {other:?}"),
        }
    };
    assert_eq!(
        fields(json!({"x": 1, "y": 0, "sigma": 0})),
        ["obstacles[0].track[1].velocity.sigma"]
    );
    assert_eq!(
        fields(json!({"x": 1e5, "y": 0, "sigma": 1})),
        ["obstacles[0].track[1].velocity.x"]
    );
    // All three are required.
    let req = json!({
        "obstacles": [{"id": "t", "polygon": [{"x": -1, "y": -1}, {"x": 1, "y": -1}, {"x": 0, "y": 1}],
            "track": [{"t": 0, "x": 0, "y": 0, "velocity": {"x": 1, "y": 0}}]}],
        "times": [1]
    });
    assert!(serde_json::from_value::<PredictRequest>(req).is_err());
}
