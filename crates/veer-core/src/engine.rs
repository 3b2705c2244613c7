//! The one entry point of the core: validate a request, run it, build the response.
//! Both the CLI and the network transports call these functions and nothing deeper.

use std::time::Instant;

use rand::RngExt;

use crate::error::Error;
use crate::model::{
    ContinuityCauseMsg, ContinuityKindMsg, ContinuityMsg, ConvergencePointMsg, EscapeMsg,
    EstimateMsg, MeasurementNoiseMsg, MotionClassMsg, NoiseSourceMsg, ObstaclePredictionMsg,
    ObstacleResultMsg, PathPointMsg, PlanRequest, PlanResponse, PointMsg, PredictRequest,
    PredictResponse, PredictedPointMsg, SafetyMsg, SourceMsg, StatusMsg, StopReasonMsg, WindowMsg,
};
pub use crate::planning::Control;
use crate::planning::{
    self, ContinuityCause, ContinuityKind, PlanOutput, Source, Status, StopReason, TimedWaypoint,
};
use crate::prediction::{
    MeasurementNoise, MotionClass, NoiseSource, PredictedPosition, predict_obstacles,
};
use crate::validate::{self, Limits};

/// Validates and plans a request (DESIGN §1). Without `planner.seed` a seed is drawn here and
/// returned in the answer.
///
/// With `planner.on_deadline = best_effort` and a deadline, the search stops early enough to
/// answer the best safe path found by then; otherwise a passed deadline is
/// [`Error::DeadlineExceeded`]. Either way a deadline that passes is never answered late.
pub fn plan(
    req: &PlanRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<PlanResponse, Error> {
    let started = Instant::now();
    let input = validate::plan_input(req, limits)?;
    let seed = input.planner.seed.unwrap_or_else(|| rand::rng().random());
    let out = planning::plan(&input, seed, &control)?;
    Ok(plan_response(out, started.elapsed().as_secs_f64() * 1e3))
}

fn point(v: crate::math::Vec2) -> PointMsg {
    PointMsg { x: v.x, y: v.y }
}

fn class(c: MotionClass) -> MotionClassMsg {
    match c {
        MotionClass::Static => MotionClassMsg::Static,
        MotionClass::Linear => MotionClassMsg::Linear,
        MotionClass::Maneuvering => MotionClassMsg::Maneuvering,
        MotionClass::Intent => MotionClassMsg::Intent,
    }
}

fn predicted(p: &PredictedPosition) -> PredictedPointMsg {
    PredictedPointMsg {
        t: p.t,
        x: p.position.x,
        y: p.position.y,
        sigma: p.sigma,
        rotation: p.rotation,
        rotation_sigma: p.rotation_sigma,
    }
}

fn noise(n: &MeasurementNoise) -> MeasurementNoiseMsg {
    MeasurementNoiseMsg {
        sigma: n.sigma,
        source: match n.source {
            NoiseSource::Given => NoiseSourceMsg::Given,
            NoiseSource::PerObservation => NoiseSourceMsg::PerObservation,
            NoiseSource::Estimated => NoiseSourceMsg::Estimated,
            NoiseSource::Default => NoiseSourceMsg::Default,
        },
        dof: n.dof.and_then(|d| u32::try_from(d).ok()),
    }
}

/// A finite number, or `None` (JSON null) — the wire never carries NaN or ±∞.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn plan_response(out: PlanOutput, elapsed_ms: f64) -> PlanResponse {
    let PlanOutput {
        status,
        path,
        obstacles,
        windows,
        length,
        global_length,
        flight_time,
        min_clearance,
        seed,
        reason,
        conflicting_obstacles,
        warnings,
        escape,
        continuity,
        safety,
    } = out;
    let risk = safety.risk.as_ref();
    PlanResponse {
        status: match status {
            Status::Clear => StatusMsg::Clear,
            Status::Replanned => StatusMsg::Replanned,
            Status::Infeasible => StatusMsg::Infeasible,
        },
        path: path.iter().map(path_point).collect(),
        obstacles: obstacles
            .into_iter()
            .map(|o| ObstacleResultMsg {
                id: o.id,
                motion: class(o.class),
                reason: o.reason,
                measurement_noise: o.noise.as_ref().map(noise),
                threat: o.threat,
                min_clearance_global: finite(o.min_clearance_global),
                min_clearance: o.min_clearance.and_then(finite),
                predicted: o.predicted.iter().map(predicted).collect(),
                risk: o.risk.and_then(|r| finite(r.risk)),
                risk_peak_t: o
                    .risk
                    .filter(|r| r.risk > 0.0)
                    .and_then(|r| finite(r.peak_t)),
            })
            .collect(),
        windows: windows
            .into_iter()
            .map(|w| WindowMsg {
                obstacle_ids: w.obstacle_ids,
                entry: point(w.entry),
                exit: point(w.exit),
                initial_detour: w.initial_detour.into_iter().map(point).collect(),
                generations: w.generations,
                converged_at: w.converged_at,
                stop_reason: match w.stop_reason {
                    StopReason::Generations => StopReasonMsg::Generations,
                    StopReason::Stall => StopReasonMsg::Stall,
                    StopReason::TimeBudget => StopReasonMsg::TimeBudget,
                    StopReason::Deadline => StopReasonMsg::Deadline,
                },
                evaluations: w.evaluations,
                convergence: w
                    .convergence
                    .iter()
                    .map(|s| ConvergencePointMsg {
                        generation: s.generation,
                        best: s.best,
                        mean: s.mean,
                    })
                    .collect(),
            })
            .collect(),
        length,
        global_length,
        flight_time,
        min_clearance: min_clearance.and_then(finite),
        seed,
        elapsed_ms,
        reason,
        conflicting_obstacles,
        warnings,
        escape: escape.map(|e| EscapeMsg {
            path: e.path.iter().map(path_point).collect(),
            horizon_s: e.horizon,
            shortfall_m: e.shortfall,
            min_clearance_m: finite(e.min_clearance),
            risk: e.risk,
        }),
        continuity: continuity.map(|c| ContinuityMsg {
            kind: match c.kind {
                ContinuityKind::Kept => ContinuityKindMsg::Kept,
                ContinuityKind::Switched => ContinuityKindMsg::Switched,
                ContinuityKind::New => ContinuityKindMsg::New,
            },
            cause: match c.cause {
                ContinuityCause::StillSafe => ContinuityCauseMsg::StillSafe,
                ContinuityCause::NothingBetter => ContinuityCauseMsg::NothingBetter,
                ContinuityCause::Faster => ContinuityCauseMsg::Faster,
                ContinuityCause::Refined => ContinuityCauseMsg::Refined,
                ContinuityCause::Unsafe => ContinuityCauseMsg::Unsafe,
                ContinuityCause::Unflyable => ContinuityCauseMsg::Unflyable,
                ContinuityCause::NotComparable => ContinuityCauseMsg::NotComparable,
            },
            reason: c.reason,
        }),
        safety: SafetyMsg {
            safety_distance_m: safety.rule.safety_distance,
            confidence: safety.rule.confidence,
            hard_horizon_s: safety.hard_horizon().and_then(finite),
            prediction_horizon_s: safety.prediction_horizon.and_then(finite),
            max_risk: safety.rule.max_risk,
            hold_after_arrival_s: safety.rule.hold,
            risk: risk.and_then(|r| finite(r.total)),
            risk_beyond_hard_horizon: risk.and_then(|r| finite(r.beyond_hard_horizon)),
            risk_flown_blind: safety.risk_flown_blind.and_then(finite),
        },
    }
}

