//! A soak run (not CI): starts `veer serve`, finds its capacity for a mix of requests, then
//! offers 70 % of it for `--duration-s` (an hour by default): small and large plans, plans
//! of moving obstacles, invalid requests, slow gRPC plans that hit their deadline, and REST
//! clients that hang up mid-plan. Every few seconds it samples the server's RSS, open file
//! descriptors and threads and the interval's p99 latency; at the end it fits each series'
//! slope per hour (after a warm-up), writes `samples.csv` and `soak.svg` into `--out`, and
//! prints the slopes. `bench/soak.sh` runs it.
//!
//! ```text
//! cargo build --release && cargo run --release --example soak -- --duration-s 3600
//! ```

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use clap::Parser;
use plotters::prelude::*;
use veer::grpc::convert;
use veer::grpc::pb::planner_client::PlannerClient;
use veer_core::model::PlanRequest;

#[derive(Debug, Parser)]
struct Args {
    /// How long to soak, seconds.
    #[arg(long, default_value_t = 3600)]
    duration_s: u64,
    /// Sampling interval, seconds.
    #[arg(long, default_value_t = 5)]
    sample_s: u64,
    /// Fraction of the measured capacity to offer.
    #[arg(long, default_value_t = 0.7)]
    load: f64,
    /// The binary to soak.
    #[arg(long, default_value = "target/release/veer")]
    veer: std::path::PathBuf,
    /// Where `samples.csv` and `soak.svg` go.
    #[arg(long, default_value = "target/soak")]
    out: std::path::PathBuf,
}

const HTTP: &str = "127.0.0.1:18480";
const GRPC: &str = "127.0.0.1:18481";

/// One kind of request of the mix, with its share.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Small,
    Moving,
    Large,
    Invalid,
    SlowWithDeadline,
    Disconnect,
}

const MIX: [(Kind, u32); 6] = [
    (Kind::Small, 45),
    (Kind::Moving, 20),
    (Kind::Large, 10),
    (Kind::Invalid, 10),
    (Kind::SlowWithDeadline, 10),
    (Kind::Disconnect, 5),
];

fn scenario(name: &str) -> PlanRequest {
    veer_lab::scenario::read_request(&format!("scenarios/{name}")).expect("run from the repo")
}

struct Requests {
    small: PlanRequest,
    moving: PlanRequest,
    large: PlanRequest,
    slow: PlanRequest,
}

/// Sends one request of `kind`; the latency of a plan that was answered, else `None`.
async fn send(
    kind: Kind,
    r: &Requests,
    http: &reqwest::Client,
    grpc: &mut PlannerClient<tonic::transport::Channel>,
) -> Option<f64> {
    let started = Instant::now();
    let url = format!("http://{HTTP}/v1/plan");
    let ok = match kind {
        Kind::Small | Kind::Moving | Kind::Large => {
            let req = match kind {
                Kind::Small => &r.small,
                Kind::Moving => &r.moving,
                _ => &r.large,
            };
            http.post(&url)
                .json(req)
                .send()
                .await
                .is_ok_and(|a| a.status() == 200)
        }
        Kind::Invalid => {
            let _ = http
                .post(&url)
                .header("content-type", "application/json")
                .body(r#"{"global_path": [], "obstacles": [], "uav": {"speed": -1, "safety_distance": 1}}"#)
                .send()
                .await;
            false
        }
        Kind::SlowWithDeadline => {
            let mut call = tonic::Request::new(convert::plan_request_out(r.slow.clone()));
            call.set_timeout(Duration::from_millis(150));
            let _ = grpc.plan(call).await;
            false
        }
        Kind::Disconnect => {
            let _ = http
                .post(&url)
                .json(&r.slow)
                .timeout(Duration::from_millis(20))
                .send()
                .await;
            false
        }
    };
    ok.then(|| started.elapsed().as_secs_f64() * 1e3)
}

/// `VmRSS` (MiB), open descriptors and threads of process `pid`.
fn sample(pid: u32) -> (f64, usize, usize) {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    let field = |name: &str| -> f64 {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.split_whitespace().next()?.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).map_or(0, |d| d.count());
    (field("VmRSS:") / 1024.0, fds, field("Threads:") as usize)
}

/// Least-squares slope of `y` against `x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx > 0.0 { sxy / sxx } else { 0.0 }
}

