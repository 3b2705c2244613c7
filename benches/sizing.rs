//! Sizing (README "Sizing"): how many plans one core of a replica answers for the requests a
//! fleet really sends, and what that means for 100, 1,000 and 10,000 UAVs replanning once a
//! second.
//!
//! The requests are the replans of closed-loop encounters (`crates/veer-lab/src/encounters.rs`:
//! a 600 m mission meeting one tracked target, replanning every second with
//! `previous_plan`), split into the ones answered `clear` (nothing in the way) and the rest
//! (a detour, kept or new, or an escape), plus the article's small static scenario. One
//! `veer serve --workers 1` runs pinned to CPU 0 and this process (the clients) to CPU 1, so
//! the server has exactly one core; 4 clients keep it busy in closed loop over REST, then
//! over gRPC. The server's CPU time is read from `/proc`, so a figure is plans per second
//! of CPU, whatever the clients cost.
//!
//! `cargo bench --bench sizing` (about 4 minutes on 2 cores); `VEER_SIZING_ENCOUNTERS=N`
//! (default 100) and `VEER_SIZING_SECONDS=S` (default 15 per run) change its size.
use veer_judge as support;

use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use support::{env_or, percentile};
use veer::grpc::convert;
use veer::grpc::pb::planner_client::PlannerClient;
use veer_core::model::{PlanRequest, StatusMsg};
use veer_lab::encounters::encounter;

const HTTP: &str = "127.0.0.1:18580";
const GRPC: &str = "127.0.0.1:18581";
/// Clients in closed loop: enough to keep one worker busy, within its admission queue.
const CLIENTS: usize = 4;
/// The autoscaler's CPU target (`deploy/kubernetes/autoscaling.yaml`).
const TARGET_UTILISATION: f64 = 0.7;
/// Cores per replica (the Deployment's CPU limit).
const CORES_PER_REPLICA: f64 = 2.0;

/// A set of requests, each once as JSON and once as the gRPC message.
struct Set {
    name: &'static str,
    json: Vec<Vec<u8>>,
    proto: Vec<veer::grpc::pb::PlanRequest>,
    /// Mean in-process plan time, ms (one thread, no transport).
    in_process_ms: f64,
}

impl Set {
    fn new(name: &'static str, requests: &[PlanRequest], in_process_ms: f64) -> Self {
        Set {
            name,
            json: requests
                .iter()
                .map(|r| serde_json::to_vec(r).unwrap_or_default())
                .collect(),
            proto: requests
                .iter()
                .map(|r| convert::plan_request_out(r.clone()))
                .collect(),
            in_process_ms,
        }
    }

    /// The requests of `replans` (each with its in-process plan time, ms) that `keep` picks.
    fn of(
        name: &'static str,
        replans: &[(PlanRequest, f64, bool)],
        keep: impl Fn(bool) -> bool,
    ) -> Self {
        let (requests, ms): (Vec<PlanRequest>, Vec<f64>) = replans
            .iter()
            .filter(|(_, _, clear)| keep(*clear))
            .map(|(r, ms, _)| (r.clone(), *ms))
            .unzip();
        let mean = ms.iter().sum::<f64>() / ms.len().max(1) as f64;
        Set::new(name, &requests, mean)
    }
}

/// What one run measured.
struct Measured {
    answered: usize,
    other: usize,
    wall_s: f64,
    cpu_s: f64,
    p50_ms: f64,
    p99_ms: f64,
}

/// User plus system CPU seconds of process `pid`, all its threads.
fn cpu_seconds(pid: u32, ticks_per_s: f64) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    // Fields after the command name, which is in parentheses and may hold spaces.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name.
    let ticks = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(u), Some(s)) => (u + s) / ticks_per_s,
        _ => f64::NAN,
    }
}

