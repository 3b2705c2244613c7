//! Conversions between the protobuf messages and the core's messages, in both directions.
//! Messages are destructured without `..`, so a new proto field does not compile until it
//! is handled here.
//!
//! Requests from the wire are checked for what protobuf can carry but JSON cannot (unknown
//! enum numbers, a missing `uav`); every other check is the core's validator's.

use super::pb;
use veer_core::model::{
    ContinuityCauseMsg, ContinuityKindMsg, ContinuityMsg, ConvergencePointMsg, EncodingMsg,
    EscapeMsg, EstimateMsg, FleetPlanRequest, FleetPlanResponse, FleetUavMsg, FleetUavResultMsg,
    IntentPointMsg, MeasurementNoiseMsg, MotionClassMsg, MotionMsg, NoiseSourceMsg, ObservationMsg,
    ObstacleMsg, ObstaclePredictionMsg, ObstacleResultMsg, OnDeadlineMsg, PathPointMsg,
    PlanRequest, PlanResponse, PlannerMsg, PointMsg, PredictRequest, PredictResponse,
    PredictedPointMsg, PresetMsg, PreviousPlanMsg, SeparationMsg, SourceMsg, StatusMsg,
    StopReasonMsg, TrackingMsg, UavMsg, WindowMsg,
};
use veer_core::validate::ValidationError;
pub(super) use veer_core::validate::Violations;

/// Reads an enum field; 0 (`*_UNSPECIFIED`) is `None`, an unknown number a violation.
pub(super) fn enum_field<E: TryFrom<i32>, T>(
    v: &mut Violations,
    field: impl FnOnce() -> String,
    raw: i32,
    map: impl FnOnce(E) -> Option<T>,
) -> Option<T> {
    if raw == 0 {
        return None;
    }
    match E::try_from(raw) {
        Ok(e) => map(e),
        Err(_) => {
            v.fail(field(), format!("unknown enum value {raw}"));
            None
        }
    }
}

pub(super) fn point_in(p: pb::Point) -> PointMsg {
    let pb::Point { x, y } = p;
    PointMsg { x, y }
}

pub(super) fn point_out(p: PointMsg) -> pb::Point {
    let PointMsg { x, y } = p;
    pb::Point { x, y }
}

fn obstacle_in(v: &mut Violations, i: usize, o: pb::Obstacle) -> ObstacleMsg {
    let pb::Obstacle {
        id,
        polygon,
        track,
        motion,
        intent,
        intent_sigma_m,
        intent_sigma_growth_m_s,
    } = o;
    let motion = motion_in(v, || format!("obstacles[{i}].motion"), motion);
    ObstacleMsg {
        id,
        polygon: polygon.into_iter().map(point_in).collect(),
        track: track
            .into_iter()
            .map(|o| {
                let pb::Observation { t, x, y, sigma } = o;
                ObservationMsg { t, x, y, sigma }
            })
            .collect(),
        motion,
        intent: intent
            .into_iter()
            .map(|p| {
                let pb::IntentPoint { x, y, t } = p;
                IntentPointMsg { x, y, t }
            })
            .collect(),
        intent_sigma_m,
        intent_sigma_growth_m_s,
    }
}

fn obstacle_out(o: ObstacleMsg) -> pb::Obstacle {
    let ObstacleMsg {
        id,
        polygon,
        track,
        motion,
        intent,
        intent_sigma_m,
        intent_sigma_growth_m_s,
    } = o;
    pb::Obstacle {
        id,
        polygon: polygon.into_iter().map(point_out).collect(),
        track: track
            .into_iter()
            .map(|o| {
                let ObservationMsg { t, x, y, sigma } = o;
                pb::Observation { t, x, y, sigma }
            })
            .collect(),
        motion: motion_out(motion),
        intent: intent
            .into_iter()
            .map(|p| {
                let IntentPointMsg { x, y, t } = p;
                pb::IntentPoint { x, y, t }
            })
            .collect(),
        intent_sigma_m,
        intent_sigma_growth_m_s,
    }
}

/// A wire motion model (0: absent).
pub(super) fn motion_in(
    v: &mut Violations,
    field: impl FnOnce() -> String,
    raw: i32,
) -> Option<MotionMsg> {
    enum_field(v, field, raw, |m: pb::Motion| match m {
        pb::Motion::Unspecified => None,
        pb::Motion::Auto => Some(MotionMsg::Auto),
        pb::Motion::Static => Some(MotionMsg::Static),
        pb::Motion::Linear => Some(MotionMsg::Linear),
        pb::Motion::Maneuvering => Some(MotionMsg::Maneuvering),
    })
}

