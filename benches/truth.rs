//! The truth battery at full size (DESIGN §3.6): the coverage table of the prediction per
//! motion kind, noise level and horizon (with σ against an oracle told the kind of motion
//! and the true noise, and against a mixture oracle told only the noise), then plans flown
//! against the true motion, and the two oracles' own detours flown the same way.
//!
//! `cargo bench --bench truth` (1000 plans, 200 tracks per kind and noise level);
//! `VEER_TRUTH_PLANS=N VEER_TRUTH_TRACKS=M` change the counts, `VEER_TRUTH_SEED` the seeds.
//! `VEER_TRUTH_K=1.5,2,2.5,3` plans at each confidence k in turn (the oracles too) and ends
//! with the trade-off between collisions and `infeasible` answers, one row per planner and k.
//! `VEER_TRUTH_RULE=HARD_S,HOLD_S,MAX_RISK` plans veer under the two-tier rule
//! (`planner.hard_horizon_s`, `hold_after_arrival_s`, `max_risk`, DESIGN §3.9). The plans
//! end with the risk's calibration: plans binned by the risk their answer declares, and how
//! often each bin's plans, flown to their end, came within the safety distance of the truth.
use veer_judge as support;

use std::collections::BTreeMap;

use support::env_or;
use support::truth::{self, Coverage, HORIZONS, KINDS, NOISE_LEVELS, Outcome};
use veer_core::engine;
use veer_core::validate::Limits;

fn main() {
    let tracks = env_or("VEER_TRUTH_TRACKS", 200);
    let plans = env_or("VEER_TRUTH_PLANS", 1000);
    let base = env_or("VEER_TRUTH_SEED", 0);
    if tracks > 0 {
        coverage_table(tracks, base, truth::COVERAGE_K);
    }
    let k = veer_core::prediction::DEFAULT_CONFIDENCE;
    let ks = std::env::var("VEER_TRUTH_K").map_or_else(
        |_| vec![k],
        |v| {
            v.split(',')
                .map(|s| {
                    s.trim()
                        .parse()
                        .expect("VEER_TRUTH_K: comma-separated numbers")
                })
                .collect()
        },
    );
    if plans == 0 {
        return;
    }
    let rows: Vec<(f64, [AsPlanner; 3])> = ks
        .iter()
        .map(|&k| {
            println!("\n# k = {k}");
            (k, plan_table(plans, base, k))
        })
        .collect();
    if rows.len() > 1 {
        frontier_table(plans, &rows);
    }
}

const PLANNERS: [&str; 3] = ["veer", "mixture oracle", "oracle told the kinds"];

/// Collisions against `infeasible` where the truth leaves a way, per planner and k: what
/// a wider margin buys in safety and costs in answers.
fn frontier_table(plans: u64, rows: &[(f64, [AsPlanner; 3])]) {
    println!();
    println!("## Trade-off over k ({plans} plans each)");
    println!();
    println!(
        "| k | planner | collisions | inside safety | no detour although the truth leaves a way |"
    );
    println!("|---|---|---|---|---|");
    for (k, planners) in rows {
        for (name, p) in PLANNERS.iter().zip(planners) {
            println!(
                "| {k} | {name} | {} | {} | {} ({:.1} %) |",
                p.collisions,
                p.inside,
                p.shut_open,
                100.0 * p.shut_open as f64 / plans as f64
            );
        }
    }
}

