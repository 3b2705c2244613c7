//! REST error paths and headers: every answer is problem+json with the status of DESIGN §6.1
//! and matches openapi.yaml.

use serde_json::Value;

use crate::common::{TestServer, config, http, metric, post_json, scenario};
use crate::contracts::assert_matches_spec;

/// Posts `body` and returns the status and the problem document, checked against the spec.
async fn problem(server: &TestServer, body: impl Into<reqwest::Body>) -> (u16, Value) {
    let resp = post_json(server, "/v1/plan", body).await;
    let status = resp.status().as_u16();
    assert_eq!(
        resp.headers()["content-type"],
        "application/problem+json",
        "status {status}"
    );
    let body: Value = resp.json().await.unwrap();
    assert_eq!(body["status"], status);
    assert_matches_spec("/v1/plan", "post", status, &body);
    (status, body)
}

fn fields(problem: &Value) -> Vec<String> {
    problem["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["field"].as_str().unwrap().to_string())
        .collect()
}

fn scenario_json() -> Value {
    serde_json::to_value(scenario("paper-5.1-small-static.json")).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn client_errors_are_problems_naming_the_field() {
    let server = TestServer::start(config()).await;

    let (status, _) = problem(&server, "{\"global_path\": [").await;
    assert_eq!(status, 400, "truncated JSON");
    let (status, _) = problem(&server, format!("{} trailing", scenario_json())).await;
    assert_eq!(status, 400, "trailing characters");
    let (status, _) = problem(&server, "[".repeat(10_000)).await;
    assert_eq!(status, 400, "deeply nested JSON");

    let mut v = scenario_json();
    v["uav"]["speed"] = (-1.0).into();
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 422);
    assert_eq!(fields(&p), ["uav.speed"]);

    let mut v = scenario_json();
    v["global_path"][1]["x"] = "east".into();
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 422);
    assert_eq!(fields(&p), ["global_path[1].x"]);

    let mut v = scenario_json();
    v.as_object_mut().unwrap().remove("uav");
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 422);
    assert_eq!(fields(&p), ["uav"]);

    // An optional field is either absent or a value; null is what the schema refuses too.
    let mut v = scenario_json();
    v["tracking"] = serde_json::json!({"confidence": null});
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 422);
    assert_eq!(fields(&p), ["tracking.confidence"]);

    let mut v = scenario_json();
    v["planner"]["colour"] = "red".into();
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 422);
    assert_eq!(fields(&p), ["planner.colour"]);

    let mut v = scenario_json();
    v["obstacles"][0]["polygon"] = serde_json::json!([
        {"x": 0, "y": 0}, {"x": 1, "y": 1}, {"x": 1, "y": 0}, {"x": 0, "y": 1}
    ]);
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 422);
    assert_eq!(fields(&p), ["obstacles[0].polygon"]);

    // Nothing to avoid needs no `obstacles` field.
    let mut v = scenario_json();
    v.as_object_mut().expect("an object").remove("obstacles");
    let resp = post_json(&server, "/v1/plan", v.to_string()).await;
    assert_eq!(resp.status(), 200);
    let body: Value = resp.json().await.expect("JSON");
    assert_eq!(body["status"], "clear", "{body}");

    let resp = http()
        .post(server.url("/v1/plan"))
        .header("content-type", "text/plain")
        .body(scenario_json().to_string())
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 415);
    let body: Value = resp.json().await.unwrap();
    assert_matches_spec("/v1/plan", "post", 415, &body);

    assert!(
        metric(
            &server,
            r#"veer_requests_total{transport="rest",route="/v1/plan",status="422"}"#
        )
        .await
            >= 5.0
    );
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_oversize_body_is_413() {
    let mut c = config();
    c.max_body_bytes = 4096;
    let server = TestServer::start(c).await;
    let mut v = scenario_json();
    let point = serde_json::json!({"x": 1.0, "y": 1.0});
    v["global_path"] = Value::Array(vec![point; 1000]);
    let (status, p) = problem(&server, v.to_string()).await;
    assert_eq!(status, 413);
    assert!(p["detail"].as_str().unwrap().contains("4096"));
    // A body under the limit still plans.
    let resp = post_json(&server, "/v1/plan", scenario_json().to_string()).await;
    assert_eq!(resp.status(), 200);
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn request_ids_are_returned_and_kept() {
    let server = TestServer::start(config()).await;
    let resp = http().get(server.url("/healthz")).send().await.unwrap();
    let id = resp.headers()["x-request-id"].to_str().unwrap().to_string();
    assert_eq!(id.len(), 36, "a UUID: {id}");
    let resp = http()
        .get(server.url("/healthz"))
        .header("x-request-id", "ground-station-42")
        .send()
        .await
        .unwrap();
    assert_eq!(resp.headers()["x-request-id"], "ground-station-42");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cors_is_off_by_default_and_configurable() {
    let server = TestServer::start(config()).await;
    let resp = http()
        .get(server.url("/healthz"))
        .header("origin", "https://ground.example")
        .send()
        .await
        .unwrap();
    assert!(resp.headers().get("access-control-allow-origin").is_none());
    server.shutdown().await;

    let mut c = config();
    c.cors_origins = vec!["https://ground.example".into()];
    let server = TestServer::start(c).await;
    let resp = http()
        .get(server.url("/healthz"))
        .header("origin", "https://ground.example")
        .send()
        .await
        .unwrap();
    assert_eq!(
        resp.headers()["access-control-allow-origin"],
        "https://ground.example"
    );
    let resp = http()
        .get(server.url("/healthz"))
        .header("origin", "https://elsewhere.example")
        .send()
        .await
        .unwrap();
    assert!(resp.headers().get("access-control-allow-origin").is_none());
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_count_requests_and_generations() {
    let server = TestServer::start(config()).await;
    let ok = r#"veer_requests_total{transport="rest",route="/v1/plan",status="200"}"#;
    let grpc_ok =
        r#"veer_requests_total{transport="grpc",route="/veer.v1.Planner/Plan",status="Ok"}"#;
    assert_eq!(metric(&server, ok).await, 0.0);
    assert_eq!(metric(&server, "veer_ga_generations_total").await, 0.0);
    let resp = post_json(&server, "/v1/plan", scenario_json().to_string()).await;
    assert_eq!(resp.status(), 200);
    let plan: veer_core::model::PlanResponse = resp.json().await.unwrap();
    let generations: u32 = plan.windows.iter().map(|w| w.generations).sum();
    assert!(generations > 0);
    assert_eq!(metric(&server, ok).await, 1.0);
    assert_eq!(
        metric(&server, "veer_ga_generations_total").await,
        f64::from(generations)
    );
    assert_eq!(
        metric(
            &server,
            r#"veer_plan_duration_seconds_count{transport="rest"}"#
        )
        .await,
        1.0
    );
    let mut grpc = server.grpc().await;
    grpc.plan(crate::common::grpc_plan(scenario(
        "paper-5.1-small-static.json",
    )))
    .await
    .unwrap();
    assert_eq!(metric(&server, grpc_ok).await, 1.0);
    assert_eq!(metric(&server, "veer_workers_busy").await, 0.0);
    assert_eq!(metric(&server, "veer_queue_depth").await, 0.0);
    server.shutdown().await;
}

/// What a client that does not wait for `100 Continue` reads after sending all of `body`
/// with `framing` (`Content-Length` or chunked) over a raw socket: the status line, or the
/// error that stopped it.
fn raw_post(addr: &str, body: &[u8], chunked: bool) -> String {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(addr).expect("connects");
    s.set_write_timeout(Some(std::time::Duration::from_secs(20)))
        .unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(20)))
        .unwrap();
    let framing = if chunked {
        "Transfer-Encoding: chunked".to_string()
    } else {
        format!("Content-Length: {}", body.len())
    };
    let head = format!(
        "POST /v1/plan HTTP/1.1\r\nHost: veer\r\nContent-Type: application/json\r\n{framing}\r\n\r\n"
    );
    let sent = s.write_all(head.as_bytes()).and_then(|()| {
        if chunked {
            for c in body.chunks(64 * 1024) {
                s.write_all(format!("{:x}\r\n", c.len()).as_bytes())?;
                s.write_all(c)?;
                s.write_all(b"\r\n")?;
            }
            s.write_all(b"0\r\n\r\n")
        } else {
            s.write_all(body)
        }
    });
    if let Err(e) = sent {
        return format!("send failed: {e}");
    }
    let mut answer = vec![0u8; 512];
    match s.read(&mut answer) {
        Ok(n) => String::from_utf8_lossy(&answer[..n])
            .lines()
            .next()
            .unwrap_or("")
            .to_string(),
        Err(e) => format!("read failed: {e}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_sends_its_whole_body_reads_the_413() {
    let mut c = config();
    c.max_body_bytes = 1 << 20;
    let server = TestServer::start(c).await;
    let addr = server.base.trim_start_matches("http://").to_string();
    // Three times the limit, with each framing: the body is read and dropped, then the 413.
    let big = format!("{{\"x\": \"{}\"}}", "a".repeat(3 << 20)).into_bytes();
    for chunked in [false, true] {
        let (a, b) = (addr.clone(), big.clone());
        let line = tokio::task::spawn_blocking(move || raw_post(&a, &b, chunked))
            .await
            .unwrap();
        assert_eq!(line, "HTTP/1.1 413 Payload Too Large", "chunked: {chunked}");
    }
    // A chunked body under the limit is planned as before.
    let small = scenario_json().to_string().into_bytes();
    let line = tokio::task::spawn_blocking(move || raw_post(&addr, &small, true))
        .await
        .unwrap();
    assert_eq!(line, "HTTP/1.1 200 OK");
    server.shutdown().await;
}
