//! What the planning unit tests share: a request of the local API made ready to plan, its
//! obstacle field, and the local problem between two of its points.

use serde_json::json;

use super::cost::LocalProblem;
use super::field::ObstacleField;
use super::input::PlanInput;
use super::planner::obstacle_field;
use crate::geometry::Aabb;
use crate::math::Vec2;
use crate::model::PlanRequest;
use crate::prediction::predict_obstacles;
use crate::validate::{self, Limits};

/// A 20 m path along the x axis past a 2 × 2 m box centred at (10, `box_y`), at 1 m/s with a
/// 0.5 m safety distance and no wind.
pub(super) fn boxed(box_y: f64, seed: u64) -> PlanInput {
    let (lo, hi) = (box_y - 1.0, box_y + 1.0);
    input(json!({
        "global_path": [{"x": 0.0, "y": 0.0}, {"x": 20.0, "y": 0.0}],
        "obstacles": [{"id": "box", "polygon": [
            {"x": 9.0, "y": lo}, {"x": 11.0, "y": lo}, {"x": 11.0, "y": hi}, {"x": 9.0, "y": hi}]}],
        "uav": {"speed": 1.0, "safety_distance": 0.5},
        "planner": {"seed": seed}
    }))
}

/// A request as the planner gets it, from its JSON.
pub(super) fn input(request: serde_json::Value) -> PlanInput {
    let req: PlanRequest = serde_json::from_value(request).expect("a request");
    validate::plan_input(&req, &Limits::default()).expect("a valid request")
}

/// `input`'s obstacles prepared over the next `horizon` seconds.
pub(super) fn field(input: &PlanInput, horizon: f64) -> ObstacleField {
    let predictions = predict_obstacles(&input.obstacles, &input.tracking).predictions;
    obstacle_field(input, &predictions, input.start_time + horizon)
}

/// The local problem from `p` to `q` at the request's start, without entry or exit
/// direction, in a box `pad` metres around both.
pub(super) fn problem<'a>(
    input: &PlanInput,
    field: &'a ObstacleField,
    p: Vec2,
    q: Vec2,
    pad: f64,
) -> LocalProblem<'a> {
    LocalProblem {
        p,
        q,
        t_p: input.start_time,
        dir_in: None,
        dir_out: None,
        flight: input.flight,
        max_turn: input.max_turn_deg.to_radians(),
        field,
        bounds: Aabb::of_segment(p, q).expanded(pad),
        turn_weight: (q - p).norm() / input.flight.speed,
        risk_budget: input.planner.max_risk,
        hold_at_q: 0.0,
    }
}