/// A motion model as its wire number.
pub(super) fn motion_out(m: Option<MotionMsg>) -> i32 {
    (match m {
        None => pb::Motion::Unspecified,
        Some(MotionMsg::Auto) => pb::Motion::Auto,
        Some(MotionMsg::Static) => pb::Motion::Static,
        Some(MotionMsg::Linear) => pb::Motion::Linear,
        Some(MotionMsg::Maneuvering) => pb::Motion::Maneuvering,
    }) as i32
}

pub(super) fn tracking_in(t: pb::Tracking) -> TrackingMsg {
    let pb::Tracking {
        process_noise,
        measurement_noise,
        initial_velocity_variance,
        confidence,
    } = t;
    TrackingMsg {
        process_noise,
        measurement_noise,
        initial_velocity_variance,
        confidence,
    }
}

pub(super) fn tracking_out(t: TrackingMsg) -> pb::Tracking {
    let TrackingMsg {
        process_noise,
        measurement_noise,
        initial_velocity_variance,
        confidence,
    } = t;
    pb::Tracking {
        process_noise,
        measurement_noise,
        initial_velocity_variance,
        confidence,
    }
}

pub(super) fn planner_in(v: &mut Violations, p: pb::PlannerOptions) -> PlannerMsg {
    let pb::PlannerOptions {
        preset,
        seed,
        population,
        generations,
        crossover_rate,
        mutation_rate,
        sa_iterations,
        sa_temperature,
        waypoints,
        encoding,
        stall_generations,
        time_budget_ms,
        on_deadline,
        switch_margin,
        commit_horizon_s,
    } = p;
    PlannerMsg {
        switch_margin,
        commit_horizon_s,
        preset: enum_field(
            v,
            || "planner.preset".into(),
            preset,
            |e: pb::Preset| match e {
                pb::Preset::Unspecified => None,
                pb::Preset::Default => Some(PresetMsg::Default),
                pb::Preset::Paper => Some(PresetMsg::Paper),
            },
        ),
        seed,
        population,
        generations,
        crossover_rate,
        mutation_rate,
        sa_iterations,
        sa_temperature,
        waypoints,
        encoding: enum_field(
            v,
            || "planner.encoding".into(),
            encoding,
            |e: pb::Encoding| match e {
                pb::Encoding::Unspecified => None,
                pb::Encoding::Binary => Some(EncodingMsg::Binary),
                pb::Encoding::Real => Some(EncodingMsg::Real),
            },
        ),
        stall_generations,
        time_budget_ms,
        on_deadline: enum_field(
            v,
            || "planner.on_deadline".into(),
            on_deadline,
            |e: pb::OnDeadline| match e {
                pb::OnDeadline::Unspecified => None,
                pb::OnDeadline::Fail => Some(OnDeadlineMsg::Fail),
                pb::OnDeadline::BestEffort => Some(OnDeadlineMsg::BestEffort),
            },
        ),
    }
}

pub(super) fn planner_out(p: PlannerMsg) -> pb::PlannerOptions {
    let PlannerMsg {
        preset,
        seed,
        population,
        generations,
        crossover_rate,
        mutation_rate,
        sa_iterations,
        sa_temperature,
        waypoints,
        encoding,
        stall_generations,
        time_budget_ms,
        on_deadline,
        switch_margin,
        commit_horizon_s,
    } = p;
    pb::PlannerOptions {
        switch_margin,
        commit_horizon_s,
        preset: match preset {
            None => pb::Preset::Unspecified,
            Some(PresetMsg::Default) => pb::Preset::Default,
            Some(PresetMsg::Paper) => pb::Preset::Paper,
        } as i32,
        seed,
        population,
        generations,
        crossover_rate,
        mutation_rate,
        sa_iterations,
        sa_temperature,
        waypoints,
        encoding: match encoding {
            None => pb::Encoding::Unspecified,
            Some(EncodingMsg::Binary) => pb::Encoding::Binary,
            Some(EncodingMsg::Real) => pb::Encoding::Real,
        } as i32,
        stall_generations,
        time_budget_ms,
        on_deadline: match on_deadline {
            None => pb::OnDeadline::Unspecified,
            Some(OnDeadlineMsg::Fail) => pb::OnDeadline::Fail,
            Some(OnDeadlineMsg::BestEffort) => pb::OnDeadline::BestEffort,
        } as i32,
    }
}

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

