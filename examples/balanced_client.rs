//! A fleet manager's gRPC client that balances plans over several veer replicas and retries
//! refused or lost calls (`veer::client`): sends a scenario's request (with its seed) at a
//! fixed concurrency and prints what came back, how many calls needed retries, and latency.
//!
//! ```text
//! cargo run --release -- serve --grpc-addr 127.0.0.1:50051 --http-addr 127.0.0.1:8080 &
//! cargo run --release -- serve --grpc-addr 127.0.0.1:50052 --http-addr 127.0.0.1:8081 &
//! cargo run --release --example balanced_client -- \
//!     --endpoints http://127.0.0.1:50051,http://127.0.0.1:50052 --requests 2000
//! ```

use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use tokio::sync::Mutex;
use veer::client::{BalancedPlanner, RetryPolicy};
use veer_core::model::PlanRequest;

#[derive(Debug, Parser)]
struct Args {
    /// The replicas' gRPC endpoints, comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    endpoints: Vec<String>,
    /// A scenario file (its `request`) or a PlanRequest.
    #[arg(long, default_value = "scenarios/paper-5.1-small-static.json")]
    scenario: String,
    /// Plans to send in all.
    #[arg(long, default_value_t = 1000)]
    requests: usize,
    /// Plans in flight at once.
    #[arg(long, default_value_t = 4)]
    concurrency: usize,
}

#[tokio::main]
async fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let req: PlanRequest = veer_lab::scenario::read_request(&args.scenario)?;
    let planner = BalancedPlanner::new(&args.endpoints, RetryPolicy::default())?;
    let left = Arc::new(Mutex::new(args.requests));
    let results = Arc::new(Mutex::new(Vec::new()));
    let started = Instant::now();
    let mut workers = Vec::new();
    for _ in 0..args.concurrency.max(1) {
        let (planner, req, left, results) =
            (planner.clone(), req.clone(), left.clone(), results.clone());
        workers.push(tokio::spawn(async move {
            loop {
                {
                    let mut n = left.lock().await;
                    if *n == 0 {
                        return;
                    }
                    *n -= 1;
                }
                let sent = Instant::now();
                let outcome = planner.plan(req.clone()).await;
                let ms = sent.elapsed().as_secs_f64() * 1e3;
                results.lock().await.push((outcome.map(|p| p.retries), ms));
            }
        }));
    }
    for w in workers {
        w.await?;
    }
    let results = results.lock().await;
    let mut latencies: Vec<f64> = results.iter().map(|r| r.1).collect();
    latencies.sort_by(f64::total_cmp);
    let at = |p: f64| latencies[((latencies.len() - 1) as f64 * p).round() as usize];
    let failed = results.iter().filter(|r| r.0.is_err()).count();
    let retried = results
        .iter()
        .filter(|r| matches!(r.0, Ok(n) if n > 0))
        .count();
    println!(
        "{} plans in {:.1} s over {} endpoints: {} answered, {retried} needed retries, {failed} failed; p50 {:.1} ms, p99 {:.1} ms",
        results.len(),
        started.elapsed().as_secs_f64(),
        args.endpoints.len(),
        results.len() - failed,
        at(0.5),
        at(0.99)
    );
    for r in results.iter().filter_map(|r| r.0.as_ref().err()).take(5) {
        println!("failed: {r}");
    }
    Ok(())
}
