//! Fleet planning against planning each UAV alone (DESIGN §5.7): time, and how many fleets
//! come out deconflicted, for 2, 5, 10 and 20 UAVs.
//!
//! `cargo bench --bench fleet` (40 fleets per size); `VEER_FLEET_RUNS=N` changes the count.
use veer_judge as support;

use std::time::Instant;

use serde_json::json;
use support::fleet::{random_fleet, sampled_separation};
use support::{env_or, percentile};
use veer_core::engine::{self, Control};
use veer_core::model::{FleetPlanRequest, PlanRequest, StatusMsg};
use veer_core::validate::Limits;

fn main() {
    let runs = env_or("VEER_FLEET_RUNS", 40);
    let limits = Limits::default();
    println!("fleet planning, {runs} random fleets per size, one thread");
    println!();
    println!(
        "| UAVs | fleet plan ms, median / p95 | N individual plans ms, median / p95 | fleet / individual (median of ratios) | fleets deconflicted | of the individual plans, fleets with no pair too close | UAVs infeasible in the fleet / alone |"
    );
    println!("|---|---|---|---|---|---|---|");
    for n in [2usize, 5, 10, 20] {
        let (mut fleet_ms, mut alone_ms, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
        let (mut clean, mut alone_clean, mut inf_fleet, mut inf_alone) = (0, 0, 0, 0);
        for seed in 0..runs {
            let v = random_fleet(1000 * n as u64 + seed, n);
            let req: FleetPlanRequest = serde_json::from_value(v.clone()).expect("a fleet");
            let started = Instant::now();
            let resp = veer_core::fleet::plan(&req, &limits, Control::none()).expect("valid");
            let f = started.elapsed().as_secs_f64() * 1e3;
            clean += usize::from(resp.deconflicted);
            inf_fleet += resp
                .uavs
                .iter()
                .filter(|u| u.plan.status == StatusMsg::Infeasible)
                .count();
            let started = Instant::now();
            let alone: Vec<_> = (0..n)
                .map(|k| {
                    let u = &v["uavs"][k];
                    let one: PlanRequest = serde_json::from_value(json!({
                        "global_path": u["global_path"], "obstacles": v["obstacles"],
                        "uav": u["uav"], "planner": v["planner"]
                    }))
                    .expect("a request");
                    engine::plan(&one, &limits, Control::none()).expect("valid")
                })
                .collect();
            let a = started.elapsed().as_secs_f64() * 1e3;
            inf_alone += alone
                .iter()
                .filter(|r| r.status == StatusMsg::Infeasible)
                .count();
            let need = |k: usize| {
                v["uavs"][k]["uav"]["safety_distance"]
                    .as_f64()
                    .unwrap_or(0.0)
            };
            let too_close = (0..n).any(|i| {
                (i + 1..n).any(|j| {
                    !alone[i].path.is_empty()
                        && !alone[j].path.is_empty()
                        && sampled_separation(&alone[i].path, &alone[j].path) < need(i) + need(j)
                })
            });
            alone_clean += usize::from(!too_close);
            fleet_ms.push(f);
            alone_ms.push(a);
            ratio.push(f / a);
        }
        for v in [&mut fleet_ms, &mut alone_ms, &mut ratio] {
            v.sort_by(f64::total_cmp);
        }
        println!(
            "| {n} | {:.1} / {:.1} | {:.1} / {:.1} | {:.2} | {clean} of {runs} | {alone_clean} of {runs} | {inf_fleet} / {inf_alone} |",
            percentile(&fleet_ms, 0.5),
            percentile(&fleet_ms, 0.95),
            percentile(&alone_ms, 0.5),
            percentile(&alone_ms, 0.95),
            percentile(&ratio, 0.5),
        );
    }
}
