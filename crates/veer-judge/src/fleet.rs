//! Random fleets (DESIGN §5.7) for `tests/fleet.rs` and `benches/fleet.rs`, and a
//! separation checker that samples the final paths on its own.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use veer_core::engine::{self, Control};
use veer_core::model::{PathPointMsg, PlanRequest, PlanResponse};
use veer_core::validate::Limits;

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

/// The diameter of the shared airspace of an `n`-UAV [`airspace_fleet`], metres: 1.2 km up
/// to 50 UAVs, then growing with √n (2 km at 100, 4.5 km at 500), so that fleets of
/// hundreds are about as dense as 50 in 1.2 km.
#[must_use]
pub fn airspace_diameter(n: usize) -> f64 {
    (2000.0 * (n as f64 / 100.0).sqrt()).max(1200.0)
}

/// A random fleet sharing one airspace, as a fleet manager would send it: `n` UAVs all
/// airborne at t = 0, start and goal on the rim of a circle of [`airspace_diameter`] (beyond
/// 100 UAVs, within its outer tenth: a 4.5 km circle has room for fewer than 1000 ends 15 m
/// apart), each at least 15 m from every other start and goal and at least 60° round from
/// its own start; 30 % of the paths bent through a point of the inner half; 8-15 m/s,
/// safety distance 5 m, priority 0-2; 0-3 static boxes of 20-80 m inside, clear of every
/// start and goal.
///
/// # Panics
/// If the ends cannot be placed (never for the sizes of the fleet bench).
#[must_use]
pub fn airspace_fleet(seed: u64, n: usize) -> serde_json::Value {
    airspace_fleet_in(seed, n, airspace_diameter(n))
}

/// An [`airspace_fleet`] in a circle of `diameter` metres instead: crowded below its
/// [`airspace_diameter`].
///
/// # Panics
/// If the ends cannot be placed.
#[must_use]
pub fn airspace_fleet_in(seed: u64, n: usize, diameter: f64) -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let r = diameter / 2.0;
    let band = if n > 100 { 0.1 * r } else { 0.0 };
    let rim = |a: f64, inward: f64| {
        let radius = r - band * inward;
        (radius * a.cos(), radius * a.sin())
    };
    let mut tries = 0u32;
    let mut ends: Vec<P> = Vec::new();
    let far_from_ends =
        |ends: &[P], p: P| ends.iter().all(|q| (q.0 - p.0).hypot(q.1 - p.1) >= 15.0);
    let mut uavs = Vec::new();
    while uavs.len() < n {
        let a = std::f64::consts::TAU * rng.random::<f64>();
        let turn = std::f64::consts::FRAC_PI_3
            + (std::f64::consts::TAU - 2.0 * std::f64::consts::FRAC_PI_3) * rng.random::<f64>();
        tries += 1;
        assert!(tries < 10_000_000, "no room for {n} UAVs' ends");
        let (s, g) = (
            rim(a, rng.random::<f64>()),
            rim(a + turn, rng.random::<f64>()),
        );
        if !far_from_ends(&ends, s)
            || !far_from_ends(&ends, g)
            || (s.0 - g.0).hypot(s.1 - g.1) < 15.0
        {
            continue;
        }
        ends.extend([s, g]);
        let mut path = vec![json!({"x": s.0, "y": s.1})];
        if rng.random::<f64>() < 0.3 {
            let (ra, rr) = (
                std::f64::consts::TAU * rng.random::<f64>(),
                0.5 * r * rng.random::<f64>().sqrt(),
            );
            path.push(json!({"x": rr * ra.cos(), "y": rr * ra.sin()}));
        }
        path.push(json!({"x": g.0, "y": g.1}));
        uavs.push(json!({
            "id": format!("u{}", uavs.len()),
            "global_path": path,
            "uav": {"speed": 8.0 + 7.0 * rng.random::<f64>(), "safety_distance": 5.0, "start_time": 0.0},
            "priority": rng.random_range(0..3)
        }));
    }
    let boxes = rng.random_range(0..4);
    let mut obstacles = Vec::new();
    while obstacles.len() < boxes {
        let (w, h) = (
            20.0 + 60.0 * rng.random::<f64>(),
            20.0 + 60.0 * rng.random::<f64>(),
        );
        let (ca, cr) = (
            std::f64::consts::TAU * rng.random::<f64>(),
            0.8 * r * rng.random::<f64>().sqrt(),
        );
        let c = (cr * ca.cos(), cr * ca.sin());
        let clear = ends
            .iter()
            .all(|e| (e.0 - c.0).abs() > w / 2.0 + 10.0 || (e.1 - c.1).abs() > h / 2.0 + 10.0);
        if !clear {
            continue;
        }
        let (x0, y0, x1, y1) = (c.0 - w / 2.0, c.1 - h / 2.0, c.0 + w / 2.0, c.1 + h / 2.0);
        obstacles.push(json!({"id": format!("box{}", obstacles.len()),
            "polygon": [{"x": x0, "y": y0}, {"x": x1, "y": y0}, {"x": x1, "y": y1}, {"x": x0, "y": y1}]}));
    }
    json!({"uavs": uavs, "obstacles": obstacles, "planner": {"seed": seed}})
}

