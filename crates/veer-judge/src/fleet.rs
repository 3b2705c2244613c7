//! Random fleets (DESIGN §5.7) for `tests/fleet.rs` and `benches/fleet.rs`, and a
//! separation checker that samples the final paths on its own.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use veer_core::model::PathPointMsg;

use super::P;

/// A random fleet: `n` UAVs on 300-600 m missions through a 700 m square, crossing and
/// converging (every other one aims near a common point), with a shared static box and a
/// tracked mover.
#[must_use]
pub fn random_fleet(seed: u64, n: usize) -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let hub = (
        300.0 + 100.0 * rng.random::<f64>(),
        300.0 + 100.0 * rng.random::<f64>(),
    );
    let mut uavs = Vec::new();
    let mut starts: Vec<P> = Vec::new();
    while uavs.len() < n {
        let a = std::f64::consts::TAU * rng.random::<f64>();
        let s = (350.0 + 320.0 * a.cos(), 350.0 + 320.0 * a.sin());
        if starts.iter().any(|q| (q.0 - s.0).hypot(q.1 - s.1) < 40.0) {
            continue;
        }
        let goal = if uavs.len() % 2 == 0 {
            // Converging: toward the hub, stopping short of it or passing it by a
            // different amount each.
            let f = 0.6 + 0.6 * rng.random::<f64>();
            (s.0 + f * (hub.0 - s.0), s.1 + f * (hub.1 - s.1))
        } else {
            (
                700.0 - s.0 + 40.0 * (rng.random::<f64>() - 0.5),
                700.0 - s.1,
            )
        };
        starts.push(s);
        uavs.push(json!({
            "id": format!("u{}", uavs.len()),
            "global_path": [{"x": s.0, "y": s.1}, {"x": goal.0, "y": goal.1}],
            "uav": {"speed": 8.0 + 6.0 * rng.random::<f64>(), "safety_distance": 3.0 + 4.0 * rng.random::<f64>()},
            "priority": rng.random_range(0..3)
        }));
    }
    let bx = (
        200.0 + 200.0 * rng.random::<f64>(),
        150.0 + 300.0 * rng.random::<f64>(),
    );
    let track: Vec<serde_json::Value> = (0..6)
        .map(|k| {
            let t = -5.0 + f64::from(k);
            json!({"t": t, "x": 100.0 + 4.0 * t, "y": 500.0 - 3.0 * t, "sigma": 0.01})
        })
        .collect();
    json!({
        "uavs": uavs,
        "obstacles": [
            {"id": "box", "polygon": [{"x": bx.0, "y": bx.1}, {"x": bx.0 + 30.0, "y": bx.1},
                {"x": bx.0 + 30.0, "y": bx.1 + 20.0}, {"x": bx.0, "y": bx.1 + 20.0}]},
            {"id": "mover", "polygon": [{"x": -4, "y": -4}, {"x": 4, "y": -4}, {"x": 4, "y": 4}, {"x": -4, "y": 4}],
             "track": track}
        ],
        "planner": {"seed": seed}
    })
}

/// Where a timed path is at `t`, held at its ends.
#[must_use]
pub fn at(path: &[PathPointMsg], t: f64) -> P {
    if t <= path[0].t {
        return (path[0].x, path[0].y);
    }
    for w in path.windows(2) {
        if t <= w[1].t {
            let f = if w[1].t > w[0].t {
                (t - w[0].t) / (w[1].t - w[0].t)
            } else {
                1.0
            };
            return (
                w[0].x + f * (w[1].x - w[0].x),
                w[0].y + f * (w[1].y - w[0].y),
            );
        }
    }
    let l = &path[path.len() - 1];
    (l.x, l.y)
}

/// The smallest distance between two paths, sampled every 5 ms while both fly (infinite
/// when they never do).
#[must_use]
pub fn sampled_separation(a: &[PathPointMsg], b: &[PathPointMsg]) -> f64 {
    let t0 = a[0].t.max(b[0].t);
    let t1 = a[a.len() - 1].t.min(b[b.len() - 1].t);
    if t0 > t1 {
        return f64::INFINITY;
    }
    let n = ((t1 - t0) / 0.005).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let t = t0 + (t1 - t0) * i as f64 / n as f64;
            let (p, q) = (at(a, t), at(b, t));
            (p.0 - q.0).hypot(p.1 - q.1)
        })
        .fold(f64::INFINITY, f64::min)
}
