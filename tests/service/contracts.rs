//! The contracts stay true: `openapi.yaml` lists exactly the routes served, real responses
//! validate against its schemas, the proto mirrors the JSON field for field, conversions
//! round-trip, and both transports give the CLI's answer.

use std::collections::BTreeSet;

use prost::Message;
use serde_json::{Value, json};
use veer::grpc::{convert, geo, pb};
use veer_core::geo::model::{
    GeoPlanRequest, GeoPlanResponse, GeoPredictRequest, GeoPredictResponse, OutputMsg,
};
use veer_core::model::{PlanResponse, PredictRequest};

use crate::common::{TestServer, config, grpc_plan, http, post_json, scenario};
use crate::support;

/// The OpenAPI document as JSON.
pub fn openapi() -> Value {
    serde_yaml_ng::from_str(veer::rest::OPENAPI_YAML).expect("openapi.yaml parses")
}

/// The schema of one response of the spec, resolved to a validator.
pub fn response_validator(path: &str, method: &str, status: u16) -> jsonschema::Validator {
    let doc = openapi();
    let mut resp = &doc["paths"][path][method]["responses"][status.to_string()];
    assert!(
        !resp.is_null(),
        "openapi.yaml has no {status} for {method} {path}"
    );
    if let Some(r) = resp["$ref"].as_str() {
        let name = r.trim_start_matches("#/components/responses/");
        resp = &doc["components"]["responses"][name];
    }
    let content = resp["content"].as_object().expect("response content");
    // The JSON answer where there is one (`/v1/geo/plan` also answers GeoJSON).
    let body = content
        .get("application/json")
        .or_else(|| content.values().next())
        .expect("a media type");
    // The schema's refs point into `#/components/...`: validate inside the whole document.
    let schema = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "components": doc["components"],
        "allOf": [body["schema"]],
    });
    jsonschema::draft202012::new(&schema).expect("schema compiles")
}

/// Asserts that `body` is what the spec says `method path` answers with `status`.
pub fn assert_matches_spec(path: &str, method: &str, status: u16, body: &Value) {
    let v = response_validator(path, method, status);
    let errors: Vec<String> = v.iter_errors(body).map(|e| e.to_string()).collect();
    assert!(
        errors.is_empty(),
        "{method} {path} {status} does not match openapi.yaml: {errors:?}\n{body}"
    );
}

