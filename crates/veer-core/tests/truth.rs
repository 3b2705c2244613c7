//! The truth battery in CI (DESIGN §3.6): predictions and plans judged against the TRUE
//! motion of the obstacles, with sensor noise of 0.01-3 m. The full battery is
//! `cargo bench --bench truth`.
use veer_judge as support;

use support::truth::{self, Coverage, HORIZONS, KINDS, NOISE_LEVELS, Outcome};
use veer_core::engine;
use veer_core::validate::Limits;

/// Tracks per motion kind and noise level.
const TRACKS: u64 = 40;
/// Plans flown against the truth.
const PLANS: u64 = 200;

#[test]
fn predicted_sigma_covers_the_true_position_at_the_nominal_rate() {
    let k = truth::COVERAGE_K;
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
        // 8× for targets that are truly static: a track called static carries the velocity
        // and acceleration of the movers it cannot be told from (DESIGN §3.4), which is what
        // keeps those movers from being hit, and which a still target does not need (5.85 at
        // 10 s here on 2026-12-21, 7.26 over the bench's 200 tracks per cell).
        let widest = if kind == truth::Kind::Static {
            8.0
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

/// Safety against the truth, and completeness against what the track can tell. Within the
/// hard horizon a plan never touches the true obstacle and rarely comes inside the safety
/// distance; flown blind to its end, it comes within the safety distance no more often
/// than the risk it declares for that (`safety.risk_flown_blind`) allows. `infeasible` is
/// rare where a detour keeps veer's own margins. Where only a detour that knows the true
/// motion exists, `infeasible` is the honest answer; those are counted, and the ones where
/// a mixture oracle told the true noise (DESIGN §3.6) keeps the rule the answer states
/// (k·σ within the hard horizon, the budget's quantile of σ there beyond) are held to 15 %
/// of the plans (BENCHMARKS.md has the current share), so that σ growing wider than the
/// track warrants fails here.
#[test]
fn plans_are_safe_against_the_true_motion_and_infeasible_only_when_the_track_leaves_no_detour() {
    let (mut collisions, mut inside, mut missed, mut uncertain) = (Vec::new(), 0, Vec::new(), 0);
    let mut mixture_open = 0;
    // Flown blind to the end: the risk declared for it, and whether it came within the
    // safety distance.
    let (mut declared, mut came_close, mut flown) = (0.0, 0, 0);
    for seed in 0..PLANS {
        let case = truth::plan_case(seed);
        let resp = engine::plan(&case.request, &Limits::default(), engine::Control::none())
            .expect("a valid plan request");
        let safety = case.request.uav.safety_distance;
        if let (Some(hard), Some(start), Some(blind)) = (
            resp.safety.hard_horizon_s,
            resp.path.first(),
            resp.safety.risk_flown_blind,
        ) {
            let near = truth::flown_until(&resp.path, start.t + hard);
            let c = truth::flown_clearance(&near, &case.truths, &case.shapes);
            if c <= 0.0 {
                collisions.push((seed, c));
            } else if c < safety {
                inside += 1;
            }
            let whole = truth::flown_until(&resp.path, f64::INFINITY);
            flown += 1;
            declared += blind;
            came_close +=
                usize::from(truth::flown_clearance(&whole, &case.truths, &case.shapes) < safety);
        }
        match truth::judge(&case, &resp) {
            Outcome::InfeasibleMissed => missed.push(seed),
            Outcome::InfeasibleUncertain => {
                uncertain += 1;
                let rule = truth::OracleRule::stated(&resp.safety);
                mixture_open += usize::from(truth::mixture_aware_detour(&case, rule).is_some());
            }
            _ => {}
        }
    }
    let observed = support::risk::wilson(came_close, flown.max(1));
    eprintln!(
        "{PLANS} plans: within the hard horizon {} collisions and {inside} inside the safety \
         distance; flown blind {came_close} of {flown} within it (declared {declared:.2}, \
         observed share {:.3} [{:.3}, {:.3}]); {} planner misses, {uncertain} infeasible where \
         only the truth leaves a detour, {mixture_open} of them with a detour that keeps the \
         stated rule under the mixture oracle's prediction",
        collisions.len(),
        observed.p,
        observed.low,
        observed.high,
        missed.len()
    );
    assert!(
        collisions.is_empty(),
        "collisions with the true obstacle within the hard horizon: {collisions:?}"
    );
    let share = |n: usize| n as f64 / PLANS as f64;
    assert!(
        share(inside) <= 0.05,
        "{inside} of {PLANS} plans inside the safety distance within the hard horizon"
    );
    assert!(
        observed.low <= declared / flown.max(1) as f64,
        "flown blind, {came_close} of {flown} came within the safety distance: more than the \
         {declared:.2} declared"
    );
    assert!(
        share(missed.len()) <= 0.05,
        "{} of {PLANS} answers infeasible although a detour keeps the margins: {missed:?}",
        missed.len()
    );
    assert!(
        share(mixture_open) <= 0.15,
        "{mixture_open} of {PLANS} answers infeasible although a detour keeps the stated rule \
         under the mixture oracle's prediction"
    );
}

/// A target that crosses the goal 2 s in and moves on at 5 m/s: tracked to 1 cm the goal is
/// free by the time the UAV arrives (6 s) and the plan goes straight; tracked to 3 m over
/// 1.5 s its k·σ circle (σ_v ≈ 3√2/1.5 m/s alone) keeps the goal covered from the earliest
/// arrival to the horizon, and under the single tier veer says so at once instead of
/// searching its whole budget. Under the two tiers the arrival is beyond the hard horizon,
/// where the error is the one at 3 s: the goal is free by then, at a risk within budget.
#[test]
fn a_goal_the_track_cannot_clear_is_infeasible_with_the_reason() {
    use veer_core::model::{
        ObservationMsg, ObstacleMsg, PlanRequest, PlannerMsg, StatusMsg, UavMsg,
    };
    let request = |sigma: f64, planner: Option<PlannerMsg>| {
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
                    velocity: None,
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
                min_waypoint_spacing_m: None,
            },
            wind: None,
            previous_plan: None,
            tracking: None,
            planner,
        }
    };
    let single_tier = PlannerMsg {
        hard_horizon_s: Some(3600.0),
        hold_after_arrival_s: Some(0.0),
        ..PlannerMsg::default()
    };
    let plan = |r: &PlanRequest| {
        engine::plan(r, &Limits::default(), engine::Control::none()).expect("a valid request")
    };
    let precise = plan(&request(0.01, Some(single_tier)));
    assert_eq!(precise.status, StatusMsg::Clear, "{:?}", precise.reason);
    let noisy = plan(&request(3.0, Some(single_tier)));
    assert_eq!(noisy.status, StatusMsg::Infeasible);
    let reason = noisy.reason.unwrap_or_default();
    assert!(
        reason.contains("end of the path stays within the required margin"),
        "{reason}"
    );
    let tiered = plan(&request(3.0, None));
    assert_ne!(tiered.status, StatusMsg::Infeasible, "{:?}", tiered.reason);
    let beyond = tiered.safety.risk_beyond_hard_horizon.expect("planned");
    assert!(beyond <= 1e-3, "{beyond:e}");
}

