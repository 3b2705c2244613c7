//! Each answer judged: a plan flown against the truth, an `infeasible` searched against the
//! truth and against veer's own margins, predictions measured against the true position.

use veer_core::model::{MotionClassMsg, NoiseSourceMsg, PlanResponse};

use super::battery::{PlanCase, TrackCase, flown_clearance};
use super::oracles::{model_aware_detour, truth_aware_detour};
use crate::{P, norm, sub};

/// How one plan fared against the truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// Flown clearance ≥ the safety distance.
    Safe(f64),
    /// Closer than the safety distance, not touching.
    InsideSafety(f64),
    /// Touched or entered a true obstacle.
    Collision(f64),
    /// `infeasible`, and the truth-aware search found nothing either.
    InfeasibleJustified,
    /// `infeasible`; a detour safe against the truth exists, but none is safe against
    /// veer's k·σ prediction: the track could not tell where the target goes.
    InfeasibleUncertain,
    /// `infeasible` although a detour safe against veer's own prediction exists: the
    /// planner missed it.
    InfeasibleMissed,
}

/// Judges an answer against the truth.
pub fn judge(case: &PlanCase, resp: &PlanResponse) -> Outcome {
    use veer_core::model::StatusMsg;
    if resp.status == StatusMsg::Infeasible {
        return if truth_aware_detour(case).is_none() {
            Outcome::InfeasibleJustified
        } else if model_aware_detour(case).is_some() {
            Outcome::InfeasibleMissed
        } else {
            Outcome::InfeasibleUncertain
        };
    }
    let path: Vec<(P, f64)> = resp.path.iter().map(|p| ((p.x, p.y), p.t)).collect();
    let c = flown_clearance(&path, &case.truths, &case.shapes);
    if c <= 0.0 {
        Outcome::Collision(c)
    } else if c < case.request.uav.safety_distance {
        Outcome::InsideSafety(c)
    } else {
        Outcome::Safe(c)
    }
}

/// Errors of one predict answer against the truth, per horizon: (|error|, σ).
pub fn prediction_errors(
    case: &TrackCase,
    resp: &veer_core::model::PredictResponse,
) -> Vec<(f64, f64)> {
    let o = &resp.obstacles[0];
    o.predicted
        .iter()
        .map(|p| {
            let truth = case.truth.position(p.t);
            (norm(sub((p.x, p.y), truth)), p.sigma)
        })
        .collect()
}

/// The class and noise source veer reported (for the tables).
pub fn reported(
    resp: &veer_core::model::PredictResponse,
) -> (MotionClassMsg, Option<NoiseSourceMsg>) {
    let o = &resp.obstacles[0];
    (o.motion, o.measurement_noise.map(|n| n.source))
}
