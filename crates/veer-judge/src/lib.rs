//! Test support written independently of the planner: a safety checker with its own
//! point–polygon distance, a visibility-graph shortest path, and request generators.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use veer_core::model::{
    ObservationMsg, ObstacleMsg, PlanRequest, PlanResponse, PlannerMsg, PointMsg, UavMsg,
};
use veer_core::prediction::{Motion, Observation, Prediction, Track, TrackingParams};

pub mod fleet;
pub mod risk;
pub mod truth;

/// The repository's bundled scenario files.
pub const SCENARIO_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");

/// Plain (x, y) pairs: nothing here uses the library's geometry.
pub type P = (f64, f64);

/// a − b.
pub fn sub(a: P, b: P) -> P {
    (a.0 - b.0, a.1 - b.1)
}
/// The dot product a · b.
pub fn dot(a: P, b: P) -> f64 {
    a.0 * b.0 + a.1 * b.1
}
/// The z of the cross product a × b: positive when b is counter-clockwise of a.
pub fn cross(a: P, b: P) -> f64 {
    a.0 * b.1 - a.1 * b.0
}
/// The Euclidean length of a.
pub fn norm(a: P) -> f64 {
    dot(a, a).sqrt()
}

/// The distance from p to the segment ab.
pub fn point_segment(p: P, a: P, b: P) -> f64 {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm(sub(p, (a.0 + ab.0 * t, a.1 + ab.1 * t)))
}

/// Even–odd ray casting.
pub fn inside(p: P, poly: &[P]) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) {
            let x = a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0);
            if p.0 < x {
                c = !c;
            }
        }
    }
    c
}

