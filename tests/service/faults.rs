//! Faults and floods: a worker that panics fails only its own request and the
//! pool keeps its size; ten times the pool's capacity over both transports gets correct
//! plans or quick refusals, bounded memory, and a healthy service afterwards; SIGTERM in the
//! middle of a flood answers every admitted request and exits 0.

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::Value;
use tokio::sync::Mutex;
use tonic::Code;
use veer::grpc::pb::planner_client::PlannerClient;
use veer_core::engine::{self, Control};
use veer_core::model::{PlanRequest, PlanResponse, PlannerMsg};
use veer_core::validate::Limits;

use crate::common::{
    Binary, TestServer, config, eventually, get_status, grpc_plan, http, metric, post_json,
    scenario, slow_plan, spawn_plan,
};
use crate::contracts::assert_matches_spec;

fn seeded(seed: u64) -> PlanRequest {
    let mut req = scenario("paper-5.1-small-static.json");
    req.planner = Some(PlannerMsg {
        seed: Some(seed),
        ..req.planner.unwrap_or_default()
    });
    req
}

/// The plan without its timing, for comparing answers.
fn without_elapsed(plan: &PlanResponse) -> Value {
    let mut v = serde_json::to_value(plan).unwrap();
    v.as_object_mut().unwrap().remove("elapsed_ms");
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panicking_worker_fails_only_its_own_request() {
    let mut c = config();
    c.workers = Some(2);
    c.queue = Some(8);
    let server = TestServer::start(c).await;
    let service = &server.running.as_ref().unwrap().service;
    service.faults().panic_on_seed(Some(666));
    let expected = engine::plan(&seeded(7), &Limits::default(), Control::none()).unwrap();

    // Two doomed requests (one per transport) among good ones, all at once.
    let mut grpc = server.grpc().await;
    let rest_bad = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&seeded(666)).unwrap(),
    );
    let rest_good = post_json(&server, "/v1/plan", serde_json::to_vec(&seeded(7)).unwrap());
    let mut grpc2 = grpc.clone();
    let grpc_bad = grpc.plan(grpc_plan(seeded(666)));
    let grpc_good = grpc2.plan(grpc_plan(seeded(7)));
    let (rest_bad, rest_good, grpc_bad, grpc_good) =
        tokio::join!(rest_bad, rest_good, grpc_bad, grpc_good);

    assert_eq!(rest_bad.status(), 500);
    let problem: Value = rest_bad.json().await.unwrap();
    assert_matches_spec("/v1/plan", "post", 500, &problem);
    // The panic message stays in the log, not in the answer.
    assert!(!problem.to_string().contains("injected"), "{problem}");
    assert_eq!(grpc_bad.unwrap_err().code(), Code::Internal);

    assert_eq!(rest_good.status(), 200);
    let good: PlanResponse = rest_good.json().await.unwrap();
    assert_eq!(without_elapsed(&good), without_elapsed(&expected));
    let good = veer::grpc::convert::plan_response_in(grpc_good.unwrap().into_inner()).unwrap();
    assert_eq!(without_elapsed(&good), without_elapsed(&expected));

    assert_eq!(metric(&server, "veer_worker_panics_total").await, 2.0);
    // The pool still has both workers: two long plans run at the same time.
    assert_eq!(server.executor().workers(), 2);
    let (a, b) = (
        spawn_plan(&server.base, &slow_plan(400)),
        spawn_plan(&server.base, &slow_plan(400)),
    );
    eventually("both workers plan at once", || {
        server.executor().busy() == 2
    })
    .await;
    assert_eq!(a.await.unwrap().status(), 200);
    assert_eq!(b.await.unwrap().status(), 200);
    service.faults().panic_on_seed(None);
    let resp = post_json(
        &server,
        "/v1/plan",
        serde_json::to_vec(&seeded(666)).unwrap(),
    )
    .await;
    assert_eq!(resp.status(), 200, "disarmed");
    server.shutdown().await;
}

/// What the clients of a flood received.
#[derive(Default, Debug)]
struct Outcomes {
    /// Complete plans equal to the in-process plan, with their latency.
    ok: Vec<Duration>,
    /// 429 / RESOURCE_EXHAUSTED, with their latency.
    refused: Vec<Duration>,
    /// 503 / UNAVAILABLE: draining, or (gRPC) the listener already closed.
    draining: usize,
    /// REST connections refused: the listener already closed, nothing was sent.
    not_connected: usize,
    /// Requests a closing connection took down before the server read them (HTTP/1.1
    /// keep-alive races, refused HTTP/2 streams). That none of them was admitted is checked
    /// by counting: the server's answered plans equal the plans received.
    unsent: Vec<String>,
    /// Anything else: a lost, truncated or wrong answer.
    wrong: Vec<String>,
}

