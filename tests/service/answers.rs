//! No non-finite number leaves veer: random valid requests at every scale veer accepts
//! (centimetres to thousands of kilometres, 0.01 to 10⁴ m/s, times far from 0), single, fleet
//! and geographic, over REST and gRPC alike. Every answer validates against its own schema in
//! `openapi.yaml` (a NaN or infinity would be written as `null`, which no `number` accepts),
//! every refusal is a 422 of the problem schema, and both transports give the same answer.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use veer::grpc::{convert, geo};

use crate::common::{TestServer, config, post_json};
use crate::contracts::response_validator;

/// One random scene in a local frame: a global path, obstacles about it and a UAV.
struct Scene {
    path: Vec<[f64; 2]>,
    /// Static polygons, absolute.
    statics: Vec<Vec<[f64; 2]>>,
    /// Movers: a track of (t, x, y) and a footprint radius.
    movers: Vec<(Vec<[f64; 3]>, f64)>,
    speed: f64,
    safety: f64,
    wind: Option<[f64; 2]>,
    start_time: f64,
}

/// Log-uniform in [lo, hi].
fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (rng.random_range(lo.ln()..=hi.ln())).exp()
}

/// A scene `scale` metres across give or take a factor of 10, its start `far` metres out.
fn scene(rng: &mut ChaCha8Rng, scale: f64, far: f64) -> Scene {
    let length = scale * rng.random_range(0.2..2.0);
    let origin = [rng.random_range(-far..=far), rng.random_range(-far..=far)];
    let heading: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let (s, c) = heading.sin_cos();
    let at = |along: f64, across: f64| {
        [
            origin[0] + c * along - s * across,
            origin[1] + s * along + c * across,
        ]
    };
    let n = rng.random_range(2..=4usize);
    let path: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let along = length * i as f64 / (n - 1) as f64;
            let across = if i == 0 || i == n - 1 {
                0.0
            } else {
                length * rng.random_range(-0.2..0.2)
            };
            at(along, across)
        })
        .collect();
    // From crawling to fast, but a mission of at most a day: longer ones only spend the
    // test's time on the planner's budget.
    let speed = log_uniform(rng, 0.01, 1.0e4).max(length / 86_400.0);
    let mut statics = Vec::new();
    for _ in 0..rng.random_range(0..=2) {
        let centre = at(
            length * rng.random_range(0.2..0.8),
            length * rng.random_range(-0.1..0.1),
        );
        let r = length * rng.random_range(0.02..0.12);
        let k = rng.random_range(3..=7usize);
        let phase: f64 = rng.random_range(0.0..1.0);
        statics.push(
            (0..k)
                .map(|j| {
                    let a = std::f64::consts::TAU * (j as f64 + phase) / k as f64;
                    [centre[0] + r * a.cos(), centre[1] + r * a.sin()]
                })
                .collect(),
        );
    }
    let start_time = if rng.random_bool(0.5) {
        0.0
    } else {
        rng.random_range(-1.0e6..1.0e6)
    };
    let mut movers = Vec::new();
    for _ in 0..rng.random_range(0..=2) {
        // Toward a point of the path, at up to twice the UAV's speed, seen once a second with
        // noise up to a tenth of its step, maybe turning.
        let meet = at(length * rng.random_range(0.2..0.8), 0.0);
        let v = speed * rng.random_range(0.1..2.0);
        let h0: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let turn: f64 = if rng.random_bool(0.3) {
            rng.random_range(-0.2..0.2)
        } else {
            0.0
        };
        let noise = v * rng.random_range(0.0..0.1);
        // Seconds from the last fix to the meeting point, about when the UAV gets there.
        let lead = length / speed * rng.random_range(0.3..0.7);
        // Where the mover is `s` seconds after the meeting (s < 0 before it), turning at
        // `turn` rad/s at speed v.
        let along = |s: f64| -> [f64; 2] {
            if turn.abs() < 1e-9 {
                [meet[0] + v * s * h0.cos(), meet[1] + v * s * h0.sin()]
            } else {
                let r = v / turn;
                [
                    meet[0] + r * ((h0 + turn * s).sin() - h0.sin()),
                    meet[1] - r * ((h0 + turn * s).cos() - h0.cos()),
                ]
            }
        };
        let m = rng.random_range(4..=10usize);
        let track = (0..m)
            .map(|j| {
                let ago = (m - 1 - j) as f64;
                let p = along(-lead - ago);
                [
                    start_time - ago,
                    p[0] + noise * rng.random_range(-1.0..1.0),
                    p[1] + noise * rng.random_range(-1.0..1.0),
                ]
            })
            .collect();
        movers.push((track, length * rng.random_range(0.01..0.05)));
    }
    let wind = rng.random_bool(0.4).then(|| {
        let w = speed * rng.random_range(0.0..1.1);
        let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        [w * a.cos(), w * a.sin()]
    });
    Scene {
        path,
        statics,
        movers,
        speed,
        safety: length * rng.random_range(0.0..0.03),
        wind,
        start_time,
    }
}

