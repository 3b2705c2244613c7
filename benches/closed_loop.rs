//! The closed-loop battery (DESIGN §10): random encounters flown in closed loop against the
//! true motion, with and without `previous_plan`, on two threads.
//!
//! `cargo bench --bench closed_loop` (1000 encounters); `VEER_CLOSED_LOOP_RUNS=N` changes
//! the count, `VEER_CLOSED_LOOP_SEED` the first seed, `VEER_CLOSED_LOOP_K` the confidence k
//! sent with every plan, `VEER_CLOSED_LOOP_RULE=HARD_S,HOLD_S,MAX_RISK` the two-tier rule
//! (`planner.hard_horizon_s`, `hold_after_arrival_s`, `max_risk`, DESIGN §3.9), and
//! `VEER_CLOSED_LOOP_DUMP=DIR` writes each encounter to `DIR/encounter-SEED.json` for
//! `veer simulate` to replay, and `VEER_CLOSED_LOOP_VELOCITY=SIGMA` has every sensor report
//! the velocity too, with that 1-σ error per axis (m/s), as ADS-B does.
use veer_judge as support;

use std::collections::BTreeMap;

use support::{env_or, on_two_threads, percentile};
use veer_lab::encounters::encounter;
use veer_lab::simulate::{Summary, run};

/// One encounter flown both ways.
struct Pair {
    kind: &'static str,
    sigma: f64,
    with: Summary,
    without: Summary,
    ms_with: Vec<f64>,
    ms_without: Vec<f64>,
}

/// The two-tier rule's options: hard horizon, hold, risk budget.
type Rule = Option<(f64, f64, f64)>;