/// Runs `clients` closed-loop clients (half REST, half gRPC) sending `req` until `until`,
/// or, with `stop_when_draining`, until each has been told the server is going away.
async fn flood(
    http_addr: &str,
    grpc_addr: &str,
    clients: usize,
    req: &PlanRequest,
    until: Instant,
    stop_when_draining: bool,
) -> Outcomes {
    let expected =
        without_elapsed(&engine::plan(req, &Limits::default(), Control::none()).unwrap());
    let outcomes = Arc::new(Mutex::new(Outcomes::default()));
    let mut tasks = Vec::new();
    for i in 0..clients {
        let outcomes = outcomes.clone();
        let expected = expected.clone();
        let body = serde_json::to_vec(req).unwrap();
        let wire = grpc_plan(req.clone());
        let url = format!("http://{http_addr}/v1/plan");
        let mut grpc = PlannerClient::connect(format!("http://{grpc_addr}"))
            .await
            .unwrap();
        let client = http();
        tasks.push(tokio::spawn(async move {
            while Instant::now() < until {
                let t0 = Instant::now();
                let answer: Result<PlanResponse, String> = if i % 2 == 0 {
                    match client
                        .post(&url)
                        .header("content-type", "application/json")
                        .body(body.clone())
                        .send()
                        .await
                    {
                        Ok(r) if r.status() == 200 => {
                            r.json().await.map_err(|e| format!("truncated: {e}"))
                        }
                        Ok(r) => Err(r.status().as_u16().to_string()),
                        Err(e) if e.is_connect() => Err("not connected".into()),
                        Err(e) => Err(format!("unsent: {e:?}")),
                    }
                } else {
                    match grpc.plan(wire.clone()).await {
                        Ok(r) => veer::grpc::convert::plan_response_in(r.into_inner())
                            .map_err(|e| format!("{e:?}")),
                        Err(s) if s.code() == Code::Cancelled => {
                            Err(format!("unsent: {:?}: {}", s.code(), s.message()))
                        }
                        // A call the client started as the server's GOAWAY or its closing
                        // connection reached it: tonic says INTERNAL "h2 protocol error" or
                        // UNKNOWN "transport error", and the server never took it (the
                        // count of plans answered shows it). Retried like a reset.
                        Err(s)
                            if matches!(s.code(), Code::Internal | Code::Unknown)
                                && (s.message().starts_with("h2 protocol error")
                                    || s.message() == "transport error") =>
                        {
                            Err(format!("unsent: {:?}: {}", s.code(), s.message()))
                        }
                        Err(s) => Err(format!("{:?}", s.code())),
                    }
                };
                let took = t0.elapsed();
                let mut o = outcomes.lock().await;
                match answer.as_ref().map_err(String::as_str) {
                    Ok(plan) if without_elapsed(plan) == expected => o.ok.push(took),
                    Ok(plan) => o.wrong.push(format!("a different plan: {plan:?}")),
                    Err("429" | "ResourceExhausted") => {
                        o.refused.push(took);
                        drop(o);
                        // Refused clients come back soon, as a real client honouring a
                        // short back-off would, so the flood lasts the whole run.
                        tokio::time::sleep(Duration::from_millis(2)).await;
                    }
                    Err("503" | "Unavailable") => {
                        o.draining += 1;
                        if stop_when_draining {
                            return;
                        }
                    }
                    Err("not connected") => {
                        o.not_connected += 1;
                        if stop_when_draining {
                            return;
                        }
                    }
                    Err(other) if other.starts_with("unsent") => {
                        o.unsent.push(other.to_string());
                        if stop_when_draining {
                            return;
                        }
                    }
                    Err(other) => o.wrong.push(other.to_string()),
                }
            }
        }));
    }
    for t in tasks {
        t.await.unwrap();
    }
    Arc::try_unwrap(outcomes).unwrap().into_inner()
}

fn median(v: &[Duration]) -> Duration {
    let mut v = v.to_vec();
    v.sort();
    v.get(v.len() / 2).copied().unwrap_or_default()
}

