//! gRPC error paths, health and reflection.

use std::time::Duration;

use tonic::Code;
use tonic_health::pb::HealthCheckRequest;
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::health_client::HealthClient;
use tonic_reflection::pb::v1::ServerReflectionRequest;
use tonic_reflection::pb::v1::server_reflection_client::ServerReflectionClient;
use tonic_reflection::pb::v1::server_reflection_request::MessageRequest;
use tonic_reflection::pb::v1::server_reflection_response::MessageResponse;
use tonic_types::StatusExt;
use veer::grpc::pb;

use crate::common::{TestServer, config, grpc_plan, scenario};

fn violations(status: &tonic::Status) -> Vec<String> {
    status
        .get_details_bad_request()
        .expect("BadRequest details")
        .field_violations
        .into_iter()
        .map(|v| v.field)
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_requests_are_invalid_argument_with_field_violations() {
    let server = TestServer::start(config()).await;
    let mut client = server.grpc().await;

    let mut req = grpc_plan(scenario("paper-5.1-small-static.json"));
    req.uav.as_mut().unwrap().speed = f64::NAN;
    req.global_path[0].x = f64::INFINITY;
    let status = client.plan(req).await.unwrap_err();
    assert_eq!(status.code(), Code::InvalidArgument);
    assert_eq!(violations(&status), ["global_path[0].x", "uav.speed"]);

    let mut req = grpc_plan(scenario("paper-5.1-small-static.json"));
    req.uav = None;
    req.obstacles[0].motion = 99;
    let status = client.plan(req).await.unwrap_err();
    assert_eq!(status.code(), Code::InvalidArgument);
    assert_eq!(violations(&status), ["obstacles[0].motion", "uav"]);

    let status = client
        .predict(pb::PredictRequest {
            obstacles: Vec::new(),
            tracking: None,
            times: vec![f64::NAN],
        })
        .await
        .unwrap_err();
    assert_eq!(status.code(), Code::InvalidArgument);
    assert_eq!(violations(&status), ["times[0]"]);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_oversize_message_is_refused() {
    let mut c = config();
    c.max_body_bytes = 4096;
    let server = TestServer::start(c).await;
    let mut client = server.grpc().await;
    let mut req = grpc_plan(scenario("paper-5.1-small-static.json"));
    req.global_path = vec![pb::Point { x: 1.0, y: 1.0 }; 1000];
    let status = client.plan(req).await.unwrap_err();
    assert_eq!(status.code(), Code::OutOfRange, "{status:?}");
    // The connection is still good.
    let ok = client
        .plan(grpc_plan(scenario("paper-5.1-small-static.json")))
        .await;
    assert!(ok.is_ok());
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn grpc_timeout_is_deadline_exceeded_not_cancelled() {
    let server = TestServer::start(config()).await;
    let mut client = server.grpc().await;
    let mut req = tonic::Request::new(grpc_plan(crate::common::slow_plan(5_000)));
    req.set_timeout(Duration::from_millis(400));
    let status = client.plan(req).await.unwrap_err();
    assert_eq!(status.code(), Code::DeadlineExceeded, "{status:?}");
    // The worker was freed: the plan stopped at its next generation.
    crate::common::eventually("the worker is free", || server.executor().admitted() == 0).await;
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_and_reflection_answer() {
    let server = TestServer::start(config()).await;
    let channel = tonic::transport::Endpoint::from_shared(server.grpc_url.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    let mut health = HealthClient::new(channel.clone());
    for service in ["", veer::grpc::SERVICE_NAME] {
        let resp = health
            .check(HealthCheckRequest {
                service: service.into(),
            })
            .await
            .unwrap()
            .into_inner();
        assert_eq!(resp.status(), ServingStatus::Serving, "service {service:?}");
    }

    let mut reflection = ServerReflectionClient::new(channel);
    let request = ServerReflectionRequest {
        host: String::new(),
        message_request: Some(MessageRequest::ListServices(String::new())),
    };
    let mut stream = reflection
        .server_reflection_info(tokio_stream_once(request))
        .await
        .unwrap()
        .into_inner();
    let resp = stream.message().await.unwrap().expect("one answer");
    let Some(MessageResponse::ListServicesResponse(list)) = resp.message_response else {
        panic!("not a service list: {resp:?}");
    };
    let names: Vec<String> = list.service.into_iter().map(|s| s.name).collect();
    assert!(
        names.contains(&veer::grpc::SERVICE_NAME.to_string()),
        "{names:?}"
    );
    assert!(
        names.contains(&"grpc.health.v1.Health".to_string()),
        "{names:?}"
    );

    // The proto itself can be fetched, as grpcurl does without the proto file.
    let request = ServerReflectionRequest {
        host: String::new(),
        message_request: Some(MessageRequest::FileContainingSymbol(
            "veer.v1.Planner".into(),
        )),
    };
    let mut stream = reflection
        .server_reflection_info(tokio_stream_once(request))
        .await
        .unwrap()
        .into_inner();
    let resp = stream.message().await.unwrap().expect("one answer");
    assert!(matches!(
        resp.message_response,
        Some(MessageResponse::FileDescriptorResponse(ref f)) if !f.file_descriptor_proto.is_empty()
    ));
    server.shutdown().await;
}

/// A request stream of one message.
fn tokio_stream_once(
    request: ServerReflectionRequest,
) -> impl tonic::codegen::tokio_stream::Stream<Item = ServerReflectionRequest> {
    tonic::codegen::tokio_stream::iter([request])
}
