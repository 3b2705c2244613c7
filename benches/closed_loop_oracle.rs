//! The closed loop's frontier (DESIGN §10): the same encounters flown with veer's own
//! prediction and with two oracles' predictions sent in its place, under the same rule and
//! the same planner, so that what the oracles fly is the best a prediction from these
//! tracks can buy.
//!
//! - *mixture*: told the sensor's true noise, not the kind of motion
//!   (`veer_judge::truth::mixture_prediction`);
//! - *straight*: told the noise and that the target flies straight at constant speed (the
//!   least-squares line), flown only where every target does.
//!
//! Each prediction goes to veer as the obstacle's intent, a point every 0.5 s for 30 s and
//! every 2 s after, each with its σ (`sigma_m`), in place of the track; veer plans against
//! it as against its own prediction (hard margin, risk beyond, DESIGN §3.9). Every
//! encounter is flown with `previous_plan`.
//!
//! `cargo bench --bench closed_loop_oracle` (100 encounters of `veer_lab::encounters` and
//! the bundled `scenarios/sim-*.json`); `VEER_ORACLE_RUNS=N`, `VEER_ORACLE_SEED=S`.
use veer_judge as support;

use std::collections::BTreeMap;

use support::truth::{mixture_prediction, straight_prediction};
use support::{env_or, on_two_threads, percentile};
use veer_core::model::{IntentPointMsg, PlanRequest};
use veer_lab::encounters::encounter;
use veer_lab::simulate::scenario::SimScenario;
use veer_lab::simulate::{Summary, run_with};

/// One run's summary and plan times (ms).
type Flight = (Summary, Vec<f64>);

/// Whose prediction a run plans against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Predictor {
    Veer,
    Mixture,
    Straight,
}

impl Predictor {
    fn name(self) -> &'static str {
        match self {
            Predictor::Veer => "veer",
            Predictor::Mixture => "mixture oracle",
            Predictor::Straight => "straight oracle",
        }
    }
}

/// When the oracle's intent has a point, from `now`: every 0.5 s for 30 s, every 2 s to
/// 400 s, past any horizon veer predicts these missions over.
fn oracle_times(now: f64) -> Vec<f64> {
    let near = (0..60).map(|i| f64::from(i) * 0.5);
    let far = (0..=185).map(|i| 30.0 + f64::from(i) * 2.0);
    near.chain(far).map(|h| now + h).collect()
}

/// The client that sends `predictor`'s prediction of each tracked obstacle instead of its
/// track; `noise` is each sensor's σ by obstacle id.
fn client(predictor: Predictor, noise: BTreeMap<String, f64>) -> impl Fn(&mut PlanRequest) {
    move |req: &mut PlanRequest| {
        if predictor == Predictor::Veer {
            return;
        }
        let times = oracle_times(req.uav.start_time.unwrap_or(0.0));
        for o in &mut req.obstacles {
            let Some(&sigma) = o.id.as_ref().and_then(|id| noise.get(id)) else {
                continue;
            };
            if o.track.len() < 3 {
                // Too short to fit: veer's own prediction stands.
                continue;
            }
            let predicted = match predictor {
                Predictor::Mixture => mixture_prediction(&o.track, sigma, &times),
                _ => straight_prediction(&o.track, sigma, &times),
            };
            o.intent = times
                .iter()
                .zip(predicted)
                .map(|(&t, ((x, y), s))| IntentPointMsg {
                    x,
                    y,
                    t,
                    // Past 10 km (the API's bound) σ no longer matters to any plan.
                    sigma_m: Some(s.min(1e4)),
                })
                .collect();
            o.track.clear();
        }
    }
}

/// Whether every tracked obstacle of `s` flies straight at constant speed.
fn all_straight(s: &SimScenario) -> bool {
    s.obstacles.iter().filter(|o| o.sensor.is_some()).all(|o| {
        o.motion
            .iter()
            .all(|m| m.acceleration == 0.0 && m.turn_rate_deg_s == 0.0)
    })
}

/// `s` flown with `previous_plan` against `predictor`'s predictions; plan times in ms.
fn fly(s: &SimScenario, predictor: Predictor) -> Flight {
    let noise = s
        .obstacles
        .iter()
        .filter_map(|o| o.sensor.map(|x| (o.id.clone(), x.sigma_m)))
        .collect();
    let mut s = s.clone();
    s.send_previous_plan = true;
    let run = run_with(&s, client(predictor, noise))
        .unwrap_or_else(|e| panic!("{} on seed {}: {e}", predictor.name(), s.seed));
    let ms = run.log.iter().map(|r| r.elapsed_ms).collect();
    (run.summary, ms)
}

