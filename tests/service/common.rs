//! Starting a server for a test, and the requests the tests send.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use tokio::sync::oneshot;
use veer::config::ServeConfig;
use veer::grpc::pb;
use veer::grpc::pb::planner_client::PlannerClient;
use veer::model::{PlanRequest, PlannerMsg, PresetMsg};
use veer::serve::{self, Running};

use crate::support;

/// A running server and the means to stop it.
pub struct TestServer {
    pub running: Option<Running>,
    pub base: String,
    pub grpc_url: String,
    stop: Option<oneshot::Sender<()>>,
}

/// Defaults with both listeners on ephemeral loopback ports.
pub fn config() -> ServeConfig {
    let mut c = ServeConfig::defaults();
    c.http_addr = "127.0.0.1:0".parse().unwrap();
    c.grpc_addr = "127.0.0.1:0".parse().unwrap();
    c
}

impl TestServer {
    pub async fn start(config: ServeConfig) -> Self {
        let (stop, stopped) = oneshot::channel::<()>();
        let running = serve::start(&config, async {
            let _ = stopped.await;
        })
        .await
        .expect("server starts");
        TestServer {
            base: format!("http://{}", running.http_addr),
            grpc_url: format!("http://{}", running.grpc_addr),
            running: Some(running),
            stop: Some(stop),
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn grpc(&self) -> PlannerClient<tonic::transport::Channel> {
        PlannerClient::connect(self.grpc_url.clone())
            .await
            .expect("gRPC connects")
    }

    pub async fn health(
        &self,
    ) -> tonic_health::pb::health_client::HealthClient<tonic::transport::Channel> {
        let channel = tonic::transport::Endpoint::from_shared(self.grpc_url.clone())
            .unwrap()
            .connect()
            .await
            .expect("gRPC connects");
        tonic_health::pb::health_client::HealthClient::new(channel)
    }

    pub fn executor(&self) -> &veer::executor::Executor {
        self.running.as_ref().expect("running").service.executor()
    }

    /// Begins the graceful shutdown (as SIGTERM would).
    pub fn begin_shutdown(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
    }

    /// Shuts down and waits for the server to exit.
    pub async fn shutdown(mut self) {
        self.begin_shutdown();
        let running = self.running.take().expect("running");
        tokio::time::timeout(Duration::from_secs(30), running.wait())
            .await
            .expect("server exits in time")
            .expect("server exits cleanly");
    }
}

/// Waits (bounded) until `cond` holds.
pub async fn eventually(what: &str, mut cond: impl FnMut() -> bool) {
    let end = Instant::now() + Duration::from_secs(10);
    while !cond() {
        assert!(Instant::now() < end, "timed out waiting until {what}");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

pub fn http() -> reqwest::Client {
    reqwest::Client::new()
}

/// A scenario request with its stored seed.
pub fn scenario(name: &str) -> PlanRequest {
    support::load_scenario(name).0
}

/// A plan that keeps a worker busy for about `ms` milliseconds: the small static scenario
/// with no generation or stall stop, ended by its time budget.
pub fn slow_plan(ms: u64) -> PlanRequest {
    let mut req = scenario("paper-5.1-small-static.json");
    req.planner = Some(PlannerMsg {
        preset: Some(PresetMsg::Paper),
        seed: Some(1),
        generations: Some(100_000),
        stall_generations: Some(0),
        time_budget_ms: Some(ms),
        ..PlannerMsg::default()
    });
    req
}

pub fn grpc_plan(req: PlanRequest) -> pb::PlanRequest {
    veer::grpc::convert::plan_request_out(req)
}

/// Posts JSON bytes to `path`.
pub async fn post_json(
    server: &TestServer,
    path: &str,
    body: impl Into<reqwest::Body>,
) -> reqwest::Response {
    http()
        .post(server.url(path))
        .header("content-type", "application/json")
        .body(body)
        .send()
        .await
        .expect("request sent")
}

/// Reads one sample of the Prometheus text at `/metrics`; 0 if absent.
pub async fn metric(server: &TestServer, sample: &str) -> f64 {
    let text = http()
        .get(server.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    text.lines()
        .find_map(|l| {
            l.strip_prefix(sample)
                .and_then(|rest| rest.strip_prefix(' '))
        })
        .map_or(0.0, |v| v.trim().parse().unwrap())
}
