//! The client's direction: requests written to the wire, answers read from it.

use veer_core::model::{
    ContinuityCauseMsg, ContinuityKindMsg, ContinuityMsg, ConvergencePointMsg, EscapeMsg,
    EstimateMsg, FleetPlanRequest, FleetPlanResponse, FleetUavMsg, FleetUavResultMsg,
    MeasurementNoiseMsg, MotionClassMsg, NoiseSourceMsg, ObstaclePredictionMsg, ObstacleResultMsg,
    PathPointMsg, PlanRequest, PlanResponse, PredictRequest, PredictResponse, PredictedPointMsg,
    SafetyMsg, SeparationMsg, StatusMsg, StopReasonMsg, WindowMsg,
};

use super::parts::{
    ResponseError, bad, obstacle_out, path_point_out, planner_out, point_in, point_out, source_in,
    tracking_out, uav_out,
};
use crate::grpc::pb;

/// The core's plan request as a wire message (for clients).
#[must_use]
pub fn plan_request_out(r: PlanRequest) -> pb::PlanRequest {
    let PlanRequest {
        global_path,
        obstacles,
        wind,
        uav,
        tracking,
        planner,
        previous_plan,
    } = r;
    pb::PlanRequest {
        previous_plan: previous_plan.map(|p| pb::PreviousPlan {
            path: p.path.into_iter().map(path_point_out).collect(),
        }),
        global_path: global_path.into_iter().map(point_out).collect(),
        obstacles: obstacles.into_iter().map(obstacle_out).collect(),
        wind: wind.map(point_out),
        uav: Some(uav_out(uav)),
        tracking: tracking.map(tracking_out),
        planner: planner.map(planner_out),
    }
}

/// The core's predict request as a wire message (for clients).
#[must_use]
pub fn predict_request_out(r: PredictRequest) -> pb::PredictRequest {
    let PredictRequest {
        obstacles,
        tracking,
        times,
    } = r;
    pb::PredictRequest {
        obstacles: obstacles.into_iter().map(obstacle_out).collect(),
        tracking: tracking.map(tracking_out),
        times,
    }
}

pub(crate) fn noise_in(
    field: &str,
    n: pb::MeasurementNoise,
) -> Result<MeasurementNoiseMsg, ResponseError> {
    let pb::MeasurementNoise { sigma, source, dof } = n;
    let source = match pb::NoiseSource::try_from(source) {
        Ok(pb::NoiseSource::Given) => NoiseSourceMsg::Given,
        Ok(pb::NoiseSource::PerObservation) => NoiseSourceMsg::PerObservation,
        Ok(pb::NoiseSource::Estimated) => NoiseSourceMsg::Estimated,
        Ok(pb::NoiseSource::Default) => NoiseSourceMsg::Default,
        Ok(pb::NoiseSource::Unspecified) | Err(_) => {
            return Err(bad(field, format!("enum value {source}")));
        }
    };
    Ok(MeasurementNoiseMsg { sigma, source, dof })
}

pub(crate) fn path_in(
    field: &str,
    path: Vec<pb::PathPoint>,
) -> Result<Vec<PathPointMsg>, ResponseError> {
    path.into_iter()
        .enumerate()
        .map(|(i, p)| {
            let pb::PathPoint { x, y, t, source } = p;
            let Some(source) = source_in(source) else {
                return Err(bad(
                    format!("{field}[{i}].source"),
                    format!("enum value {source}"),
                ));
            };
            Ok(PathPointMsg { x, y, t, source })
        })
        .collect()
}

pub(crate) fn class_in(field: &str, raw: i32) -> Result<MotionClassMsg, ResponseError> {
    match pb::MotionClass::try_from(raw) {
        Ok(pb::MotionClass::Static) => Ok(MotionClassMsg::Static),
        Ok(pb::MotionClass::Linear) => Ok(MotionClassMsg::Linear),
        Ok(pb::MotionClass::Maneuvering) => Ok(MotionClassMsg::Maneuvering),
        Ok(pb::MotionClass::Intent) => Ok(MotionClassMsg::Intent),
        Ok(pb::MotionClass::Unspecified) | Err(_) => Err(bad(field, format!("enum value {raw}"))),
    }
}

pub(crate) fn predicted_in(p: pb::PredictedPoint) -> PredictedPointMsg {
    let pb::PredictedPoint {
        t,
        x,
        y,
        sigma,
        rotation,
        rotation_sigma,
    } = p;
    PredictedPointMsg {
        t,
        x,
        y,
        sigma,
        rotation,
        rotation_sigma,
    }
}