/// One row: the runs of one predictor on one set.
fn row(name: &str, runs: &[&Flight]) {
    let mut flown: Vec<f64> = runs
        .iter()
        .map(|(s, _)| s.flown_length_m / s.global_length_m)
        .collect();
    flown.sort_by(f64::total_cmp);
    let replans: usize = runs.iter().map(|(s, _)| s.replans).sum();
    let escapes: usize = runs.iter().map(|(s, _)| s.escapes_flown).sum();
    let mut ms: Vec<f64> = runs.iter().flat_map(|(_, m)| m.iter().copied()).collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "| {name} | {} | {} | {:.3} | {:.3} | {:.3} | {:.1} % | {} | {} | {} | {:.0} |",
        runs.len(),
        runs.iter().filter(|(s, _)| s.arrived).count(),
        percentile(&flown, 0.5),
        percentile(&flown, 0.95),
        percentile(&flown, 1.0),
        100.0 * escapes as f64 / replans.max(1) as f64,
        runs.iter().filter(|(s, _)| s.collided).count(),
        runs.iter()
            .filter(|(s, _)| s.time_inside_safety_s > 0.0)
            .count(),
        runs.iter()
            .filter(|(s, _)| s.side_switches > s.forced_switches)
            .count(),
        percentile(&ms, 0.99),
    );
}

const HEADER: &str = "| noise σ (m), predictor | runs | at the goal | flown / mission p50 | p95 | worst | replans followed by an escape | collisions | runs inside the safety distance | unforced switches | plan time p99 (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|";

fn main() {
    let runs = env_or("VEER_ORACLE_RUNS", 100);
    let first = env_or("VEER_ORACLE_SEED", 0);
    let seeds: Vec<u64> = (first..first + runs).collect();
    type Flown = (u64, &'static str, f64, Predictor, Flight);
    let flown: Vec<Flown> = on_two_threads(&seeds, |&seed| {
        let (kind, sigma, s) = encounter(seed);
        let mut predictors = vec![Predictor::Veer, Predictor::Mixture];
        if all_straight(&s) {
            predictors.push(Predictor::Straight);
        }
        predictors
            .into_iter()
            .map(|p| (seed, kind, sigma, p, fly(&s, p)))
            .collect::<Vec<_>>()
    })
    .into_iter()
    .flatten()
    .collect();
    println!(
        "closed-loop frontier: encounters {first}..{}, with previous_plan",
        first + runs
    );
    for (title, straight_only) in [("all kinds", false), ("targets flying straight", true)] {
        println!();
        println!("{title}:");
        println!();
        println!("{HEADER}");
        // Keyed by millimetres, so that the levels sort by size.
        let mut sets: BTreeMap<(u64, Predictor), Vec<&Flight>> = BTreeMap::new();
        for (seed, _, sigma, p, r) in &flown {
            let straight = flown
                .iter()
                .any(|f| f.0 == *seed && f.3 == Predictor::Straight);
            if straight_only && !straight {
                continue;
            }
            if !straight_only && *p == Predictor::Straight {
                continue;
            }
            sets.entry(((sigma * 1000.0).round() as u64, *p))
                .or_default()
                .push(r);
        }
        for ((mm, p), set) in &sets {
            row(&format!("{} m, {}", *mm as f64 / 1000.0, p.name()), set);
        }
    }
    println!();
    println!("bundled sims:");
    println!();
    println!(
        "{}",
        HEADER.replace("noise σ (m), predictor", "sim, predictor")
    );
    let mut files: Vec<_> = std::fs::read_dir("scenarios")
        .expect("the scenarios directory")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("sim-") && n.ends_with(".json"))
        })
        .collect();
    files.sort();
    for file in files {
        let text = std::fs::read_to_string(&file).expect("a readable scenario");
        let s: SimScenario = serde_json::from_str(&text).expect("a sim scenario");
        let name = file
            .file_stem()
            .and_then(|n| n.to_str())
            .unwrap_or("?")
            .to_string();
        let mut predictors = vec![Predictor::Veer, Predictor::Mixture];
        if all_straight(&s) {
            predictors.push(Predictor::Straight);
        }
        for p in predictors {
            let r = fly(&s, p);
            row(&format!("{name}, {}", p.name()), &[&r]);
        }
    }
}
