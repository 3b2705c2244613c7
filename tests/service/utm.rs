//! Operational intents and F3548 volumes over both transports: the bundled UTM scenario
//! answers alike over REST and gRPC and matches the OpenAPI document, its volumes come alone
//! with `?format=f3548_volumes`, a geographic fleet keeps clear of the intents by each UAV's
//! priority, and a bad volume is named alike by both.

use serde_json::{Value, json};
use veer::grpc::geo;
use veer_core::geo::model::{
    GeoFleetPlanRequest, GeoFleetPlanResponse, GeoPlanRequest, GeoPlanResponse,
};
use veer_core::model::StatusMsg;

use crate::common::{TestServer, config, post_json};
use crate::contracts::assert_matches_spec;
use crate::fleet::{problem_fields, violation_fields};

/// The bundled scenario's request, as JSON.
fn scenario() -> Value {
    let path = format!(
        "{}/scenarios/geo-utm-intents.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("the scenario")).expect("JSON");
    doc["request"].clone()
}

fn typed<T: serde::de::DeserializeOwned>(v: &Value) -> T {
    serde_json::from_value(v.clone()).expect("a request")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_intents_scenario_answers_alike_over_rest_and_grpc_and_matches_the_spec() {
    let server = TestServer::start(config()).await;
    let req = scenario();
    let resp = post_json(
        &server,
        "/v1/geo/plan",
        serde_json::to_vec(&req).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let body: Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/geo/plan", "post", 200, &body);
    let mut rest: GeoPlanResponse = serde_json::from_value(body).expect("an answer");
    assert_eq!(rest.local.status, StatusMsg::Replanned);
    let threats: Vec<bool> = rest.obstacles.iter().map(|o| o.threat).collect();
    assert_eq!(threats, [true, false, false, false]);
    assert!(
        rest.f3548_volumes.len() >= 2,
        "{}",
        rest.f3548_volumes.len()
    );
    let mut grpc = server.grpc().await;
    let wire = grpc
        .plan_geo(geo::plan_request_out(typed::<GeoPlanRequest>(&req)))
        .await
        .expect("an answer")
        .into_inner();
    let mut over_grpc = geo::plan_response_in(wire).expect("a readable answer");
    rest.local.elapsed_ms = 0.0;
    over_grpc.local.elapsed_ms = 0.0;
    assert_eq!(rest, over_grpc);
    // Just the volumes, as a JSON array of Volume4D.
    let resp = post_json(
        &server,
        "/v1/geo/plan?format=f3548_volumes",
        serde_json::to_vec(&req).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let alone: Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/geo/plan", "post", 200, &alone);
    assert_eq!(
        alone,
        serde_json::to_value(&rest.f3548_volumes).expect("json")
    );
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fleet_keeps_clear_of_the_intents_of_each_uavs_priority_and_higher() {
    let server = TestServer::start(config()).await;
    let single = scenario();
    // Two UAVs on the scenario's mission, 400 m apart north-south: "high" outranks the
    // crossing intent (priority 0) and flies through, "low" gives way to it.
    let path = single["global_path"].clone();
    let mut north = path.clone();
    for p in north.as_array_mut().expect("a path") {
        p["latitude_deg"] = json!(p["latitude_deg"].as_f64().expect("a latitude") + 0.0036);
    }
    let crossing = single["operational_intents"][0].clone();
    let req = json!({
        "epoch": single["epoch"],
        "uavs": [
            {"id": "high", "global_path": north, "uav": {"speed": 10.0, "safety_distance": 10.0},
             "priority": 1, "outputs": ["f3548_volumes"]},
            {"id": "low", "global_path": path, "uav": {"speed": 10.0, "safety_distance": 10.0},
             "outputs": ["f3548_volumes"]},
        ],
        "operational_intents": [crossing.clone(), {
            // The same volume 400 m north, for "high" to meet.
            "details": {"volumes": [{
                "volume": {
                    "outline_polygon": {"vertices": crossing["details"]["volumes"][0]["volume"]["outline_polygon"]["vertices"]
                        .as_array().expect("vertices").iter()
                        .map(|v| json!({"lat": v["lat"].as_f64().expect("lat") + 0.0036, "lng": v["lng"]}))
                        .collect::<Vec<_>>()},
                    "altitude_lower": {"value": 50.0, "reference": "W84", "units": "M"},
                    "altitude_upper": {"value": 150.0, "reference": "W84", "units": "M"},
                },
                "time_start": {"value": "2026-05-04T12:00:20Z", "format": "RFC3339"},
                "time_end": {"value": "2026-05-04T12:00:45Z", "format": "RFC3339"},
            }], "priority": 0},
        }],
        "planner": {"seed": 7},
    });
    // The UAVs need an altitude for their volumes: the scenario's waypoints carry 100 m.
    let resp = post_json(
        &server,
        "/v1/geo/fleet/plan",
        serde_json::to_vec(&req).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let body: Value = resp.json().await.expect("JSON");
    assert_matches_spec("/v1/geo/fleet/plan", "post", 200, &body);
    let mut rest: GeoFleetPlanResponse = serde_json::from_value(body).expect("a fleet answer");
    let high = &rest.uavs[0].plan;
    let low = &rest.uavs[1].plan;
    assert_eq!(high.local.status, StatusMsg::Clear, "{:?}", high.obstacles);
    assert!(high.obstacles.iter().all(|o| !o.threat));
    assert!(
        high.obstacles
            .iter()
            .any(|o| o.reason.contains("below this flight's 1"))
    );
    assert_eq!(
        low.local.status,
        StatusMsg::Replanned,
        "{:?}",
        low.obstacles
    );
    assert!(!high.f3548_volumes.is_empty() && !low.f3548_volumes.is_empty());
    let mut grpc = server.grpc().await;
    let wire = grpc
        .plan_geo_fleet(geo::fleet_request_out(typed::<GeoFleetPlanRequest>(&req)))
        .await
        .expect("an answer")
        .into_inner();
    let mut over_grpc = geo::fleet_response_in(wire).expect("a readable answer");
    rest.elapsed_ms = 0.0;
    over_grpc.elapsed_ms = 0.0;
    for u in rest.uavs.iter_mut().chain(over_grpc.uavs.iter_mut()) {
        u.plan.local.elapsed_ms = 0.0;
    }
    assert_eq!(rest, over_grpc);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_volume_is_named_alike_over_rest_and_grpc() {
    let server = TestServer::start(config()).await;
    let mut req = scenario();
    req["operational_intents"][1]["details"]["volumes"][0]["time_end"]["value"] =
        json!("2026-05-04T11:00:00Z");
    req["operational_intents"][2]["details"]["volumes"][0]["volume"]["altitude_lower"]["units"] =
        json!("FT");
    let resp = post_json(
        &server,
        "/v1/geo/plan",
        serde_json::to_vec(&req).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 422);
    let expected = [
        "operational_intents[1].details.volumes[0].time_end",
        "operational_intents[2].details.volumes[0].volume.altitude_lower.units",
    ];
    let mut fields = problem_fields(resp).await;
    fields.sort();
    assert_eq!(fields, expected);
    let mut grpc = server.grpc().await;
    let status = grpc
        .plan_geo(geo::plan_request_out(typed::<GeoPlanRequest>(&req)))
        .await
        .expect_err("refused");
    assert_eq!(status.code(), tonic::Code::InvalidArgument);
    let mut fields = violation_fields(&status);
    fields.sort();
    assert_eq!(fields, expected);
    server.shutdown().await;
}