/// A depot launching its fleet at once, as a delivery hub would: `n` UAVs on pads 12 m apart
/// (a hexagonal grid about the origin), all airborne at t = 0, each to a goal on a 400 m
/// circle at least 15 m from every other goal; 8-15 m/s, safety distance 5 m (a pair needs
/// 10 m), priority 0-2, no obstacles. With `returning`, every other UAV flies the other way,
/// from the circle to its pad. A UAV whose pad a UAV planned before it flies over in its
/// first seconds has no detour: the crowded case that a later departure or a lower speed
/// may mend ([`with_leeway`]).
#[must_use]
pub fn depot_fleet(seed: u64, n: usize, returning: bool) -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    const PAD_M: f64 = 12.0;
    // Pads in rings of the hexagonal grid, nearest the centre first.
    let mut pads: Vec<P> = Vec::new();
    let rings = (1..)
        .find(|&k: &i64| 3 * k * (k + 1) + 1 >= n as i64)
        .unwrap_or(1);
    for q in -rings..=rings {
        for r in (-rings).max(-q - rings)..=rings.min(-q + rings) {
            let x = PAD_M * (q as f64 + r as f64 / 2.0);
            let y = PAD_M * r as f64 * 3f64.sqrt() / 2.0;
            pads.push((x, y));
        }
    }
    pads.sort_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)));
    pads.truncate(n);
    let mut goals: Vec<P> = Vec::new();
    while goals.len() < n {
        let a = std::f64::consts::TAU * rng.random::<f64>();
        let g = (400.0 * a.cos(), 400.0 * a.sin());
        if goals.iter().all(|q| (q.0 - g.0).hypot(q.1 - g.1) >= 15.0) {
            goals.push(g);
        }
    }
    let uavs: Vec<serde_json::Value> = pads
        .iter()
        .zip(&goals)
        .enumerate()
        .map(|(k, (s, g))| {
            let (from, to) = if returning && k % 2 == 1 { (g, s) } else { (s, g) };
            json!({
                "id": format!("d{k}"),
                "global_path": [{"x": from.0, "y": from.1}, {"x": to.0, "y": to.1}],
                "uav": {"speed": 8.0 + 7.0 * rng.random::<f64>(), "safety_distance": 5.0, "start_time": 0.0},
                "priority": rng.random_range(0..3)
            })
        })
        .collect();
    json!({"uavs": uavs, "obstacles": [], "planner": {"seed": seed}})
}

/// `fleet` with every UAV allowed to leave up to `max_delay_s` later and to fly down to
/// `min_speed_fraction` of its speed (each `None`: not that one).
#[must_use]
pub fn with_leeway(
    mut fleet: serde_json::Value,
    max_delay_s: Option<f64>,
    min_speed_fraction: Option<f64>,
) -> serde_json::Value {
    if let Some(uavs) = fleet["uavs"].as_array_mut() {
        for u in uavs {
            if let Some(d) = max_delay_s {
                u["max_delay_s"] = json!(d);
            }
            if let (Some(f), Some(v)) = (min_speed_fraction, u["uav"]["speed"].as_f64()) {
                u["min_speed"] = json!(f * v);
            }
        }
    }
    fleet
}

/// The number of pairs whose paths come closer than `need(a) + need(b)` while both fly,
/// by the judge's own sampling: every path sampled on a common 0.5 s grid and bucketed in
/// a square grid; where two come within their separation plus what two UAVs at `max_speed`
/// close in 0.5 s, the pair is sampled every 5 ms over that second.
#[must_use]
pub fn pairs_too_close(
    paths: &[Vec<PathPointMsg>],
    need: &dyn Fn(usize) -> f64,
    max_speed: f64,
) -> usize {
    const COARSE_S: f64 = 0.5;
    const FINE_S: f64 = 0.005;
    let flying: Vec<usize> = (0..paths.len()).filter(|&i| !paths[i].is_empty()).collect();
    let widest = flying.iter().map(|&i| need(i)).fold(0.0, f64::max);
    let closing = 2.0 * max_speed * COARSE_S;
    let cell = 2.0 * widest + closing;
    let span = |i: usize| (paths[i][0].t, paths[i][paths[i].len() - 1].t);
    let t_start = flying
        .iter()
        .map(|&i| span(i).0)
        .fold(f64::INFINITY, f64::min);
    let t_end = flying
        .iter()
        .map(|&i| span(i).1)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut too_close = std::collections::BTreeSet::new();
    let steps = ((t_end - t_start) / COARSE_S).ceil().max(0.0) as usize;
    for k in 0..=steps {
        let t = t_start + k as f64 * COARSE_S;
        let mut grid: std::collections::HashMap<(i64, i64), Vec<(usize, P)>> =
            std::collections::HashMap::new();
        for &i in &flying {
            let (a, b) = span(i);
            if t < a - COARSE_S || t > b + COARSE_S {
                continue;
            }
            let q = at(&paths[i], t);
            let key = ((q.0 / cell).floor() as i64, (q.1 / cell).floor() as i64);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    let Some(others) = grid.get(&(key.0 + dx, key.1 + dy)) else {
                        continue;
                    };
                    for &(j, r) in others {
                        let limit = need(i) + need(j);
                        if (q.0 - r.0).hypot(q.1 - r.1) >= limit + closing
                            || too_close.contains(&(j, i))
                        {
                            continue;
                        }
                        // Both fly over this second?
                        let from = (t - COARSE_S).max(span(i).0).max(span(j).0);
                        let to = (t + COARSE_S).min(span(i).1).min(span(j).1);
                        let n = ((to - from) / FINE_S).ceil().max(0.0) as usize;
                        let close = from <= to
                            && (0..=n).any(|s| {
                                let u = from + (to - from) * s as f64 / n.max(1) as f64;
                                let (p, o) = (at(&paths[i], u), at(&paths[j], u));
                                (p.0 - o.0).hypot(p.1 - o.1) < limit - 1e-3
                            });
                        if close {
                            too_close.insert((j, i));
                        }
                    }
                }
            }
            grid.entry(key).or_default().push((i, q));
        }
    }
    too_close.len()
}