/// Runs `CLIENTS` closed-loop clients over `set` for `seconds`, after a 2 s warm-up.
async fn measure(set: &Arc<Set>, grpc: bool, seconds: f64, pid: u32, ticks: f64) -> Measured {
    let http = reqwest::Client::new();
    let channel = PlannerClient::connect(format!("http://{GRPC}"))
        .await
        .expect("the server's gRPC port");
    let run = |until: Instant, record: bool| {
        let tally = Arc::new(Mutex::new((Vec::<f64>::new(), 0usize)));
        let tasks: Vec<_> = (0..CLIENTS)
            .map(|c| {
                let (set, http, mut channel, tally) =
                    (set.clone(), http.clone(), channel.clone(), tally.clone());
                tokio::spawn(async move {
                    let n = set.json.len();
                    let mut k = c * n / CLIENTS;
                    while Instant::now() < until {
                        let t0 = Instant::now();
                        let ok = if grpc {
                            channel.plan(set.proto[k % n].clone()).await.is_ok()
                        } else {
                            match http
                                .post(format!("http://{HTTP}/v1/plan"))
                                .header("content-type", "application/json")
                                .body(set.json[k % n].clone())
                                .send()
                                .await
                            {
                                Ok(r) => r.status() == 200 && r.bytes().await.is_ok(),
                                Err(_) => false,
                            }
                        };
                        let ms = t0.elapsed().as_secs_f64() * 1e3;
                        if record {
                            let mut t = tally.lock().expect("tally");
                            if ok { t.0.push(ms) } else { t.1 += 1 }
                        }
                        k += 1;
                    }
                })
            })
            .collect();
        (tasks, tally)
    };
    let (warm, _) = run(Instant::now() + Duration::from_secs(2), false);
    for t in warm {
        let _ = t.await;
    }
    let cpu0 = cpu_seconds(pid, ticks);
    let started = Instant::now();
    let (tasks, tally) = run(started + Duration::from_secs_f64(seconds), true);
    for t in tasks {
        let _ = t.await;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let cpu_s = cpu_seconds(pid, ticks) - cpu0;
    let (mut ms, other) = std::mem::take(&mut *tally.lock().expect("tally"));
    ms.sort_by(f64::total_cmp);
    Measured {
        answered: ms.len(),
        other,
        wall_s,
        cpu_s,
        p50_ms: percentile(&ms, 0.5),
        p99_ms: percentile(&ms, 0.99),
    }
}

/// Pins process `pid` (all its threads) to `cpu`; false when that cannot be done.
fn pin(pid: u32, cpu: usize) -> bool {
    Command::new("taskset")
        .args(["-a", "-p", "-c", &cpu.to_string(), &pid.to_string()])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn main() {
    let encounters = env_or("VEER_SIZING_ENCOUNTERS", 100);
    let seconds = env_or("VEER_SIZING_SECONDS", 15) as f64;
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let pinned = cores >= 2 && pin(std::process::id(), 1);

    // The fleet's requests: every replan of the encounters, as the vehicle sent it, with the
    // simulator's own timing of its plan and whether it was answered `clear`.
    let mut replans: Vec<(PlanRequest, f64, bool)> = Vec::new();
    for seed in 0..encounters {
        let (_, _, mut s) = encounter(seed);
        s.send_previous_plan = true;
        let run = veer_lab::simulate::run(&s).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        for (replan, request) in run.log.iter().zip(run.requests) {
            replans.push((
                request,
                replan.elapsed_ms,
                replan.status == StatusMsg::Clear,
            ));
        }
    }
    let quiet = replans.iter().filter(|r| r.2).count();
    let small = veer_lab::scenario::read_request("scenarios/paper-5.1-small-static.json")
        .expect("run from the repository");
    // One request: timed over 200 plans.
    let started = Instant::now();
    let limits = veer_core::validate::Limits::default();
    for _ in 0..200 {
        let _ = veer_core::engine::plan(&small, &limits, veer_core::engine::Control::none());
    }
    let small_ms = started.elapsed().as_secs_f64() * 1e3 / 200.0;
    let sets = [
        Arc::new(Set::of("encounter replans, all", &replans, |_| true)),
        Arc::new(Set::of(
            "encounter replans answered clear",
            &replans,
            |clear| clear,
        )),
        Arc::new(Set::of(
            "encounter replans detouring or escaping",
            &replans,
            |clear| !clear,
        )),
        Arc::new(Set::new("article small static", &[small], small_ms)),
    ];

    let veer_bin = env!("CARGO_BIN_EXE_veer");
    let mut server = if pinned {
        let mut c = Command::new("taskset");
        c.args(["-c", "0", veer_bin]);
        c
    } else {
        Command::new(veer_bin)
    };
    let mut server = server
        .args([
            "serve",
            "--workers",
            "1",
            "--http-addr",
            HTTP,
            "--grpc-addr",
            GRPC,
        ])
        .env("VEER_LOG_FORMAT", "json")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("veer serve");
    let pid = server.id();
    let ticks = Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
        .unwrap_or(100.0);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    let rows: Vec<(usize, bool, Measured)> = rt.block_on(async {
        let http = reqwest::Client::new();
        while http
            .get(format!("http://{HTTP}/readyz"))
            .send()
            .await
            .map_or(true, |r| r.status() != 200)
        {
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let mut rows = Vec::new();
        for (i, set) in sets.iter().enumerate() {
            for grpc in [false, true] {
                rows.push((i, grpc, measure(set, grpc, seconds, pid, ticks).await));
            }
        }
        rows
    });
    let _ = server.kill();
    let _ = server.wait();

    println!(
        "sizing: {encounters} encounters ({} replans: {} clear, {} detouring or escaping); {}; {CLIENTS} clients, {seconds} s per run",
        replans.len(),
        quiet,
        replans.len() - quiet,
        if pinned {
            "server on CPU 0 with 1 worker, clients on CPU 1"
        } else {
            "NOT pinned (fewer than 2 cores or no taskset): figures include the clients"
        }
    );
    println!();
    println!(
        "| requests | in-process ms per plan | transport | answered per s | server CPU ms per plan | plans per CPU-second | p50 / p99 ms | not answered |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut per_plan_ms = vec![0.0f64; sets.len()];
    for (i, grpc, m) in &rows {
        let cpu_ms = m.cpu_s * 1e3 / m.answered.max(1) as f64;
        per_plan_ms[*i] = per_plan_ms[*i].max(cpu_ms);
        println!(
            "| {} | {:.2} | {} | {:.1} | {:.2} | {:.0} | {:.1} / {:.1} | {} |",
            sets[*i].name,
            sets[*i].in_process_ms,
            if *grpc { "gRPC" } else { "REST" },
            m.answered as f64 / m.wall_s,
            cpu_ms,
            1e3 / cpu_ms,
            m.p50_ms,
            m.p99_ms,
            m.other,
        );
    }
    println!();
    println!(
        "Cores and {CORES_PER_REPLICA}-core replicas for UAVs replanning at 1 Hz, at {:.0} % CPU (the slower transport's CPU per plan):",
        TARGET_UTILISATION * 100.0
    );
    println!();
    println!("| every UAV sends | 100 UAVs | 1,000 UAVs | 10,000 UAVs |");
    println!("|---|---|---|---|");
    for (i, set) in sets.iter().enumerate().take(3) {
        let cells: Vec<String> = [100.0, 1_000.0, 10_000.0]
            .iter()
            .map(|n| {
                let cores = n * per_plan_ms[i] / 1e3 / TARGET_UTILISATION;
                let replicas = (cores / CORES_PER_REPLICA).ceil().max(2.0);
                format!("{cores:.1} cores, {replicas:.0} replicas")
            })
            .collect();
        println!("| {} | {} |", set.name, cells.join(" | "));
    }
}
