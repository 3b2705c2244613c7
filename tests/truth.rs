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
const PLANS: u64 = 400;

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
        // Within 5 points below nominal, and σ not more than 3× the RMS error, at 5 and 10 s;
        // 5× for targets that are truly static: a track called static carries the velocity
        // and acceleration of the movers it cannot be told from (DESIGN §3.4), which is what
        // keeps those movers from being hit, and which a still target does not need.
        let widest = if kind == truth::Kind::Static {
            5.0
        } else {
            3.0
        };
        for h in [1, 2] {
            let c = cells[h];
            assert!(
                c.fraction() >= truth::nominal(k) - 0.05,
                "{kind:?} at {} s: {:.1} % of true positions within {k}σ",
                HORIZONS[h],
                100.0 * c.fraction()
            );
            assert!(
                c.ratio() <= widest,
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

/// A target that crosses the goal 2 s in and moves on at 5 m/s: tracked to 1 cm the goal is
/// free by the time the UAV arrives (6 s) and the plan goes straight; tracked to 3 m over
/// 1.5 s its k·σ circle (σ_v ≈ 3√2/1.5 m/s alone) keeps the goal covered from the earliest
/// arrival to the horizon, and veer says so at once instead of searching its whole budget.
#[test]
fn a_goal_the_track_cannot_clear_is_infeasible_with_the_reason() {
    use veer::model::{ObservationMsg, ObstacleMsg, PlanRequest, StatusMsg, UavMsg};
    let request = |sigma: f64| {
        // Deterministic "noise": alternating ±σ on both axes, and the sigma sent per fix.
        let track = (0..4)
            .map(|i| {
                let t = -1.5 + 0.5 * f64::from(i);
                let e = if i % 2 == 0 { sigma } else { -sigma };
                ObservationMsg {
                    t,
                    x: 60.0 + e,
                    y: -10.0 + 5.0 * t - e,
                    sigma: Some(sigma),
                }
            })
            .collect();
        PlanRequest {
            global_path: support::pts(&[(0.0, 0.0), (60.0, 0.0)]),
            obstacles: vec![ObstacleMsg {
                id: Some("crossing".into()),
                polygon: support::pts(&[(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]),
                track,
                motion: None,
                ..ObstacleMsg::default()
            }],
            uav: UavMsg {
                speed: 10.0,
                safety_distance: 2.0,
                start_time: None,
                max_turn_deg: None,
            },
            wind: None,
            previous_plan: None,
            tracking: None,
            planner: None,
        }
    };
    let precise = engine::plan(&request(0.01), &Limits::default(), engine::Control::none())
        .expect("a valid plan request");
    assert_eq!(precise.status, StatusMsg::Clear, "{:?}", precise.reason);
    let noisy = engine::plan(&request(3.0), &Limits::default(), engine::Control::none())
        .expect("a valid plan request");
    assert_eq!(noisy.status, StatusMsg::Infeasible);
    let reason = noisy.reason.unwrap_or_default();
    assert!(
        reason.contains("end of the path stays within the required margin"),
        "{reason}"
    );
}