/// The wire UAV (required: its absence is a violation).
pub(super) fn uav_in(v: &mut Violations, uav: Option<pb::Uav>) -> UavMsg {
    match uav {
        Some(u) => {
            let pb::Uav {
                speed,
                safety_distance,
                start_time,
                max_turn_deg,
            } = u;
            UavMsg {
                speed,
                safety_distance,
                start_time,
                max_turn_deg,
            }
        }
        None => {
            v.fail("uav", "required");
            UavMsg {
                speed: 0.0,
                safety_distance: 0.0,
                start_time: None,
                max_turn_deg: None,
            }
        }
    }
}

/// The UAV as a wire message.
pub(super) fn uav_out(u: UavMsg) -> pb::Uav {
    let UavMsg {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
    } = u;
    pb::Uav {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
    }
}

/// A path point's source as its wire number.
pub(super) fn source_out(s: SourceMsg) -> i32 {
    (match s {
        SourceMsg::Global => pb::Source::Global,
        SourceMsg::Local => pb::Source::Local,
    }) as i32
}

/// A wire source; `None` for 0 or an unknown number.
pub(super) fn source_in(raw: i32) -> Option<SourceMsg> {
    match pb::Source::try_from(raw) {
        Ok(pb::Source::Global) => Some(SourceMsg::Global),
        Ok(pb::Source::Local) => Some(SourceMsg::Local),
        Ok(pb::Source::Unspecified) | Err(_) => None,
    }
}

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

fn class_out(c: MotionClassMsg) -> i32 {
    let class = match c {
        MotionClassMsg::Static => pb::MotionClass::Static,
        MotionClassMsg::Linear => pb::MotionClass::Linear,
        MotionClassMsg::Maneuvering => pb::MotionClass::Maneuvering,
        MotionClassMsg::Intent => pb::MotionClass::Intent,
    };
    class as i32
}

fn predicted_out(p: PredictedPointMsg) -> pb::PredictedPoint {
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

fn noise_out(n: MeasurementNoiseMsg) -> pb::MeasurementNoise {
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

fn noise_in(field: &str, n: pb::MeasurementNoise) -> Result<MeasurementNoiseMsg, ResponseError> {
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

fn path_point_out(p: PathPointMsg) -> pb::PathPoint {
    let PathPointMsg { x, y, t, source } = p;
    pb::PathPoint {
        x,
        y,
        t,
        source: source_out(source),
    }
}

fn path_in(field: &str, path: Vec<pb::PathPoint>) -> Result<Vec<PathPointMsg>, ResponseError> {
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
    } = r;
    pb::PlanResponse {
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
            } = e;
            pb::Escape {
                path: path.into_iter().map(path_point_out).collect(),
                horizon_s,
                shortfall_m,
                min_clearance_m,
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

/// A wire message that the core could not have sent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ResponseError {
    /// The field.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

pub(super) fn bad(field: impl Into<String>, message: impl Into<String>) -> ResponseError {
    ResponseError {
        field: field.into(),
        message: message.into(),
    }
}

fn class_in(field: &str, raw: i32) -> Result<MotionClassMsg, ResponseError> {
    match pb::MotionClass::try_from(raw) {
        Ok(pb::MotionClass::Static) => Ok(MotionClassMsg::Static),
        Ok(pb::MotionClass::Linear) => Ok(MotionClassMsg::Linear),
        Ok(pb::MotionClass::Maneuvering) => Ok(MotionClassMsg::Maneuvering),
        Ok(pb::MotionClass::Intent) => Ok(MotionClassMsg::Intent),
        Ok(pb::MotionClass::Unspecified) | Err(_) => Err(bad(field, format!("enum value {raw}"))),
    }
}

fn predicted_in(p: pb::PredictedPoint) -> PredictedPointMsg {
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
    } = r;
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
            } = e;
            Ok::<_, ResponseError>(EscapeMsg {
                path: path_in("escape.path", path)?,
                horizon_s,
                shortfall_m,
                min_clearance_m,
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
                }
            })
            .collect(),
        obstacles: obstacles.into_iter().map(obstacle_out).collect(),
        wind: wind.map(point_out),
        tracking: tracking.map(tracking_out),
        planner: planner.map(planner_out),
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