/// Encounter `seed` flown with and without `previous_plan`, every plan at confidence `k`,
/// with the two-tier rule and the sensors' velocity σ when given.
fn fly(seed: u64, k: Option<f64>, rule: Rule, velocity: Option<f64>) -> Pair {
    let (kind, sigma, mut s) = encounter(seed);
    for sensor in s.obstacles.iter_mut().filter_map(|o| o.sensor.as_mut()) {
        sensor.velocity_sigma_m_s = velocity;
    }
    if k.is_some() {
        s.tracking.get_or_insert_with(Default::default).confidence = k;
    }
    if let Some((hard, hold, max_risk)) = rule {
        let p = s.planner.get_or_insert_with(Default::default);
        p.hard_horizon_s = Some(hard);
        p.hold_after_arrival_s = Some(hold);
        p.max_risk = Some(max_risk);
    }
    s.send_previous_plan = true;
    if let Ok(dir) = std::env::var("VEER_CLOSED_LOOP_DUMP") {
        // The scenario as flown with `previous_plan`, for `veer simulate` to replay.
        let file = std::path::Path::new(&dir).join(format!("encounter-{seed}.json"));
        let text = serde_json::to_string_pretty(&s).expect("a scenario serialises");
        std::fs::write(&file, text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    }
    let with = run(&s).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    s.send_previous_plan = false;
    let without = run(&s).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    Pair {
        kind,
        sigma,
        ms_with: with.log.iter().map(|r| r.elapsed_ms).collect(),
        ms_without: without.log.iter().map(|r| r.elapsed_ms).collect(),
        with: with.summary,
        without: without.summary,
    }
}

fn main() {
    let runs = env_or("VEER_CLOSED_LOOP_RUNS", 1000);
    let first = env_or("VEER_CLOSED_LOOP_SEED", 0);
    // Read here, not in the workers: a worker's panic would only empty its half.
    let k: Option<f64> = std::env::var("VEER_CLOSED_LOOP_K")
        .ok()
        .map(|v| v.parse().expect("VEER_CLOSED_LOOP_K: a number"));
    let rule: Rule = std::env::var("VEER_CLOSED_LOOP_RULE").ok().map(|v| {
        let x: Vec<f64> = v
            .split(',')
            .map(|p| p.trim().parse().expect("VEER_CLOSED_LOOP_RULE: numbers"))
            .collect();
        assert_eq!(x.len(), 3, "VEER_CLOSED_LOOP_RULE: HARD_S,HOLD_S,MAX_RISK");
        (x[0], x[1], x[2])
    });
    let velocity: Option<f64> = std::env::var("VEER_CLOSED_LOOP_VELOCITY")
        .ok()
        .map(|v| v.parse().expect("VEER_CLOSED_LOOP_VELOCITY: a number"));
    let seeds: Vec<u64> = (first..first + runs).collect();
    let pairs: Vec<Pair> = on_two_threads(&seeds, |&s| fly(s, k, rule, velocity));
    println!(
        "closed-loop battery: {} encounters, seeds {first}..{}",
        pairs.len(),
        first + runs
    );
    println!();
    println!(
        "| set | runs | collisions | runs inside the safety distance | time inside (s, total) | switches per encounter | of them forced | escapes flown | worst true clearance (m) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut groups: BTreeMap<String, Vec<&Pair>> = BTreeMap::new();
    for p in &pairs {
        groups
            .entry(format!("{} at {} m", p.kind, p.sigma))
            .or_default()
            .push(p);
        groups.entry(format!("all {}", p.kind)).or_default().push(p);
        groups.entry("all".into()).or_default().push(p);
    }
    for (name, set) in &groups {
        for (mode, pick) in [("with", true), ("without", false)] {
            let get = |p: &&Pair| {
                if pick {
                    p.with.clone()
                } else {
                    p.without.clone()
                }
            };
            let s: Vec<Summary> = set.iter().map(get).collect();
            let encounters: usize = s.iter().map(|x| x.encounters).sum();
            let switches: usize = s.iter().map(|x| x.side_switches).sum();
            let forced: usize = s.iter().map(|x| x.forced_switches).sum();
            println!(
                "| {name}, {mode} previous_plan | {} | {} | {} | {:.1} | {:.3} | {forced} | {} | {:.2} |",
                s.len(),
                s.iter().filter(|x| x.collided).count(),
                s.iter().filter(|x| x.time_inside_safety_s > 0.0).count(),
                s.iter().map(|x| x.time_inside_safety_s).sum::<f64>(),
                switches as f64 / encounters.max(1) as f64,
                s.iter().map(|x| x.escapes_flown).sum::<usize>(),
                s.iter()
                    .map(|x| x.min_true_clearance_m)
                    .fold(f64::INFINITY, f64::min),
            );
        }
    }
    let ratio: Vec<f64> = pairs
        .iter()
        .map(|p| p.with.flown_length_m / p.without.flown_length_m)
        .collect();
    let mut sorted = ratio.clone();
    sorted.sort_by(f64::total_cmp);
    println!();
    println!(
        "flown length with / without previous_plan: median {:.4}, p95 {:.4}, worst {:.4}",
        percentile(&sorted, 0.5),
        percentile(&sorted, 0.95),
        percentile(&sorted, 1.0)
    );
    println!();
    println!(
        "| noise σ (m) | runs | reached the goal | flown / mission p50 | p95 | worst | replans followed by an escape | runs inside the safety distance | plan time p99 (ms) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    // Keyed by millimetres, so that the levels sort by size.
    let mut by_noise: BTreeMap<u64, Vec<&Pair>> = BTreeMap::new();
    for p in &pairs {
        by_noise
            .entry((p.sigma * 1000.0).round() as u64)
            .or_default()
            .push(p);
    }
    for (mm, set) in &by_noise {
        let mut flown: Vec<f64> = set
            .iter()
            .map(|p| p.with.flown_length_m / p.with.global_length_m)
            .collect();
        flown.sort_by(f64::total_cmp);
        let replans: usize = set.iter().map(|p| p.with.replans).sum();
        let escapes: usize = set.iter().map(|p| p.with.escapes_flown).sum();
        let mut ms: Vec<f64> = set.iter().flat_map(|p| p.ms_with.iter().copied()).collect();
        ms.sort_by(f64::total_cmp);
        println!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.1} % | {} | {:.0} |",
            *mm as f64 / 1000.0,
            set.len(),
            set.iter().filter(|p| p.with.arrived).count(),
            percentile(&flown, 0.5),
            percentile(&flown, 0.95),
            percentile(&flown, 1.0),
            100.0 * escapes as f64 / replans.max(1) as f64,
            set.iter()
                .filter(|p| p.with.time_inside_safety_s > 0.0)
                .count(),
            percentile(&ms, 0.99),
        );
    }
    let encounters_switching = |with: bool| {
        pairs
            .iter()
            .filter(|p| if with { p.with.side_switches } else { p.without.side_switches } > 0)
            .count()
    };
    println!(
        "encounters with a side switch: {} with, {} without (of {})",
        encounters_switching(true),
        encounters_switching(false),
        pairs.len()
    );
    let unforced = |with: bool| {
        pairs
            .iter()
            .filter(|p| {
                let s = if with { &p.with } else { &p.without };
                s.side_switches > s.forced_switches
            })
            .count()
    };
    println!(
        "encounters with a switch that was not forced (the kept side unsafe, or flying an escape): {} with, {} without (of {})",
        unforced(true),
        unforced(false),
        pairs.len()
    );
    let mut with: Vec<f64> = pairs
        .iter()
        .flat_map(|p| p.ms_with.iter().copied())
        .collect();
    let mut without: Vec<f64> = pairs
        .iter()
        .flat_map(|p| p.ms_without.iter().copied())
        .collect();
    with.sort_by(f64::total_cmp);
    without.sort_by(f64::total_cmp);
    println!(
        "plan time, ms: with previous_plan p50 {:.2} p99 {:.1} max {:.1}; without p50 {:.2} p99 {:.1} max {:.1} ({} and {} plans)",
        percentile(&with, 0.5),
        percentile(&with, 0.99),
        percentile(&with, 1.0),
        percentile(&without, 0.5),
        percentile(&without, 0.99),
        percentile(&without, 1.0),
        with.len(),
        without.len()
    );
    let collided: Vec<u64> = pairs
        .iter()
        .zip(&seeds)
        .filter(|(p, _)| p.with.collided || p.without.collided)
        .map(|(_, s)| *s)
        .collect();
    println!("seeds that collided (either way): {collided:?}");
    let inside: Vec<(u64, f64, f64)> = pairs
        .iter()
        .zip(&seeds)
        .filter(|(p, _)| p.with.time_inside_safety_s > 0.0)
        .map(|(p, s)| (*s, p.with.time_inside_safety_s, p.with.min_true_clearance_m))
        .collect();
    println!(
        "seeds inside the safety distance with previous_plan (seed, s, closest m): {inside:?}"
    );
    let unforced: Vec<u64> = pairs
        .iter()
        .zip(&seeds)
        .filter(|(p, _)| p.with.side_switches > p.with.forced_switches)
        .map(|(_, s)| *s)
        .collect();
    println!("seeds with an unforced switch with previous_plan: {unforced:?}");
}
