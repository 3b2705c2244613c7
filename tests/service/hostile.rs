//! Hostile inputs over both transports, against the real binary: each gets a
//! clear 4xx / INVALID_ARGUMENT (or the size codes) naming the field where there is one,
//! within a bounded time; the process stays up and its memory bounded. The test prints the
//! table that RELIABILITY.md shows.

use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tonic::Code;
use tonic::codec::{Codec, DecodeBuf, Decoder, EncodeBuf, Encoder};
use veer::grpc::pb;

use crate::common::{Binary, grpc_plan, http, scenario};

/// Body limit of the server under test: large enough that million-element arrays reach
/// validation, so that both the size limit and the count limits are exercised.
const BODY_LIMIT: usize = 64 << 20;

enum Rest {
    Json(&'static str, Value),
    Raw(&'static str, &'static str, Vec<u8>),
}

enum Grpc {
    Plan(Box<pb::PlanRequest>),
    Predict(pb::PredictRequest),
    PlanGeo(Box<pb::GeoPlanRequest>),
    PlanFleet(Box<pb::FleetPlanRequest>),
    Raw(&'static str, Vec<u8>),
    None(&'static str),
}

struct Case {
    input: &'static str,
    rest: Rest,
    rest_expect: (u16, &'static str),
    grpc: Grpc,
    grpc_expect: (Code, &'static str),
}

fn plan_json() -> Value {
    serde_json::to_value(scenario("paper-5.1-small-static.json")).unwrap()
}

fn plan_pb() -> pb::PlanRequest {
    grpc_plan(scenario("paper-5.1-small-static.json"))
}

/// A JSON body with `marker` (a string value) replaced by raw text that is not JSON.
fn with_raw(mut v: Value, set: impl FnOnce(&mut Value), raw: &str) -> Vec<u8> {
    set(&mut v);
    v.to_string().replace("\"@RAW@\"", raw).into_bytes()
}

fn points(n: usize) -> Vec<Value> {
    (0..n)
        .map(|i| json!({"x": i as f64 * 0.001, "y": 0.5}))
        .collect()
}

fn pb_points(n: usize) -> Vec<pb::Point> {
    (0..n)
        .map(|i| pb::Point {
            x: i as f64 * 0.001,
            y: 0.5,
        })
        .collect()
}

fn cases() -> Vec<Case> {
    let mut c = Vec::new();
    let mut add = |input, rest, rest_expect, grpc, grpc_expect| {
        c.push(Case {
            input,
            rest,
            rest_expect,
            grpc,
            grpc_expect,
        });
    };
    let plan = |f: &dyn Fn(&mut Value)| {
        let mut v = plan_json();
        f(&mut v);
        Rest::Json("/v1/plan", v)
    };
    let pbplan = |f: &dyn Fn(&mut pb::PlanRequest)| {
        let mut r = plan_pb();
        f(&mut r);
        Grpc::Plan(Box::new(r))
    };
    let raw_marker = |v: &mut Value| v["global_path"][1]["x"] = "@RAW@".into();

    add(
        "NaN coordinate",
        Rest::Raw(
            "/v1/plan",
            "application/json",
            with_raw(plan_json(), raw_marker, "NaN"),
        ),
        (400, "NaN is not JSON"),
        pbplan(&|r| r.global_path[1].x = f64::NAN),
        (Code::InvalidArgument, "global_path[1].x"),
    );
    add(
        "+Inf coordinate",
        Rest::Raw(
            "/v1/plan",
            "application/json",
            with_raw(plan_json(), raw_marker, "1e999"),
        ),
        (400, "out of range"),
        pbplan(&|r| r.global_path[1].x = f64::INFINITY),
        (Code::InvalidArgument, "global_path[1].x"),
    );
    add(
        "-Inf vertex",
        Rest::Raw(
            "/v1/plan",
            "application/json",
            with_raw(
                plan_json(),
                |v| v["obstacles"][0]["polygon"][0]["y"] = "@RAW@".into(),
                "-1e999",
            ),
        ),
        (400, "out of range"),
        pbplan(&|r| r.obstacles[0].polygon[0].y = f64::NEG_INFINITY),
        (Code::InvalidArgument, "obstacles[0].polygon[0].y"),
    );
    add(
        "1e308 coordinate",
        plan(&|v| v["global_path"][1]["y"] = 1e308.into()),
        (422, "global_path[1].y"),
        pbplan(&|r| r.global_path[1].y = 1e308),
        (Code::InvalidArgument, "global_path[1].y"),
    );
    let bowtie = json!([{"x": 5, "y": 0}, {"x": 7, "y": 2}, {"x": 7, "y": 0}, {"x": 5, "y": 2}]);
    add(
        "self-intersecting polygon",
        plan(&|v| v["obstacles"][0]["polygon"] = bowtie.clone()),
        (422, "obstacles[0].polygon"),
        pbplan(&|r| {
            r.obstacles[0].polygon = vec![
                pb::Point { x: 5.0, y: 0.0 },
                pb::Point { x: 7.0, y: 2.0 },
                pb::Point { x: 7.0, y: 0.0 },
                pb::Point { x: 5.0, y: 2.0 },
            ];
        }),
        (Code::InvalidArgument, "obstacles[0].polygon"),
    );
    add(
        "zero-area polygon",
        plan(&|v| {
            v["obstacles"][0]["polygon"] =
                json!([{"x": 5, "y": 0}, {"x": 6, "y": 1}, {"x": 7, "y": 2}]);
        }),
        (422, "obstacles[0].polygon"),
        pbplan(&|r| {
            r.obstacles[0].polygon = vec![
                pb::Point { x: 5.0, y: 0.0 },
                pb::Point { x: 6.0, y: 1.0 },
                pb::Point { x: 7.0, y: 2.0 },
            ];
        }),
        (Code::InvalidArgument, "obstacles[0].polygon"),
    );
    add(
        "duplicate consecutive waypoints",
        plan(&|v| v["global_path"][1] = v["global_path"][0].clone()),
        (422, "global_path[1]"),
        pbplan(&|r| r.global_path[1] = r.global_path[0]),
        (Code::InvalidArgument, "global_path[1]"),
    );
    let inside = |r: &mut pb::PlanRequest| {
        let p = &r.obstacles[0].polygon;
        let n = p.len() as f64;
        let (x, y) = p
            .iter()
            .fold((0.0, 0.0), |(x, y), q| (x + q.x / n, y + q.y / n));
        r.global_path[0] = pb::Point { x, y };
    };
    let mut inside_pb = plan_pb();
    inside(&mut inside_pb);
    let inside_json =
        serde_json::to_value(veer::grpc::convert::plan_request_in(inside_pb.clone()).unwrap())
            .unwrap();
    add(
        "start inside an obstacle",
        Rest::Json("/v1/plan", inside_json),
        (422, "global_path[0]"),
        Grpc::Plan(Box::new(inside_pb)),
        (Code::InvalidArgument, "global_path[0]"),
    );
    let tracked = json!({"id": "intruder", "polygon": [{"x": -0.5, "y": -0.5}, {"x": 0.5, "y": -0.5}, {"x": 0, "y": 0.5}],
        "track": [{"t": 0, "x": 3, "y": 3}, {"t": 1, "x": 3.5, "y": 3}, {"t": 1, "x": 4, "y": 3}]});
    let tracked_pb = pb::Obstacle {
        id: Some("intruder".into()),
        polygon: vec![
            pb::Point { x: -0.5, y: -0.5 },
            pb::Point { x: 0.5, y: -0.5 },
            pb::Point { x: 0.0, y: 0.5 },
        ],
        track: [(0.0, 3.0), (1.0, 3.5), (1.0, 4.0)]
            .iter()
            .map(|&(t, x)| pb::Observation {
                t,
                x,
                y: 3.0,
                sigma: None,
                velocity: None,
            })
            .collect(),
        motion: 0,
        ..Default::default()
    };
    add(
        "non-increasing track times",
        plan(&|v| v["obstacles"].as_array_mut().unwrap().push(tracked.clone())),
        (422, "obstacles[1].track[2].t"),
        pbplan(&|r| r.obstacles.push(tracked_pb.clone())),
        (Code::InvalidArgument, "obstacles[1].track[2].t"),
    );
    let declared = json!({"id": "flier", "polygon": [{"x": -0.5, "y": -0.5}, {"x": 0.5, "y": -0.5}, {"x": 0, "y": 0.5}],
        "intent": [{"x": 3, "y": 3, "t": 0}, {"x": 4, "y": 3, "t": 2}, {"x": 5, "y": 3, "t": 1}]});
    let declared_pb = pb::Obstacle {
        id: Some("flier".into()),
        polygon: tracked_pb.polygon.clone(),
        intent: [(0.0, 3.0), (2.0, 4.0), (1.0, 5.0)]
            .iter()
            .map(|&(t, x)| pb::IntentPoint {
                x,
                y: 3.0,
                t,
                sigma_m: None,
            })
            .collect(),
        ..Default::default()
    };
    add(
        "intent times decreasing",
        plan(&|v| {
            v["obstacles"]
                .as_array_mut()
                .unwrap()
                .push(declared.clone())
        }),
        (422, "obstacles[1].intent[2].t"),
        pbplan(&|r| r.obstacles.push(declared_pb.clone())),
        (Code::InvalidArgument, "obstacles[1].intent[2].t"),
    );
    add(
        "10^6 waypoints",
        plan(&|v| v["global_path"] = Value::Array(points(1_000_000))),
        (422, "global_path"),
        pbplan(&|r| r.global_path = pb_points(1_000_000)),
        (Code::InvalidArgument, "global_path"),
    );
    add(
        "10^6 polygon vertices",
        plan(&|v| v["obstacles"][0]["polygon"] = Value::Array(points(1_000_000))),
        (422, "obstacles[0].polygon"),
        pbplan(&|r| r.obstacles[0].polygon = pb_points(1_000_000)),
        (Code::InvalidArgument, "obstacles[0].polygon"),
    );
    // The smallest valid obstacle, so that a million of them fit in the body limit.
    let tiny = json!({"polygon": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 0, "y": 1}]});
    let tiny_pb = pb::Obstacle {
        id: None,
        polygon: vec![
            pb::Point { x: 0.0, y: 0.0 },
            pb::Point { x: 1.0, y: 0.0 },
            pb::Point { x: 0.0, y: 1.0 },
        ],
        track: Vec::new(),
        motion: 0,
        ..Default::default()
    };
    add(
        "10^6 obstacles",
        plan(&|v| v["obstacles"] = Value::Array(vec![tiny.clone(); 1_000_000])),
        (422, "obstacles"),
        pbplan(&|r| r.obstacles = vec![tiny_pb.clone(); 1_000_000]),
        (Code::InvalidArgument, "obstacles"),
    );
    // Fleets: each UAV the smallest valid one, so that 10^5 of them fit in the body limit.
    let fleet_uav = |i: usize| {
        json!({"id": format!("u{i}"), "global_path": [{"x": 0, "y": i}, {"x": 10, "y": i}],
               "uav": {"speed": 5, "safety_distance": 1}})
    };
    let fleet_uav_pb = |i: usize| pb::FleetUav {
        id: format!("u{i}"),
        global_path: vec![
            pb::Point {
                x: 0.0,
                y: i as f64,
            },
            pb::Point {
                x: 10.0,
                y: i as f64,
            },
        ],
        uav: Some(pb::Uav {
            speed: 5.0,
            safety_distance: 1.0,
            ..Default::default()
        }),
        ..Default::default()
    };
    add(
        "fleet of 10^5 UAVs",
        Rest::Json(
            "/v1/fleet/plan",
            json!({"uavs": (0..100_000).map(fleet_uav).collect::<Vec<_>>()}),
        ),
        (422, "uavs"),
        Grpc::PlanFleet(Box::new(pb::FleetPlanRequest {
            uavs: (0..100_000).map(fleet_uav_pb).collect(),
            ..Default::default()
        })),
        (Code::InvalidArgument, "uavs"),
    );
    add(
        "fleet: duplicate UAV ids",
        Rest::Json(
            "/v1/fleet/plan",
            json!({"uavs": [fleet_uav(0), fleet_uav(1), fleet_uav(0)]}),
        ),
        (422, "uavs[2].id"),
        Grpc::PlanFleet(Box::new(pb::FleetPlanRequest {
            uavs: vec![fleet_uav_pb(0), fleet_uav_pb(1), fleet_uav_pb(0)],
            ..Default::default()
        })),
        (Code::InvalidArgument, "uavs[2].id"),
    );
    add(
        "10^6 predict times",
        Rest::Json(
            "/v1/predict",
            json!({"obstacles": [], "times": vec![1.0; 1_000_000]}),
        ),
        (422, "times"),
        Grpc::Predict(pb::PredictRequest {
            obstacles: Vec::new(),
            tracking: None,
            times: vec![1.0; 1_000_000],
        }),
        (Code::InvalidArgument, "times"),
    );
    // The geographic front end: positions in degrees, times in RFC 3339.
    let geo_json = || {
        json!({
            "global_path": [
                {"latitude_deg": 47.3977, "longitude_deg": 8.5456},
                {"latitude_deg": 47.3977, "longitude_deg": 8.5556}
            ],
            "obstacles": [],
            "uav": {"speed": 10.0, "safety_distance": 5.0}
        })
    };
    let geo_pb = || veer::grpc::geo::plan_request_out(serde_json::from_value(geo_json()).unwrap());
    let fix = json!({"t": 0.0, "latitude_deg": 47.3977, "longitude_deg": 8.5456});
    let fix_pb = pb::GeoFix {
        time: None,
        t: Some(0.0),
        latitude_deg: 47.3977,
        longitude_deg: 8.5456,
        accuracy_h_m: None,
        altitude_m: None,
        accuracy_v_m: None,
        nacp: None,
        accuracy_h: None,
        heading_deg: None,
        horizontal_velocity_m_s: None,
        tslc_s: None,
        accuracy_velocity_m_s: None,
        nacv: None,
        accuracy_speed: None,
    };
    add(
        "geo: latitude 91°",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            v["global_path"][1]["latitude_deg"] = 91.0.into();
            v
        }),
        (422, "global_path[1].latitude_deg"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.global_path[1].latitude_deg = 91.0;
            r
        })),
        (Code::InvalidArgument, "global_path[1].latitude_deg"),
    );
    add(
        "geo: NaN longitude",
        Rest::Raw(
            "/v1/geo/plan",
            "application/json",
            with_raw(
                geo_json(),
                |v| v["global_path"][0]["longitude_deg"] = "@RAW@".into(),
                "NaN",
            ),
        ),
        (400, "NaN is not JSON"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.global_path[0].longitude_deg = f64::NAN;
            r
        })),
        (Code::InvalidArgument, "global_path[0].longitude_deg"),
    );
    add(
        "geo: waypoint on the far side of the Earth",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            v["global_path"][1] = json!({"latitude_deg": -47.0, "longitude_deg": -171.0});
            v
        }),
        (422, "global_path[1]"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.global_path[1].latitude_deg = -47.0;
            r.global_path[1].longitude_deg = -171.0;
            r
        })),
        (Code::InvalidArgument, "global_path[1]"),
    );
    add(
        "geo: epoch not RFC 3339",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            v["epoch"] = "next Tuesday".into();
            v
        }),
        (422, "epoch"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.epoch = Some("next Tuesday".into());
            r
        })),
        (Code::InvalidArgument, "epoch"),
    );
    add(
        "geo: 10^6 fixes in one track",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            v["obstacles"] =
                json!([{"footprint": {"radius_m": 3.0}, "track": vec![fix.clone(); 1_000_000]}]);
            v
        }),
        (422, "obstacles[0].track"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.obstacles = vec![pb::GeoObstacle {
                id: None,
                polygon: Vec::new(),
                footprint: Some(pb::Footprint {
                    radius_m: Some(3.0),
                    polygon: Vec::new(),
                }),
                track: vec![fix_pb.clone(); 1_000_000],
                motion: 0,
                altitude_m: None,
                ..Default::default()
            }];
            r
        })),
        (Code::InvalidArgument, "obstacles[0].track"),
    );
    let survey = || {
        json!({"fileType": "Plan", "version": 1, "mission": {"version": 2, "items": [
            {"type": "ComplexItem", "complexItemType": "survey", "version": 5}]}})
    };
    add(
        "geo: .plan with a survey missing its flight path",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            v.as_object_mut().unwrap().remove("global_path");
            v["qgc_plan"] = survey();
            v
        }),
        (422, "qgc_plan.mission.items[0]"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.global_path.clear();
            r.qgc_plan = Some(survey().to_string());
            r
        })),
        (Code::InvalidArgument, "qgc_plan.mission.items[0]"),
    );
    add(
        "geo: unknown output document",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            v["outputs"] = json!(["kml"]);
            v
        }),
        (422, "outputs[0]"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.outputs = vec![7];
            r
        })),
        (Code::InvalidArgument, "outputs[0]"),
    );
    add(
        "geo: ADS-B fix heard a day ago (tslc_s)",
        Rest::Json("/v1/geo/plan", {
            let mut v = geo_json();
            let mut old = fix.clone();
            old["tslc_s"] = 86_400.0.into();
            v["obstacles"] = json!([{"footprint": {"radius_m": 3.0}, "track": [old]}]);
            v
        }),
        (422, "obstacles[0].track[0].tslc_s"),
        Grpc::PlanGeo(Box::new({
            let mut r = geo_pb();
            r.obstacles = vec![pb::GeoObstacle {
                id: None,
                polygon: Vec::new(),
                footprint: Some(pb::Footprint {
                    radius_m: Some(3.0),
                    polygon: Vec::new(),
                }),
                track: vec![pb::GeoFix {
                    tslc_s: Some(86_400.0),
                    ..fix_pb.clone()
                }],
                motion: 0,
                altitude_m: None,
                ..Default::default()
            }];
            r
        })),
        (Code::InvalidArgument, "obstacles[0].track[0].tslc_s"),
    );
    add(
        "body 1 MiB over the size limit",
        plan(&|v| v["pad"] = "x".repeat(BODY_LIMIT + (1 << 20)).into()),
        (413, ""),
        pbplan(&|r| r.global_path = pb_points(BODY_LIMIT / 20 + (1 << 16))),
        (Code::OutOfRange, ""),
    );
    add(
        "deeply nested JSON (10^5 levels)",
        Rest::Raw(
            "/v1/plan",
            "application/json",
            format!(
                "{{\"global_path\": {}{}}}",
                "[".repeat(100_000),
                "]".repeat(100_000)
            )
            .into_bytes(),
        ),
        // Typed decoding refuses at the third level, long before any recursion limit.
        (422, "global_path[0][0]"),
        Grpc::None("protobuf messages here do not nest"),
        (Code::Ok, ""),
    );
    let encoded = prost::Message::encode_to_vec(&plan_pb());
    add(
        "truncated body",
        Rest::Raw("/v1/plan", "application/json", {
            let s = plan_json().to_string();
            s.as_bytes()[..s.len() / 2].to_vec()
        }),
        (400, "EOF"),
        Grpc::Raw(
            "/veer.v1.Planner/Plan",
            encoded[..encoded.len() / 2].to_vec(),
        ),
        (Code::InvalidArgument, "malformed"),
    );
    add(
        "garbage bytes",
        Rest::Raw(
            "/v1/plan",
            "application/json",
            vec![0xff, 0xfe, 0x00, 0x13, 0x37],
        ),
        (400, ""),
        Grpc::Raw("/veer.v1.Planner/Plan", vec![0xff; 64]),
        (Code::InvalidArgument, "malformed"),
    );
    add(
        "empty body",
        Rest::Raw("/v1/plan", "application/json", Vec::new()),
        (400, "EOF"),
        // An empty protobuf message is a valid message with every field unset.
        Grpc::Raw("/veer.v1.Planner/Plan", Vec::new()),
        (Code::InvalidArgument, "uav"),
    );
    add(
        "wrong content type",
        Rest::Raw(
            "/v1/plan",
            "text/plain",
            plan_json().to_string().into_bytes(),
        ),
        (415, ""),
        Grpc::None("the content type is the gRPC framing itself"),
        (Code::Ok, ""),
    );
    add(
        "huge generations",
        plan(&|v| v["planner"]["generations"] = 4_000_000_000u64.into()),
        (422, "planner.generations"),
        pbplan(&|r| r.planner.get_or_insert_with(Default::default).generations = Some(u32::MAX)),
        (Code::InvalidArgument, "planner.generations"),
    );
    add(
        "huge population",
        plan(&|v| v["planner"]["population"] = 1_000_000_000u64.into()),
        (422, "planner.population"),
        pbplan(&|r| {
            r.planner.get_or_insert_with(Default::default).population = Some(1_000_000_000)
        }),
        (Code::InvalidArgument, "planner.population"),
    );
    add(
        "huge time_budget_ms",
        plan(&|v| v["planner"]["time_budget_ms"] = u64::MAX.into()),
        (422, "planner.time_budget_ms"),
        pbplan(&|r| {
            r.planner
                .get_or_insert_with(Default::default)
                .time_budget_ms = Some(u64::MAX);
        }),
        (Code::InvalidArgument, "planner.time_budget_ms"),
    );
    add(
        "number where an object belongs",
        plan(&|v| v["uav"] = 7.into()),
        (422, "uav"),
        pbplan(&|r| r.uav = None),
        (Code::InvalidArgument, "uav"),
    );
    c
}

