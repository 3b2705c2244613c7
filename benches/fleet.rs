//! Fleets sharing one airspace (DESIGN §5.7): plan time, deconfliction and the speed-up
//! over the sequential priority planner that came before, with the judge's own separation
//! checker, for 10 to 500 UAVs.
//!
//! `cargo bench --bench fleet`. `VEER_FLEET_RUNS=N` fleets per size (default 10; 5 at 100
//! UAVs and more); `VEER_FLEET_SEQUENTIAL_MAX=N` the largest fleet also planned
//! sequentially (default 100: at 500 UAVs one sequential fleet takes minutes);
//! `VEER_FLEET_SIZES=50,100` the fleet sizes.
use veer_judge as support;

use std::time::Instant;

use support::fleet::{airspace_diameter, airspace_fleet, pairs_too_close, sequential_fleet};
use support::{env_or, percentile};
use veer_core::engine::Control;
use veer_core::model::{FleetPlanRequest, PathPointMsg, PlanResponse, StatusMsg};
use veer_core::validate::Limits;

fn length(path: &[PathPointMsg]) -> f64 {
    path.windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum()
}

fn infeasible(plans: &[&PlanResponse]) -> usize {
    plans
        .iter()
        .filter(|p| p.status == StatusMsg::Infeasible)
        .count()
}

fn main() {
    let runs = env_or("VEER_FLEET_RUNS", 10);
    let sequential_max = env_or("VEER_FLEET_SEQUENTIAL_MAX", 100) as usize;
    let limits = Limits {
        max_fleet: 1000,
        ..Limits::default()
    };
    println!(
        "fleet planning on {} threads; the sequential baseline up to {sequential_max} UAVs",
        rayon::current_num_threads()
    );
    println!();
    println!(
        "| UAVs | airspace | fleets | deconflicted (sequential) | UAVs infeasible (sequential) | pairs too close | `deconflicted` wrong | plan ms p50 / p95 / max | sequential ms p50 | speed-up, median | path length / sequential: median, UAVs within 1 % |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let sizes: Vec<usize> = std::env::var("VEER_FLEET_SIZES")
        .ok()
        .map(|v| v.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![10, 20, 50, 100, 200, 500]);
    for n in sizes {
        let runs = if n >= 100 { runs.min(5) } else { runs };
        let (mut ms, mut seq_ms, mut speedup, mut ratio) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let (mut clean, mut seq_clean, mut inf, mut seq_inf, mut close, mut wrong) =
            (0, 0, 0, 0, 0, 0);
        for seed in 0..runs {
            let v = airspace_fleet(1000 * n as u64 + seed, n);
            let req: FleetPlanRequest = serde_json::from_value(v.clone()).expect("a fleet");
            let started = Instant::now();
            let resp = veer_core::fleet::plan(&req, &limits, Control::none()).expect("valid");
            let f = started.elapsed().as_secs_f64() * 1e3;
            ms.push(f);
            clean += usize::from(resp.deconflicted);
            let plans: Vec<&PlanResponse> = resp.uavs.iter().map(|u| &u.plan).collect();
            let bad = infeasible(&plans);
            inf += bad;
            let paths: Vec<Vec<PathPointMsg>> = plans.iter().map(|p| p.path.clone()).collect();
            let too_close = pairs_too_close(&paths, &|_| 5.0, 15.0);
            close += too_close;
            wrong += usize::from(resp.deconflicted != (bad == 0 && too_close == 0));
            if n <= sequential_max {
                let started = Instant::now();
                let seq = sequential_fleet(&v, &limits);
                let s = started.elapsed().as_secs_f64() * 1e3;
                seq_ms.push(s);
                speedup.push(s / f);
                let seq_plans: Vec<&PlanResponse> = seq.iter().collect();
                let seq_bad = infeasible(&seq_plans);
                seq_inf += seq_bad;
                let seq_paths: Vec<Vec<PathPointMsg>> =
                    seq.iter().map(|p| p.path.clone()).collect();
                seq_clean +=
                    usize::from(seq_bad == 0 && pairs_too_close(&seq_paths, &|_| 5.0, 15.0) == 0);
                for (a, b) in paths.iter().zip(&seq_paths) {
                    if a.len() > 1 && b.len() > 1 {
                        ratio.push(length(a) / length(b));
                    }
                }
            }
        }
        for v in [&mut ms, &mut seq_ms, &mut speedup, &mut ratio] {
            v.sort_by(f64::total_cmp);
        }
        let (seq, seq_p50, up, lengths) = if seq_ms.is_empty() {
            (
                "—".to_string(),
                "—".to_string(),
                "—".to_string(),
                "—".to_string(),
            )
        } else {
            let within = ratio.iter().filter(|r| (*r - 1.0).abs() <= 0.01).count();
            (
                format!("{seq_clean}; {seq_inf}"),
                format!("{:.0}", percentile(&seq_ms, 0.5)),
                format!("{:.1}×", percentile(&speedup, 0.5)),
                format!(
                    "{:.4}, {:.1} %",
                    percentile(&ratio, 0.5),
                    100.0 * within as f64 / ratio.len().max(1) as f64
                ),
            )
        };
        let (seq_clean_s, seq_inf_s) = seq.split_once("; ").unwrap_or(("—", "—"));
        println!(
            "| {n} | {:.1} km | {runs} | {clean} ({seq_clean_s}) | {inf} ({seq_inf_s}) | {close} | {wrong} | {:.0} / {:.0} / {:.0} | {seq_p50} | {up} | {lengths} |",
            airspace_diameter(n) / 1000.0,
            percentile(&ms, 0.5),
            percentile(&ms, 0.95),
            ms.last().copied().unwrap_or(0.0),
        );
    }
}
