//! Replicas behind the shipped HAProxy configuration (`deploy/haproxy/haproxy.cfg`, Debian's
//! haproxy) on loopback: a steady load over REST and gRPC through the balancer while one
//! replica is drained (SIGTERM) and another killed (SIGKILL), then both come back. Clients
//! retry a refused or cut request with backoff, as the README tells them to. Every request
//! must end with the answer a direct call with the same seed gives. The test prints the
//! figures RELIABILITY.md shows.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use veer::client::RetryPolicy;
use veer_core::model::PlanResponse;

use crate::common::{Binary, http, metric_at, scenario};
use crate::support::percentile;

/// The balancer: `VEER_TEST_HAPROXY`, else Debian's package.
fn haproxy() -> PathBuf {
    std::env::var_os("VEER_TEST_HAPROXY")
        .map_or_else(|| PathBuf::from("/usr/sbin/haproxy"), PathBuf::from)
}

/// A free loopback port (bound and released: the balancer binds it next).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn port(addr: &str) -> String {
    addr.rsplit(':').next().unwrap().to_string()
}

/// A replica on the given addresses (`127.0.0.1:0` for any).
fn replica(http: &str, grpc: &str) -> Binary {
    Binary::spawn(&[
        ("VEER_HTTP_ADDR", http),
        ("VEER_GRPC_ADDR", grpc),
        ("VEER_DRAIN_TIMEOUT_MS", "5000"),
    ])
}

/// One request's end: when it was sent, how long it took with its retries, how many.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    sent_at: f64,
    latency_ms: f64,
    retries: u32,
    correct: bool,
}

