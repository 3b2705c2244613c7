//! The server's direction: requests read from the wire, answers written to it.

use veer_core::model::{
    ContinuityCauseMsg, ContinuityKindMsg, ContinuityMsg, ConvergencePointMsg, EscapeMsg,
    EstimateMsg, FleetPlanRequest, FleetPlanResponse, FleetUavMsg, MeasurementNoiseMsg,
    MotionClassMsg, NoiseSourceMsg, ObstaclePredictionMsg, ObstacleResultMsg, PathPointMsg,
    PlanRequest, PlanResponse, PredictRequest, PredictResponse, PredictedPointMsg, PreviousPlanMsg,
    SafetyMsg, SeparationMsg, StatusMsg, StopReasonMsg, WindowMsg,
};
use veer_core::validate::{ValidationError, Violations};

use super::parts::{
    obstacle_in, path_point_out, planner_in, point_in, point_out, source_in, tracking_in, uav_in,
};
use crate::grpc::pb;

/// A wire plan request as the core's message.
pub fn plan_request_in(r: pb::PlanRequest) -> Result<PlanRequest, ValidationError> {
    let pb::PlanRequest {
        global_path,
        obstacles,
        wind,
        uav,
        tracking,
        planner,
        previous_plan,
    } = r;
    let mut v = Violations::default();
    let obstacles = obstacles
        .into_iter()
        .enumerate()
        .map(|(i, o)| obstacle_in(&mut v, i, o))
        .collect();
    let planner = planner.map(|p| planner_in(&mut v, p));
    let uav = uav_in(&mut v, uav);
    let previous_plan = previous_plan.map(|p| PreviousPlanMsg {
        path: p
            .path
            .into_iter()
            .enumerate()
            .filter_map(|(i, q)| {
                let pb::PathPoint { x, y, t, source } = q;
                let source = source_in(source);
                if source.is_none() {
                    v.fail(
                        format!("previous_plan.path[{i}].source"),
                        "must be SOURCE_GLOBAL or SOURCE_LOCAL",
                    );
                }
                Some(PathPointMsg {
                    x,
                    y,
                    t,
                    source: source?,
                })
            })
            .collect(),
    });
    v.finish(PlanRequest {
        global_path: global_path.into_iter().map(point_in).collect(),
        obstacles,
        wind: wind.map(point_in),
        uav,
        tracking: tracking.map(tracking_in),
        planner,
        previous_plan,
    })
}

/// A wire predict request as the core's message.
pub fn predict_request_in(r: pb::PredictRequest) -> Result<PredictRequest, ValidationError> {
    let pb::PredictRequest {
        obstacles,
        tracking,
        times,
    } = r;
    let mut v = Violations::default();
    let obstacles = obstacles
        .into_iter()
        .enumerate()
        .map(|(i, o)| obstacle_in(&mut v, i, o))
        .collect();
    v.finish(PredictRequest {
        obstacles,
        tracking: tracking.map(tracking_in),
        times,
    })
}

pub(crate) fn class_out(c: MotionClassMsg) -> i32 {
    let class = match c {
        MotionClassMsg::Static => pb::MotionClass::Static,
        MotionClassMsg::Linear => pb::MotionClass::Linear,
        MotionClassMsg::Maneuvering => pb::MotionClass::Maneuvering,
        MotionClassMsg::Intent => pb::MotionClass::Intent,
    };
    class as i32
}

pub(crate) fn predicted_out(p: PredictedPointMsg) -> pb::PredictedPoint {
    let PredictedPointMsg {
        t,
        x,
        y,
        sigma,
        rotation,
        rotation_sigma,
    } = p;
    pb::PredictedPoint {
        t,
        x,
        y,
        sigma,
        rotation,
        rotation_sigma,
    }
}

pub(crate) fn noise_out(n: MeasurementNoiseMsg) -> pb::MeasurementNoise {
    let MeasurementNoiseMsg { sigma, source, dof } = n;
    pb::MeasurementNoise {
        sigma,
        source: match source {
            NoiseSourceMsg::Given => pb::NoiseSource::Given,
            NoiseSourceMsg::PerObservation => pb::NoiseSource::PerObservation,
            NoiseSourceMsg::Estimated => pb::NoiseSource::Estimated,
            NoiseSourceMsg::Default => pb::NoiseSource::Default,
        } as i32,
        dof,
    }
}