fn coverage_table(tracks: u64, base: u64, k: f64) {
    println!(
        "## coverage of k = {k} (nominal {:.1} %), σ/RMS per axis",
        100.0 * truth::nominal(k)
    );
    println!();
    print!("| kind | noise (m) | classes |");
    for h in HORIZONS {
        print!(" {h} s |");
    }
    println!(" σ / oracle σ at 5 s, 10 s (median) | σ / mixture σ at 5 s, 10 s (median) |");
    print!("|---|---|---|");
    for _ in HORIZONS {
        print!("---|");
    }
    println!("---|---|");
    let mut pooled: BTreeMap<(truth::Kind, usize), Coverage> = BTreeMap::new();
    for kind in KINDS {
        for (ni, sigma) in NOISE_LEVELS.iter().enumerate() {
            let mut cells = [Coverage::default(); 4];
            let mut classes: BTreeMap<String, usize> = BTreeMap::new();
            let mut against_oracle = [Vec::new(), Vec::new()];
            let mut against_mixture = [Vec::new(), Vec::new()];
            for i in 0..tracks {
                let seed = base + i + 1_000_000 * (ni as u64 + 10 * kind as u64);
                let case = truth::track_case(seed, kind, *sigma);
                let Ok(resp) =
                    engine::predict(&case.request, &Limits::default(), engine::Control::none())
                else {
                    println!("predict refused case {seed}");
                    continue;
                };
                let (class, _) = truth::reported(&resp);
                *classes
                    .entry(format!("{class:?}").to_lowercase())
                    .or_default() += 1;
                let oracle = truth::oracle_prediction(
                    &case.request.obstacles[0].track,
                    &case.truth,
                    case.sigma,
                    &HORIZONS,
                );
                let mixture = truth::mixture_prediction(
                    &case.request.obstacles[0].track,
                    case.sigma,
                    &HORIZONS,
                );
                for (h, (err, s)) in truth::prediction_errors(&case, &resp)
                    .into_iter()
                    .enumerate()
                {
                    cells[h].add(err, s, k);
                    pooled.entry((kind, h)).or_default().add(err, s, k);
                    if let Some(column) = [1, 2].iter().position(|c| *c == h) {
                        against_oracle[column].push(s / oracle[h].1);
                        against_mixture[column].push(s / mixture[h].1);
                    }
                }
            }
            let classes: Vec<String> = classes.iter().map(|(c, n)| format!("{c} {n}")).collect();
            print!("| {kind:?} | {sigma} | {} |", classes.join(", "));
            for c in &cells {
                print!(" {:.0} % / {:.2} |", 100.0 * c.fraction(), c.ratio());
            }
            let [at5, at10] = against_oracle.map(|mut v| median(&mut v));
            let [mix5, mix10] = against_mixture.map(|mut v| median(&mut v));
            println!(" {at5:.1} / {at10:.1} | {mix5:.1} / {mix10:.1} |");
        }
    }
    println!();
    println!("pooled over noise levels:");
    for kind in KINDS {
        print!("| {kind:?} |");
        for h in 0..HORIZONS.len() {
            let c = pooled[&(kind, h)];
            print!(" {:.0} % / {:.2} |", 100.0 * c.fraction(), c.ratio());
        }
        println!();
    }
    println!();
}

/// What an oracle's detours came to when flown against the truth.
#[derive(Debug, Default, Clone, Copy)]
struct AsPlanner {
    plans: usize,
    safe: usize,
    inside: usize,
    collisions: usize,
    /// No detour although the truth-aware search finds one.
    shut_open: usize,
}

impl AsPlanner {
    /// Counts one case: `None` when it planned nothing, else the plan's flown clearance
    /// (`None` when it cannot be flown, counted as a collision).
    fn add(&mut self, planned: Option<Option<f64>>, safety: f64, truth_open: bool) {
        match planned {
            None => self.shut_open += usize::from(truth_open),
            Some(clearance) => {
                self.plans += 1;
                match clearance {
                    Some(c) if c >= safety => self.safe += 1,
                    Some(c) if c > 0.0 => self.inside += 1,
                    _ => self.collisions += 1,
                }
            }
        }
    }
}

/// The two-tier rule of `VEER_TRUTH_RULE`, if set.
fn rule() -> Option<(f64, f64, f64)> {
    let v = std::env::var("VEER_TRUTH_RULE").ok()?;
    let x: Vec<f64> = v
        .split(',')
        .map(|p| p.trim().parse().expect("VEER_TRUTH_RULE: numbers"))
        .collect();
    assert_eq!(x.len(), 3, "VEER_TRUTH_RULE: HARD_S,HOLD_S,MAX_RISK");
    Some((x[0], x[1], x[2]))
}

/// Declared risk against what the truth did: per bin of declared risk, the plans, their
/// mean declared risk, and the share that came within the safety distance with its 95 %
/// Wilson interval. A calibrated risk has the observed share at most the declared mean.
fn calibration_table(plans: &[(f64, bool)]) {
    const EDGES: [f64; 5] = [1e-4, 1e-3, 1e-2, 1e-1, 1.0];
    println!();
    println!(
        "calibration: planned answers by the risk they declare for a blind flight \
         (`safety.risk_flown_blind`), flown to their end against the truth"
    );
    println!();
    println!(
        "| declared risk | plans | mean declared | came within the safety distance | observed share [95 % interval] |"
    );
    println!("|---|---|---|---|---|");
    let mut lower = 0.0;
    for upper in EDGES.into_iter().chain([f64::INFINITY]) {
        let bin: Vec<&(f64, bool)> = plans
            .iter()
            .filter(|(r, _)| *r >= lower && *r < upper)
            .collect();
        if !bin.is_empty() {
            let hits = bin.iter().filter(|(_, hit)| *hit).count();
            let mean = bin.iter().map(|(r, _)| r).sum::<f64>() / bin.len() as f64;
            let e = support::risk::wilson(hits, bin.len());
            println!(
                "| [{lower:.0e}, {upper:.0e}) | {} | {mean:.2e} | {hits} | {:.2e} [{:.2e}, {:.2e}] |",
                bin.len(),
                e.p,
                e.low,
                e.high
            );
        }
        lower = upper;
    }
    let hits = plans.iter().filter(|(_, hit)| *hit).count();
    let declared: f64 = plans.iter().map(|(r, _)| r).sum();
    let e = support::risk::wilson(hits, plans.len().max(1));
    println!(
        "| all | {} | {:.2e} | {hits} (declared {declared:.1}) | {:.2e} [{:.2e}, {:.2e}] |",
        plans.len(),
        declared / plans.len().max(1) as f64,
        e.p,
        e.low,
        e.high
    );
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    support::percentile(v, 0.5)
}

