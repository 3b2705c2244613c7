//! Fleets sharing one airspace (DESIGN §5.7): plan time, deconfliction and the speed-up
//! over the sequential priority planner that came before, with the judge's own separation
//! checker, for 10 to 500 UAVs.
//!
//! `cargo bench --bench fleet`. `VEER_FLEET_RUNS=N` fleets per size (default 10; 5 at 100
//! UAVs and more); `VEER_FLEET_SEQUENTIAL_MAX=N` the largest fleet also planned
//! sequentially (default 100: at 500 UAVs one sequential fleet takes minutes);
//! `VEER_FLEET_SIZES=50,100` the fleet sizes; `VEER_FLEET_PLOT=docs/fleet-scaling.svg` draws
//! plan time against fleet size there. Then crowded depots (`depot_fleet`):
//! `VEER_FLEET_DEPOTS=N` fleets per size (default 10), UAVs `infeasible` without leeway, with
//! up to 30 s of delay, down to half speed, and both, for 20 UAVs leaving and for 40 half
//! leaving, half returning.
use veer_judge as support;

use std::time::Instant;

use plotters::prelude::*;
use support::fleet::{
    airspace_diameter, airspace_fleet, depot_fleet, pairs_too_close, sequential_fleet, with_leeway,
};
use support::{env_or, percentile};
use veer_core::engine::Control;
use veer_core::model::{FleetPlanRequest, PathPointMsg, PlanResponse, StatusMsg};
use veer_core::validate::Limits;

fn length(path: &[PathPointMsg]) -> f64 {
    path.windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum()
}

/// Plan times at one fleet size, ms.
struct SizeTimes {
    uavs: f64,
    p50: f64,
    p95: f64,
    sequential_p50: Option<f64>,
}

/// A chart's points, (x, y).
type Points = Vec<(f64, f64)>;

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
    let mut curve: Vec<SizeTimes> = Vec::new();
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
        curve.push(SizeTimes {
            uavs: n as f64,
            p50: percentile(&ms, 0.5),
            p95: percentile(&ms, 0.95),
            sequential_p50: (!seq_ms.is_empty()).then(|| percentile(&seq_ms, 0.5)),
        });
    }
    if let Ok(path) = std::env::var("VEER_FLEET_PLOT") {
        match plot(&path, &curve) {
            Ok(()) => println!("\nplan time against fleet size drawn in {path}"),
            Err(e) => println!("\nno plot: {e}"),
        }
    }
    depots(&limits);
}

/// Crowded depots: UAVs `infeasible` without leeway and with each kind of it, the UAVs
/// retimed, pairs too close by the judge, and plan time.
fn depots(limits: &Limits) {
    let runs = env_or("VEER_FLEET_DEPOTS", 10);
    println!();
    println!(
        "| UAVs at one depot | fleets | leeway | UAVs infeasible | delayed | slowed | pairs too close | `deconflicted` wrong | plan ms p50 / max |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let kinds: [(&str, Option<f64>, Option<f64>); 4] = [
        ("none", None, None),
        ("up to 30 s of delay", Some(30.0), None),
        ("down to half speed", None, Some(0.5)),
        ("both", Some(30.0), Some(0.5)),
    ];
    for (n, returning) in [(20, false), (40, true)] {
        for (name, delay, speed) in kinds {
            let (mut inf, mut delayed, mut slowed, mut close, mut wrong) = (0, 0, 0, 0, 0);
            let mut ms = Vec::new();
            for seed in 0..runs {
                let v = with_leeway(depot_fleet(7000 + seed, n, returning), delay, speed);
                let req: FleetPlanRequest = serde_json::from_value(v).expect("a fleet");
                let started = Instant::now();
                let resp = veer_core::fleet::plan(&req, limits, Control::none()).expect("valid");
                ms.push(started.elapsed().as_secs_f64() * 1e3);
                let plans: Vec<&PlanResponse> = resp.uavs.iter().map(|u| &u.plan).collect();
                let bad = infeasible(&plans);
                inf += bad;
                delayed += resp.uavs.iter().filter(|u| u.delay_s.is_some()).count();
                slowed += resp.uavs.iter().filter(|u| u.speed.is_some()).count();
                let paths: Vec<Vec<PathPointMsg>> = plans.iter().map(|p| p.path.clone()).collect();
                let too_close = pairs_too_close(&paths, &|_| 5.0, 15.0);
                close += too_close;
                wrong += usize::from(resp.deconflicted != (bad == 0 && too_close == 0));
            }
            ms.sort_by(f64::total_cmp);
            let flows = if returning {
                "half leaving, half returning"
            } else {
                "all leaving"
            };
            println!(
                "| {n}, {flows} | {runs} | {name} | {inf} of {} | {delayed} | {slowed} | {close} | {wrong} | {:.0} / {:.0} |",
                n as u64 * runs,
                percentile(&ms, 0.5),
                ms.last().copied().unwrap_or(0.0),
            );
        }
    }
}

/// Plan time p50 and p95 against fleet size, log-log, with the sequential planner's p50
/// and the targets.
fn plot(path: &str, curve: &[SizeTimes]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let root = SVGBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let x_max = curve.iter().map(|c| c.uavs).fold(10.0, f64::max) * 1.3;
    let y_max = curve
        .iter()
        .flat_map(|c| [c.p95, c.sequential_p50.unwrap_or(0.0)])
        .fold(1000.0, f64::max)
        * 1.5;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Fleet plan time against fleet size (2 threads)",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d((8.0..x_max).log_scale(), (5.0..y_max).log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_desc("UAVs in the fleet")
        .y_desc("plan time, ms")
        .draw()
        .map_err(|e| err(&e))?;
    let p50: Points = curve.iter().map(|c| (c.uavs, c.p50)).collect();
    let p95: Points = curve.iter().map(|c| (c.uavs, c.p95)).collect();
    let sequential: Points = curve
        .iter()
        .filter_map(|c| Some((c.uavs, c.sequential_p50?)))
        .collect();
    let series = [
        ("p50", p50, BLUE),
        ("p95", p95, CYAN),
        ("sequential planner, p50", sequential, RED),
    ];
    for (name, data, color) in series {
        chart
            .draw_series(LineSeries::new(data.clone(), color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(data.into_iter().map(|p| Circle::new(p, 3, color.filled())))
            .map_err(|e| err(&e))?;
    }
    let targets = [(50.0, 100.0), (100.0, 300.0), (500.0, 2000.0)];
    chart
        .draw_series(
            targets
                .iter()
                .map(|&p| TriangleMarker::new(p, 6, BLACK.filled())),
        )
        .map_err(|e| err(&e))?
        .label("target p50")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, BLACK.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}