fn planner(rng: &mut ChaCha8Rng) -> Value {
    // The default budget, and an answer past it is a failure: a best-effort answer would
    // depend on timing, and the two transports could not be compared.
    json!({"generations": 15, "population": 16, "seed": rng.random_range(0..1000u64)})
}

fn xy(p: &[f64; 2]) -> Value {
    json!({"x": p[0], "y": p[1]})
}

fn local_obstacles(s: &Scene) -> Vec<Value> {
    let mut out: Vec<Value> = s
        .statics
        .iter()
        .enumerate()
        .map(|(i, poly)| json!({"id": format!("s{i}"), "polygon": poly.iter().map(xy).collect::<Vec<_>>()}))
        .collect();
    for (i, (track, r)) in s.movers.iter().enumerate() {
        let square = [[-r, -r], [*r, -r], [*r, *r], [-r, *r]];
        out.push(json!({
            "id": format!("m{i}"),
            "polygon": square.iter().map(xy).collect::<Vec<_>>(),
            "track": track.iter().map(|o| json!({"t": o[0], "x": o[1], "y": o[2]})).collect::<Vec<_>>(),
        }));
    }
    out
}

fn local_uav(s: &Scene) -> Value {
    json!({"speed": s.speed, "safety_distance": s.safety, "start_time": s.start_time})
}

fn plan_request(rng: &mut ChaCha8Rng) -> Value {
    let scale = 10f64.powi(rng.random_range(-2..=5));
    let far = if rng.random_bool(0.3) { 4.0e6 } else { 0.0 };
    let s = scene(rng, scale, far);
    let mut req = json!({
        "global_path": s.path.iter().map(xy).collect::<Vec<_>>(),
        "obstacles": local_obstacles(&s),
        "uav": local_uav(&s),
        "planner": planner(rng),
    });
    if let Some(w) = s.wind {
        req["wind"] = xy(&w);
    }
    req
}

fn fleet_request(rng: &mut ChaCha8Rng) -> Value {
    let scale = 10f64.powi(rng.random_range(-1..=4));
    let far = if rng.random_bool(0.3) { 4.0e6 } else { 0.0 };
    let shared = scene(rng, scale, far);
    let uavs: Vec<Value> = (0..rng.random_range(2..=4))
        .map(|i| {
            let s = scene(rng, scale, 0.0);
            // Every UAV in the first one's airspace.
            let shift = shared.path[0];
            let path: Vec<Value> = s
                .path
                .iter()
                .map(|p| xy(&[p[0] + shift[0], p[1] + shift[1]]))
                .collect();
            let mut u =
                json!({"id": format!("u{i}"), "global_path": path, "uav": local_uav(&shared)});
            if rng.random_bool(0.3) {
                u["max_delay_s"] = json!(rng.random_range(0.0..60.0));
            }
            u
        })
        .collect();
    let mut req =
        json!({"uavs": uavs, "obstacles": local_obstacles(&shared), "planner": planner(rng)});
    if let Some(w) = shared.wind {
        req["wind"] = xy(&w);
    }
    req
}