/// A wire plan response as the core's message (for clients and tests).
pub fn plan_response_in(r: pb::PlanResponse) -> Result<PlanResponse, ResponseError> {
    let pb::PlanResponse {
        status,
        path,
        obstacles,
        windows,
        length,
        global_length,
        flight_time,
        min_clearance,
        seed,
        elapsed_ms,
        reason,
        conflicting_obstacles,
        warnings,
        escape,
        continuity,
        safety,
    } = r;
    let safety = {
        let pb::Safety {
            safety_distance_m,
            confidence,
            hard_horizon_s,
            prediction_horizon_s,
            max_risk,
            hold_after_arrival_s,
            risk,
            risk_beyond_hard_horizon,
            risk_flown_blind,
        } = safety.ok_or_else(|| bad("safety", "missing"))?;
        SafetyMsg {
            safety_distance_m,
            confidence,
            hard_horizon_s,
            prediction_horizon_s,
            max_risk,
            hold_after_arrival_s,
            risk,
            risk_beyond_hard_horizon,
            risk_flown_blind,
        }
    };
    let continuity = continuity
        .map(|c| {
            let pb::Continuity {
                kind,
                cause,
                reason,
            } = c;
            let kind = match pb::ContinuityKind::try_from(kind) {
                Ok(pb::ContinuityKind::Kept) => ContinuityKindMsg::Kept,
                Ok(pb::ContinuityKind::Switched) => ContinuityKindMsg::Switched,
                Ok(pb::ContinuityKind::New) => ContinuityKindMsg::New,
                Ok(pb::ContinuityKind::Unspecified) | Err(_) => {
                    return Err(bad("continuity.kind", format!("enum value {kind}")));
                }
            };
            let cause = match pb::ContinuityCause::try_from(cause) {
                Ok(pb::ContinuityCause::StillSafe) => ContinuityCauseMsg::StillSafe,
                Ok(pb::ContinuityCause::NothingBetter) => ContinuityCauseMsg::NothingBetter,
                Ok(pb::ContinuityCause::Faster) => ContinuityCauseMsg::Faster,
                Ok(pb::ContinuityCause::Refined) => ContinuityCauseMsg::Refined,
                Ok(pb::ContinuityCause::Unsafe) => ContinuityCauseMsg::Unsafe,
                Ok(pb::ContinuityCause::Unflyable) => ContinuityCauseMsg::Unflyable,
                Ok(pb::ContinuityCause::NotComparable) => ContinuityCauseMsg::NotComparable,
                Ok(pb::ContinuityCause::Unspecified) | Err(_) => {
                    return Err(bad("continuity.cause", format!("enum value {cause}")));
                }
            };
            Ok(ContinuityMsg {
                kind,
                cause,
                reason,
            })
        })
        .transpose()?;
    let escape = escape
        .map(|e| {
            let pb::Escape {
                path,
                horizon_s,
                shortfall_m,
                min_clearance_m,
                risk,
            } = e;
            Ok::<_, ResponseError>(EscapeMsg {
                path: path_in("escape.path", path)?,
                horizon_s,
                shortfall_m,
                min_clearance_m,
                risk,
            })
        })
        .transpose()?;
    let status = match pb::Status::try_from(status) {
        Ok(pb::Status::Clear) => StatusMsg::Clear,
        Ok(pb::Status::Replanned) => StatusMsg::Replanned,
        Ok(pb::Status::Infeasible) => StatusMsg::Infeasible,
        Ok(pb::Status::Unspecified) | Err(_) => {
            return Err(bad("status", format!("enum value {status}")));
        }
    };
    let path = path_in("path", path)?;
    let obstacles = obstacles
        .into_iter()
        .enumerate()
        .map(|(i, o)| {
            let pb::ObstacleResult {
                id,
                motion,
                reason,
                measurement_noise,
                threat,
                min_clearance_global,
                min_clearance,
                predicted,
                risk,
                risk_peak_t,
            } = o;
            Ok(ObstacleResultMsg {
                id,
                motion: class_in(&format!("obstacles[{i}].motion"), motion)?,
                reason,
                measurement_noise: measurement_noise
                    .map(|n| noise_in(&format!("obstacles[{i}].measurement_noise"), n))
                    .transpose()?,
                threat,
                min_clearance_global,
                min_clearance,
                predicted: predicted.into_iter().map(predicted_in).collect(),
                risk,
                risk_peak_t,
            })
        })
        .collect::<Result<_, _>>()?;
    let windows = windows
        .into_iter()
        .enumerate()
        .map(|(i, w)| {
            let pb::WindowResult {
                obstacle_ids,
                entry,
                exit,
                initial_detour,
                generations,
                converged_at,
                stop_reason,
                evaluations,
                convergence,
            } = w;
            let stop_reason = match pb::StopReason::try_from(stop_reason) {
                Ok(pb::StopReason::Generations) => StopReasonMsg::Generations,
                Ok(pb::StopReason::Stall) => StopReasonMsg::Stall,
                Ok(pb::StopReason::TimeBudget) => StopReasonMsg::TimeBudget,
                Ok(pb::StopReason::Deadline) => StopReasonMsg::Deadline,
                Ok(pb::StopReason::Unspecified) | Err(_) => {
                    return Err(bad(
                        format!("windows[{i}].stop_reason"),
                        format!("enum value {stop_reason}"),
                    ));
                }
            };
            Ok(WindowMsg {
                obstacle_ids,
                entry: point_in(
                    entry.ok_or_else(|| bad(format!("windows[{i}].entry"), "missing"))?,
                ),
                exit: point_in(exit.ok_or_else(|| bad(format!("windows[{i}].exit"), "missing"))?),
                initial_detour: initial_detour.into_iter().map(point_in).collect(),
                generations,
                converged_at,
                stop_reason,
                evaluations,
                convergence: convergence
                    .into_iter()
                    .map(|c| {
                        let pb::ConvergencePoint {
                            generation,
                            best,
                            mean,
                        } = c;
                        ConvergencePointMsg {
                            generation,
                            best,
                            mean,
                        }
                    })
                    .collect(),
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(PlanResponse {
        status,
        path,
        obstacles,
        windows,
        length,
        global_length,
        flight_time,
        min_clearance,
        seed,
        elapsed_ms,
        reason,
        conflicting_obstacles,
        warnings,
        escape,
        continuity,
        safety,
    })
}

/// A wire predict response as the core's message (for clients and tests).
pub fn predict_response_in(r: pb::PredictResponse) -> Result<PredictResponse, ResponseError> {
    let pb::PredictResponse {
        obstacles,
        warnings,
    } = r;
    let obstacles = obstacles
        .into_iter()
        .enumerate()
        .map(|(i, o)| {
            let pb::ObstaclePrediction {
                id,
                motion,
                reason,
                measurement_noise,
                estimate,
                predicted,
            } = o;
            let pb::Estimate {
                t,
                labels,
                state,
                covariance,
            } = estimate.ok_or_else(|| bad(format!("obstacles[{i}].estimate"), "missing"))?;
            Ok(ObstaclePredictionMsg {
                id,
                motion: class_in(&format!("obstacles[{i}].motion"), motion)?,
                reason,
                measurement_noise: measurement_noise
                    .map(|n| noise_in(&format!("obstacles[{i}].measurement_noise"), n))
                    .transpose()?,
                estimate: EstimateMsg {
                    t,
                    labels,
                    state,
                    covariance: covariance.into_iter().map(|r| r.values).collect(),
                },
                predicted: predicted.into_iter().map(predicted_in).collect(),
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(PredictResponse {
        obstacles,
        warnings,
    })
}

/// The core's fleet request on the wire.
pub fn fleet_request_out(r: FleetPlanRequest) -> pb::FleetPlanRequest {
    let FleetPlanRequest {
        uavs,
        obstacles,
        wind,
        tracking,
        planner,
    } = r;
    pb::FleetPlanRequest {
        uavs: uavs
            .into_iter()
            .map(|u| {
                let FleetUavMsg {
                    id,
                    global_path,
                    uav,
                    priority,
                    footprint_radius_m,
                    previous_plan,
                    max_delay_s,
                    min_speed,
                } = u;
                let own = plan_request_out(PlanRequest {
                    global_path,
                    obstacles: Vec::new(),
                    wind: None,
                    uav,
                    tracking: None,
                    planner: None,
                    previous_plan,
                });
                pb::FleetUav {
                    id,
                    global_path: own.global_path,
                    uav: own.uav,
                    priority,
                    footprint_radius_m,
                    previous_plan: own.previous_plan,
                    max_delay_s,
                    min_speed,
                }
            })
            .collect(),
        obstacles: obstacles.into_iter().map(obstacle_out).collect(),
        wind: wind.map(point_out),
        tracking: tracking.map(tracking_out),
        planner: planner.map(planner_out),
    }
}

/// A pair's closest approach from the wire.
#[must_use]
pub fn separation_in(s: pb::Separation) -> SeparationMsg {
    let pb::Separation {
        a,
        b,
        min_distance_m,
        t,
        required_m,
        clear_by_altitude,
    } = s;
    SeparationMsg {
        a,
        b,
        min_distance_m,
        t,
        required_m,
        clear_by_altitude,
    }
}

/// A wire fleet answer as the core's message (for clients and tests).
pub fn fleet_response_in(r: pb::FleetPlanResponse) -> Result<FleetPlanResponse, ResponseError> {
    let pb::FleetPlanResponse {
        uavs,
        separations,
        deconflicted,
        seed,
        elapsed_ms,
    } = r;
    let uavs = uavs
        .into_iter()
        .enumerate()
        .map(|(i, u)| {
            let plan = u
                .plan
                .ok_or_else(|| bad(format!("uavs[{i}].plan"), "missing"))
                .and_then(plan_response_in)?;
            Ok(FleetUavResultMsg {
                id: u.id,
                order: u.order,
                plan,
                delay_s: u.delay_s,
                speed: u.speed,
            })
        })
        .collect::<Result<Vec<_>, ResponseError>>()?;
    Ok(FleetPlanResponse {
        uavs,
        separations: separations.into_iter().map(separation_in).collect(),
        deconflicted,
        seed,
        elapsed_ms,
    })
}
