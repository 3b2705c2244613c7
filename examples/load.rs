//! A small load client for `veer serve`: sends one plan request over REST or gRPC (or plans it
//! in-process on an executor of the same size, as the baseline) at a fixed concurrency, for a
//! bounded number of requests and time, and prints throughput, latency percentiles and
//! answers by status.
//!
//! ```text
//! cargo run --release -- serve &
//! cargo run --release --example load -- --transport grpc --concurrency 8 --requests 2000
//! ```

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use clap::{Parser, ValueEnum};
use tokio::sync::Mutex;
use veer::executor::{Executor, ExecutorMetrics, PoolSize};
use veer::grpc::convert;
use veer::grpc::pb::planner_client::PlannerClient;
use veer_core::model::PlanRequest;
use veer_core::validate::Limits;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Transport {
    Rest,
    Grpc,
    /// No network: the same executor the service uses, in this process.
    InProcess,
    /// `GET /readyz` (to measure health latency while the planners are busy).
    Readyz,
    /// `grpc.health.v1.Health/Check` for `veer.v1.Planner`.
    GrpcHealth,
    /// No planning at all: a fixed CPU loop as long as one plan, to measure the tail this
    /// machine's scheduler alone adds (BENCHMARKS.md §4).
    Spin,
}

#[derive(Debug, Parser)]
struct Args {
    /// How to send.
    #[arg(long, value_enum, default_value_t = Transport::Rest)]
    transport: Transport,
    /// REST address.
    #[arg(long, default_value = "127.0.0.1:8080")]
    http_addr: String,
    /// gRPC address.
    #[arg(long, default_value = "127.0.0.1:50051")]
    grpc_addr: String,
    /// Request file (a PlanRequest or a scenario file).
    #[arg(long, default_value = "scenarios/paper-5.1-small-static.json")]
    request: String,
    /// Requests in flight at once.
    #[arg(long, default_value_t = 1)]
    concurrency: usize,
    /// Stop after this many requests.
    #[arg(long, default_value_t = 1000)]
    requests: u64,
    /// Stop after this many seconds.
    #[arg(long, default_value_t = 30.0)]
    duration: f64,
    /// In-process only: workers (default: cores).
    #[arg(long)]
    workers: Option<usize>,
    /// In-process only: queue (default: 4 per worker, as `veer serve`).
    #[arg(long)]
    queue: Option<usize>,
    /// After a refusal, wait this long before the next request (a client that honours
    /// `Retry-After`, scaled down); 0 retries at once.
    #[arg(long, default_value_t = 0.0)]
    backoff_ms: f64,
    /// Spin only: iterations of the fixed loop.
    #[arg(long, default_value_t = 4_000_000)]
    spin_iterations: u64,
}

#[derive(Default)]
struct Tally {
    ok: Vec<f64>,
    refused: Vec<f64>,
    other: BTreeMap<String, u64>,
}

