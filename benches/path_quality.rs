//! Path quality against the exact shortest safe path: the article's static
//! scenarios without wind and two seeded sets of random static cases (convex and concave
//! polygons, 1–5 obstacles; straight and bent global paths), planned with the `paper` and
//! the `default` preset.
//!
//! Reports, per preset: success rate (a safe `clear` or `replanned` answer wherever the
//! visibility graph finds a safe path), the median and 95th percentile of detour length /
//! shortest safe path between the same entry and exit, `converged_at`, and plan time.
//!
//! `cargo bench --bench path_quality` (add `-- --cases N` for another case count).

use veer_judge as support;

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use support::*;
use veer_core::engine::{self, Control};
use veer_core::model::{PlanRequest, PresetMsg, StatusMsg};
use veer_core::validate::Limits;

struct Outcome {
    success: bool,
    ratio: Option<f64>,
    /// The whole path's length over the shortest safe path that visits every waypoint
    /// (per leg): unlike the window ratio, it does not depend on where the windows were put.
    whole: Option<f64>,
    converged_at: Vec<u32>,
    generations: Vec<u32>,
    ms: f64,
}

/// Plans `req` and compares each window's detour with the shortest safe path.
fn run(req: &PlanRequest) -> Outcome {
    let polygons = polygons_of(&req.obstacles);
    let margin = req.uav.safety_distance;
    // The best path that still visits every waypoint: the shortest safe path per leg.
    let shortest: Option<f64> = req
        .global_path
        .windows(2)
        .map(|l| shortest_safe_path((l[0].x, l[0].y), (l[1].x, l[1].y), &polygons, margin))
        .sum();
    let exists = shortest.is_some();
    let t0 = Instant::now();
    let resp = engine::plan(req, &Limits::default(), Control::none()).expect("valid request");
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let safe = worst_excess(req, &resp) >= -1e-7;
    let answered = matches!(resp.status, StatusMsg::Clear | StatusMsg::Replanned) && safe;
    let path: Vec<P> = resp.path.iter().map(|p| (p.x, p.y)).collect();
    let mut ratio: Option<f64> = None;
    if resp.status == StatusMsg::Replanned {
        for w in &resp.windows {
            let (e, x) = ((w.entry.x, w.entry.y), (w.exit.x, w.exit.y));
            let (Some(i), Some(j)) = (
                path.iter().position(|p| norm(sub(*p, e)) < 1e-9),
                path.iter().position(|p| norm(sub(*p, x)) < 1e-9),
            ) else {
                continue;
            };
            let ours: f64 = path[i..=j].windows(2).map(|s| norm(sub(s[1], s[0]))).sum();
            if let Some(best) = shortest_safe_path(e, x, &polygons, margin) {
                let r = ours / best;
                ratio = Some(ratio.map_or(r, |w: f64| w.max(r)));
            }
        }
    }
    let whole = (resp.status == StatusMsg::Replanned)
        .then(|| shortest.map(|best| resp.length / best))
        .flatten();
    Outcome {
        whole,
        success: if exists {
            answered
        } else {
            resp.status == StatusMsg::Infeasible || answered
        },
        ratio,
        converged_at: resp.windows.iter().map(|w| w.converged_at).collect(),
        generations: resp.windows.iter().map(|w| w.generations).collect(),
        ms,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cases: u64 = args
        .iter()
        .position(|a| a == "--cases")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(240);

    println!("## Article static scenarios, no wind\n");
    println!("| scenario | preset | status ok | detour / shortest | converged_at | ms |");
    println!("|---|---|---|---|---|---|");
    for name in ["paper-5.1-small-static.json", "paper-5.1-large-static.json"] {
        let (mut req, _) = load_scenario(name);
        req.wind = None;
        for (label, preset) in [("paper", PresetMsg::Paper), ("default", PresetMsg::Default)] {
            let o = run(&with_preset(req.clone(), preset));
            println!(
                "| {name} | {label} | {} | {:.4} | {:?} | {:.1} |",
                o.success,
                o.ratio.unwrap_or(f64::NAN),
                o.converged_at,
                o.ms
            );
        }
    }

    println!("\n## {cases} random static cases per path shape (1–5 convex or concave obstacles)\n");
    println!(
        "| path | preset | success | replanned | median ratio | p95 ratio | worst | whole path median / p95 / worst | median converged_at | median generations | median ms | p95 ms |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let sets = [("straight", false, 4242), ("bent", true, 4343)];
    for ((shape, bent, seed), (label, preset)) in sets.iter().flat_map(|s| {
        [("paper", PresetMsg::Paper), ("default", PresetMsg::Default)].map(|p| (*s, p))
    }) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut ok, mut ratios, mut conv, mut gens, mut ms) =
            (0, Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut failures = Vec::new();
        let mut wholes = Vec::new();
        for case in 0..cases {
            let req = with_preset(static_case(&mut rng, case, bent), preset);
            let o = run(&req);
            if o.success {
                ok += 1;
            } else {
                failures.push(case);
            }
            let bad = o.ratio.is_some_and(|r| r > 1.03) || o.whole.is_some_and(|r| r > 1.01);
            if std::env::var("VEER_SHOW_BAD").is_ok() && bad {
                println!(
                    "case {shape} {case}: ratio {:.4} whole {:.4} {}",
                    o.ratio.unwrap_or(0.0),
                    o.whole.unwrap_or(0.0),
                    serde_json::to_string(&req).unwrap_or_default()
                );
            }
            ratios.extend(o.ratio);
            wholes.extend(o.whole);
            conv.extend(o.converged_at.iter().map(|c| f64::from(*c)));
            gens.extend(o.generations.iter().map(|g| f64::from(*g)));
            ms.push(o.ms);
        }
        for v in [&mut ratios, &mut wholes, &mut conv, &mut gens, &mut ms] {
            v.sort_by(f64::total_cmp);
        }
        println!(
            "| {shape} | {label} | {ok}/{cases} ({:.1} %) | {} | {:.4} | {:.4} | {:.4} | {:.4} / {:.4} / {:.4} | {} | {} | {:.2} | {:.2} |",
            100.0 * ok as f64 / cases as f64,
            ratios.len(),
            percentile(&ratios, 0.5),
            percentile(&ratios, 0.95),
            ratios.last().copied().unwrap_or(f64::NAN),
            percentile(&wholes, 0.5),
            percentile(&wholes, 0.95),
            wholes.last().copied().unwrap_or(f64::NAN),
            percentile(&conv, 0.5),
            percentile(&gens, 0.5),
            percentile(&ms, 0.5),
            percentile(&ms, 0.95),
        );
        if !failures.is_empty() {
            println!("\n{shape} {label}: failed cases {failures:?}\n");
        }
    }
}
