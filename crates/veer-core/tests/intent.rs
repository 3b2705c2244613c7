//! Obstacles with a declared timed path (DESIGN §3.7): predicted where the path says, held
//! at its ends, checked against a track, and planned around; the plans are flown against the
//! intent by the tests' own geometry.

use veer_judge as support;

use serde_json::json;
use support::{P, point_polygon};
use veer_core::engine::{self, Control};
use veer_core::error::Error;
use veer_core::model::{
    MotionClassMsg, PlanRequest, PlanResponse, PredictRequest, PredictResponse, StatusMsg,
};
use veer_core::validate::Limits;

fn plan(v: &serde_json::Value) -> Result<PlanResponse, Error> {
    let req: PlanRequest = serde_json::from_value(v.clone()).expect("a request");
    engine::plan(&req, &Limits::default(), Control::none())
}

fn predict(v: serde_json::Value) -> PredictResponse {
    let req: PredictRequest = serde_json::from_value(v).expect("a request");
    engine::predict(&req, &Limits::default(), Control::none()).expect("valid")
}

/// A 10 × 10 m square about the reference point.
fn square() -> serde_json::Value {
    json!([{"x": -5, "y": -5}, {"x": 5, "y": -5}, {"x": 5, "y": 5}, {"x": -5, "y": 5}])
}

/// An L: east along y = 0 for 10 s, then north for 10 s, 10 m/s.
fn l_intent() -> serde_json::Value {
    json!([{"x": 0, "y": 0, "t": 0}, {"x": 100, "y": 0, "t": 10}, {"x": 100, "y": 100, "t": 20}])
}

/// Where the L puts the obstacle at `t`, written out again here.
fn l_position(t: f64) -> P {
    let t = t.clamp(0.0, 20.0);
    if t <= 10.0 {
        (10.0 * t, 0.0)
    } else {
        (100.0, 10.0 * (t - 10.0))
    }
}

/// The path's position at `t` (held at its ends).
fn on_path(resp: &PlanResponse, t: f64) -> P {
    support::fleet::at(&resp.path, t)
}

