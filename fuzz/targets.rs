//! The bodies of the fuzz targets, shared by `cargo fuzz` (`fuzz/fuzz_targets/*.rs`) and
//! by their proptest twins in `tests/fuzz_twins.rs`, which CI runs. Each takes arbitrary
//! bytes and panics only on a real defect: a panic inside veer, or a result that breaks a
//! promise (a non-finite filter state, an unsafe plan).
#![allow(dead_code)]

use std::time::{Duration, Instant};

use nalgebra::{SMatrix, SVector};
use prost::Message;
use veer::grpc::{convert, pb};
use veer_core::engine::{self, Control};
use veer_core::model::{PlanRequest, StatusMsg};
use veer_core::prediction::ctra;
use veer_core::prediction::ukf::{SigmaParams, Ukf};
use veer_core::validate::Limits;

/// Small limits, so that one input plans in milliseconds.
pub fn small_limits() -> Limits {
    Limits {
        max_obstacles: 8,
        max_vertices: 32,
        max_track: 64,
        max_path: 32,
        max_generations: 30,
        max_population: 30,
        max_time_budget_ms: 50,
        ..Limits::default()
    }
}

/// JSON bytes → request → validation → plan.
pub fn plan_json(data: &[u8]) {
    let Ok(req) = serde_json::from_slice::<PlanRequest>(data) else {
        return;
    };
    plan_checked(&req);
}

/// Protobuf bytes → `pb::PlanRequest` (or `PredictRequest`, by the first byte) →
/// conversion → validation, and for a plan the plan itself.
pub fn grpc_decode(data: &[u8]) {
    let Some((&which, bytes)) = data.split_first() else {
        return;
    };
    if which % 2 == 0 {
        let Ok(wire) = pb::PlanRequest::decode(bytes) else {
            return;
        };
        if let Ok(req) = convert::plan_request_in(wire) {
            plan_checked(&req);
        }
    } else {
        let Ok(wire) = pb::PredictRequest::decode(bytes) else {
            return;
        };
        if let Ok(req) = convert::predict_request_in(wire) {
            let _ = engine::predict(&req, &small_limits(), deadline());
        }
    }
}

fn deadline() -> Control<'static> {
    Control {
        deadline: Some(Instant::now() + Duration::from_millis(200)),
        cancelled: None,
    }
}

/// Plans and checks the answer's promises (DESIGN §5.4).
fn plan_checked(req: &PlanRequest) {
    let Ok(resp) = engine::plan(req, &small_limits(), deadline()) else {
        return;
    };
    match resp.status {
        StatusMsg::Replanned => {
            assert!(resp.path.len() >= 2, "a replanned path has waypoints");
            let (first, last) = (&resp.path[0], &resp.path[resp.path.len() - 1]);
            let (start, goal) = (
                &req.global_path[0],
                &req.global_path[req.global_path.len() - 1],
            );
            assert!((first.x - start.x).abs() < 1e-6 && (first.y - start.y).abs() < 1e-6);
            assert!((last.x - goal.x).abs() < 1e-6 && (last.y - goal.y).abs() < 1e-6);
            assert!(
                resp.path
                    .iter()
                    .all(|p| p.x.is_finite() && p.y.is_finite() && p.t.is_finite())
            );
        }
        StatusMsg::Clear => assert_eq!(resp.path.len(), req.global_path.len()),
        StatusMsg::Infeasible => assert!(resp.reason.is_some(), "infeasible names a reason"),
    }
}

/// Reads little-endian f64s from the bytes, cycling; zeros once they run out.
struct Floats<'a> {
    data: &'a [u8],
    at: usize,
}

impl Floats<'_> {
    fn next(&mut self) -> f64 {
        if self.at + 8 > self.data.len() {
            return 0.0;
        }
        let mut b = [0u8; 8];
        b.copy_from_slice(&self.data[self.at..self.at + 8]);
        self.at += 8;
        f64::from_le_bytes(b)
    }
}

/// The CTRA UKF with adversarial state, covariance, noise, σ-point parameters, time steps
/// and measurements: it may refuse a step, but never panics and never holds a non-finite
/// state after a step it accepted (DESIGN §3.2).
pub fn ukf(data: &[u8]) {
    let mut f = Floats { data, at: 0 };
    let x = SVector::<f64, { ctra::DIM }>::from_fn(|_, _| f.next());
    let p = SMatrix::<f64, { ctra::DIM }, { ctra::DIM }>::from_fn(|_, _| f.next());
    let params = SigmaParams {
        alpha: f.next(),
        beta: f.next(),
        kappa: f.next(),
    };
    let r = SMatrix::<f64, 2, 2>::from_fn(|_, _| f.next());
    let (q_jerk, q_yaw) = (f.next(), f.next());
    let mut filter = Ukf::new(x, p, params).with_angles(ctra::ANGLES, [false, false]);
    for _ in 0..4 {
        let dt = f.next();
        let y = SVector::<f64, 2>::new(f.next(), f.next());
        let q = ctra::process_noise(&filter.x, dt, q_jerk, q_yaw);
        if filter.predict(|s| ctra::transition(s, dt), &q).is_ok() {
            assert_finite(&filter);
            if filter.update(&y, ctra::measure, &r).is_ok() {
                assert_finite(&filter);
            }
        }
    }
}

fn assert_finite<const N: usize, const M: usize>(filter: &Ukf<N, M>) {
    assert!(
        filter
            .x
            .iter()
            .chain(filter.p.iter())
            .all(|v| v.is_finite()),
        "an accepted step left a non-finite state: x={:?} p={:?}",
        filter.x,
        filter.p
    );
}