#[test]
fn ten_times_capacity_is_served_or_refused_and_the_service_recovers() {
    // A separate process, so that its memory is its own.
    let veer = Binary::spawn(&[("VEER_WORKERS", "2"), ("VEER_QUEUE", "2")]);
    let capacity = 4;
    let clients = 10 * capacity;
    let req = seeded(7);
    let rt = tokio::runtime::Runtime::new().unwrap();
    let rss_idle = veer.memory_kib("VmRSS");
    let o = rt.block_on(async {
        let until = Instant::now() + Duration::from_secs(3);
        let probe = async {
            // While flooded, readiness answers.
            tokio::time::sleep(Duration::from_millis(500)).await;
            get_status(&format!("http://{}/readyz", veer.http_addr)).await
        };
        let (o, ready) = tokio::join!(
            flood(
                &veer.http_addr,
                &veer.grpc_addr,
                clients,
                &req,
                until,
                false
            ),
            probe
        );
        assert_eq!(ready, 200);
        o
    });
    let peak = veer.memory_kib("VmHWM");
    assert!(
        o.wrong.is_empty(),
        "{} wrong answers, e.g. {:?}",
        o.wrong.len(),
        &o.wrong[..o.wrong.len().min(3)]
    );
    assert_eq!(
        (o.draining, o.not_connected, o.unsent.len()),
        (0, 0, 0),
        "{o:?}"
    );
    assert!(
        o.ok.len() >= capacity,
        "only {} plans completed",
        o.ok.len()
    );
    assert!(
        o.refused.len() >= clients,
        "only {} refusals",
        o.refused.len()
    );
    // Refusals do not wait for a plan: their median is below the accepted requests'.
    assert!(
        median(&o.refused) < median(&o.ok),
        "refusals took {:?}, plans {:?}",
        median(&o.refused),
        median(&o.ok)
    );
    // Memory stays bounded: nothing queues past the pool's capacity.
    assert!(peak < 100 * 1024, "peak RSS {peak} KiB");

    // Healthy afterwards: ready, and planning.
    rt.block_on(async {
        assert_eq!(
            get_status(&format!("http://{}/readyz", veer.http_addr)).await,
            200
        );
        let after = flood(
            &veer.http_addr,
            &veer.grpc_addr,
            2,
            &req,
            Instant::now() + Duration::from_millis(300),
            false,
        )
        .await;
        assert!(
            after.refused.is_empty() && after.wrong.is_empty() && !after.ok.is_empty(),
            "{after:?}"
        );
    });
    eprintln!(
        "flood: {clients} clients for 3 s, {} plans, {} refusals, refusal median {:?}, plan median {:?}, server RSS idle {rss_idle} KiB, peak {peak} KiB",
        o.ok.len(),
        o.refused.len(),
        median(&o.refused),
        median(&o.ok),
    );
}

#[test]
fn sigterm_in_the_middle_of_a_flood_loses_nothing() {
    let mut veer = Binary::spawn(&[("VEER_WORKERS", "2"), ("VEER_QUEUE", "6")]);
    let req = seeded(7);
    let rt = tokio::runtime::Runtime::new().unwrap();
    let clients = 16;
    let o = rt.block_on(async {
        let flooding = flood(
            &veer.http_addr,
            &veer.grpc_addr,
            clients,
            &req,
            Instant::now() + Duration::from_secs(60),
            true,
        );
        let term = async {
            tokio::time::sleep(Duration::from_millis(1_000)).await;
            veer.sigterm();
        };
        tokio::join!(flooding, term).0
    });
    let stopped = veer.next("stopped");
    assert_eq!(veer.wait(), Some(0));
    let answered = stopped["fields"]["plans_answered"].as_u64().unwrap();
    // Every plan the server finished reached its client, complete and correct: none lost,
    // none half-answered.
    assert_eq!(o.ok.len() as u64, answered, "{o:?}");
    assert!(o.wrong.is_empty(), "{:?}", o.wrong);
    assert!(answered > 0);
    // Every client was told, one way or the other, that the server was going away.
    assert_eq!(
        o.draining + o.not_connected + o.unsent.len(),
        clients,
        "{o:?}"
    );
    eprintln!(
        "SIGTERM under load: {} plans answered and received, {} refusals, {} told draining, {} not connected, {} unsent {:?}",
        o.ok.len(),
        o.refused.len(),
        o.draining,
        o.not_connected,
        o.unsent.len(),
        o.unsent
    );
}
