//! The real binary: `veer` with no subcommand serves, logs JSON when asked, and on SIGTERM
//! finishes the plan in flight, then exits 0.

use std::time::Duration;

use crate::common::{Binary, slow_plan, spawn_plan};

#[test]
fn sigterm_drains_the_plan_in_flight_and_exits_zero() {
    let mut veer = Binary::spawn(&[("VEER_WORKERS", "1")]);
    let http_addr = veer.http_addr.clone();
    assert!(
        veer.raw
            .lock()
            .unwrap()
            .iter()
            .any(|l| l.contains("veer serve configuration") && l.contains("workers: Some(1)"))
    );
    let rt = tokio::runtime::Runtime::new().unwrap();
    // The task must be spawned inside the runtime.
    let plan = {
        let _in_runtime = rt.enter();
        spawn_plan(&format!("http://{http_addr}"), &slow_plan(800))
    };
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
    veer.sigterm();
    veer.next("shutdown requested: draining");
    let resp = rt.block_on(plan).unwrap();
    assert_eq!(resp.status(), 200);
    // Read the whole answer: a client that does not read cannot let the server close.
    let answer: veer_core::model::PlanResponse = rt.block_on(resp.json()).unwrap();
    assert_eq!(answer.status, veer_core::model::StatusMsg::Replanned);
    let answered = veer.next("finished processing request");
    assert!(
        answered["span"]["request_id"].as_str().unwrap().len() == 36,
        "{answered}"
    );
    veer.next("stopped");
    assert_eq!(veer.wait(), Some(0));
}
