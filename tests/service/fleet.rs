//! The fleet endpoint over both transports: the same answer from REST and gRPC for the same
//! seed, and a bad fleet refused naming its fields.

use tonic::Code;
use tonic_types::StatusExt;
use veer::model::{FleetPlanRequest, FleetPlanResponse, StatusMsg};

use crate::common::{TestServer, config, post_json};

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

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fleet_is_planned_alike_over_rest_and_grpc() {
    let server = TestServer::start(config()).await;
    let body = serde_json::to_vec(&request()).expect("json");
    let resp = post_json(&server, "/v1/fleet/plan", body).await;
    assert_eq!(resp.status(), 200);
    let rest: FleetPlanResponse = resp.json().await.expect("a fleet answer");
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
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_fleet_is_refused_naming_its_fields_over_both_transports() {
    let server = TestServer::start(config()).await;
    let mut bad = request();
    bad.uavs[1].id = "east".into();
    bad.uavs[0].uav.speed = -1.0;
    let resp = post_json(
        &server,
        "/v1/fleet/plan",
        serde_json::to_vec(&bad).expect("json"),
    )
    .await;
    assert_eq!(resp.status(), 422);
    let problem: serde_json::Value = resp.json().await.expect("a problem");
    let fields: Vec<&str> = problem["errors"]
        .as_array()
        .expect("errors")
        .iter()
        .filter_map(|e| e["field"].as_str())
        .collect();
    assert_eq!(fields, ["uavs[0].uav.speed", "uavs[1].id"]);
    let mut client = server.grpc().await;
    let status = client
        .plan_fleet(veer::grpc::convert::fleet_request_out(bad))
        .await
        .expect_err("refused");
    assert_eq!(status.code(), Code::InvalidArgument);
    let fields: Vec<String> = status
        .get_details_bad_request()
        .expect("BadRequest details")
        .field_violations
        .into_iter()
        .map(|v| v.field)
        .collect();
    assert_eq!(fields, ["uavs[0].uav.speed", "uavs[1].id"]);
    server.shutdown().await;
}
