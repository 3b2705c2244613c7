//! The real binary: `veer` with no subcommand serves, logs JSON when asked, and on SIGTERM
//! finishes the plan in flight, then exits 0.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use serde_json::Value;

use crate::common::slow_plan;

#[test]
fn sigterm_drains_the_plan_in_flight_and_exits_zero() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_veer"))
        .env("VEER_HTTP_ADDR", "127.0.0.1:0")
        .env("VEER_GRPC_ADDR", "127.0.0.1:0")
        .env("VEER_LOG_FORMAT", "json")
        .env("VEER_WORKERS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (lines_tx, lines) = mpsc::channel::<Value>();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let v: Value =
                serde_json::from_str(&line).unwrap_or_else(|_| panic!("not JSON: {line}"));
            if lines_tx.send(v).is_err() {
                break;
            }
        }
    });
    let next = |what: &str| -> Value {
        loop {
            let v = lines
                .recv_timeout(Duration::from_secs(20))
                .unwrap_or_else(|_| panic!("no log line {what:?}"));
            if v["fields"]["message"] == what {
                return v;
            }
        }
    };
    let config = next("veer serve configuration");
    assert!(
        config["fields"]["config"]
            .as_str()
            .unwrap()
            .contains("workers: Some(1)")
    );
    let listening = next("listening");
    let http_addr = listening["fields"]["http_addr"]
        .as_str()
        .unwrap()
        .to_string();

    let rt = tokio::runtime::Runtime::new().unwrap();
    let url = format!("http://{http_addr}/v1/plan");
    let body = serde_json::to_vec(&slow_plan(800)).unwrap();
    let plan = rt.spawn(async move {
        reqwest::Client::new()
            .post(url)
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap()
    });
    // Wait until the plan runs on the worker.
    let metrics = format!("http://{http_addr}/metrics");
    rt.block_on(async {
        let end = std::time::Instant::now() + Duration::from_secs(20);
        loop {
            let text = reqwest::get(&metrics).await.unwrap().text().await.unwrap();
            if text.lines().any(|l| l == "veer_workers_busy 1") {
                break;
            }
            assert!(std::time::Instant::now() < end, "the plan never started");
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    });
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) with a pid we spawned and still own (not yet waited for).
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    next("shutdown requested: draining");
    let resp = rt.block_on(plan).unwrap();
    assert_eq!(resp.status(), 200);
    // Read the whole answer: a client that does not read cannot let the server close.
    let answer: veer::model::PlanResponse = rt.block_on(resp.json()).unwrap();
    assert_eq!(answer.status, veer::model::StatusMsg::Replanned);
    let answered = next("finished processing request");
    assert!(
        answered["span"]["request_id"].as_str().unwrap().len() == 36,
        "{answered}"
    );
    next("stopped");
    let exit = child.wait().unwrap();
    assert_eq!(exit.code(), Some(0));
}