/// The oracle that `infeasible` answers are measured against (DESIGN §3.6) is the exact
/// posterior of the true kind of motion: hand-derived spreads for the polynomial kinds, and
/// an exact circle recovered by the turn fit.
#[test]
fn the_oracle_is_the_exact_posterior_of_the_true_motion() {
    use support::truth::{Kind, Truth};
    let times = [-3.0, -2.0, -1.0, 0.0];
    let moving = |kind, a: (f64, f64), omega| Truth {
        kind,
        p0: (10.0, -4.0),
        v0: (3.0, 4.0),
        a,
        omega,
    };
    // Static, 4 exact fixes at σ = 2: the mean is the point, σ = 2/√4.
    let still = Truth {
        kind: Kind::Static,
        ..moving(Kind::Static, (0.0, 0.0), 0.0)
    };
    let [(p, s)] = truth::oracle_prediction(&exact_track(&still, &times), &still, 2.0, &[7.0])[..]
    else {
        panic!("one time asked, one answer");
    };
    assert!(
        (p.0 - 10.0).abs() < 1e-12 && (p.1 + 4.0).abs() < 1e-12,
        "{p:?}"
    );
    assert!((s - 1.0).abs() < 1e-12, "σ {s}");
    // Straight at σ = 1: var(t) = 1/n + (t − t̄)²/Sxx, t̄ = −1.5, Sxx = 5; at 10 s
    // 0.25 + 11.5²/5 = 26.7.
    let straight = moving(Kind::Straight, (0.0, 0.0), 0.0);
    let [(p, s)] =
        truth::oracle_prediction(&exact_track(&straight, &times), &straight, 1.0, &[10.0])[..]
    else {
        panic!("one time asked, one answer");
    };
    let q = straight.position(10.0);
    assert!(
        (p.0 - q.0).abs() < 1e-9 && (p.1 - q.1).abs() < 1e-9,
        "{p:?} {q:?}"
    );
    assert!((s - 26.7_f64.sqrt()).abs() < 1e-9, "σ {s}");
    // Accelerating at 1 cm: the prior on a/2 (0.5²) shrinks the fitted a/2 by
    // f = v/(0.25 + v), v = σ²/Σr² its variance from the data, r the residual of t² on
    // (1, t) over the fixes (1, −1, −1, 1, so v = 1e-4/4). The prediction at t moves by
    // r(t)·f·|a|/2, r(5) = 25 − (3.5 − 3·6.5) = 41.
    let accelerating = moving(Kind::Accelerating, (0.6, 0.8), 0.0);
    let at = truth::oracle_prediction(
        &exact_track(&accelerating, &times),
        &accelerating,
        0.01,
        &[5.0],
    );
    let q = accelerating.position(5.0);
    let off = ((at[0].0.0 - q.0).powi(2) + (at[0].0.1 - q.1).powi(2)).sqrt();
    let v = 1e-4 / 4.0;
    let expected = 41.0 * v / (0.25 + v) * 0.5;
    assert!((off - expected).abs() < 1e-7, "{off} against {expected}");
    // Turning at 12 °/s: the fit from exact fixes lands on the circle 5 s ahead (at 0.1 mm
    // the turn-rate prior's pull is below a micrometre).
    let turning = moving(Kind::Turning, (0.0, 0.0), 12f64.to_radians());
    let at = truth::oracle_prediction(&exact_track(&turning, &times), &turning, 1e-4, &[5.0]);
    let q = turning.position(5.0);
    assert!(
        (at[0].0.0 - q.0).abs() < 1e-6 && (at[0].0.1 - q.1).abs() < 1e-6,
        "{:?} {q:?}",
        at[0].0
    );
    assert!(at[0].1 > 0.0 && at[0].1 < 0.01, "σ {}", at[0].1);
}