/// A closed-loop client: one plan (`one` answers whether it was right and how many retries
/// it took), a 20 ms pause, again, until `run_for` after `t0`; each plan recorded.
async fn steady<F, Fut>(t0: Instant, run_for: Duration, outcomes: Arc<Mutex<Vec<Outcome>>>, one: F)
where
    F: Fn() -> Fut,
    Fut: std::future::Future<Output = (bool, u32)>,
{
    while t0.elapsed() < run_for {
        let sent = Instant::now();
        let (correct, retries) = one().await;
        outcomes.lock().unwrap().push(Outcome {
            sent_at: (sent - t0).as_secs_f64(),
            latency_ms: sent.elapsed().as_secs_f64() * 1e3,
            retries,
            correct,
        });
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn replicas_behind_haproxy_lose_nothing_when_one_drains_and_one_dies() {
    let mut replicas: Vec<Binary> = (0..3)
        .map(|_| replica("127.0.0.1:0", "127.0.0.1:0"))
        .collect();
    let addrs: Vec<(String, String)> = replicas
        .iter()
        .map(|r| (r.http_addr.clone(), r.grpc_addr.clone()))
        .collect();
    let (lb_rest, lb_grpc) = (
        format!("127.0.0.1:{}", free_port()),
        format!("127.0.0.1:{}", free_port()),
    );
    let mut cmd = std::process::Command::new(haproxy());
    cmd.arg("-f")
        .arg(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("deploy/haproxy/haproxy.cfg"))
        .arg("-db")
        .env("VEER_LB_REST", &lb_rest)
        .env("VEER_LB_GRPC", &lb_grpc)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    for (i, (h, g)) in addrs.iter().enumerate() {
        cmd.env(format!("VEER_{}_HOST", i + 1), "127.0.0.1")
            .env(format!("VEER_{}_REST_PORT", i + 1), port(h))
            .env(format!("VEER_{}_GRPC_PORT", i + 1), port(g));
    }
    let mut lb = cmd
        .spawn()
        .unwrap_or_else(|e| panic!("{} does not start: {e}", haproxy().display()));
    // The balancer is up when it answers through to a replica.
    let start = Instant::now();
    while http()
        .get(format!("http://{lb_rest}/readyz"))
        .send()
        .await
        .map_or(true, |r| r.status() != 200)
    {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "haproxy never answers"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    tokio::time::sleep(Duration::from_secs(1)).await;

    // The request and the answer a direct call gives it.
    let req = scenario("paper-5.1-small-static.json");
    let want: PlanResponse = http()
        .post(format!("http://{}/v1/plan", addrs[0].0))
        .json(&req)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();

    let outcomes: Arc<Mutex<Vec<Outcome>>> = Arc::default();
    let t0 = Instant::now();
    let run_for = Duration::from_secs(16);
    let mut clients = Vec::new();
    for _ in 0..3 {
        let (req, want, lb_rest) = (req.clone(), want.path.clone(), lb_rest.clone());
        let client = reqwest::Client::new();
        clients.push(tokio::spawn(steady(
            t0,
            run_for,
            outcomes.clone(),
            move || {
                let (client, req, want, lb_rest) =
                    (client.clone(), req.clone(), want.clone(), lb_rest.clone());
                async move {
                    // The README's policy (`veer::client`'s): 429/502/503/504 and cut or
                    // refused connections, backoff from 50 ms doubling to 1 s, 30 tries.
                    let policy = RetryPolicy::default();
                    let mut retries = 0;
                    loop {
                        let answer = client
                            .post(format!("http://{lb_rest}/v1/plan"))
                            .json(&req)
                            .timeout(Duration::from_secs(10))
                            .send()
                            .await;
                        match answer {
                            Ok(r) if r.status() == 200 => {
                                let got: PlanResponse = r.json().await.unwrap();
                                return (got.path == want, retries);
                            }
                            Ok(r) if ![429, 502, 503, 504].contains(&r.status().as_u16()) => {
                                panic!("not retryable: {}", r.status())
                            }
                            _ if retries + 1 >= policy.max_tries => return (false, retries),
                            _ => {
                                tokio::time::sleep(policy.backoff(retries)).await;
                                retries += 1;
                            }
                        }
                    }
                }
            },
        )));
    }
    // gRPC clients (`veer::client`, as `examples/balanced_client.rs` runs it): two through
    // the balancer, and two fleet-manager clients that balance over the replicas themselves.
    let direct: Arc<Mutex<Vec<Outcome>>> = Arc::default();
    let endpoints: Vec<String> = addrs.iter().map(|(_, g)| format!("http://{g}")).collect();
    let balanced =
        veer::client::BalancedPlanner::new(&endpoints, RetryPolicy::default()).expect("endpoints");
    let via_lb =
        veer::client::BalancedPlanner::new(&[format!("http://{lb_grpc}")], RetryPolicy::default())
            .expect("the balancer's endpoint");
    for (planner, outcomes) in [
        (via_lb.clone(), outcomes.clone()),
        (via_lb, outcomes.clone()),
        (balanced.clone(), direct.clone()),
        (balanced, direct.clone()),
    ] {
        let (req, want) = (req.clone(), want.path.clone());
        clients.push(tokio::spawn(steady(t0, run_for, outcomes, move || {
            let (planner, req, want) = (planner.clone(), req.clone(), want.clone());
            async move {
                match planner.plan(req).await {
                    Ok(p) => (p.response.path == want, p.retries),
                    Err(_) => (false, RetryPolicy::default().max_tries),
                }
            }
        })));
    }

    // The faults: at 4 s replica 1 drains (SIGTERM), at 6 s replica 2 dies (SIGKILL); at
    // 9 s both come back on their addresses.
    tokio::time::sleep(Duration::from_secs(4)).await;
    replicas[0].sigterm();
    tokio::time::sleep(Duration::from_secs(2)).await;
    replicas[1].child.kill().unwrap();
    let drained = tokio::task::block_in_place(|| replicas[0].wait());
    assert_eq!(drained, Some(0), "the drained replica exits cleanly");
    let _ = replicas[1].child.wait();
    tokio::time::sleep(Duration::from_secs(3)).await;
    replicas[0] = replica(&addrs[0].0, &addrs[0].1);
    replicas[1] = replica(&addrs[1].0, &addrs[1].1);
    for c in clients {
        c.await.unwrap();
    }
    // Both came back into the pool: each answered plans through the balancer.
    for r in &replicas[..2] {
        let plans = metric_at(&format!("http://{}", r.http_addr), "veer_plans_total").await;
        assert!(plans > 10.0, "a replica back in the pool plans: {plans}");
    }
    let _ = lb.kill();
    let _ = lb.wait();

    let through_lb = outcomes.lock().unwrap().clone();
    let balanced = direct.lock().unwrap().clone();
    eprintln!(
        "| clients | requests sent | answered correctly | retried by the client (retries) | failed | p50 / p99 before | p50 / p99 during faults | p50 / p99 after |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for (who, outcomes) in [
        ("3 REST + 2 gRPC through HAProxy", &through_lb),
        ("2 gRPC balancing themselves", &balanced),
    ] {
        report(who, outcomes);
    }
}

/// Prints one row of the table and asserts that nothing was lost.
fn report(who: &str, outcomes: &[Outcome]) {
    let sent = outcomes.len();
    let failed = outcomes.iter().filter(|o| !o.correct).count();
    let retried = outcomes.iter().filter(|o| o.retries > 0).count();
    let retries: u32 = outcomes.iter().map(|o| o.retries).sum();
    let window = |from: f64, to: f64| {
        let mut v: Vec<f64> = outcomes
            .iter()
            .filter(|o| (from..to).contains(&o.sent_at))
            .map(|o| o.latency_ms)
            .collect();
        v.sort_by(f64::total_cmp);
        (v.len(), percentile(&v, 0.5), percentile(&v, 0.99))
    };
    let before = window(0.0, 4.0);
    let during = window(4.0, 11.0);
    let after = window(11.0, 100.0);
    eprintln!(
        "| {who} | {sent} | {} | {retried} ({retries}) | {failed} | {:.1} / {:.1} ms | {:.1} / {:.1} ms | {:.1} / {:.1} ms |",
        sent - failed,
        before.1,
        before.2,
        during.1,
        during.2,
        after.1,
        after.2
    );
    assert!(sent > 100, "{who}: a steady load: {sent}");
    assert!(during.0 > 20 && after.0 > 20, "{who}: {during:?} {after:?}");
    assert_eq!(
        failed, 0,
        "{who}: every request answered correctly in the end"
    );
}