/// Plans `plans` cases at confidence `k`, prints their tables and returns how each planner
/// did.
fn plan_table(plans: u64, base: u64, k: f64) -> [AsPlanner; 3] {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut times = Vec::new();
    let mut infeasible_times = Vec::new();
    let mut by_noise: BTreeMap<String, [usize; 7]> = BTreeMap::new();
    // Per noise level: plans the truth leaves a way in, and of them those veer, the mixture
    // oracle and the oracle told the kinds answer without a k·σ detour.
    let mut shut: BTreeMap<String, [usize; 4]> = BTreeMap::new();
    let mut as_planner = [AsPlanner::default(); 3];
    // Each planned answer's declared risk, and whether flown it came within the safety
    // distance of the truth.
    let mut calibration: Vec<(f64, bool)> = Vec::new();
    // Plans inside the safety distance (not touching) and colliding within the hard horizon.
    let mut close_within_hard = [0usize; 2];
    for i in 0..plans {
        let seed = base + i;
        let mut case = truth::plan_case(seed);
        case.request
            .tracking
            .get_or_insert_with(Default::default)
            .confidence = Some(k);
        if let Some((hard, hold, max_risk)) = rule() {
            let planner = case.request.planner.get_or_insert_with(Default::default);
            planner.hard_horizon_s = Some(hard);
            planner.hold_after_arrival_s = Some(hold);
            planner.max_risk = Some(max_risk);
        }
        let resp = match engine::plan(&case.request, &Limits::default(), engine::Control::none()) {
            Ok(r) => r,
            Err(e) => {
                println!("case {seed}: refused: {e}");
                *counts.entry("refused").or_default() += 1;
                continue;
            }
        };
        times.push(resp.elapsed_ms);
        let outcome = truth::judge(&case, &resp);
        // The judge has already searched against the truth for an `infeasible` answer.
        let truth_open = match outcome {
            Outcome::InfeasibleJustified => false,
            Outcome::InfeasibleUncertain | Outcome::InfeasibleMissed => true,
            Outcome::Safe(_) | Outcome::InsideSafety(_) | Outcome::Collision(_) => {
                truth::truth_aware_detour(&case).is_some()
            }
        };
        // Both oracles planned as if they were the planner, under the rule veer's answer
        // states, and flown against the truth.
        let oracle_rule = truth::OracleRule::stated(&resp.safety);
        let mixture = truth::mixture_aware_detour(&case, oracle_rule);
        let oracle = truth::oracle_aware_detour(&case, oracle_rule);
        let safety = case.request.uav.safety_distance;
        let flown = match outcome {
            Outcome::Safe(c) | Outcome::InsideSafety(c) | Outcome::Collision(c) => Some(Some(c)),
            _ => None,
        };
        as_planner[0].add(flown, safety, truth_open);
        // Flown to its end without asking again: the risk of a blind flight is the one to
        // hold it to (`risk` itself under one tier).
        if let (Some(Some(c)), Some(risk)) = (flown, resp.safety.risk_flown_blind) {
            calibration.push((risk, c < safety));
        }
        // Under two tiers a plan is only held to the safety distance + k·σ up to the hard
        // horizon: what it meets after that, flown blind, the vehicle would have asked again
        // about. So the close passes are split at the hard horizon.
        if let (Some(Some(c)), Some(hard)) = (flown, resp.safety.hard_horizon_s)
            && c < safety
        {
            let start = resp.path.first().map_or(0.0, |p| p.t);
            let near = truth::flown_until(&resp.path, start + hard);
            let c_near = truth::flown_clearance(&near, &case.truths, &case.shapes);
            println!(
                "case {seed}: within the hard horizon ({hard} s) the clearance is {c_near:.2} m"
            );
            close_within_hard[usize::from(c_near <= 0.0)] += usize::from(c_near < safety);
        }
        for (row, path) in [(1, &mixture), (2, &oracle)] {
            let planned = path.as_ref().map(|p| truth::detour_clearance(&case, p));
            as_planner[row].add(planned, safety, truth_open);
        }
        let oracle_open = truth_open && oracle.is_some();
        let (name, slot) = match outcome {
            Outcome::Safe(_) => ("safe", 0),
            Outcome::InsideSafety(_) => ("inside safety distance", 1),
            Outcome::Collision(_) => ("collision", 2),
            Outcome::InfeasibleJustified => ("infeasible, no safe detour exists", 3),
            Outcome::InfeasibleUncertain if !oracle_open => (
                "infeasible: a detour is safe against the truth, none keeps the rule under \
                 veer's prediction nor under the oracle's",
                4,
            ),
            Outcome::InfeasibleUncertain => (
                "infeasible: a detour is safe against the truth and one keeps the rule under \
                 the oracle's prediction, none under veer's",
                6,
            ),
            Outcome::InfeasibleMissed => ("infeasible although a k·σ-safe detour exists", 5),
        };
        if matches!(
            outcome,
            Outcome::InfeasibleJustified | Outcome::InfeasibleUncertain | Outcome::InfeasibleMissed
        ) {
            infeasible_times.push(resp.elapsed_ms);
        }
        if matches!(
            outcome,
            Outcome::Collision(_) | Outcome::InsideSafety(_) | Outcome::InfeasibleMissed
        ) {
            let classes: Vec<_> = resp
                .obstacles
                .iter()
                .map(|o| (o.motion, o.threat, o.predicted.last().map(|p| p.sigma)))
                .collect();
            println!(
                "case {seed}: {name} ({outcome:?}); kinds {:?}, noise {}; {:?}; {classes:?}",
                case.kinds, case.sigma, resp.reason
            );
        }
        if truth_open {
            let row = shut.entry(format!("{}", case.sigma)).or_default();
            row[0] += 1;
            row[1] += usize::from(matches!(
                outcome,
                Outcome::InfeasibleUncertain | Outcome::InfeasibleMissed
            ));
            row[2] += usize::from(mixture.is_none());
            row[3] += usize::from(!oracle_open);
        }
        *counts.entry(name).or_default() += 1;
        by_noise.entry(format!("{}", case.sigma)).or_default()[slot] += 1;
    }
    println!();
    println!("## {plans} plans flown against the true motion");
    println!();
    println!(
        "within the hard horizon: {} inside the safety distance, {} collisions",
        close_within_hard[0], close_within_hard[1]
    );
    println!();
    for (name, n) in &counts {
        println!("- {name}: {n} ({:.1} %)", 100.0 * *n as f64 / plans as f64);
    }
    println!();
    println!(
        "| noise (m) | safe | inside safety | collision | infeasible: no detour | infeasible: none at k·σ, oracle neither | infeasible: none at k·σ, the oracle's keeps it | infeasible: planner missed |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (noise, c) in &by_noise {
        println!(
            "| {noise} | {} | {} | {} | {} | {} | {} | {} |",
            c[0], c[1], c[2], c[3], c[4], c[6], c[5]
        );
    }
    println!();
    println!(
        "where the truth leaves a way: answered with no k·σ detour by veer, by the mixture \
         oracle told the noise, by the oracle told the kinds and the noise"
    );
    println!();
    println!("| noise (m) | truth leaves a way | veer | mixture oracle | oracle |");
    println!("|---|---|---|---|---|");
    let mut all = [0; 4];
    for (noise, row) in &shut {
        println!(
            "| {noise} | {} | {} | {} | {} |",
            row[0], row[1], row[2], row[3]
        );
        for (a, r) in all.iter_mut().zip(row) {
            *a += r;
        }
    }
    let pct = |n: usize| 100.0 * n as f64 / plans as f64;
    println!(
        "| all | {} | {} ({:.1} % of all plans) | {} ({:.1} %) | {} ({:.1} %) |",
        all[0],
        all[1],
        pct(all[1]),
        all[2],
        pct(all[2]),
        all[3],
        pct(all[3])
    );
    println!();
    println!(
        "veer and the two oracles as planners (an oracle's plan: the first detour of the grid \
         search that keeps k·σ of its own prediction), flown against the truth"
    );
    println!();
    println!(
        "| planner | plans | safe | inside safety | collision | no detour although the truth \
         leaves a way |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, p) in PLANNERS.iter().zip(&as_planner) {
        println!(
            "| {name} | {} | {} | {} | {} | {} ({:.1} %) |",
            p.plans,
            p.safe,
            p.inside,
            p.collisions,
            p.shut_open,
            100.0 * p.shut_open as f64 / plans as f64
        );
    }
    let pct = |v: &mut Vec<f64>, p: f64| {
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            f64::NAN
        } else {
            v[((v.len() - 1) as f64 * p).round() as usize]
        }
    };
    calibration_table(&calibration);
    println!();
    println!(
        "plan time: median {:.1} ms, p95 {:.1} ms; infeasible answers median {:.1} ms",
        pct(&mut times, 0.5),
        pct(&mut times, 0.95),
        pct(&mut infeasible_times, 0.5)
    );
    as_planner
}
