//! The two-tier rule (DESIGN §3.9): a crossing target met beyond the hard horizon gets a
//! plan that keeps safety distance + k·σ up to the hard horizon and the safety distance
//! after it, checked by the judges' own sampler, and whose risk beyond it is within the
//! budget; asked for a hard horizon past the prediction horizon, the single tier of a
//! caller that flies the plan to its end.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use veer_core::engine;
use veer_core::model::{
    ObservationMsg, ObstacleMsg, PlanRequest, PlannerMsg, PointMsg, StatusMsg, UavMsg,
};
use veer_core::validate::Limits;
use veer_judge::worst_excess_tiered;

/// A 10 m aircraft crossing a 600 m mission at 15 m/s, tracked for 9 s at 1 Hz through 1 m
/// of noise: flown straight, the vehicle meets it about 32 s in.
fn crossing(planner: PlannerMsg) -> PlanRequest {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let noise = Normal::new(0.0, 1.0).expect("a finite σ");
    let polygon = (0..12)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 12.0;
            PointMsg {
                x: 10.35 * a.cos(),
                y: 10.35 * a.sin(),
            }
        })
        .collect();
    let track = (-9..=0)
        .map(|k| {
            let t = f64::from(k);
            ObservationMsg {
                t,
                x: 330.0 + noise.sample(&mut rng),
                y: 480.0 - 15.0 * t + noise.sample(&mut rng),
                sigma: Some(1.0),
                velocity: None,
            }
        })
        .collect();
    PlanRequest {
        global_path: vec![PointMsg { x: 0.0, y: 0.0 }, PointMsg { x: 600.0, y: 0.0 }],
        obstacles: vec![ObstacleMsg {
            id: Some("aircraft".into()),
            polygon,
            track,
            ..ObstacleMsg::default()
        }],
        wind: None,
        uav: UavMsg {
            speed: 10.0,
            safety_distance: 10.0,
            start_time: None,
            max_turn_deg: None,
            min_waypoint_spacing_m: None,
        },
        tracking: None,
        planner: Some(PlannerMsg {
            seed: Some(1),
            ..planner
        }),
        previous_plan: None,
    }
}

const HARD: f64 = 10.0;
const BUDGET: f64 = 0.1;

/// The single tier: k·σ out to the prediction horizon, no wait judged at the goal.
fn single_tier() -> PlannerMsg {
    PlannerMsg {
        hard_horizon_s: Some(3600.0),
        hold_after_arrival_s: Some(0.0),
        ..PlannerMsg::default()
    }
}