/// The local frame's metres as degrees about (`lat0`, `lon0`): enough for a scene of a few
/// hundred kilometres to stay a valid one.
fn geo_at(lat0: f64, lon0: f64, p: [f64; 2]) -> Value {
    let lat = lat0 + p[1] / 111_320.0;
    let lon = lon0 + p[0] / (111_320.0 * lat0.to_radians().cos());
    json!({"latitude_deg": lat, "longitude_deg": lon})
}

fn geo_scene(rng: &mut ChaCha8Rng, s: &Scene, lat0: f64, lon0: f64) -> (Vec<Value>, Vec<Value>) {
    let path = s.path.iter().map(|p| geo_at(lat0, lon0, *p)).collect();
    let mut obstacles: Vec<Value> = s
        .statics
        .iter()
        .enumerate()
        .map(|(i, poly)| {
            json!({"id": format!("s{i}"),
                "polygon": poly.iter().map(|p| geo_at(lat0, lon0, *p)).collect::<Vec<_>>()})
        })
        .collect();
    for (i, (track, r)) in s.movers.iter().enumerate() {
        let fixes: Vec<Value> = track
            .iter()
            .map(|o| {
                let mut f = geo_at(lat0, lon0, [o[1], o[2]]);
                f["t"] = json!(o[0]);
                f["accuracy_h_m"] = json!(rng.random_range(0.5..30.0));
                f
            })
            .collect();
        obstacles
            .push(json!({"id": format!("m{i}"), "footprint": {"radius_m": r}, "track": fixes}));
    }
    (path, obstacles)
}

fn geo_request(rng: &mut ChaCha8Rng) -> Value {
    let scale = 10f64.powi(rng.random_range(-1..=4));
    let s = scene(rng, scale, 0.0);
    let (lat0, lon0) = (
        rng.random_range(-70.0..70.0),
        rng.random_range(-179.0..179.0),
    );
    let (path, obstacles) = geo_scene(rng, &s, lat0, lon0);
    let altitude = rng.random_range(0.0..500.0);
    let mut req = json!({
        "epoch": EPOCH,
        "global_path": path,
        "obstacles": obstacles,
        "uav": {"speed": s.speed, "safety_distance": s.safety, "altitude_m": altitude},
        "planner": planner(rng),
        "outputs": ["qgc_plan", "geojson", "f3548_volumes"],
    });
    if rng.random_bool(0.5) {
        req["operational_intents"] = json!(intents(rng, &s, lat0, lon0, altitude));
    }
    if let Some(w) = s.wind {
        req["wind"] = json!({"north_m_s": w[1], "east_m_s": w[0]});
    }
    req
}

const EPOCH: &str = "2026-05-04T12:00:00Z";

/// An F3548 time `t` seconds after [`EPOCH`].
fn f3548_time(t: f64) -> Value {
    let epoch: jiff::Timestamp = EPOCH.parse().expect("the epoch");
    let at = epoch
        .checked_add(jiff::SignedDuration::from_secs_f64(t))
        .expect("within the years 0001-9999");
    json!({"value": format!("{at:.3}"), "format": "RFC3339"})
}

