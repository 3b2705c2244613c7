//! The fleet endpoints over both transports: the same answer from REST and gRPC for the same
//! seed, answers that match the OpenAPI document, and a bad fleet refused naming its fields.

use tonic::Code;
use tonic_types::StatusExt;
use veer_core::geo::model::{GeoFleetPlanRequest, GeoFleetPlanResponse};
use veer_core::model::{FleetPlanRequest, FleetPlanResponse, StatusMsg};

use crate::common::{TestServer, config, post_json};
use crate::contracts::assert_matches_spec;

fn request() -> FleetPlanRequest {
    serde_json::from_value(serde_json::json!({
        "uavs": [
            {"id": "east", "global_path": [{"x": 0, "y": 0}, {"x": 200, "y": 0}],
             "uav": {"speed": 10, "safety_distance": 5}, "priority": 1},
            {"id": "north", "global_path": [{"x": 100, "y": -100}, {"x": 100, "y": 100}],
             "uav": {"speed": 10, "safety_distance": 5}}
        ],
        "obstacles": [{"id": "mast", "polygon": [{"x": 40, "y": 30}, {"x": 60, "y": 30},
            {"x": 60, "y": 50}, {"x": 40, "y": 50}]}],
        "planner": {"seed": 11}
    }))
    .expect("a fleet request")
}

/// The fields a 422 problem names, in order.
pub async fn problem_fields(resp: reqwest::Response) -> Vec<String> {
    let problem: serde_json::Value = resp.json().await.expect("a problem");
    problem["errors"]
        .as_array()
        .expect("errors")
        .iter()
        .filter_map(|e| e["field"].as_str().map(str::to_owned))
        .collect()
}