fn path_point(w: &TimedWaypoint) -> PathPointMsg {
    PathPointMsg {
        x: w.position.x,
        y: w.position.y,
        t: w.t,
        source: match w.source {
            Source::Global => SourceMsg::Global,
            Source::Local => SourceMsg::Local,
        },
    }
}

/// The collision risk of flying the request's global path as it is and then waiting at its
/// end for `hold` seconds (DESIGN §3.8), under the request's own prediction; `Ok(None)`
/// when the path cannot be flown in the request's wind.
pub fn assess(
    req: &PlanRequest,
    limits: &Limits,
    hold: crate::math::Seconds,
) -> Result<Option<planning::PathRisk>, Error> {
    let input = validate::plan_input(req, limits)?;
    Ok(planning::assess(&input, hold))
}

/// Validates a predict request and predicts every obstacle at the requested times (DESIGN §6.1).
pub fn predict(
    req: &PredictRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<PredictResponse, Error> {
    if let Some(i) = control.interrupt() {
        return Err(i.into());
    }
    let input = validate::predict_input(req, limits)?;
    let fitted = predict_obstacles(&input.obstacles, &input.tracking);
    let obstacles = input
        .obstacles
        .iter()
        .zip(&fitted.predictions)
        .map(|(o, pred)| {
            let e = pred.estimate();
            ObstaclePredictionMsg {
                id: o.id.clone(),
                motion: class(pred.class),
                reason: pred.reason.clone(),
                measurement_noise: pred.noise.as_ref().map(noise),
                estimate: EstimateMsg {
                    t: e.t,
                    labels: e.labels.iter().map(|s| (*s).to_string()).collect(),
                    state: e.state,
                    covariance: e.covariance,
                },
                predicted: input
                    .times
                    .iter()
                    .map(|t| predicted(&pred.at(*t)))
                    .collect(),
            }
        })
        .collect();
    Ok(PredictResponse {
        obstacles,
        warnings: fitted.warnings,
    })
}