#[tokio::main]
async fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let req: PlanRequest = veer_lab::scenario::read_request(&args.request)?;
    let body = serde_json::to_vec(&req)?;
    let wire = convert::plan_request_out(req.clone());
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let workers = args.workers.unwrap_or(cores);
    let executor = (args.transport == Transport::InProcess)
        .then(|| {
            Executor::start(
                PoolSize {
                    workers,
                    queue: args.queue.unwrap_or(4 * workers),
                },
                ExecutorMetrics::default(),
            )
        })
        .transpose()?;
    let http = reqwest::Client::new();
    let grpc = if args.transport == Transport::Grpc {
        Some(PlannerClient::connect(format!("http://{}", args.grpc_addr)).await?)
    } else {
        None
    };
    let url = format!("http://{}/v1/plan", args.http_addr);
    let readyz = format!("http://{}/readyz", args.http_addr);
    let health = if args.transport == Transport::GrpcHealth {
        let channel =
            tonic::transport::Endpoint::from_shared(format!("http://{}", args.grpc_addr))?
                .connect()
                .await?;
        Some(tonic_health::pb::health_client::HealthClient::new(channel))
    } else {
        None
    };

    let sent = Arc::new(AtomicU64::new(0));
    let tally = Arc::new(Mutex::new(Tally::default()));
    let end = Instant::now() + Duration::from_secs_f64(args.duration);
    let started = Instant::now();
    let mut tasks = Vec::new();
    for _ in 0..args.concurrency.max(1) {
        let (sent, tally) = (sent.clone(), tally.clone());
        let (readyz, mut health) = (readyz.clone(), health.clone());
        let (http, mut grpc, url, body, wire, req, executor) = (
            http.clone(),
            grpc.clone(),
            url.clone(),
            body.clone(),
            wire.clone(),
            req.clone(),
            executor.clone(),
        );
        let requests = args.requests;
        let transport = args.transport;
        let backoff = Duration::from_secs_f64(args.backoff_ms.max(0.0) / 1e3);
        let spin_iterations = args.spin_iterations;
        tasks.push(tokio::spawn(async move {
            while Instant::now() < end && sent.fetch_add(1, Ordering::Relaxed) < requests {
                let t0 = Instant::now();
                let outcome: Result<(), String> = match transport {
                    Transport::Rest => match http
                        .post(&url)
                        .header("content-type", "application/json")
                        .body(body.clone())
                        .send()
                        .await
                    {
                        Ok(r) => {
                            let status = r.status().as_u16();
                            let _ = r.bytes().await;
                            if status == 200 {
                                Ok(())
                            } else {
                                Err(status.to_string())
                            }
                        }
                        Err(e) => Err(format!("transport: {e}")),
                    },
                    Transport::Grpc => match grpc.as_mut() {
                        Some(g) => g
                            .plan(wire.clone())
                            .await
                            .map(|_| ())
                            .map_err(|s| format!("{:?}", s.code())),
                        None => Err("no client".into()),
                    },
                    Transport::Readyz => match http.get(&readyz).send().await {
                        Ok(r) if r.status() == 200 => Ok(()),
                        Ok(r) => Err(r.status().as_u16().to_string()),
                        Err(e) => Err(format!("transport: {e}")),
                    },
                    Transport::GrpcHealth => match health.as_mut() {
                        Some(h) => h
                            .check(tonic_health::pb::HealthCheckRequest {
                                service: veer::grpc::SERVICE_NAME.into(),
                            })
                            .await
                            .map(|_| ())
                            .map_err(|s| format!("{:?}", s.code())),
                        None => Err("no client".into()),
                    },
                    Transport::InProcess => match executor.as_ref() {
                        Some(ex) => {
                            let req = req.clone();
                            ex.run(None, move |c| {
                                veer_core::engine::plan(&req, &Limits::default(), c)
                                    .map_err(veer::Error::from)
                            })
                            .await
                            .map(|_| ())
                            .map_err(|e| format!("{e:?}"))
                        }
                        None => Err("no executor".into()),
                    },
                    Transport::Spin => tokio::task::spawn_blocking(move || spin(spin_iterations))
                        .await
                        .map(|_| ())
                        .map_err(|e| format!("{e:?}")),
                };
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                let mut t = tally.lock().await;
                match outcome {
                    Ok(()) => t.ok.push(ms),
                    Err(code)
                        if code == "429" || code == "ResourceExhausted" || code == "Overloaded" =>
                    {
                        t.refused.push(ms);
                        drop(t);
                        if !backoff.is_zero() {
                            tokio::time::sleep(backoff).await;
                        }
                    }
                    Err(code) => *t.other.entry(code).or_default() += 1,
                }
            }
        }));
    }
    for t in tasks {
        t.await?;
    }
    let wall = started.elapsed().as_secs_f64();
    let mut t = tally.lock().await;
    t.ok.sort_by(f64::total_cmp);
    t.refused.sort_by(f64::total_cmp);
    let pct = veer_core::math::percentile;
    println!(
        "transport={:?} concurrency={} wall_s={wall:.2} ok={} throughput_per_s={:.1} p50_ms={:.3} p99_ms={:.3} max_ms={:.3} refused={} refused_p99_ms={:.3} errors={:?}",
        args.transport,
        args.concurrency,
        t.ok.len(),
        t.ok.len() as f64 / wall,
        pct(&t.ok, 0.5),
        pct(&t.ok, 0.99),
        t.ok.last().copied().unwrap_or(f64::NAN),
        t.refused.len(),
        pct(&t.refused, 0.99),
        t.other,
    );
    Ok(())
}

/// A fixed amount of arithmetic the optimiser cannot remove.
fn spin(iterations: u64) -> u64 {
    let mut x = 0x9E37_79B9_7F4A_7C15_u64;
    for i in 0..iterations {
        x = std::hint::black_box(x.rotate_left(5) ^ i).wrapping_mul(0x2545_F491_4F6C_DD1D);
    }
    x
}