/// Other operators' intents about the mission: each a box or a circle about a point of it,
/// there for a stretch of the flight, in its altitude band or above it, of a priority
/// below, at or above the flight's.
fn intents(rng: &mut ChaCha8Rng, s: &Scene, lat0: f64, lon0: f64, altitude: f64) -> Vec<Value> {
    let length: f64 = s
        .path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let duration = length / s.speed;
    (0..rng.random_range(1..=3))
        .map(|_| {
            let k = rng.random_range(0..s.path.len() - 1);
            let f = rng.random_range(0.0..1.0);
            let (a, b) = (s.path[k], s.path[k + 1]);
            let centre = [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f];
            let half = length * rng.random_range(0.02..0.1);
            let outline = if rng.random_bool(0.5) {
                let c = geo_at(lat0, lon0, centre);
                json!({"outline_circle": {
                    "center": {"lat": c["latitude_deg"], "lng": c["longitude_deg"]},
                    "radius": {"value": half, "units": "M"}}})
            } else {
                let corner = |dx: f64, dy: f64| {
                    let q = geo_at(lat0, lon0, [centre[0] + dx, centre[1] + dy]);
                    json!({"lat": q["latitude_deg"], "lng": q["longitude_deg"]})
                };
                json!({"outline_polygon": {"vertices": [corner(-half, -half), corner(half, -half),
                    corner(half, half), corner(-half, half)]}})
            };
            let floor = altitude + if rng.random_bool(0.7) { -50.0 } else { 300.0 };
            let mut volume = outline;
            volume["altitude_lower"] = json!({"value": floor, "reference": "W84", "units": "M"});
            volume["altitude_upper"] =
                json!({"value": floor + 100.0, "reference": "W84", "units": "M"});
            let from = s.start_time + duration * rng.random_range(-0.2..1.0);
            let to = from + duration * rng.random_range(0.05..0.5);
            json!({"details": {
                "volumes": [{"volume": volume, "time_start": f3548_time(from), "time_end": f3548_time(to)}],
                "priority": rng.random_range(-1..=1),
            }})
        })
        .collect()
}

/// What one request came to: 200 with its answer, or refused.
enum Outcome {
    Answered(Value),
    Refused,
}

/// Posts `req` to `path` and checks the answer against the schema of its status.
async fn over_rest(server: &TestServer, path: &str, req: &Value) -> Result<Outcome, TestCaseError> {
    let resp = post_json(server, path, serde_json::to_vec(req).expect("json")).await;
    let status = resp.status().as_u16();
    prop_assert!(
        status == 200 || status == 422,
        "{path} answered {status} to {req}"
    );
    let body: Value = resp.json().await.expect("a JSON body");
    let errors: Vec<String> = response_validator(path, "post", status)
        .iter_errors(&body)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    prop_assert!(
        errors.is_empty(),
        "{path} {status} breaks its schema: {errors:?}\nrequest {req}\nanswer {body}"
    );
    Ok(if status == 200 {
        Outcome::Answered(body)
    } else {
        Outcome::Refused
    })
}

/// Zeroes the measured times, the only thing two answers may differ in.
fn without_elapsed(mut v: Value) -> Value {
    match &mut v {
        Value::Object(m) => {
            for (k, x) in m.iter_mut() {
                if k == "elapsed_ms" {
                    *x = json!(0.0);
                } else {
                    *x = without_elapsed(x.take());
                }
            }
        }
        Value::Array(a) => {
            for x in a.iter_mut() {
                *x = without_elapsed(x.take());
            }
        }
        _ => {}
    }
    v
}

/// The gRPC twin of a REST answer: the same answer, or refused alike.
fn same(
    path: &str,
    rest: &Outcome,
    grpc: Result<Value, tonic::Status>,
) -> Result<(), TestCaseError> {
    match (rest, grpc) {
        (Outcome::Answered(a), Ok(b)) => {
            let diff = first_difference(&without_elapsed(a.clone()), &without_elapsed(b), "");
            prop_assert!(diff.is_none(), "{path} differs over gRPC at {diff:?}");
        }
        (Outcome::Refused, Err(s)) => prop_assert_eq!(s.code(), tonic::Code::InvalidArgument),
        (Outcome::Answered(_), Err(s)) => {
            prop_assert!(false, "{path}: gRPC refused what REST answered: {s}")
        }
        (Outcome::Refused, Ok(_)) => prop_assert!(false, "{path}: gRPC answered what REST refused"),
    }
    Ok(())
}

/// The number of cases of each kind, and how many of them must be answered: a generator
/// whose requests were mostly refused would test nothing.
const CASES: u32 = 60;

