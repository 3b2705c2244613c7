//! veer's half of the peer benchmark (`bench/peers.sh`, BENCHMARKS.md §3): the seeded
//! static cases of `path_quality` (straight and bent global paths) planned in process with
//! the `default` and `paper` presets, each with the exact per-leg optimum, written as JSON
//! lines for `bench/peers_ompl.py` to plan with OMPL; then the moving-obstacle battery,
//! where only veer applies, summarised here.
//!
//! `cargo bench --bench peers -- --out FILE [--cases N] [--moving N]`

use veer_judge as support;

use std::io::Write;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use support::*;
use veer_core::engine::{self, Control};
use veer_core::model::{PlanRequest, PresetMsg, StatusMsg};
use veer_core::validate::Limits;

/// Plans `req` with `preset`: its status, length, plan time (ms) and whether the answer is
/// safe by the independent checker.
fn plan(req: &PlanRequest, preset: PresetMsg) -> serde_json::Value {
    let req = with_preset(req.clone(), preset);
    let t0 = Instant::now();
    let resp = engine::plan(&req, &Limits::default(), Control::none()).expect("valid request");
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let ok = resp.status != StatusMsg::Infeasible && worst_excess(&req, &resp) >= -1e-7;
    json!({"ok": ok, "length": resp.length, "ms": ms, "status": format!("{:?}", resp.status)})
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .cloned()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cases: u64 = arg(&args, "--cases")
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let moving: u64 = arg(&args, "--moving")
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let out = arg(&args, "--out").unwrap_or_else(|| "target/peers/cases.jsonl".into());
    if let Some(dir) = std::path::Path::new(&out).parent() {
        std::fs::create_dir_all(dir).expect("output directory");
    }
    let mut file = std::io::BufWriter::new(std::fs::File::create(&out).expect("output file"));
    for (shape, bent, seed) in [("straight", false, 4242), ("bent", true, 4343)] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for case in 0..cases {
            let req = static_case(&mut rng, case, bent);
            let polygons = polygons_of(&req.obstacles);
            let margin = req.uav.safety_distance;
            let path: Vec<P> = req.global_path.iter().map(|p| (p.x, p.y)).collect();
            let t0 = Instant::now();
            let optimum: Option<f64> = path
                .windows(2)
                .map(|l| shortest_safe_path(l[0], l[1], &polygons, margin))
                .sum();
            let optimum_ms = t0.elapsed().as_secs_f64() * 1e3;
            let line = json!({
                "set": shape, "case": case, "margin": margin, "path": path,
                "polygons": polygons, "optimum": optimum, "optimum_ms": optimum_ms,
                "veer": {
                    "default": plan(&req, PresetMsg::Default),
                    "paper": plan(&req, PresetMsg::Paper),
                },
            });
            writeln!(file, "{line}").expect("write");
        }
    }
    file.flush().expect("flush");
    println!("wrote {} static cases to {out}", 2 * cases);

    // Moving obstacles: the truth battery's cases (DESIGN §3.6), veer only.
    let (mut times, mut infeasible_times) = (Vec::new(), Vec::new());
    for seed in 0..moving {
        let case = truth::plan_case(seed);
        let t0 = Instant::now();
        let resp = engine::plan(&case.request, &Limits::default(), Control::none())
            .expect("valid request");
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        times.push(ms);
        if resp.status == StatusMsg::Infeasible {
            infeasible_times.push(ms);
        }
    }
    for v in [&mut times, &mut infeasible_times] {
        v.sort_by(f64::total_cmp);
    }
    println!(
        "moving battery, {moving} plans (`default`): median {:.1} ms, p95 {:.1} ms; {} infeasible, median {:.1} ms",
        percentile(&times, 0.5),
        percentile(&times, 0.95),
        infeasible_times.len(),
        percentile(&infeasible_times, 0.5),
    );
}
