//! The escape move of `infeasible` answers (DESIGN §5.5), on cases whose best move can be
//! worked out by hand.

use serde_json::json;
use veer_core::engine::{self, Control};
use veer_core::model::{EscapeMsg, PlanRequest, PlanResponse, SourceMsg, StatusMsg};
use veer_core::validate::Limits;

fn plan(v: serde_json::Value) -> PlanResponse {
    let req: PlanRequest = serde_json::from_value(v).expect("a request");
    engine::plan(&req, &Limits::default(), Control::none()).expect("valid")
}

fn escape_of(resp: &PlanResponse) -> &EscapeMsg {
    assert_eq!(resp.status, StatusMsg::Infeasible, "{:?}", resp.reason);
    assert!(resp.path.is_empty(), "an escape is never the answer's path");
    let e = resp.escape.as_ref().expect("an escape");
    assert!(e.path.iter().all(|p| p.source == SourceMsg::Local));
    assert_eq!(e.path[0].t, 0.0);
    assert_eq!(e.horizon_s, 10.0);
    e
}

/// Distance from (x, y) to the box [x0, x1] × [y0, y1].
fn to_box(x: f64, y: f64, b: (f64, f64, f64, f64)) -> f64 {
    let dx = (b.0 - x).max(x - b.1).max(0.0);
    let dy = (b.2 - y).max(y - b.3).max(0.0);
    dx.hypot(dy)
}

#[test]
fn a_start_inside_a_margin_gets_out_of_it() {
    // 5 m from a box with 10 m required: 5 m short at the start, whatever is flown.
    let b = (5.0, 40.0, -20.0, 20.0);
    let resp = plan(json!({
        "global_path": [{"x": 0, "y": 0}, {"x": 1000, "y": 0}],
        "obstacles": [{"id": "box", "polygon": [{"x": b.0, "y": b.2}, {"x": b.1, "y": b.2},
            {"x": b.1, "y": b.3}, {"x": b.0, "y": b.3}]}],
        "uav": {"speed": 10, "safety_distance": 10}, "planner": {"seed": 1}
    }));
    assert!(resp.reason.as_deref().is_some_and(|r| r.contains("start")));
    let e = escape_of(&resp);
    assert!((e.shortfall_m - 5.0).abs() < 1e-3, "{e:?}");
    assert!(
        (e.min_clearance_m.expect("finite") - 5.0).abs() < 1e-6,
        "{e:?}"
    );
    // Within the safety distance now, of an obstacle whose place is certain: a chance of 1,
    // and no entry after (it leaves, and K is left for good).
    assert!((e.risk - 1.0).abs() < 1e-9, "{e:?}");
    // It ends outside the margin, and every turn point is farther out than the start.
    let end = e.path.last().expect("an end");
    assert!(to_box(end.x, end.y, b) >= 10.0, "{e:?}");
    for p in &e.path[1..] {
        assert!(to_box(p.x, p.y, b) > 5.0, "{p:?}");
    }
    // 10 s at 10 m/s: each leg as long as its time allows.
    let flown: f64 = e
        .path
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum();
    assert!((flown - 100.0).abs() < 1e-6, "{flown}");
}

#[test]
fn a_mission_that_is_safe_for_now_is_the_escape() {
    // The goal lies inside a box: infeasible, but the first 10 s of the mission keep every
    // margin, and nothing ends nearer to where the mission goes.
    let resp = plan(json!({
        "global_path": [{"x": 0, "y": 0}, {"x": 1000, "y": 0}],
        "obstacles": [{"id": "goal", "polygon": [{"x": 990, "y": -10}, {"x": 1010, "y": -10},
            {"x": 1010, "y": 10}, {"x": 990, "y": 10}]}],
        "uav": {"speed": 10, "safety_distance": 5}, "planner": {"seed": 1}
    }));
    let e = escape_of(&resp);
    assert_eq!(e.shortfall_m, 0.0);
    assert_eq!(
        e.risk, 0.0,
        "an untracked box far from the move runs no risk"
    );
    let end = e.path.last().expect("an end");
    assert!(
        (end.x - 100.0).abs() < 1e-9 && end.y.abs() < 1e-9,
        "{end:?}"
    );
    assert!((end.t - 10.0).abs() < 1e-9);
}

#[test]
fn a_wall_coming_head_on_is_fled_from() {
    // A 1200 m wide front closing at 10 m/s from 150 m: no detour gets round it (its ends
    // are 600 m off, and it closes on a vehicle fleeing sideways at 10 m/s within 30 s), and
    // flying the mission meets it after 7.5 s. Flying away at 10 m/s holds the gap.
    let track: Vec<_> = (0..5)
        .map(|k| json!({"t": -4.0 + f64::from(k), "x": 190.0 - 10.0 * f64::from(k), "y": 0.0, "sigma": 0.1}))
        .collect();
    let resp = plan(json!({
        "global_path": [{"x": 0, "y": 0}, {"x": 1000, "y": 0}],
        "obstacles": [{"id": "front", "motion": "linear", "track": track,
            "polygon": [{"x": 0, "y": -600}, {"x": 20, "y": -600}, {"x": 20, "y": 600}, {"x": 0, "y": 600}]}],
        "uav": {"speed": 10, "safety_distance": 5}, "planner": {"seed": 1}
    }));
    let e = escape_of(&resp);
    // It keeps the margin for its 10 s, and heads away from the front as it ends (it was
    // judged flying on for another 10 s).
    assert_eq!(e.shortfall_m, 0.0, "{e:?}");
    assert!(e.min_clearance_m.expect("finite") > 5.0, "{e:?}");
    assert!(e.risk < 1e-6, "σ of centimetres and the margin kept: {e:?}");
    let n = e.path.len();
    assert!(e.path[n - 1].x < e.path[n - 2].x, "{e:?}");
    for w in e.path.windows(2) {
        assert!(w[1].t > w[0].t, "{e:?}");
    }
}