/// The fleet as it was planned before the fleet core planned in parallel: every UAV in
/// priority order (ties in request order), one after another, against the shared obstacles
/// and every UAV planned before it as an obstacle with an intent (a 16-gon about its final
/// path whose inscribed circle is that UAV's safety distance). The baseline of the fleet
/// bench; answers in request order.
///
/// # Panics
/// On a request that is not a valid fleet without footprints.
#[must_use]
pub fn sequential_fleet(v: &serde_json::Value, limits: &Limits) -> Vec<PlanResponse> {
    let uavs = v["uavs"].as_array().expect("uavs");
    let mut order: Vec<usize> = (0..uavs.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(uavs[i]["priority"].as_i64().unwrap_or(0)));
    let inner = Limits {
        max_obstacles: limits.max_obstacles + limits.max_fleet,
        ..*limits
    };
    let mut answers: Vec<Option<PlanResponse>> = vec![None; uavs.len()];
    let mut intents: Vec<serde_json::Value> = Vec::new();
    for &i in &order {
        let u = &uavs[i];
        let mut obstacles = v["obstacles"].as_array().cloned().unwrap_or_default();
        obstacles.extend(intents.iter().cloned());
        let req: PlanRequest = serde_json::from_value(json!({
            "global_path": u["global_path"], "obstacles": obstacles,
            "uav": u["uav"], "planner": v["planner"]
        }))
        .expect("a request");
        let resp = engine::plan(&req, &inner, Control::none()).expect("valid");
        let flown: Vec<serde_json::Value> = flown(&resp, &req)
            .into_iter()
            .map(|(x, y, t)| json!({"x": x, "y": y, "t": t}))
            .collect();
        let inscribed = req.uav.safety_distance.max(0.01);
        let corner = inscribed / (std::f64::consts::PI / 16.0).cos();
        let polygon: Vec<serde_json::Value> = (0..16)
            .map(|k| {
                let a = std::f64::consts::TAU * (f64::from(k) + 0.5) / 16.0;
                json!({"x": corner * a.cos(), "y": corner * a.sin()})
            })
            .collect();
        intents.push(
            json!({"id": format!("uav:{}", u["id"].as_str().expect("an id")),
            "polygon": polygon, "intent": flown}),
        );
        answers[i] = Some(resp);
    }
    answers.into_iter().flatten().collect()
}

/// What a UAV flies after an answer: its path, the escape of an `infeasible` one, or its
/// global path at its airspeed; times strictly increasing.
#[must_use]
pub fn flown(resp: &PlanResponse, req: &PlanRequest) -> Vec<(f64, f64, f64)> {
    let mut points: Vec<(f64, f64, f64)> = if !resp.path.is_empty() {
        resp.path.iter().map(|p| (p.x, p.y, p.t)).collect()
    } else if let Some(e) = resp.escape.as_ref().filter(|e| !e.path.is_empty()) {
        e.path.iter().map(|p| (p.x, p.y, p.t)).collect()
    } else {
        let mut t = req.uav.start_time.unwrap_or(0.0);
        let mut out: Vec<(f64, f64, f64)> = Vec::new();
        for p in &req.global_path {
            if let Some(&(x, y, _)) = out.last() {
                t += (p.x - x).hypot(p.y - y) / req.uav.speed;
            }
            out.push((p.x, p.y, t));
        }
        out
    };
    points.dedup_by(|b, a| b.2 <= a.2);
    if points.len() == 1 {
        let p = points[0];
        points.push((p.0, p.1, p.2 + 1.0));
    }
    points
}