/// The mixture oracle (told the noise, not the kind; DESIGN §3.6) finds each kind of motion
/// from a 1 cm track: its prediction 5 s on lies within 2σ of the truth, and σ stays under
/// half a metre, which only the right kind can give (a turn read as an acceleration is
/// metres off by then).
#[test]
fn the_mixture_oracle_tells_the_kinds_apart_at_one_centimetre() {
    use support::truth::{Kind, Truth};
    let times = [-4.0, -3.0, -2.0, -1.0, 0.0];
    for (kind, a, omega) in [
        (Kind::Static, (0.0, 0.0), 0.0),
        (Kind::Straight, (0.0, 0.0), 0.0),
        (Kind::Accelerating, (0.6, 0.8), 0.0),
        (Kind::OffHeading, (-0.8, 0.6), 0.0),
        (Kind::Turning, (0.0, 0.0), 9f64.to_radians()),
    ] {
        let truth = Truth {
            kind,
            p0: (10.0, -4.0),
            v0: if kind == Kind::Static {
                (0.0, 0.0)
            } else {
                (3.0, 4.0)
            },
            a,
            omega,
        };
        let track = exact_track(&truth, &times);
        let [(p, s)] = truth::mixture_prediction(&track, 0.01, &[5.0])[..] else {
            panic!("one time asked, one answer");
        };
        let q = truth.position(5.0);
        let off = ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
        assert!(off <= 2.0 * s && s < 0.5, "{kind:?}: {off} m off, σ {s}");
    }
}

/// Fixes of `truth` at `times` without noise.
fn exact_track(
    truth: &support::truth::Truth,
    times: &[f64],
) -> Vec<veer_core::model::ObservationMsg> {
    times
        .iter()
        .map(|&t| {
            let p = truth.position(t);
            veer_core::model::ObservationMsg {
                t,
                x: p.0,
                y: p.1,
                sigma: None,
                velocity: None,
            }
        })
        .collect()
}
