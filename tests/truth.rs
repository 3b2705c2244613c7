//! The truth battery in CI (DESIGN §3.6): predictions and plans judged against the TRUE
//! motion of the obstacles, with sensor noise of 0.01-3 m. The full battery is
//! `cargo bench --bench truth`.
mod support;

use support::truth::{self, Coverage, HORIZONS, KINDS, NOISE_LEVELS, Outcome};
use veer::engine;
use veer::validate::Limits;

/// Tracks per motion kind and noise level.
const TRACKS: u64 = 40;
/// Plans flown against the truth.
const PLANS: u64 = 150;

#[test]
fn predicted_sigma_covers_the_true_position_at_the_nominal_rate() {
    let k = veer::prediction::DEFAULT_CONFIDENCE;
    for kind in KINDS {
        let mut cells = [Coverage::default(); HORIZONS.len()];
        for (ni, sigma) in NOISE_LEVELS.iter().enumerate() {
            for i in 0..TRACKS {
                let case =
                    truth::track_case(i + 1000 * ni as u64 + 100_000 * kind as u64, kind, *sigma);
                let resp =
                    engine::predict(&case.request, &Limits::default(), engine::Control::none())
                        .expect("a valid predict request");
                for (h, (err, s)) in truth::prediction_errors(&case, &resp)
                    .into_iter()
                    .enumerate()
                {
                    cells[h].add(err, s, k);
                }
            }
        }
        // Within 5 points below nominal, and σ not more than 3× the RMS error, at 5 and 10 s.
        for h in [1, 2] {
            let c = cells[h];
            assert!(
                c.fraction() >= truth::nominal(k) - 0.05,
                "{kind:?} at {} s: {:.1} % of true positions within {k}σ",
                HORIZONS[h],
                100.0 * c.fraction()
            );
            assert!(
                c.ratio() <= 3.0,
                "{kind:?} at {} s: σ/RMS {:.2}",
                HORIZONS[h],
                c.ratio()
            );
        }
    }
}

/// Safety against the truth, and completeness against what the track can tell: a plan
/// never touches the true obstacle, rarely comes inside the safety distance, and
/// `infeasible` is rare where a detour keeps veer's own k·σ margin. Where only a detour
/// that knows the true motion exists (the track cannot rule out the motion that blocks
/// every other), `infeasible` is the honest answer; those are counted, not failed
/// (DESIGN §3.6).
#[test]
fn plans_are_safe_against_the_true_motion_and_infeasible_only_when_the_track_leaves_no_detour() {
    let (mut collisions, mut inside, mut missed, mut uncertain) = (Vec::new(), 0, Vec::new(), 0);
    for seed in 0..PLANS {
        let case = truth::plan_case(seed);
        let resp = engine::plan(&case.request, &Limits::default(), engine::Control::none())
            .expect("a valid plan request");
        match truth::judge(&case, &resp) {
            Outcome::Collision(c) => collisions.push((seed, c)),
            Outcome::InsideSafety(_) => inside += 1,
            Outcome::InfeasibleMissed => missed.push(seed),
            Outcome::InfeasibleUncertain => uncertain += 1,
            Outcome::Safe(_) | Outcome::InfeasibleJustified => {}
        }
    }
    eprintln!(
        "{PLANS} plans: {} collisions, {inside} inside the safety distance, {} planner misses, \
         {uncertain} infeasible where only the truth leaves a detour",
        collisions.len(),
        missed.len()
    );
    assert!(
        collisions.is_empty(),
        "collisions with the true obstacle: {collisions:?}"
    );
    let share = |n: usize| n as f64 / PLANS as f64;
    assert!(
        share(inside) <= 0.05,
        "{inside} of {PLANS} plans inside the safety distance"
    );
    assert!(
        share(missed.len()) <= 0.05,
        "{} of {PLANS} answers infeasible although a detour keeps the k·σ margin: {missed:?}",
        missed.len()
    );
}