#[test]
fn a_far_crossing_gets_a_plan_that_keeps_the_hard_margin_near_and_the_budget_beyond() {
    let single = crossing(single_tier());
    let answer = engine::plan(&single, &Limits::default(), engine::Control::none())
        .expect("a valid request");
    assert_eq!(
        answer.status,
        StatusMsg::Infeasible,
        "the single tier's k·σ out to the horizon leaves no detour"
    );
    let tiered = crossing(PlannerMsg {
        hard_horizon_s: Some(HARD),
        hold_after_arrival_s: Some(10.0),
        max_risk: Some(BUDGET),
        ..PlannerMsg::default()
    });
    let answer = engine::plan(&tiered, &Limits::default(), engine::Control::none())
        .expect("a valid request");
    assert_eq!(answer.status, StatusMsg::Replanned, "{:?}", answer.reason);
    let excess = worst_excess_tiered(&tiered, &answer, HARD);
    assert!(excess >= -1e-6, "a margin broken by {excess} m");
    let mut flown = tiered.clone();
    flown.global_path = answer
        .path
        .iter()
        .map(|p| PointMsg { x: p.x, y: p.y })
        .collect();
    let risk = engine::assess(&flown, &Limits::default(), 10.0)
        .expect("a valid request")
        .expect("flyable without wind");
    assert!(
        risk.beyond_hard_horizon <= BUDGET,
        "risk {:.3e} beyond the hard horizon",
        risk.beyond_hard_horizon
    );
    // The answer says what it promises: the rule, and the risk its own path runs.
    let safety = &answer.safety;
    assert_eq!(safety.hard_horizon_s, Some(HARD));
    assert_eq!(safety.max_risk, BUDGET);
    assert_eq!(safety.hold_after_arrival_s, 10.0);
    assert_eq!((safety.safety_distance_m, safety.confidence), (10.0, 2.0));
    let said = safety.risk.expect("a planned answer has a risk");
    assert!(
        (said - risk.total).abs() <= 1e-9 * risk.total,
        "{said} against {risk:?}"
    );
    let beyond = safety.risk_beyond_hard_horizon.expect("a planned answer");
    assert!((beyond - risk.beyond_hard_horizon).abs() <= 1e-9 * risk.total.max(1e-12));
    // Flown blind, the same path meets the error as it grows: the single tier's risk of it.
    let mut blind = flown.clone();
    blind.planner = Some(PlannerMsg {
        hold_after_arrival_s: Some(10.0),
        ..single_tier()
    });
    let grown = engine::assess(&blind, &Limits::default(), 10.0)
        .expect("a valid request")
        .expect("flyable without wind");
    let said_blind = safety.risk_flown_blind.expect("a planned answer");
    assert!(
        (said_blind - grown.total).abs() <= 1e-6 * grown.total,
        "{said_blind} against {grown:?}"
    );
    assert!(
        said_blind > 2.0 * said,
        "the error at the hard horizon is smaller than the grown one: {said_blind} against {said}"
    );
    let aircraft = &answer.obstacles[0];
    assert_eq!(aircraft.risk, Some(said), "one obstacle carries all of it");
    let peak = aircraft.risk_peak_t.expect("a risk above 0 has a peak");
    assert!(peak > 0.0 && peak < answer.flight_time + 10.0, "{peak}");
    let straight = engine::assess(&tiered, &Limits::default(), 10.0)
        .expect("a valid request")
        .expect("flyable without wind");
    assert!(
        straight.beyond_hard_horizon > BUDGET,
        "the straight path's risk {:.3e} would need no detour",
        straight.beyond_hard_horizon
    );
}

#[test]
fn a_hard_horizon_past_the_prediction_horizon_is_the_single_tier() {
    let plain = crossing(single_tier());
    let long = crossing(PlannerMsg {
        hard_horizon_s: Some(240.0),
        ..single_tier()
    });
    let a =
        engine::plan(&plain, &Limits::default(), engine::Control::none()).expect("a valid request");
    let b =
        engine::plan(&long, &Limits::default(), engine::Control::none()).expect("a valid request");
    assert_eq!(a.status, b.status);
    assert_eq!(a.path, b.path);
    assert_eq!(a.reason, b.reason);
    // Both report the hard tier over the whole prediction horizon: four times the flight
    // of 60 s.
    for answer in [&a, &b] {
        assert_eq!(answer.safety.hard_horizon_s, Some(240.0));
        assert_eq!(answer.safety.prediction_horizon_s, Some(240.0));
        assert_eq!(answer.safety.risk, None, "infeasible: no path, no risk");
        assert_eq!(answer.safety.risk_flown_blind, None);
    }
}

#[test]
fn an_infeasible_answer_names_the_part_of_the_rule_no_detour_keeps() {
    // The aircraft crosses the goal a few seconds after the earliest arrival, while the
    // vehicle waits there: no detour changes that, and the wait is beyond the hard horizon.
    // The reason names the budget and what the best detour runs beyond it.
    let mut tight = crossing(PlannerMsg {
        hard_horizon_s: Some(HARD),
        hold_after_arrival_s: Some(10.0),
        max_risk: Some(1e-9),
        ..PlannerMsg::default()
    });
    for fix in &mut tight.obstacles[0].track {
        fix.x += 270.0;
        fix.y += 15.0 * 34.0;
    }
    let answer =
        engine::plan(&tight, &Limits::default(), engine::Control::none()).expect("a valid request");
    assert_eq!(answer.status, StatusMsg::Infeasible);
    let reason = answer.reason.expect("an infeasible answer says why");
    assert!(
        reason.starts_with(
            "no detour keeps the collision risk beyond the hard horizon within max_risk 1.0e-9"
        ),
        "{reason}"
    );
    let runs: f64 = reason
        .rsplit("the best runs ")
        .next()
        .and_then(|r| r.strip_suffix(" there"))
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("a risk in {reason}"));
    assert!(
        runs > BUDGET && runs <= 1.0,
        "waiting in the aircraft's way is a large risk: {reason}"
    );
}