/// The fields an INVALID_ARGUMENT status names, in order.
pub fn violation_fields(status: &tonic::Status) -> Vec<String> {
    status
        .get_details_bad_request()
        .expect("BadRequest details")
        .field_violations
        .into_iter()
        .map(|v| v.field)
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fleet_is_planned_alike_over_rest_and_grpc() {
    let server = TestServer::start(config()).await;
    let body = serde_json::to_vec(&request()).expect("json");
    let resp = post_json(&server, "/v1/fleet/plan", body).await;
    assert_eq!(resp.status(), 200);
    let body: serde_json::Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/fleet/plan", "post", 200, &body);
    let rest: FleetPlanResponse = serde_json::from_value(body).expect("a fleet answer");
    assert!(rest.deconflicted, "{:?}", rest.separations);
    assert_eq!(rest.uavs[1].plan.status, StatusMsg::Replanned);
    let mut client = server.grpc().await;
    let grpc = client
        .plan_fleet(veer::grpc::convert::fleet_request_out(request()))
        .await
        .expect("a fleet answer")
        .into_inner();
    let grpc = veer::grpc::convert::fleet_response_in(grpc).expect("a well-formed answer");
    assert_eq!(grpc.seed, 11);
    for (a, b) in rest.uavs.iter().zip(&grpc.uavs) {
        assert_eq!(
            (&a.id, a.order, &a.plan.path),
            (&b.id, b.order, &b.plan.path)
        );
    }
    assert_eq!(rest.separations, grpc.separations);
    // A ground hold (DESIGN §5.7): "north" starts 2 m beside "east"'s line 5 m ahead of it,
    // with no detour; allowed to wait, it leaves 2 s later (veer-core's tests/fleet.rs works it out)
    // over both transports.
    let mut held = request();
    held.obstacles.clear();
    held.uavs[0].global_path[0].x = -5.0;
    held.uavs[1].global_path = vec![
        veer_core::model::PointMsg { x: 0.0, y: 2.0 },
        veer_core::model::PointMsg { x: 0.0, y: 200.0 },
    ];
    held.uavs[1].max_delay_s = Some(8.0);
    held.uavs[1].min_speed = Some(5.0);
    let resp = post_json(
        &server,
        "/v1/fleet/plan",
        serde_json::to_vec(&held).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let body: serde_json::Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/fleet/plan", "post", 200, &body);
    assert_eq!(body["uavs"][1]["delay_s"], 2.0, "{body}");
    assert!(body["uavs"][0].get("delay_s").is_none());
    let rest: FleetPlanResponse = serde_json::from_value(body).expect("a fleet answer");
    let grpc = client
        .plan_fleet(veer::grpc::convert::fleet_request_out(held))
        .await
        .expect("a fleet answer")
        .into_inner();
    let grpc = veer::grpc::convert::fleet_response_in(grpc).expect("a well-formed answer");
    assert!(grpc.deconflicted);
    for (a, b) in rest.uavs.iter().zip(&grpc.uavs) {
        assert_eq!(
            (a.delay_s, a.speed, &a.plan.path),
            (b.delay_s, b.speed, &b.plan.path)
        );
    }
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_fleet_is_refused_naming_its_fields_over_both_transports() {
    let server = TestServer::start(config()).await;
    let mut bad = request();
    bad.uavs[1].id = "east".into();
    bad.uavs[0].uav.speed = -1.0;
    bad.uavs[1].min_speed = Some(20.0);
    let resp = post_json(
        &server,
        "/v1/fleet/plan",
        serde_json::to_vec(&bad).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 422);
    let fields = problem_fields(resp).await;
    assert_eq!(
        fields,
        ["uavs[0].uav.speed", "uavs[1].id", "uavs[1].min_speed"]
    );
    let mut client = server.grpc().await;
    let status = client
        .plan_fleet(veer::grpc::convert::fleet_request_out(bad))
        .await
        .expect_err("refused");
    assert_eq!(status.code(), Code::InvalidArgument);
    let fields = violation_fields(&status);
    assert_eq!(
        fields,
        ["uavs[0].uav.speed", "uavs[1].id", "uavs[1].min_speed"]
    );
    server.shutdown().await;
}

/// The crossing of [`request`] about PX4's simulator home in degrees (a degree of latitude
/// is ~111 km; of longitude, ~75 km there), A at 60 m and B at 150 m so that altitude keeps
/// them apart, and a mast up to 80 m on A's line.
fn geo_request() -> GeoFleetPlanRequest {
    let (lat, lon) = (47.397_742, 8.545_594);
    let p = |east: f64, north: f64| {
        serde_json::json!({"latitude_deg": lat + north / 111_200.0,
                           "longitude_deg": lon + east / 75_300.0})
    };
    serde_json::from_value(serde_json::json!({
        "epoch": "2026-12-18T12:00:00Z",
        "uavs": [
            {"id": "east", "global_path": [p(0.0, 0.0), p(200.0, 0.0)],
             "uav": {"speed": 10, "safety_distance": 5, "altitude_m": 60}, "priority": 1},
            {"id": "north", "global_path": [p(100.0, -100.0), p(100.0, 100.0)],
             "uav": {"speed": 10, "safety_distance": 5, "altitude_m": 150},
             "outputs": ["geojson"]}
        ],
        "obstacles": [{"id": "mast", "altitude_m": {"min": 0, "max": 80},
            "polygon": [p(40.0, -10.0), p(60.0, -10.0), p(60.0, 10.0), p(40.0, 10.0)]}],
        "planner": {"seed": 11}
    }))
    .expect("a geographic fleet request")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_geographic_fleet_is_planned_alike_over_rest_and_grpc() {
    let server = TestServer::start(config()).await;
    let body = serde_json::to_vec(&geo_request()).expect("json");
    let resp = post_json(&server, "/v1/geo/fleet/plan", body).await;
    assert_eq!(resp.status(), 200);
    let body: serde_json::Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/geo/fleet/plan", "post", 200, &body);
    let rest: GeoFleetPlanResponse = serde_json::from_value(body).expect("a fleet answer");
    assert!(rest.deconflicted, "{:?}", rest.separations);
    assert!(rest.separations[0].clear_by_altitude.is_some());
    assert_eq!(rest.uavs[0].plan.local.status, StatusMsg::Replanned);
    assert_eq!(rest.uavs[1].plan.local.status, StatusMsg::Clear);
    assert!(rest.uavs[1].plan.geojson.is_some());
    assert_eq!(rest.epoch.as_deref(), Some("2026-12-18T12:00:00.000Z"));
    let mut client = server.grpc().await;
    let grpc = client
        .plan_geo_fleet(veer::grpc::geo::fleet_request_out(geo_request()))
        .await
        .expect("a fleet answer")
        .into_inner();
    let grpc = veer::grpc::geo::fleet_response_in(grpc).expect("a well-formed answer");
    assert_eq!(grpc.seed, 11);
    assert_eq!(grpc.origin, rest.origin);
    for (a, b) in rest.uavs.iter().zip(&grpc.uavs) {
        assert_eq!(
            (&a.id, a.order, &a.plan.path, &a.plan.obstacles),
            (&b.id, b.order, &b.plan.path, &b.plan.obstacles)
        );
    }
    assert_eq!(rest.separations, grpc.separations);
    // At one altitude, the two meet; "north" may wait or slow, and both transports say
    // alike what it was given.
    let mut level = geo_request();
    level.uavs[1].uav.altitude_m = Some(60.0);
    level.uavs[1].max_delay_s = Some(20.0);
    level.uavs[1].min_speed = Some(5.0);
    let resp = post_json(
        &server,
        "/v1/geo/fleet/plan",
        serde_json::to_vec(&level).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let body: serde_json::Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/geo/fleet/plan", "post", 200, &body);
    let rest: GeoFleetPlanResponse = serde_json::from_value(body).expect("a fleet answer");
    let grpc = client
        .plan_geo_fleet(veer::grpc::geo::fleet_request_out(level))
        .await
        .expect("a fleet answer")
        .into_inner();
    let grpc = veer::grpc::geo::fleet_response_in(grpc).expect("a well-formed answer");
    assert_eq!(rest.deconflicted, grpc.deconflicted);
    for (a, b) in rest.uavs.iter().zip(&grpc.uavs) {
        assert_eq!(
            (a.delay_s, a.speed, &a.plan.path),
            (b.delay_s, b.speed, &b.plan.path)
        );
    }
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_geographic_fleet_is_refused_naming_its_fields_over_both_transports() {
    let server = TestServer::start(config()).await;
    let mut bad = geo_request();
    bad.uavs[1].id = "east".into();
    bad.uavs[0].global_path[1].latitude_deg = 95.0;
    let want = ["uavs[0].global_path[1].latitude_deg", "uavs[1].id"];
    let resp = post_json(
        &server,
        "/v1/geo/fleet/plan",
        serde_json::to_vec(&bad).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 422);
    let fields = problem_fields(resp).await;
    assert_eq!(fields, want);
    let mut client = server.grpc().await;
    let status = client
        .plan_geo_fleet(veer::grpc::geo::fleet_request_out(bad))
        .await
        .expect_err("refused");
    assert_eq!(status.code(), Code::InvalidArgument);
    let fields = violation_fields(&status);
    assert_eq!(fields, want);
    server.shutdown().await;
}