#[test]
fn every_answer_to_a_valid_request_validates_against_its_schema() {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("a runtime");
    let server = rt.block_on(TestServer::start(config()));
    let client = rt.block_on(server.grpc());
    let answered = std::cell::Cell::new(0u32);
    // The same cases on every run: a failure is reproduced by running the test again.
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: CASES,
            failure_persistence: None,
            // A seed shrinks to nothing simpler: the failing case is reported as found.
            max_shrink_iters: 0,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let result = runner.run(&(any::<u64>(), 0..3u8), |(seed, kind)| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut grpc = client.clone();
        rt.block_on(async {
            let (path, req, twin) = match kind {
                0 => {
                    let req = plan_request(&mut rng);
                    let answer = grpc.plan(convert::plan_request_out(typed(&req))).await;
                    let twin = as_json(answer, convert::plan_response_in);
                    ("/v1/plan", req, twin)
                }
                1 => {
                    let req = fleet_request(&mut rng);
                    let answer = grpc.plan_fleet(convert::fleet_request_out(typed(&req))).await;
                    let twin = as_json(answer, convert::fleet_response_in);
                    ("/v1/fleet/plan", req, twin)
                }
                _ if rng.random_bool(0.5) => {
                    let req = geo_request(&mut rng);
                    let answer = grpc.plan_geo(geo::plan_request_out(typed(&req))).await;
                    let twin = as_json(answer, geo::plan_response_in);
                    ("/v1/geo/plan", req, twin)
                }
                _ => {
                    // Two UAVs flying one geographic mission in opposite directions.
                    let one = geo_request(&mut rng);
                    let mut req = json!({"epoch": one["epoch"], "obstacles": one["obstacles"],
                        "uavs": [{"id": "a", "global_path": one["global_path"], "uav": one["uav"],
                                  "outputs": ["f3548_volumes"], "priority": 1},
                            {"id": "b", "global_path": reversed(&one["global_path"]), "uav": one["uav"]}],
                        "planner": one["planner"]});
                    if one.get("operational_intents").is_some() {
                        req["operational_intents"] = one["operational_intents"].clone();
                    }
                    let answer = grpc.plan_geo_fleet(geo::fleet_request_out(typed(&req))).await;
                    let twin = as_json(answer, geo::fleet_response_in);
                    ("/v1/geo/fleet/plan", req, twin)
                }
            };
            let rest = over_rest(&server, path, &req).await?;
            if matches!(rest, Outcome::Answered(_)) {
                answered.set(answered.get() + 1);
            }
            same(path, &rest, twin)
        })
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        answered.get() >= CASES * 3 / 4,
        "only {} of {CASES} requests were answered: the generator makes invalid ones",
        answered.get()
    );
    rt.block_on(server.shutdown());
}

/// `req` as the typed request a gRPC client converts.
fn typed<T: serde::de::DeserializeOwned>(req: &Value) -> T {
    serde_json::from_value(req.clone()).expect("a typed request")
}

/// A gRPC answer as the JSON document REST would give, or its status.
fn as_json<P, T: serde::Serialize, E: std::fmt::Debug>(
    answer: Result<tonic::Response<P>, tonic::Status>,
    convert: impl FnOnce(P) -> Result<T, E>,
) -> Result<Value, tonic::Status> {
    answer.map(|r| {
        let typed = convert(r.into_inner()).expect("a well-formed answer");
        serde_json::to_value(typed).expect("JSON")
    })
}

fn reversed(path: &Value) -> Value {
    let mut v = path.as_array().cloned().unwrap_or_default();
    v.reverse();
    Value::Array(v)
}

/// Where two JSON documents first differ, as a JSON pointer with both values.
fn first_difference(a: &Value, b: &Value, at: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for k in x.keys().chain(y.keys()) {
                let (u, v) = (
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                );
                if let Some(d) = first_difference(u, v, &format!("{at}/{k}")) {
                    return Some(d);
                }
            }
            None
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &format!("{at}/{i}"))),
        _ => (a != b).then(|| format!("{at}: REST {a} gRPC {b}")),
    }
}