/// Raw bytes in, raw bytes out: a gRPC client that can send what no generated client would.
#[derive(Clone, Default)]
struct RawCodec;

impl Codec for RawCodec {
    type Encode = Vec<u8>;
    type Decode = Vec<u8>;
    type Encoder = RawCodec;
    type Decoder = RawCodec;
    fn encoder(&mut self) -> Self::Encoder {
        RawCodec
    }
    fn decoder(&mut self) -> Self::Decoder {
        RawCodec
    }
}

impl Encoder for RawCodec {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn encode(&mut self, item: Vec<u8>, buf: &mut EncodeBuf<'_>) -> Result<(), tonic::Status> {
        bytes::BufMut::put_slice(buf, &item);
        Ok(())
    }
}

impl Decoder for RawCodec {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn decode(&mut self, buf: &mut DecodeBuf<'_>) -> Result<Option<Vec<u8>>, tonic::Status> {
        let n = bytes::Buf::remaining(buf);
        Ok(Some(bytes::Buf::copy_to_bytes(buf, n).to_vec()))
    }
}

fn violations(status: &tonic::Status) -> Vec<String> {
    use tonic_types::StatusExt;
    status
        .get_details_bad_request()
        .map(|b| b.field_violations.into_iter().map(|v| v.field).collect())
        .unwrap_or_default()
}