#[test]
fn openapi_lists_exactly_the_routes_served() {
    let doc = openapi();
    let mut in_spec = BTreeSet::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for method in item.as_object().unwrap().keys() {
            in_spec.insert((method.to_uppercase(), path.clone()));
        }
    }
    let served: BTreeSet<(String, String)> = veer::rest::ROUTES
        .iter()
        .map(|(m, p)| ((*m).to_string(), (*p).to_string()))
        .collect();
    assert_eq!(in_spec, served);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_listed_route_is_served_and_nothing_else() {
    let server = TestServer::start(config()).await;
    let client = http();
    for (method, path) in veer::rest::ROUTES {
        let req = match *method {
            "GET" => client.get(server.url(path)),
            "POST" => client
                .post(server.url(path))
                .header("content-type", "application/json")
                .body("{}"),
            other => panic!("unexpected method {other}"),
        };
        let status = req.send().await.unwrap().status().as_u16();
        assert!(
            status != 404 && status != 405,
            "{method} {path} is listed but answered {status}"
        );
    }
    let resp = client.get(server.url("/v1/plans")).send().await.unwrap();
    assert_eq!(resp.status(), 404);
    let resp = client.get(server.url("/v1/plan")).send().await.unwrap();
    assert_eq!(resp.status(), 405);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn real_responses_validate_against_the_spec() {
    let server = TestServer::start(config()).await;
    for name in support::SCENARIOS {
        let req = scenario(name);
        let resp = post_json(&server, "/v1/plan", serde_json::to_vec(&req).unwrap()).await;
        assert_eq!(resp.status(), 200);
        let body: Value = resp.json().await.unwrap();
        assert_matches_spec("/v1/plan", "post", 200, &body);
    }
    // An infeasible answer (goal inside the obstacle) has nulls and a reason.
    let mut req = scenario("paper-5.1-small-static.json");
    req.global_path.last_mut().unwrap().x = 12.2;
    req.global_path.last_mut().unwrap().y = -1.3;
    let body: Value = post_json(&server, "/v1/plan", serde_json::to_vec(&req).unwrap())
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(body["status"], "infeasible", "{body}");
    assert_matches_spec("/v1/plan", "post", 200, &body);

    let predict = predict_request();
    let resp = post_json(
        &server,
        "/v1/predict",
        serde_json::to_vec(&predict).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/predict", "post", 200, &body);

    let geo = geo_scenario();
    let resp = post_json(&server, "/v1/geo/plan", serde_json::to_vec(&geo).unwrap()).await;
    assert_eq!(resp.status(), 200);
    let body: Value = resp.json().await.unwrap();
    assert_eq!(body["local"]["status"], "replanned", "{body}");
    assert_matches_spec("/v1/geo/plan", "post", 200, &body);
    let resp = post_json(
        &server,
        "/v1/geo/predict",
        serde_json::to_vec(&geo_predict_request()).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 200);
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/geo/predict", "post", 200, &body);

    for (path, status) in [("/healthz", 200), ("/readyz", 200)] {
        let body: Value = http()
            .get(server.url(path))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_matches_spec(path, "get", status, &body);
    }
    let resp = http()
        .get(server.url("/openapi.yaml"))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.text().await.unwrap(), veer::rest::OPENAPI_YAML);
    server.shutdown().await;
}

/// The geographic scenario of `scenarios/`.
fn geo_scenario() -> GeoPlanRequest {
    let path = format!(
        "{}/scenarios/geo-mast-and-survey-drone.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    serde_json::from_value(doc["request"].clone()).unwrap()
}

/// The geographic scenario's obstacles, predicted at a few times.
fn geo_predict_request() -> GeoPredictRequest {
    let geo = geo_scenario();
    GeoPredictRequest {
        origin: geo.origin,
        epoch: geo.epoch,
        obstacles: geo.obstacles,
        tracking: None,
        times: vec![0.0, 5.0, 30.0],
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_geographic_routes_answer_alike_over_rest_and_grpc() {
    let server = TestServer::start(config()).await;
    let mut grpc = server.grpc().await;
    let mut req = geo_scenario();
    req.outputs = vec![OutputMsg::QgcPlan, OutputMsg::Geojson];
    let mut rest: GeoPlanResponse =
        post_json(&server, "/v1/geo/plan", serde_json::to_vec(&req).unwrap())
            .await
            .json()
            .await
            .unwrap();
    let wire = grpc
        .plan_geo(geo::plan_request_out(req))
        .await
        .unwrap()
        .into_inner();
    let mut over_grpc = geo::plan_response_in(wire).unwrap();
    rest.local.elapsed_ms = 0.0;
    over_grpc.local.elapsed_ms = 0.0;
    assert_eq!(rest, over_grpc);
    assert_eq!(rest.path.len(), rest.local.path.len());
    assert!(rest.path.iter().all(|p| p.time.is_some()));
    assert!(rest.qgc_plan.is_some() && rest.geojson.is_some());

    let req = geo_predict_request();
    let rest: GeoPredictResponse = post_json(
        &server,
        "/v1/geo/predict",
        serde_json::to_vec(&req).unwrap(),
    )
    .await
    .json()
    .await
    .unwrap();
    let wire = grpc
        .predict_geo(geo::predict_request_out(req))
        .await
        .unwrap()
        .into_inner();
    assert_eq!(rest, geo::predict_response_in(wire).unwrap());
    // A field the JSON names is named over gRPC too.
    let mut bad = geo_scenario();
    bad.global_path[1].latitude_deg = 91.0;
    let status = grpc.plan_geo(geo::plan_request_out(bad)).await.unwrap_err();
    assert_eq!(status.code(), tonic::Code::InvalidArgument);
    assert!(
        status.message().contains("global_path[1].latitude_deg"),
        "{}",
        status.message()
    );
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_format_query_answers_with_just_that_document() {
    let server = TestServer::start(config()).await;
    let mut req = geo_scenario();
    req.outputs = vec![OutputMsg::QgcPlan, OutputMsg::Geojson];
    let body = serde_json::to_vec(&req).unwrap();
    let full: GeoPlanResponse = post_json(&server, "/v1/geo/plan", body.clone())
        .await
        .json()
        .await
        .unwrap();
    // Without `outputs` in the body: the query asks for the document.
    let bare = serde_json::to_vec(&geo_scenario()).unwrap();
    let resp = post_json(&server, "/v1/geo/plan?format=qgc_plan", bare.clone()).await;
    assert_eq!(resp.status(), 200);
    assert_eq!(resp.headers()["content-type"], "application/json");
    let plan: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/geo/plan", "post", 200, &plan);
    assert_eq!(Some(plan), full.qgc_plan);
    let resp = post_json(&server, "/v1/geo/plan?format=geojson", bare).await;
    assert_eq!(resp.status(), 200);
    assert_eq!(resp.headers()["content-type"], "application/geo+json");
    let fc: Value = resp.json().await.unwrap();
    assert_eq!(fc, serde_json::to_value(full.geojson.unwrap()).unwrap());
    // An unknown format is named; an infeasible answer has no document to give.
    let resp = post_json(&server, "/v1/geo/plan?format=kml", body).await;
    assert_eq!(resp.status(), 422);
    let problem: Value = resp.json().await.unwrap();
    assert_eq!(problem["errors"][0]["field"], "format");
    let mut blocked = geo_scenario();
    let end = *blocked.global_path.last().unwrap();
    let corner = |dlat: f64, dlon: f64| veer_core::geo::model::GeoPositionMsg {
        latitude_deg: end.latitude_deg + dlat,
        longitude_deg: end.longitude_deg + dlon,
        altitude_m: None,
    };
    blocked.obstacles[0].polygon = vec![
        corner(-0.001, -0.001),
        corner(-0.001, 0.001),
        corner(0.001, 0.001),
        corner(0.001, -0.001),
    ];
    let blocked = serde_json::to_vec(&blocked).unwrap();
    let resp = post_json(&server, "/v1/geo/plan", blocked.clone()).await;
    let answer: GeoPlanResponse = resp.json().await.unwrap();
    assert_eq!(answer.local.status, veer_core::model::StatusMsg::Infeasible);
    let resp = post_json(&server, "/v1/geo/plan?format=qgc_plan", blocked).await;
    assert_eq!(resp.status(), 409);
    let problem: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/geo/plan", "post", 409, &problem);
    server.shutdown().await;
}

/// Every scenario obstacle with a track, predicted at a few times.
fn predict_request() -> PredictRequest {
    let mut obstacles = Vec::new();
    for name in support::SCENARIOS {
        obstacles.extend(scenario(name).obstacles);
    }
    // A track whose fixes report their velocity, and an intent with a σ per point.
    obstacles.extend(
        serde_json::from_value::<Vec<veer_core::model::ObstacleMsg>>(serde_json::json!([
            {"id": "adsb", "polygon": [{"x": -5, "y": -5}, {"x": 5, "y": -5}, {"x": 0, "y": 5}],
             "track": [{"t": -2, "x": 0, "y": 0, "sigma": 10,
                        "velocity": {"x": 15, "y": 0, "sigma": 1.2}},
                       {"t": -1, "x": 15, "y": 2, "sigma": 10,
                        "velocity": {"x": 14.5, "y": 0.3, "sigma": 1.2}},
                       {"t": 0, "x": 31, "y": -1, "sigma": 10,
                        "velocity": {"x": 15.2, "y": -0.2, "sigma": 1.2}}]},
            {"id": "tracker", "polygon": [{"x": -5, "y": -5}, {"x": 5, "y": -5}, {"x": 0, "y": 5}],
             "intent": [{"x": 0, "y": 50, "t": 0, "sigma_m": 2},
                        {"x": 50, "y": 50, "t": 5, "sigma_m": 4}]}
        ]))
        .expect("obstacles"),
    );
    PredictRequest {
        obstacles,
        tracking: None,
        times: vec![0.0, 1.0, 5.0],
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn scenarios_give_identical_answers_over_rest_grpc_and_the_cli() {
    let server = TestServer::start(config()).await;
    let mut grpc = server.grpc().await;
    for name in support::SCENARIOS {
        let req = scenario(name);
        let mut rest: PlanResponse =
            post_json(&server, "/v1/plan", serde_json::to_vec(&req).unwrap())
                .await
                .json()
                .await
                .unwrap();
        let wire = grpc
            .plan(grpc_plan(req.clone()))
            .await
            .unwrap()
            .into_inner();
        let mut over_grpc = convert::plan_response_in(wire).unwrap();
        let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        let out = crate::support::veer_command()
            .args(["plan", &path])
            .output()
            .unwrap();
        assert!(out.status.success());
        let mut cli: PlanResponse = serde_json::from_slice(&out.stdout).unwrap();
        // Only the measured time may differ.
        for r in [&mut rest, &mut over_grpc, &mut cli] {
            r.elapsed_ms = 0.0;
        }
        assert!(!rest.windows.is_empty(), "{name}: no detour planned");
        assert!(!rest.windows[0].convergence.is_empty());
        assert_eq!(rest, over_grpc, "{name}: REST and gRPC differ");
        assert_eq!(rest, cli, "{name}: REST and `veer plan` differ");
    }
    server.shutdown().await;
}

#[test]
fn json_and_protobuf_conversions_round_trip() {
    for name in support::SCENARIOS {
        let req = scenario(name);
        let wire = convert::plan_request_out(req.clone());
        let bytes = wire.encode_to_vec();
        let decoded = pb::PlanRequest::decode(bytes.as_slice()).unwrap();
        assert_eq!(convert::plan_request_in(decoded).unwrap(), req, "{name}");

        let resp = veer_core::engine::plan(
            &req,
            &veer_core::validate::Limits::default(),
            veer_core::engine::Control::none(),
        )
        .unwrap();
        let bytes = convert::plan_response_out(resp.clone()).encode_to_vec();
        let decoded = pb::PlanResponse::decode(bytes.as_slice()).unwrap();
        assert_eq!(convert::plan_response_in(decoded).unwrap(), resp, "{name}");
    }
    let req = predict_request();
    let wire = convert::predict_request_out(req.clone());
    assert_eq!(convert::predict_request_in(wire).unwrap(), req);
    let resp = veer_core::engine::predict(
        &req,
        &veer_core::validate::Limits::default(),
        veer_core::engine::Control::none(),
    )
    .unwrap();
    let wire = convert::predict_response_out(resp.clone());
    assert_eq!(convert::predict_response_in(wire).unwrap(), resp);
}

/// The proto message that mirrors each JSON schema of openapi.yaml.
const MIRRORS: &[(&str, &str)] = &[
    ("Point", "Point"),
    ("Observation", "Observation"),
    ("Velocity", "Velocity"),
    ("Obstacle", "Obstacle"),
    ("IntentPoint", "IntentPoint"),
    ("Uav", "Uav"),
    ("Tracking", "Tracking"),
    ("Planner", "PlannerOptions"),
    ("PlanRequest", "PlanRequest"),
    ("PathPoint", "PathPoint"),
    ("PredictedPoint", "PredictedPoint"),
    ("MeasurementNoise", "MeasurementNoise"),
    ("ObstacleResult", "ObstacleResult"),
    ("ConvergencePoint", "ConvergencePoint"),
    ("Window", "WindowResult"),
    ("PathPointXY", "Point"),
    ("PlanResponse", "PlanResponse"),
    ("Escape", "Escape"),
    ("Safety", "Safety"),
    ("PreviousPlan", "PreviousPlan"),
    ("FleetUav", "FleetUav"),
    ("FleetPlanRequest", "FleetPlanRequest"),
    ("FleetUavResult", "FleetUavResult"),
    ("Separation", "Separation"),
    ("FleetPlanResponse", "FleetPlanResponse"),
    ("Continuity", "Continuity"),
    ("GeoPreviousPlan", "GeoPreviousPlan"),
    ("PredictRequest", "PredictRequest"),
    ("Estimate", "Estimate"),
    ("ObstaclePrediction", "ObstaclePrediction"),
    ("PredictResponse", "PredictResponse"),
    ("GeoPosition", "GeoPosition"),
    ("AltitudeBand", "AltitudeBand"),
    ("GeoUav", "GeoUav"),
    ("GeoObstacleResult", "GeoObstacleResult"),
    ("GeoFix", "GeoFix"),
    ("Footprint", "Footprint"),
    ("GeoObstacle", "GeoObstacle"),
    ("GeoIntentPoint", "GeoIntentPoint"),
    ("GeoWind", "GeoWind"),
    ("GeoPlanRequest", "GeoPlanRequest"),
    ("GeoPathPoint", "GeoPathPoint"),
    ("GeoPlanResponse", "GeoPlanResponse"),
    ("GeoPredictRequest", "GeoPredictRequest"),
    ("GeoPredictedPoint", "GeoPredictedPoint"),
    ("GeoObstaclePrediction", "GeoObstaclePrediction"),
    ("GeoPredictResponse", "GeoPredictResponse"),
    ("GeoFleetUav", "GeoFleetUav"),
    ("GeoFleetPlanRequest", "GeoFleetPlanRequest"),
    ("GeoFleetUavResult", "GeoFleetUavResult"),
    ("GeoFleetPlanResponse", "GeoFleetPlanResponse"),
    ("TimeWindow", "TimeWindow"),
    ("LatLngPoint", "LatLngPoint"),
    ("Altitude", "Altitude"),
    ("Radius", "Radius"),
    ("Time", "Time"),
    ("Circle", "Circle"),
    ("Polygon", "Polygon"),
    ("Volume3D", "Volume3D"),
    ("Volume4D", "Volume4D"),
    ("OperationalIntentReference", "OperationalIntentReference"),
    ("OperationalIntentDetails", "OperationalIntentDetails"),
    ("OperationalIntent", "OperationalIntent"),
];

#[test]
fn proto_messages_mirror_the_json_schemas_field_for_field() {
    let set = prost_types::FileDescriptorSet::decode(pb::FILE_DESCRIPTOR_SET).unwrap();
    let file = set
        .file
        .iter()
        .find(|f| f.package() == "veer.v1")
        .expect("veer.v1 in the descriptor set");
    let doc = openapi();
    let schemas = doc["components"]["schemas"].as_object().unwrap();
    for (schema, message) in MIRRORS {
        let json_fields: BTreeSet<String> = schemas[*schema]["properties"]
            .as_object()
            .unwrap_or_else(|| panic!("schema {schema}"))
            .keys()
            .cloned()
            .collect();
        let proto_fields: BTreeSet<String> = file
            .message_type
            .iter()
            .find(|m| m.name() == *message)
            .unwrap_or_else(|| panic!("message {message}"))
            .field
            .iter()
            .map(|f| f.name().to_string())
            .collect();
        assert_eq!(json_fields, proto_fields, "{schema} vs {message}");
    }
    // Every request/response schema with properties has a mirror.
    let mirrored: BTreeSet<&str> = MIRRORS.iter().map(|(s, _)| *s).collect();
    for (name, schema) in schemas {
        if schema.get("properties").is_some()
            // GeoJSON travels over gRPC as its own JSON text (`obstacles_geojson`).
            && ![
                "Problem",
                "FieldError",
                "Health",
                "GeoJsonFeatureCollection",
                "GeoJsonAnswer",
                "QgcPlan",
            ]
            .contains(&name.as_str())
        {
            assert!(
                mirrored.contains(name.as_str()),
                "schema {name} has no proto mirror"
            );
        }
    }
}