/// The core's plan response as a wire message.
#[must_use]
pub fn plan_response_out(r: PlanResponse) -> pb::PlanResponse {
    let PlanResponse {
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
    let SafetyMsg {
        safety_distance_m,
        confidence,
        hard_horizon_s,
        prediction_horizon_s,
        max_risk,
        hold_after_arrival_s,
        risk,
        risk_beyond_hard_horizon,
        risk_flown_blind,
    } = safety;
    pb::PlanResponse {
        safety: Some(pb::Safety {
            safety_distance_m,
            confidence,
            hard_horizon_s,
            prediction_horizon_s,
            max_risk,
            hold_after_arrival_s,
            risk,
            risk_beyond_hard_horizon,
            risk_flown_blind,
        }),
        continuity: continuity.map(|c| {
            let ContinuityMsg {
                kind,
                cause,
                reason,
            } = c;
            pb::Continuity {
                kind: match kind {
                    ContinuityKindMsg::Kept => pb::ContinuityKind::Kept,
                    ContinuityKindMsg::Switched => pb::ContinuityKind::Switched,
                    ContinuityKindMsg::New => pb::ContinuityKind::New,
                } as i32,
                cause: match cause {
                    ContinuityCauseMsg::StillSafe => pb::ContinuityCause::StillSafe,
                    ContinuityCauseMsg::NothingBetter => pb::ContinuityCause::NothingBetter,
                    ContinuityCauseMsg::Faster => pb::ContinuityCause::Faster,
                    ContinuityCauseMsg::Refined => pb::ContinuityCause::Refined,
                    ContinuityCauseMsg::Unsafe => pb::ContinuityCause::Unsafe,
                    ContinuityCauseMsg::Unflyable => pb::ContinuityCause::Unflyable,
                    ContinuityCauseMsg::NotComparable => pb::ContinuityCause::NotComparable,
                } as i32,
                reason,
            }
        }),
        escape: escape.map(|e| {
            let EscapeMsg {
                path,
                horizon_s,
                shortfall_m,
                min_clearance_m,
                risk,
            } = e;
            pb::Escape {
                path: path.into_iter().map(path_point_out).collect(),
                horizon_s,
                shortfall_m,
                min_clearance_m,
                risk,
            }
        }),
        status: match status {
            StatusMsg::Clear => pb::Status::Clear,
            StatusMsg::Replanned => pb::Status::Replanned,
            StatusMsg::Infeasible => pb::Status::Infeasible,
        } as i32,
        path: path.into_iter().map(path_point_out).collect(),
        obstacles: obstacles
            .into_iter()
            .map(|o| {
                let ObstacleResultMsg {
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
                pb::ObstacleResult {
                    id,
                    motion: class_out(motion),
                    reason,
                    measurement_noise: measurement_noise.map(noise_out),
                    threat,
                    min_clearance_global,
                    min_clearance,
                    predicted: predicted.into_iter().map(predicted_out).collect(),
                    risk,
                    risk_peak_t,
                }
            })
            .collect(),
        windows: windows
            .into_iter()
            .map(|w| {
                let WindowMsg {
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
                pb::WindowResult {
                    obstacle_ids,
                    entry: Some(point_out(entry)),
                    exit: Some(point_out(exit)),
                    initial_detour: initial_detour.into_iter().map(point_out).collect(),
                    generations,
                    converged_at,
                    stop_reason: match stop_reason {
                        StopReasonMsg::Generations => pb::StopReason::Generations,
                        StopReasonMsg::Stall => pb::StopReason::Stall,
                        StopReasonMsg::TimeBudget => pb::StopReason::TimeBudget,
                        StopReasonMsg::Deadline => pb::StopReason::Deadline,
                    } as i32,
                    evaluations,
                    convergence: convergence
                        .into_iter()
                        .map(|c| {
                            let ConvergencePointMsg {
                                generation,
                                best,
                                mean,
                            } = c;
                            pb::ConvergencePoint {
                                generation,
                                best,
                                mean,
                            }
                        })
                        .collect(),
                }
            })
            .collect(),
        length,
        global_length,
        flight_time,
        min_clearance,
        seed,
        elapsed_ms,
        reason,
        conflicting_obstacles,
        warnings,
    }
}

/// The core's predict response as a wire message.
#[must_use]
pub fn predict_response_out(r: PredictResponse) -> pb::PredictResponse {
    let PredictResponse {
        obstacles,
        warnings,
    } = r;
    pb::PredictResponse {
        obstacles: obstacles
            .into_iter()
            .map(|o| {
                let ObstaclePredictionMsg {
                    id,
                    motion,
                    reason,
                    measurement_noise,
                    estimate,
                    predicted,
                } = o;
                let EstimateMsg {
                    t,
                    labels,
                    state,
                    covariance,
                } = estimate;
                pb::ObstaclePrediction {
                    id,
                    motion: class_out(motion),
                    reason,
                    measurement_noise: measurement_noise.map(noise_out),
                    estimate: Some(pb::Estimate {
                        t,
                        labels,
                        state,
                        covariance: covariance
                            .into_iter()
                            .map(|values| pb::Row { values })
                            .collect(),
                    }),
                    predicted: predicted.into_iter().map(predicted_out).collect(),
                }
            })
            .collect(),
        warnings,
    }
}

/// A wire fleet request as the core's message (DESIGN §5.7): each UAV's part read as a plan
/// request's would be, its violations named under `uavs[i]`.
pub fn fleet_request_in(r: pb::FleetPlanRequest) -> Result<FleetPlanRequest, ValidationError> {
    let pb::FleetPlanRequest {
        uavs,
        obstacles,
        wind,
        tracking,
        planner,
    } = r;
    let mut v = Violations::default();
    let shared = plan_request_in(pb::PlanRequest {
        obstacles,
        wind,
        uav: Some(pb::Uav::default()),
        tracking,
        planner,
        ..Default::default()
    });
    let shared = match shared {
        Ok(s) => Some(s),
        Err(e) => {
            for f in e.violations {
                v.fail(f.field, f.message);
            }
            None
        }
    };
    let mut out = Vec::with_capacity(uavs.len());
    for (i, u) in uavs.into_iter().enumerate() {
        let pb::FleetUav {
            id,
            global_path,
            uav,
            priority,
            footprint_radius_m,
            previous_plan,
            max_delay_s,
            min_speed,
        } = u;
        match plan_request_in(pb::PlanRequest {
            global_path,
            uav,
            previous_plan,
            ..Default::default()
        }) {
            Ok(own) => out.push(FleetUavMsg {
                id,
                global_path: own.global_path,
                uav: own.uav,
                priority,
                footprint_radius_m,
                previous_plan: own.previous_plan,
                max_delay_s,
                min_speed,
            }),
            Err(e) => {
                for f in e.violations {
                    v.fail(format!("uavs[{i}].{}", f.field), f.message);
                }
            }
        }
    }
    match shared {
        Some(s) => v.finish(FleetPlanRequest {
            uavs: out,
            obstacles: s.obstacles,
            wind: s.wind,
            tracking: s.tracking,
            planner: s.planner,
        }),
        None => Err(v.into_error()),
    }
}

/// The core's fleet answer on the wire.
pub fn fleet_response_out(r: FleetPlanResponse) -> pb::FleetPlanResponse {
    let FleetPlanResponse {
        uavs,
        separations,
        deconflicted,
        seed,
        elapsed_ms,
    } = r;
    pb::FleetPlanResponse {
        uavs: uavs
            .into_iter()
            .map(|u| pb::FleetUavResult {
                id: u.id,
                order: u.order,
                plan: Some(plan_response_out(u.plan)),
                delay_s: u.delay_s,
                speed: u.speed,
            })
            .collect(),
        separations: separations.into_iter().map(separation_out).collect(),
        deconflicted,
        seed,
        elapsed_ms,
    }
}

/// A pair's closest approach on the wire.
#[must_use]
pub fn separation_out(s: SeparationMsg) -> pb::Separation {
    let SeparationMsg {
        a,
        b,
        min_distance_m,
        t,
        required_m,
        clear_by_altitude,
    } = s;
    pb::Separation {
        a,
        b,
        min_distance_m,
        t,
        required_m,
        clear_by_altitude,
    }
}