const BOUND: Duration = Duration::from_secs(30);

#[test]
fn hostile_inputs_get_clear_answers_over_both_transports() {
    let limit = BODY_LIMIT.to_string();
    let veer = Binary::spawn(&[("VEER_MAX_BODY_BYTES", &limit), ("VEER_WORKERS", "2")]);
    let rt = tokio::runtime::Runtime::new().unwrap();
    let mut rows = vec![
        "| input | REST | gRPC | slowest answer |".to_string(),
        "|---|---|---|---|".to_string(),
    ];
    rt.block_on(async {
        let channel = tonic::transport::Endpoint::from_shared(format!("http://{}", veer.grpc_addr))
            .unwrap()
            .connect()
            .await
            .unwrap();
        let mut planner = pb::planner_client::PlannerClient::new(channel.clone())
            .max_encoding_message_size(usize::MAX);
        let client = http();
        for case in cases() {
            // REST.
            let (path, ctype, body) = match case.rest {
                Rest::Json(path, v) => (path, "application/json", v.to_string().into_bytes()),
                Rest::Raw(path, ctype, body) => (path, ctype, body),
            };
            let t0 = Instant::now();
            let resp = tokio::time::timeout(
                BOUND,
                client
                    .post(format!("http://{}{path}", veer.http_addr))
                    .header("content-type", ctype)
                    .body(body)
                    .send(),
            )
            .await
            .unwrap_or_else(|_| panic!("{}: REST hangs", case.input))
            .unwrap_or_else(|e| panic!("{}: REST transport error {e}", case.input));
            let status = resp.status().as_u16();
            let problem: Value = resp.json().await.unwrap();
            let rest_took = t0.elapsed();
            let (want, mention) = case.rest_expect;
            assert_eq!(status, want, "{}: {problem}", case.input);
            let fields: Vec<String> = problem["errors"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|e| e["field"].as_str().unwrap().to_string())
                        .collect()
                })
                .unwrap_or_default();
            if status == 422 {
                assert_eq!(
                    fields.first().map(String::as_str),
                    Some(mention),
                    "{}: {problem}",
                    case.input
                );
            } else if !mention.is_empty() && !mention.contains(' ') {
                assert!(
                    problem["detail"].as_str().unwrap().contains(mention),
                    "{}: {problem}",
                    case.input
                );
            }
            let rest_cell = if fields.is_empty() {
                format!(
                    "{status}: {}",
                    shorten(problem["detail"].as_str().unwrap_or(""))
                )
            } else {
                format!("{status} `{}`", fields[0])
            };

            // gRPC.
            let t0 = Instant::now();
            let answer = match case.grpc {
                Grpc::Plan(req) => Some(
                    tokio::time::timeout(BOUND, planner.plan(*req))
                        .await
                        .map(|r| r.map(|_| ())),
                ),
                Grpc::Predict(req) => Some(
                    tokio::time::timeout(BOUND, planner.predict(req))
                        .await
                        .map(|r| r.map(|_| ())),
                ),
                Grpc::PlanGeo(req) => Some(
                    tokio::time::timeout(BOUND, planner.plan_geo(*req))
                        .await
                        .map(|r| r.map(|_| ())),
                ),
                Grpc::PlanFleet(req) => Some(
                    tokio::time::timeout(BOUND, planner.plan_fleet(*req))
                        .await
                        .map(|r| r.map(|_| ())),
                ),
                Grpc::Raw(path, bytes) => {
                    let mut raw = tonic::client::Grpc::new(channel.clone());
                    raw.ready().await.unwrap();
                    Some(
                        tokio::time::timeout(
                            BOUND,
                            raw.unary(
                                tonic::Request::new(bytes),
                                tonic::codegen::http::uri::PathAndQuery::from_static(path),
                                RawCodec,
                            ),
                        )
                        .await
                        .map(|r| r.map(|_| ())),
                    )
                }
                Grpc::None(why) => {
                    rows.push(format!(
                        "| {} | {rest_cell} | n/a: {why} | {:.0} ms |",
                        case.input,
                        rest_took.as_secs_f64() * 1e3
                    ));
                    continue;
                }
            };
            let grpc_took = t0.elapsed();
            let status = answer
                .unwrap()
                .unwrap_or_else(|_| panic!("{}: gRPC hangs", case.input))
                .expect_err(case.input);
            let (want, mention) = case.grpc_expect;
            assert_eq!(status.code(), want, "{}: {status:?}", case.input);
            let fields = violations(&status);
            if want == Code::InvalidArgument && mention != "malformed" {
                assert_eq!(
                    fields.first().map(String::as_str),
                    Some(mention),
                    "{}: {status:?}",
                    case.input
                );
            } else if !mention.is_empty() {
                assert!(
                    status.message().contains(mention),
                    "{}: {status:?}",
                    case.input
                );
            }
            let grpc_cell = if fields.is_empty() {
                format!("{:?}: {}", status.code(), shorten(status.message()))
            } else {
                format!("{:?} `{}`", status.code(), fields[0])
            };
            rows.push(format!(
                "| {} | {rest_cell} | {grpc_cell} | {:.0} ms |",
                case.input,
                rest_took.max(grpc_took).as_secs_f64() * 1e3
            ));
        }
        // Still up and planning afterwards.
        let ok = planner.plan(plan_pb()).await.unwrap().into_inner();
        assert_eq!(ok.status, pb::Status::Replanned as i32);
    });
    let peak = veer.memory_kib("VmHWM");
    rows.push(format!(
        "\nserver peak RSS over the whole table: {} MiB",
        peak >> 10
    ));
    eprintln!("{}", rows.join("\n"));
    // The largest accepted body is 64 MiB; the answer to each is small.
    assert!(peak < 1024 * 1024, "peak RSS {peak} KiB");
}

fn shorten(s: &str) -> String {
    let s = s.replace('|', "/");
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}
