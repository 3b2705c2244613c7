//! Random closed-loop encounters (DESIGN §10) for `tests/simulate.rs` and
//! `benches/closed_loop.rs`: a target meeting a 600 m mission near where the UAV gets
//! there, by one of five kinds of true motion, seen at 0.1-10 m of noise.

use crate::simulate::scenario::SimScenario;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;

/// The kinds of encounter, by `seed` modulo their number.
pub const KINDS: [&str; 5] = [
    "crossing",
    "head-on",
    "overtaking",
    "turning",
    "accelerating",
];

/// Sensor noise levels, by `seed / KINDS.len()` modulo their number, metres: from a lidar's
/// to ADS-B's.
pub const NOISE: [f64; 5] = [0.1, 0.3, 1.0, 3.0, 10.0];

/// Encounter `seed`: its kind, noise and scenario.
#[must_use]
#[allow(
    clippy::panic,
    reason = "the scenario is built here from constants: one that does not parse is this generator's bug"
)]
pub fn encounter(seed: u64) -> (&'static str, f64, SimScenario) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (kinds, levels) = (KINDS.len() as u64, NOISE.len() as u64);
    let kind = KINDS[(seed % kinds) as usize];
    let sigma = NOISE[((seed / kinds) % levels) as usize];
    let meet_x = 200.0 + 250.0 * rng.random::<f64>();
    let meet_t = meet_x / 10.0;
    let (heading, speed, motion) = match kind {
        "crossing" => (
            30.0 + 120.0 * rng.random::<f64>() + 180.0 * f64::from(rng.random::<bool>() as u8),
            3.0 + 7.0 * rng.random::<f64>(),
            json!([]),
        ),
        "head-on" => (
            180.0 + 20.0 * (rng.random::<f64>() - 0.5),
            3.0 + 7.0 * rng.random::<f64>(),
            json!([]),
        ),
        "overtaking" => (
            10.0 * (rng.random::<f64>() - 0.5),
            2.0 + 4.0 * rng.random::<f64>(),
            json!([]),
        ),
        "turning" => {
            let rate =
                (3.0 + 6.0 * rng.random::<f64>()) * if rng.random::<bool>() { 1.0 } else { -1.0 };
            (
                360.0 * rng.random::<f64>(),
                4.0 + 4.0 * rng.random::<f64>(),
                json!([{"duration_s": 0.3 * meet_t}, {"duration_s": 10.0, "turn_rate_deg_s": rate}, {}]),
            )
        }
        _ => (
            360.0 * rng.random::<f64>(),
            1.0 + 2.0 * rng.random::<f64>(),
            json!([{"duration_s": 15.0, "acceleration": 0.2 + 0.3 * rng.random::<f64>()}, {}]),
        ),
    };
    // Where it starts so that it would be at the meeting point then, flying straight on.
    let h: f64 = f64::to_radians(heading);
    let cruise = match kind {
        "accelerating" => speed + 0.35 * 15.0 * 0.5,
        _ => speed,
    };
    let start = (
        meet_x - cruise * meet_t * h.cos(),
        5.0 * (rng.random::<f64>() - 0.5) - cruise * meet_t * h.sin(),
    );
    let s = serde_json::from_value(json!({
        "seed": seed,
        "global_path": [{"x": 0, "y": 0}, {"x": 600, "y": 0}],
        "uav": {"speed": 10, "safety_distance": 10},
        "obstacles": [{"id": "target", "start": {"x": start.0, "y": start.1},
            "heading_deg": heading, "speed": speed, "motion": motion,
            "footprint": [{"x": -5, "y": -5}, {"x": 5, "y": -5}, {"x": 5, "y": 5}, {"x": -5, "y": 5}],
            "sensor": {"rate_hz": 1, "sigma_m": sigma}}]
    }))
    .unwrap_or_else(|e| panic!("encounter {seed}: {e}"));
    (kind, sigma, s)
}