#[tokio::main]
async fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    std::fs::create_dir_all(&args.out)?;
    let mut server = std::process::Command::new(&args.veer)
        .args(["serve", "--http-addr", HTTP, "--grpc-addr", GRPC])
        .env("VEER_LOG_FORMAT", "json")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()?;
    let pid = server.id();
    let http = reqwest::Client::new();
    while http
        .get(format!("http://{HTTP}/readyz"))
        .send()
        .await
        .map_or(true, |r| r.status() != 200)
    {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let mut slow = scenario("paper-5.1-large-static.json");
    slow.planner = slow.planner.map(|p| veer_core::model::PlannerMsg {
        generations: Some(50_000),
        stall_generations: Some(50_000),
        ..p
    });
    let requests = Arc::new(Requests {
        small: scenario("paper-5.1-small-static.json"),
        moving: scenario("paper-5.2-uniform-moving.json"),
        large: scenario("paper-5.1-large-static.json"),
        slow,
    });
    let grpc = PlannerClient::connect(format!("http://{GRPC}")).await?;
    let total: u32 = MIX.iter().map(|m| m.1).sum();
    let pick = move |k: u64| {
        let mut x = (k.wrapping_mul(2_654_435_761) % u64::from(total)) as u32;
        for (kind, share) in MIX {
            if x < share {
                return kind;
            }
            x -= share;
        }
        Kind::Small
    };

    // Capacity: the mix, closed loop at 4 clients per core for 10 s.
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let done = Arc::new(Mutex::new(0u64));
    let until = Instant::now() + Duration::from_secs(10);
    let mut tasks = Vec::new();
    for c in 0..4 * cores as u64 {
        let (r, h, mut g, done) = (requests.clone(), http.clone(), grpc.clone(), done.clone());
        tasks.push(tokio::spawn(async move {
            let mut k = c * 1_000_003;
            while Instant::now() < until {
                send(pick(k), &r, &h, &mut g).await;
                *done.lock().unwrap() += 1;
                k += 1;
            }
        }));
    }
    for t in tasks {
        t.await?;
    }
    let capacity = *done.lock().unwrap() as f64 / 10.0;
    let rate = capacity * args.load;
    println!("capacity {capacity:.1} requests/s for the mix; offering {rate:.1}/s");

    // The soak: requests at a fixed rate, each in its own task; samples every `sample_s`.
    let latencies = Arc::new(Mutex::new(Vec::<f64>::new()));
    let started = Instant::now();
    let end = started + Duration::from_secs(args.duration_s);
    let mut next_sample = started + Duration::from_secs(args.sample_s);
    let mut rows: Vec<(f64, f64, usize, usize, f64)> = Vec::new();
    let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / rate.max(0.1)));
    let mut k = 0u64;
    while Instant::now() < end {
        tick.tick().await;
        let (r, h, mut g, lat) = (
            requests.clone(),
            http.clone(),
            grpc.clone(),
            latencies.clone(),
        );
        let kind = pick(k);
        k += 1;
        tokio::spawn(async move {
            if let Some(ms) = send(kind, &r, &h, &mut g).await {
                lat.lock().unwrap().push(ms);
            }
        });
        if Instant::now() >= next_sample {
            next_sample += Duration::from_secs(args.sample_s);
            let mut v = std::mem::take(&mut *latencies.lock().unwrap());
            v.sort_by(f64::total_cmp);
            let p99 = veer_core::math::percentile(&v, 0.99);
            let (rss, fds, threads) = sample(pid);
            rows.push((started.elapsed().as_secs_f64(), rss, fds, threads, p99));
        }
    }
    let _ = server.kill();
    let _ = server.wait();

    let mut csv = String::from("t_s,rss_mib,fds,threads,p99_ms\n");
    for r in &rows {
        csv.push_str(&format!(
            "{:.1},{:.2},{},{},{:.2}\n",
            r.0, r.1, r.2, r.3, r.4
        ));
    }
    std::fs::write(args.out.join("samples.csv"), csv)?;
    // Slopes per hour, after a minute of warm-up.
    let warm: Vec<_> = rows
        .iter()
        .filter(|r| r.0 >= 60.0 && r.4.is_finite())
        .collect();
    let x: Vec<f64> = warm.iter().map(|r| r.0 / 3600.0).collect();
    // Each series by the sample field it reads.
    type Row = (f64, f64, usize, usize, f64);
    type Series = (&'static str, fn(&Row) -> f64);
    let series: [Series; 4] = [
        ("RSS, MiB", |r| r.1),
        ("open fds", |r| r.2 as f64),
        ("threads", |r| r.3 as f64),
        ("p99 latency, ms", |r| r.4),
    ];
    println!(
        "{} samples over {:.0} s; slope per hour after the first minute:",
        rows.len(),
        started.elapsed().as_secs_f64()
    );
    for (name, field) in &series {
        let y: Vec<f64> = warm.iter().map(|r| field(r)).collect();
        let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
        println!("  {name}: mean {mean:.2}, slope {:+.3}/h", slope(&x, &y));
    }
    let svg = args.out.join("soak.svg");
    let root = SVGBackend::new(&svg, (900, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let t_max = rows.last().map_or(1.0, |r| r.0);
    for (area, (name, field)) in root.split_evenly((4, 1)).iter().zip(&series) {
        let values: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.0, field(r)))
            .filter(|p| p.1.is_finite())
            .collect();
        let hi = values.iter().map(|p| p.1).fold(1.0, f64::max) * 1.2;
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .caption(*name, ("sans-serif", 14))
            .x_label_area_size(24)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..t_max, 0.0..hi)?;
        chart.configure_mesh().x_desc("seconds").draw()?;
        chart.draw_series(LineSeries::new(values, &BLUE))?;
    }
    root.present()?;
    println!(
        "wrote {} and soak.svg",
        args.out.join("samples.csv").display()
    );
    Ok(())
}