/// Distance from a point to a polygon, 0 inside.
pub fn point_polygon(p: P, poly: &[P]) -> f64 {
    if inside(p, poly) {
        return 0.0;
    }
    let n = poly.len();
    (0..n)
        .map(|i| point_segment(p, poly[i], poly[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

fn proper_cross(a: P, b: P, c: P, d: P) -> bool {
    let d1 = cross(sub(d, c), sub(a, c));
    let d2 = cross(sub(d, c), sub(b, c));
    let d3 = cross(sub(b, a), sub(c, a));
    let d4 = cross(sub(b, a), sub(d, a));
    (d1 > 0.0) != (d2 > 0.0)
        && (d3 > 0.0) != (d4 > 0.0)
        && d1 != 0.0
        && d2 != 0.0
        && d3 != 0.0
        && d4 != 0.0
}

/// Distance from a segment to a polygon, 0 if they intersect.
pub fn segment_polygon(a: P, b: P, poly: &[P]) -> f64 {
    let n = poly.len();
    if inside(a, poly) || inside(b, poly) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (c, d) = (poly[i], poly[(i + 1) % n]);
        if proper_cross(a, b, c, d) {
            return 0.0;
        }
        best = best
            .min(point_segment(a, c, d))
            .min(point_segment(b, c, d))
            .min(point_segment(c, a, b))
            .min(point_segment(d, a, b));
    }
    best
}

/// One obstacle as the checker sees it.
pub struct CheckObstacle {
    /// The outline at the last fix (or for good, if static).
    pub polygon: Vec<P>,
    /// veer's own prediction of its motion; `None` for a static obstacle.
    pub prediction: Option<Prediction>,
}

impl CheckObstacle {
    /// The obstacle's polygon at `t` and the clearance the documented contract requires
    /// from it: the polygon turns by the predicted heading change, and k·σ of the heading
    /// widens the margin by what such a turn can move the farthest vertex, 2ρ sin(kσ_θ / 2).
    pub fn required_at(&self, t: f64, safety: f64, k: f64) -> (Vec<P>, f64) {
        let Some(pred) = &self.prediction else {
            return (self.polygon.clone(), safety);
        };
        let at = pred.at(t);
        let c = (at.position.x, at.position.y);
        let (s, co) = at.rotation.sin_cos();
        let poly = self
            .polygon
            .iter()
            .map(|v| (c.0 + co * v.0 - s * v.1, c.1 + s * v.0 + co * v.1))
            .collect();
        let radius = self.polygon.iter().map(|v| norm(*v)).fold(0.0, f64::max);
        let turn = (k * at.rotation_sigma).min(std::f64::consts::PI);
        (
            poly,
            safety + k * at.sigma + 2.0 * radius * (0.5 * turn).sin(),
        )
    }
}

/// The request's tracking options with the documented defaults filled in.
pub fn tracking_of(req: &PlanRequest) -> TrackingParams {
    let d = TrackingParams::default();
    let t = req.tracking.unwrap_or_default();
    TrackingParams {
        process_noise: t.process_noise,
        measurement_noise: t.measurement_noise,
        initial_velocity_variance: t.initial_velocity_variance,
        confidence: t.confidence.unwrap_or(d.confidence),
    }
}

/// Builds the checker's view of a request's obstacles, fitting the same motion models the
/// service documents (the prediction is the contract; the geometry is checked here).
pub fn check_obstacles(req: &PlanRequest) -> Vec<CheckObstacle> {
    let tracking = tracking_of(req);
    req.obstacles
        .iter()
        .map(|o| {
            let polygon = o.polygon.iter().map(|p| (p.x, p.y)).collect();
            let prediction = (!o.track.is_empty()).then(|| {
                let track = Track::new(
                    o.track
                        .iter()
                        .map(|t| Observation {
                            t: t.t,
                            position: veer_core::math::Vec2::new(t.x, t.y),
                            sigma: t.sigma,
                            velocity: None,
                        })
                        .collect(),
                )
                .expect("test tracks are valid");
                let motion = match o.motion {
                    Some(veer_core::model::MotionMsg::Static) => Motion::Static,
                    Some(veer_core::model::MotionMsg::Linear) => Motion::Linear,
                    Some(veer_core::model::MotionMsg::Maneuvering) => Motion::Maneuvering,
                    _ => Motion::Auto,
                };
                Prediction::from_track(&track, motion, &tracking)
            });
            CheckObstacle {
                polygon,
                prediction,
            }
        })
        .collect()
}

/// The smallest (clearance − required margin) over the path, sampled densely in time, the
/// margin being the one the answer says it kept: safety distance + k·σ within its hard
/// horizon and the safety distance after it. Negative means unsafe.
pub fn worst_excess(req: &PlanRequest, resp: &PlanResponse) -> f64 {
    let hard_until = match (resp.path.first(), resp.safety.hard_horizon_s) {
        (Some(start), Some(h)) => start.t + h,
        _ => f64::INFINITY,
    };
    worst_excess_tiered(req, resp, hard_until)
}

/// [`worst_excess`] with the margin safety distance + k·σ required up to time `hard_until`
/// and the safety distance alone after it: the two-tier rule's margins.
pub fn worst_excess_tiered(req: &PlanRequest, resp: &PlanResponse, hard_until: f64) -> f64 {
    let obstacles = check_obstacles(req);
    let safety = req.uav.safety_distance;
    let confidence = tracking_of(req).confidence;
    let mut worst = f64::INFINITY;
    for w in resp.path.windows(2) {
        let (a, b) = ((w[0].x, w[0].y), (w[1].x, w[1].y));
        let len = norm(sub(b, a));
        let n = ((len / (safety.max(1e-3) / 20.0)).ceil() as usize).clamp(200, 20_000);
        for i in 0..=n {
            let f = i as f64 / n as f64;
            let p = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
            let t = w[0].t + (w[1].t - w[0].t) * f;
            let k = if t <= hard_until { confidence } else { 0.0 };
            for o in &obstacles {
                let (poly, need) = o.required_at(t, safety, k);
                worst = worst.min(point_polygon(p, &poly) - need);
            }
        }
    }
    worst
}

/// Shortest path from `s` to `g` keeping distance ≥ `m` from every polygon: a visibility
/// graph whose nodes are P, Q and points on arcs of radius m/cos(π/K) around convex
/// vertices (so chords between neighbours stay outside the inflated region).
pub fn shortest_safe_path(s: P, g: P, polygons: &[Vec<P>], m: f64) -> Option<f64> {
    shortest_safe_route(s, g, polygons, m).map(|(d, _)| d)
}

/// [`shortest_safe_path`] with the route's points.
pub fn shortest_safe_route(s: P, g: P, polygons: &[Vec<P>], m: f64) -> Option<(f64, Vec<P>)> {
    const K: usize = 96;
    let tol = 1e-9;
    let mut nodes = vec![s, g];
    for poly in polygons {
        let n = poly.len();
        let area: f64 = (0..n).map(|i| cross(poly[i], poly[(i + 1) % n])).sum();
        let ccw = area > 0.0;
        for i in 0..n {
            let (prev, v, next) = (poly[(i + n - 1) % n], poly[i], poly[(i + 1) % n]);
            let turn = cross(sub(v, prev), sub(next, v));
            let convex = if ccw { turn > 0.0 } else { turn < 0.0 };
            if !convex {
                continue;
            }
            // Outward normals of the two edges.
            let outward = |e: P| {
                let l = norm(e);
                if ccw {
                    (e.1 / l, -e.0 / l)
                } else {
                    (-e.1 / l, e.0 / l)
                }
            };
            let n1 = outward(sub(v, prev));
            let n2 = outward(sub(next, v));
            let a1 = n1.1.atan2(n1.0);
            let mut sweep = n2.1.atan2(n2.0) - a1;
            if ccw {
                while sweep < 0.0 {
                    sweep += std::f64::consts::TAU;
                }
            } else {
                while sweep > 0.0 {
                    sweep -= std::f64::consts::TAU;
                }
            }
            let steps = ((sweep.abs() / (std::f64::consts::TAU / K as f64)).ceil() as usize).max(1);
            let dth = sweep / steps as f64;
            let r = m / (dth.abs() / 2.0).cos() * (1.0 + 1e-9) + 1e-9;
            for k in 0..=steps {
                let th = a1 + dth * k as f64;
                nodes.push((v.0 + r * th.cos(), v.1 + r * th.sin()));
            }
        }
    }
    let free = |p: P| {
        polygons
            .iter()
            .all(|poly| point_polygon(p, poly) >= m - tol)
    };
    let keep: Vec<bool> = nodes
        .iter()
        .enumerate()
        .map(|(i, p)| i < 2 || free(*p))
        .collect();
    let n = nodes.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    let mut from = vec![usize::MAX; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let u = (0..n)
            .filter(|i| !done[*i] && keep[*i])
            .min_by(|a, b| dist[*a].total_cmp(&dist[*b]))?;
        if !dist[u].is_finite() {
            return None;
        }
        if u == 1 {
            let mut route = vec![nodes[1]];
            let mut k = 1;
            while from[k] != usize::MAX {
                k = from[k];
                route.push(nodes[k]);
            }
            route.reverse();
            return Some((dist[1], route));
        }
        done[u] = true;
        for v in 0..n {
            if done[v] || !keep[v] {
                continue;
            }
            let d = dist[u] + norm(sub(nodes[v], nodes[u]));
            if d < dist[v]
                && polygons
                    .iter()
                    .all(|poly| segment_polygon(nodes[u], nodes[v], poly) >= m - tol)
            {
                dist[v] = d;
                from[v] = u;
            }
        }
    }
    None
}

/// A convex polygon: `n` points on an ellipse around `c`, counter-clockwise.
pub fn convex_polygon(c: P, rx: f64, ry: f64, n: usize, phase: f64) -> Vec<P> {
    (0..n)
        .map(|i| {
            let th = phase + std::f64::consts::TAU * i as f64 / n as f64;
            (c.0 + rx * th.cos(), c.1 + ry * th.sin())
        })
        .collect()
}

/// A concave star: alternating outer and inner radii around `c`.
pub fn star_polygon(c: P, r_out: f64, r_in: f64, points: usize, phase: f64) -> Vec<P> {
    (0..2 * points)
        .map(|i| {
            let th = phase + std::f64::consts::PI * i as f64 / points as f64;
            let r = if i % 2 == 0 { r_out } else { r_in };
            (c.0 + r * th.cos(), c.1 + r * th.sin())
        })
        .collect()
}

/// The pairs as veer's message points.
pub fn pts(v: &[P]) -> Vec<PointMsg> {
    v.iter().map(|p| PointMsg { x: p.0, y: p.1 }).collect()
}

/// A static obstacle in world coordinates.
pub fn static_obstacle(id: &str, poly: &[P]) -> ObstacleMsg {
    ObstacleMsg {
        id: Some(id.into()),
        polygon: pts(poly),
        track: Vec::new(),
        motion: Some(veer_core::model::MotionMsg::Static),
        ..ObstacleMsg::default()
    }
}

/// A constant-velocity obstacle: `shape` relative to its reference point, observed once a
/// second for 5 s up to t = 0, at `at_zero` when t = 0.
pub fn moving_obstacle(id: &str, shape: &[P], at_zero: P, v: P) -> ObstacleMsg {
    let track = (-5..=0)
        .map(|k| {
            let t = k as f64;
            ObservationMsg {
                t,
                x: at_zero.0 + v.0 * t,
                y: at_zero.1 + v.1 * t,
                sigma: None,
                velocity: None,
            }
        })
        .collect();
    ObstacleMsg {
        id: Some(id.into()),
        polygon: pts(shape),
        track,
        motion: None,
        ..ObstacleMsg::default()
    }
}

/// A bundled scenario file's request and its whole JSON.
pub fn load_scenario(name: &str) -> (PlanRequest, serde_json::Value) {
    let path = format!("{SCENARIO_DIR}/{name}");
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let v: serde_json::Value = serde_json::from_str(&text).expect("scenario JSON");
    let req = serde_json::from_value(v["request"].clone()).expect("scenario request");
    (req, v)
}

/// The article's four scenarios (sections 5.1 and 5.2).
pub const SCENARIOS: [&str; 4] = [
    "paper-5.1-small-static.json",
    "paper-5.1-large-static.json",
    "paper-5.2-uniform-moving.json",
    "paper-5.2-accelerating.json",
];

/// A random static case (`benches/path_quality.rs`, `benches/peers.rs`): a straight global path from (0, 0) to (20, 0), or with `bent` 3–5
/// waypoints up to 3 m off that line, and 1–5 obstacles near it.
pub fn static_case(rng: &mut ChaCha8Rng, seed: u64, bent: bool) -> PlanRequest {
    let global_path = if bent {
        let n = rng.random_range(3..=5);
        (0..n)
            .map(|i| {
                let end = i == 0 || i == n - 1;
                PointMsg {
                    x: 20.0 * i as f64 / (n - 1) as f64,
                    y: if end {
                        0.0
                    } else {
                        -3.0 + 6.0 * rng.random::<f64>()
                    },
                }
            })
            .collect()
    } else {
        vec![PointMsg { x: 0.0, y: 0.0 }, PointMsg { x: 20.0, y: 0.0 }]
    };
    let n_obs = rng.random_range(1..=5);
    let mut obstacles = Vec::new();
    for k in 0..n_obs {
        let x = 4.0 + 12.0 * rng.random::<f64>();
        let c = (x, y_on(&global_path, x) - 2.0 + 4.0 * rng.random::<f64>());
        let poly = if rng.random_bool(0.5) {
            convex_polygon(
                c,
                0.5 + rng.random::<f64>(),
                0.5 + rng.random::<f64>(),
                rng.random_range(3..=7),
                rng.random::<f64>() * 6.0,
            )
        } else {
            star_polygon(
                c,
                1.0 + rng.random::<f64>(),
                0.45,
                rng.random_range(3..=6),
                rng.random::<f64>() * 6.0,
            )
        };
        obstacles.push(static_obstacle(&format!("o{k}"), &poly));
    }
    PlanRequest {
        global_path,
        obstacles,
        wind: None,
        uav: UavMsg {
            speed: 1.0,
            safety_distance: 0.1,
            start_time: None,
            // The exact optimum it is compared with knows no turn limit.
            max_turn_deg: Some(180.0),
            min_waypoint_spacing_m: None,
        },
        tracking: None,
        previous_plan: None,
        planner: Some(PlannerMsg {
            seed: Some(seed),
            ..Default::default()
        }),
    }
}

/// The path's y at `x`, for a path whose x only grows.
pub fn y_on(path: &[PointMsg], x: f64) -> f64 {
    path.windows(2).find(|l| l[1].x >= x).map_or(0.0, |l| {
        l[0].y + (l[1].y - l[0].y) * (x - l[0].x) / (l[1].x - l[0].x)
    })
}

/// `req` with the planner preset `preset`.
pub fn with_preset(mut req: PlanRequest, preset: veer_core::model::PresetMsg) -> PlanRequest {
    req.planner.get_or_insert_with(Default::default).preset = Some(preset);
    req
}

pub use veer_core::math::percentile;

/// `work` over `items` on two threads, a half each (the benches' two cores), the results
/// in the items' order. A worker that panics loses only its half.
pub fn on_two_threads<T: Sync, R: Send>(items: &[T], work: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let work = &work;
    std::thread::scope(|scope| {
        let halves: Vec<_> = items
            .chunks(items.len().div_ceil(2).max(1))
            .map(|chunk| scope.spawn(move || chunk.iter().map(work).collect::<Vec<R>>()))
            .collect();
        halves
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

/// The benches' size knobs: the environment variable `name` as a number, else `default`.
pub fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The polygons of `obstacles` as plain points.
pub fn polygons_of(obstacles: &[ObstacleMsg]) -> Vec<Vec<P>> {
    obstacles
        .iter()
        .map(|o| o.polygon.iter().map(|p| (p.x, p.y)).collect())
        .collect()
}
