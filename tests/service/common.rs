//! Starting a server for a test, and the requests the tests send.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use tokio::sync::oneshot;
use veer::config::ServeConfig;
use veer::grpc::pb;
use veer::grpc::pb::planner_client::PlannerClient;
use veer::serve::{self, Running};
use veer_core::model::{PlanRequest, PlannerMsg, PresetMsg};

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
    // Built without reading the environment: a developer's VEER_* settings stay out.
    ServeConfig {
        http_addr: "127.0.0.1:0".parse().unwrap(),
        grpc_addr: "127.0.0.1:0".parse().unwrap(),
        ..ServeConfig::default()
    }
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
    metric_at(&server.base, sample).await
}

/// The body of a GET of `url`, as text.
pub async fn get_text(url: &str) -> String {
    http().get(url).send().await.unwrap().text().await.unwrap()
}

/// [`metric`] of the server at `base` (`http://host:port`).
pub async fn metric_at(base: &str, sample: &str) -> f64 {
    get_text(&format!("{base}/metrics"))
        .await
        .lines()
        .find_map(|l| {
            l.strip_prefix(sample)
                .and_then(|rest| rest.strip_prefix(' '))
        })
        .map_or(0.0, |v| v.trim().parse().unwrap())
}

/// The real `veer` binary, serving on ephemeral loopback ports with JSON logs.
pub struct Binary {
    pub child: std::process::Child,
    pub http_addr: String,
    pub grpc_addr: String,
    lines: std::sync::mpsc::Receiver<serde_json::Value>,
    /// Every stderr line so far, as written.
    pub raw: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

impl Binary {
    /// Starts `veer` with these extra environment variables and waits until it listens.
    pub fn spawn(env: &[(&str, &str)]) -> Self {
        use std::io::{BufRead, BufReader};
        let mut cmd = crate::support::veer_command();
        cmd.env("VEER_HTTP_ADDR", "127.0.0.1:0")
            .env("VEER_GRPC_ADDR", "127.0.0.1:0")
            .env("VEER_LOG_FORMAT", "json")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped());
        for (k, v) in env {
            cmd.env(k, v);
        }
        let mut child = cmd.spawn().expect("veer starts");
        let (tx, lines) = std::sync::mpsc::channel();
        let raw = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let stderr = child.stderr.take().expect("piped stderr");
        let keep = raw.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let v: serde_json::Value =
                    serde_json::from_str(&line).unwrap_or_else(|_| panic!("not JSON: {line}"));
                keep.lock().unwrap().push(line);
                if tx.send(v).is_err() {
                    break;
                }
            }
        });
        let mut b = Binary {
            child,
            http_addr: String::new(),
            grpc_addr: String::new(),
            lines,
            raw,
        };
        let listening = b.next("listening");
        b.http_addr = listening["fields"]["http_addr"]
            .as_str()
            .unwrap()
            .to_string();
        b.grpc_addr = listening["fields"]["grpc_addr"]
            .as_str()
            .unwrap()
            .to_string();
        b
    }

    /// The next log line whose message is `what` (bounded wait).
    pub fn next(&self, what: &str) -> serde_json::Value {
        loop {
            let v = self
                .lines
                .recv_timeout(Duration::from_secs(20))
                .unwrap_or_else(|_| panic!("no log line {what:?}"));
            if v["fields"]["message"] == what {
                return v;
            }
        }
    }

    /// Sends SIGTERM.
    pub fn sigterm(&self) {
        // A pid we spawned and still own (not yet waited for); rustix wraps kill(2) safely.
        let pid = rustix::process::Pid::from_child(&self.child);
        rustix::process::kill_process(pid, rustix::process::Signal::TERM).unwrap();
    }

    /// A `kB` field of `/proc/<pid>/status` (`VmRSS`, `VmHWM`), in KiB.
    pub fn memory_kib(&self, field: &str) -> u64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap();
        status
            .lines()
            .find_map(|l| l.strip_prefix(field)?.strip_prefix(':'))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap_or_else(|| panic!("no {field} in /proc status"))
    }

    /// Waits for the exit code.
    pub fn wait(&mut self) -> Option<i32> {
        self.child.wait().unwrap().code()
    }
}

impl Drop for Binary {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// POSTs `req` to the plan route at `base` (a `http://host:port`) in a task of its own,
/// for tests that need a plan running while they do something else.
pub fn spawn_plan(base: &str, req: &PlanRequest) -> tokio::task::JoinHandle<reqwest::Response> {
    let body = serde_json::to_vec(req).unwrap();
    let url = format!("{base}/v1/plan");
    tokio::spawn(async move {
        http()
            .post(url)
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap()
    })
}

/// The status of a GET of `url`.
pub async fn get_status(url: &str) -> u16 {
    http().get(url).send().await.unwrap().status().as_u16()
}
