//! The executor under pressure, through both transports: overload, deadlines, client
//! disconnects, health while busy, and graceful shutdown.

use std::time::Duration;

use serde_json::Value;
use tonic::Code;
use tonic_health::pb::HealthCheckRequest;
use tonic_health::pb::health_check_response::ServingStatus;
use veer_core::model::{OnDeadlineMsg, PlanResponse, StatusMsg};

use crate::common::{
    TestServer, config, eventually, grpc_plan, http, metric, post_json, slow_plan, spawn_plan,
};
use crate::contracts::assert_matches_spec;

/// One worker and no queue: the second concurrent request is refused.
fn tiny_pool() -> veer::config::ServeConfig {
    let mut c = config();
    c.workers = Some(1);
    c.queue = Some(0);
    c
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn overload_is_refused_at_once_over_both_transports() {
    let server = TestServer::start(tiny_pool()).await;
    let busy = spawn_plan(&server.base, &slow_plan(1_500));
    eventually("the worker is busy", || server.executor().busy() == 1).await;

    let resp = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&slow_plan(10)).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 429);
    assert_eq!(resp.headers()["retry-after"], "1");
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/plan", "post", 429, &body);

    let mut client = server.grpc().await;
    let status = client.plan(grpc_plan(slow_plan(10))).await.unwrap_err();
    assert_eq!(status.code(), Code::ResourceExhausted);

    // Health stays fast while the only worker plans.
    let resp = http().get(server.url("/readyz")).send().await.unwrap();
    assert_eq!(resp.status(), 200);
    let mut health = server.health().await;
    let resp = health
        .check(HealthCheckRequest {
            service: veer::grpc::SERVICE_NAME.into(),
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(resp.status(), ServingStatus::Serving);

    // The accepted request completes normally.
    let resp = busy.await.unwrap();
    assert_eq!(resp.status(), 200);
    let plan: PlanResponse = resp.json().await.unwrap();
    assert_eq!(plan.status, StatusMsg::Replanned);
    assert_eq!(metric(&server, "veer_rejected_overloaded_total").await, 2.0);
    // And the next one is admitted.
    let resp = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&slow_plan(10)).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 200);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_passed_deadline_is_504_and_frees_the_worker() {
    let mut c = tiny_pool();
    c.request_timeout_ms = 200;
    let server = TestServer::start(c).await;
    let resp = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&slow_plan(5_000)).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 504);
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/plan", "post", 504, &body);
    eventually("the worker is free", || server.executor().admitted() == 0).await;

    // With best_effort the same request answers the best safe path found in time.
    let mut req = slow_plan(5_000);
    req.planner.as_mut().unwrap().on_deadline = Some(OnDeadlineMsg::BestEffort);
    let resp = post_json(&server, "/v1/plan", serde_json::to_vec(&req).unwrap()).await;
    assert_eq!(resp.status(), 200);
    let plan: PlanResponse = resp.json().await.unwrap();
    assert_eq!(plan.status, StatusMsg::Replanned);
    assert!(plan.min_clearance.unwrap() >= 0.05 - 1e-9);
    assert!(plan.elapsed_ms < 200.0, "{}", plan.elapsed_ms);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_disconnects_frees_its_worker() {
    let server = TestServer::start(tiny_pool()).await;
    let client = reqwest::Client::builder()
        .timeout(Duration::from_millis(200))
        .build()
        .unwrap();
    let err = client
        .post(server.url("/v1/plan"))
        .header("content-type", "application/json")
        .body(serde_json::to_vec(&slow_plan(10_000)).unwrap())
        .send()
        .await
        .unwrap_err();
    assert!(err.is_timeout());
    eventually("the worker is free", || server.executor().admitted() == 0).await;

    let mut grpc = server.grpc().await;
    let call = tokio::spawn(async move { grpc.plan(grpc_plan(slow_plan(10_000))).await });
    eventually("the gRPC plan runs", || server.executor().busy() == 1).await;
    call.abort();
    eventually("the worker is free again", || {
        server.executor().admitted() == 0
    })
    .await;
    let resp = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&slow_plan(10)).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 200);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_drains_in_flight_work_and_refuses_new_work() {
    let mut c = config();
    c.workers = Some(2);
    c.queue = Some(2);
    let mut server = TestServer::start(c).await;
    let mut in_flight = Vec::new();
    for _ in 0..3 {
        in_flight.push(spawn_plan(&server.base, &slow_plan(600)));
    }
    let mut grpc = server.grpc().await;
    let grpc_call = {
        let mut g = grpc.clone();
        tokio::spawn(async move { g.plan(grpc_plan(slow_plan(600))).await })
    };
    eventually("all four are admitted", || {
        server.executor().admitted() == 4
    })
    .await;

    server.begin_shutdown();
    eventually("the executor refuses work", || {
        server.executor().is_closed()
    })
    .await;
    let resp = http().get(server.url("/readyz")).send().await.unwrap();
    assert_eq!(resp.status(), 503);
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/readyz", "get", 503, &body);
    let mut health = server.health().await;
    let h = health
        .check(HealthCheckRequest {
            service: veer::grpc::SERVICE_NAME.into(),
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(h.status(), ServingStatus::NotServing);

    let resp = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&slow_plan(10)).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 503);
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/plan", "post", 503, &body);
    let status = grpc.plan(grpc_plan(slow_plan(10))).await.unwrap_err();
    assert_eq!(status.code(), Code::Unavailable);

    // Every admitted request is answered in full.
    for call in in_flight {
        let resp = call.await.unwrap();
        assert_eq!(resp.status(), 200);
        let plan: PlanResponse = resp.json().await.unwrap();
        assert_eq!(plan.status, StatusMsg::Replanned);
    }
    let plan = grpc_call.await.unwrap().unwrap().into_inner();
    assert_eq!(plan.status, veer::grpc::pb::Status::Replanned as i32);
    drop(grpc);
    drop(health);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn requests_past_the_in_flight_bound_wait_unread_while_health_answers() {
    let mut c = config();
    c.workers = Some(2);
    c.max_in_flight = 1;
    let server = TestServer::start(c).await;
    let first = spawn_plan(&server.base, &slow_plan(600));
    eventually("the first plan runs", || server.executor().busy() == 1).await;
    let second = spawn_plan(&server.base, &slow_plan(10));
    let mut grpc = server.grpc().await;
    let third = tokio::spawn(async move { grpc.plan(grpc_plan(slow_plan(10))).await.map(|_| ()) });
    // A worker is free, yet the others are not admitted: they wait for the one permit,
    // over both transports. Health is not held back.
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert_eq!(server.executor().admitted(), 1);
    let resp = http().get(server.url("/readyz")).send().await.unwrap();
    assert_eq!(resp.status(), 200);
    assert_eq!(first.await.unwrap().status(), 200);
    assert_eq!(second.await.unwrap().status(), 200);
    third.await.unwrap().unwrap();
    server.shutdown().await;
}