/// The smallest distance from the flown path to the square flying the L, every 10 ms.
fn clearance_to_l(resp: &PlanResponse) -> f64 {
    let end = resp.path.last().expect("a path").t;
    let square: Vec<P> = vec![(-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)];
    (0..=(end * 100.0).ceil() as usize)
        .map(|i| {
            let t = i as f64 / 100.0;
            let (u, o) = (on_path(resp, t), l_position(t));
            point_polygon((u.0 - o.0, u.1 - o.1), &square)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn an_intent_is_predicted_along_its_path_and_held_at_its_ends() {
    let resp = predict(json!({
        "obstacles": [{"id": "a", "polygon": square(), "intent": l_intent(),
            "intent_sigma_m": 2.0, "intent_sigma_growth_m_s": 0.5}],
        "times": [-3, 0, 5, 10, 15, 20, 30]
    }));
    let o = &resp.obstacles[0];
    assert_eq!(o.motion, MotionClassMsg::Intent);
    let expected = [
        (-3.0, (0.0, 0.0), 2.0),
        (0.0, (0.0, 0.0), 2.0),
        (5.0, (50.0, 0.0), 4.5),
        (10.0, (100.0, 0.0), 7.0),
        (15.0, (100.0, 50.0), 9.5),
        (20.0, (100.0, 100.0), 12.0),
        (30.0, (100.0, 100.0), 17.0),
    ];
    for (p, (t, (x, y), sigma)) in o.predicted.iter().zip(expected) {
        assert_eq!(p.t, t);
        assert!((p.x - x).abs() < 1e-9 && (p.y - y).abs() < 1e-9, "{p:?}");
        assert!((p.sigma - sigma).abs() < 1e-9, "{p:?}");
        assert_eq!(p.rotation, 0.0);
    }
    // The estimate is the intent's first point and its first leg's velocity.
    assert_eq!(o.estimate.state, vec![0.0, 0.0, 10.0, 0.0]);
}

#[test]
fn a_uav_crossing_the_intent_where_the_obstacle_will_be_goes_round_it() {
    // The UAV flies north along x = 100 from y = -100 at 10 m/s: at t = 10 it would reach
    // (100, 0), where the obstacle turns the corner of its L.
    let req = json!({
        "global_path": [{"x": 100, "y": -100}, {"x": 100, "y": 250}],
        "obstacles": [{"id": "a", "polygon": square(), "intent": l_intent()}],
        "uav": {"speed": 10, "safety_distance": 5}, "planner": {"seed": 1}
    });
    let resp = plan(&req).expect("valid");
    assert_eq!(resp.status, StatusMsg::Replanned, "{:?}", resp.reason);
    assert_eq!(resp.obstacles[0].motion, MotionClassMsg::Intent);
    assert!(resp.obstacles[0].threat);
    let clearance = clearance_to_l(&resp);
    assert!(clearance >= 5.0 - 1e-3, "{clearance} m");
    // The same crossing 40 s later: the obstacle has long since stopped at (100, 100),
    // where the intent leaves it, and the path through there is blocked for good.
    let mut late = req.clone();
    late["uav"]["start_time"] = json!(40.0);
    let resp = plan(&late).expect("valid");
    assert_eq!(resp.status, StatusMsg::Replanned, "{:?}", resp.reason);
    assert!(clearance_to_l(&resp) >= 5.0 - 1e-3);
    // Crossing its first leg at x = 50 after the obstacle has passed there (t = 5) is
    // clear: an intent says when, not only where.
    let behind = json!({
        "global_path": [{"x": 50, "y": -150}, {"x": 50, "y": 100}],
        "obstacles": [{"id": "a", "polygon": square(), "intent": l_intent()}],
        "uav": {"speed": 10, "safety_distance": 5}, "planner": {"seed": 1}
    });
    let resp = plan(&behind).expect("valid");
    assert_eq!(resp.status, StatusMsg::Clear, "{:?}", resp.reason);
    assert!(clearance_to_l(&resp) >= 5.0);
}

#[test]
fn a_corner_between_knots_is_not_cut() {
    // A hairpin every 0.3 s, finer than the planner's 0.5 s knots: the obstacle zigzags
    // across y = 0 while it moves east at 2 m/s. The UAV's mission crosses its band.
    let zig: Vec<serde_json::Value> = (0..=100)
        .map(|i| {
            let t = 0.3 * f64::from(i);
            json!({"x": 2.0 * t, "y": if i % 2 == 0 { -6.0 } else { 6.0 }, "t": t})
        })
        .collect();
    let resp = plan(&json!({
        "global_path": [{"x": 20, "y": -100}, {"x": 20, "y": 100}],
        "obstacles": [{"id": "z", "polygon": [{"x": -1, "y": -1}, {"x": 1, "y": -1},
            {"x": 1, "y": 1}, {"x": -1, "y": 1}], "intent": zig.clone()}],
        "uav": {"speed": 10, "safety_distance": 3}, "planner": {"seed": 2}
    }))
    .expect("valid");
    assert_ne!(resp.status, StatusMsg::Infeasible, "{:?}", resp.reason);
    let at = |t: f64| -> P {
        let last = zig.len() - 1;
        let i = ((t / 0.3).floor() as usize).min(last - 1);
        let (a, b) = (&zig[i], &zig[i + 1]);
        let f = ((t - 0.3 * i as f64) / 0.3).clamp(0.0, 1.0);
        let g = |v: &serde_json::Value, k: &str| v[k].as_f64().expect("a number");
        (
            g(a, "x") + f * (g(b, "x") - g(a, "x")),
            g(a, "y") + f * (g(b, "y") - g(a, "y")),
        )
    };
    let unit: Vec<P> = vec![(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let end = resp.path.last().expect("a path").t.min(30.0);
    let worst = (0..=(end * 200.0) as usize)
        .map(|i| {
            let t = i as f64 / 200.0;
            let (u, o) = (on_path(&resp, t), at(t));
            point_polygon((u.0 - o.0, u.1 - o.1), &unit)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(worst >= 3.0 - 1e-3, "{worst} m");
}

#[test]
fn a_track_checks_the_intent_and_wins_when_they_disagree() {
    // Fixes along the L's first leg, 0.5 m noise-free: the obstacle conforms.
    let along: Vec<serde_json::Value> = (0..5)
        .map(|k| json!({"t": f64::from(k), "x": 10.0 * f64::from(k), "y": 0.0, "sigma": 0.5}))
        .collect();
    let resp = predict(json!({
        "obstacles": [{"id": "a", "polygon": square(), "intent": l_intent(), "track": along}],
        "times": [15]
    }));
    let o = &resp.obstacles[0];
    assert_eq!(o.motion, MotionClassMsg::Intent, "{}", o.reason);
    assert!(o.reason.contains("conforms"), "{}", o.reason);
    assert!((o.predicted[0].y - 50.0).abs() < 1e-9);
    // Fixes heading south instead: 40 m off the intent at the last fix. The track's
    // prediction is used, and the answer says why.
    let south: Vec<serde_json::Value> = (0..5)
        .map(|k| json!({"t": f64::from(k), "x": 0.0, "y": -10.0 * f64::from(k), "sigma": 0.5}))
        .collect();
    let resp = predict(json!({
        "obstacles": [{"id": "a", "polygon": square(), "intent": l_intent(), "track": south}],
        "times": [6]
    }));
    let o = &resp.obstacles[0];
    assert_eq!(o.motion, MotionClassMsg::Linear, "{}", o.reason);
    assert!(
        resp.warnings
            .iter()
            .any(|w| w.contains("obstacle a: intent not followed")),
        "{:?}",
        resp.warnings
    );
    assert!(
        (o.predicted[0].y + 60.0).abs() < 1.0,
        "{:?}",
        o.predicted[0]
    );
}

#[test]
fn a_bad_intent_is_refused_naming_the_field() {
    let fields = |obstacle: serde_json::Value| -> Vec<String> {
        let req = json!({
            "global_path": [{"x": 0, "y": 0}, {"x": 100, "y": 0}],
            "obstacles": [obstacle],
            "uav": {"speed": 10, "safety_distance": 5}
        });
        match plan(&req) {
            Err(Error::Invalid(e)) => e.violations.into_iter().map(|v| v.field).collect(),
            other => panic!("not refused: {other:?}"),
        }
    };
    let decreasing = json!([{"x": 0, "y": 0, "t": 0}, {"x": 10, "y": 0, "t": 5},
        {"x": 20, "y": 0, "t": 4}]);
    assert_eq!(
        fields(json!({"polygon": square(), "intent": decreasing})),
        ["obstacles[0].intent[2].t"]
    );
    assert_eq!(
        fields(json!({"polygon": square(), "intent": [{"x": 0, "y": 0, "t": 0}]})),
        ["obstacles[0].intent"]
    );
    assert_eq!(
        fields(json!({"polygon": square(), "intent": l_intent(), "intent_sigma_m": -1})),
        ["obstacles[0].intent_sigma_m"]
    );
    assert_eq!(
        fields(json!({"polygon": square(), "intent_sigma_growth_m_s": 1})),
        ["obstacles[0].intent_sigma_growth_m_s"]
    );
    assert_eq!(
        fields(json!({"polygon": square(), "intent": l_intent(), "motion": "linear"})),
        ["obstacles[0].motion"]
    );
    // A per-point σ on some points only, beside an obstacle-wide one, or negative.
    let partly = json!([{"x": 0, "y": 0, "t": 0, "sigma_m": 1}, {"x": 10, "y": 0, "t": 5}]);
    assert_eq!(
        fields(json!({"polygon": square(), "intent": partly})),
        ["obstacles[0].intent[1].sigma_m"]
    );
    let both =
        json!([{"x": 0, "y": 0, "t": 0, "sigma_m": 1}, {"x": 10, "y": 0, "t": 5, "sigma_m": 2}]);
    assert_eq!(
        fields(json!({"polygon": square(), "intent": both, "intent_sigma_m": 1})),
        ["obstacles[0].intent_sigma_m"]
    );
    let negative =
        json!([{"x": 0, "y": 0, "t": 0, "sigma_m": 1}, {"x": 10, "y": 0, "t": 5, "sigma_m": -2}]);
    assert_eq!(
        fields(json!({"polygon": square(), "intent": negative})),
        ["obstacles[0].intent[1].sigma_m"]
    );
}

/// A still obstacle at (50, 0) whose own prediction says how uncertain it is: σ 0 up to
/// t = 5 and from t = 5.5 on, 20 m at t = 5.25, between the field's knots at 5.0 and 5.5.
fn bulging_intent() -> serde_json::Value {
    json!([{"x": 50, "y": 0, "t": 0, "sigma_m": 0}, {"x": 50, "y": 0, "t": 5, "sigma_m": 0},
        {"x": 50, "y": 0, "t": 5.25, "sigma_m": 20}, {"x": 50, "y": 0, "t": 5.5, "sigma_m": 0},
        {"x": 50, "y": 0, "t": 10, "sigma_m": 0}])
}

#[test]
fn an_intent_may_give_its_sigma_point_by_point() {
    let resp = predict(json!({
        "obstacles": [{"id": "a", "polygon": square(), "intent": bulging_intent()}],
        "times": [-1, 0, 5, 5.125, 5.25, 5.375, 5.5, 20]
    }));
    let o = &resp.obstacles[0];
    assert_eq!(o.motion, MotionClassMsg::Intent);
    let sigmas: Vec<f64> = o.predicted.iter().map(|p| p.sigma).collect();
    let expected = [0.0, 0.0, 0.0, 10.0, 20.0, 10.0, 0.0, 0.0];
    for (got, want) in sigmas.iter().zip(expected) {
        assert!((got - want).abs() < 1e-9, "{sigmas:?}");
    }
}

#[test]
fn a_per_point_sigma_between_knots_keeps_its_margin() {
    // The UAV flies along y = 30 at 10 m/s and is beside the obstacle at t = 5, under one
    // tier (margins to the horizon). σ is 0 at every knot, so 30 m would clear the 5 m
    // safety distance; between the knots at 5.0 and 5.5 the margin peaks at 5 + 2·20 = 45 m.
    let req = |intent: serde_json::Value| {
        json!({
            "global_path": [{"x": 0, "y": 30}, {"x": 100, "y": 30}],
            "obstacles": [{"id": "a", "polygon": square(), "intent": intent}],
            "uav": {"speed": 10, "safety_distance": 5},
            "planner": {"seed": 1, "hard_horizon_s": 1000, "hold_after_arrival_s": 0}
        })
    };
    let flat =
        json!([{"x": 50, "y": 0, "t": 0, "sigma_m": 0}, {"x": 50, "y": 0, "t": 10, "sigma_m": 0}]);
    let resp = plan(&req(flat)).expect("valid");
    assert_eq!(resp.status, StatusMsg::Clear, "{:?}", resp.reason);
    let resp = plan(&req(bulging_intent())).expect("valid");
    assert_eq!(resp.status, StatusMsg::Replanned, "{:?}", resp.reason);
    // At t = 5.25 the path keeps the 45 m from the square's outline the margin asks for
    // (the grown polygon's distance), checked by the test's own geometry.
    let square: Vec<P> = vec![(-5.0, -5.0), (5.0, -5.0), (5.0, 5.0), (-5.0, 5.0)];
    let u = on_path(&resp, 5.25);
    let d = point_polygon((u.0 - 50.0, u.1), &square);
    assert!(d >= 45.0 - 1e-3, "{d} m from the square at t = 5.25");
}
