//! The pieces both directions share: points, obstacles, motion, tracking, planner
//! options, the UAV, sources and enum fields, and what a bad answer from a server is.

use veer_core::model::{
    EncodingMsg, IntentPointMsg, MotionMsg, ObservationMsg, ObstacleMsg, OnDeadlineMsg,
    PathPointMsg, PlannerMsg, PointMsg, PresetMsg, SourceMsg, TimeWindowMsg, TrackingMsg, UavMsg,
    VelocityMsg,
};

use crate::grpc::pb;

pub(crate) use veer_core::validate::Violations;

/// Reads an enum field; 0 (`*_UNSPECIFIED`) is `None`, an unknown number a violation.
pub(crate) fn enum_field<E: TryFrom<i32>, T>(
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

pub(crate) fn point_in(p: pb::Point) -> PointMsg {
    let pb::Point { x, y } = p;
    PointMsg { x, y }
}

pub(crate) fn point_out(p: PointMsg) -> pb::Point {
    let PointMsg { x, y } = p;
    pb::Point { x, y }
}

pub(crate) fn obstacle_in(v: &mut Violations, i: usize, o: pb::Obstacle) -> ObstacleMsg {
    let pb::Obstacle {
        id,
        polygon,
        track,
        motion,
        intent,
        intent_sigma_m,
        intent_sigma_growth_m_s,
        time_window,
        clearance_m,
    } = o;
    let motion = motion_in(v, || format!("obstacles[{i}].motion"), motion);
    ObstacleMsg {
        id,
        polygon: polygon.into_iter().map(point_in).collect(),
        track: track
            .into_iter()
            .map(|o| {
                let pb::Observation {
                    t,
                    x,
                    y,
                    sigma,
                    velocity,
                } = o;
                ObservationMsg {
                    t,
                    x,
                    y,
                    sigma,
                    velocity: velocity.map(|v| {
                        let pb::Velocity { x, y, sigma } = v;
                        VelocityMsg { x, y, sigma }
                    }),
                }
            })
            .collect(),
        motion,
        intent: intent
            .into_iter()
            .map(|p| {
                let pb::IntentPoint { x, y, t, sigma_m } = p;
                IntentPointMsg { x, y, t, sigma_m }
            })
            .collect(),
        intent_sigma_m,
        intent_sigma_growth_m_s,
        time_window: time_window.map(|w| {
            let pb::TimeWindow { start, end } = w;
            TimeWindowMsg { start, end }
        }),
        clearance_m,
    }
}

pub(crate) fn obstacle_out(o: ObstacleMsg) -> pb::Obstacle {
    let ObstacleMsg {
        id,
        polygon,
        track,
        motion,
        intent,
        intent_sigma_m,
        intent_sigma_growth_m_s,
        time_window,
        clearance_m,
    } = o;
    pb::Obstacle {
        id,
        polygon: polygon.into_iter().map(point_out).collect(),
        track: track
            .into_iter()
            .map(|o| {
                let ObservationMsg {
                    t,
                    x,
                    y,
                    sigma,
                    velocity,
                } = o;
                pb::Observation {
                    t,
                    x,
                    y,
                    sigma,
                    velocity: velocity.map(|v| {
                        let VelocityMsg { x, y, sigma } = v;
                        pb::Velocity { x, y, sigma }
                    }),
                }
            })
            .collect(),
        motion: motion_out(motion),
        intent: intent
            .into_iter()
            .map(|p| {
                let IntentPointMsg { x, y, t, sigma_m } = p;
                pb::IntentPoint { x, y, t, sigma_m }
            })
            .collect(),
        intent_sigma_m,
        intent_sigma_growth_m_s,
        time_window: time_window.map(|w| {
            let TimeWindowMsg { start, end } = w;
            pb::TimeWindow { start, end }
        }),
        clearance_m,
    }
}

/// A wire motion model (0: absent).
pub(crate) fn motion_in(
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
pub(crate) fn motion_out(m: Option<MotionMsg>) -> i32 {
    (match m {
        None => pb::Motion::Unspecified,
        Some(MotionMsg::Auto) => pb::Motion::Auto,
        Some(MotionMsg::Static) => pb::Motion::Static,
        Some(MotionMsg::Linear) => pb::Motion::Linear,
        Some(MotionMsg::Maneuvering) => pb::Motion::Maneuvering,
    }) as i32
}

pub(crate) fn tracking_in(t: pb::Tracking) -> TrackingMsg {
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

pub(crate) fn tracking_out(t: TrackingMsg) -> pb::Tracking {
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

pub(crate) fn planner_in(v: &mut Violations, p: pb::PlannerOptions) -> PlannerMsg {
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
        hard_horizon_s,
        max_risk,
        hold_after_arrival_s,
    } = p;
    PlannerMsg {
        switch_margin,
        commit_horizon_s,
        hard_horizon_s,
        max_risk,
        hold_after_arrival_s,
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

pub(crate) fn planner_out(p: PlannerMsg) -> pb::PlannerOptions {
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
        hard_horizon_s,
        max_risk,
        hold_after_arrival_s,
    } = p;
    pb::PlannerOptions {
        switch_margin,
        commit_horizon_s,
        hard_horizon_s,
        max_risk,
        hold_after_arrival_s,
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

/// The wire UAV (required: its absence is a violation).
pub(crate) fn uav_in(v: &mut Violations, uav: Option<pb::Uav>) -> UavMsg {
    match uav {
        Some(u) => {
            let pb::Uav {
                speed,
                safety_distance,
                start_time,
                max_turn_deg,
                min_waypoint_spacing_m,
            } = u;
            UavMsg {
                speed,
                safety_distance,
                start_time,
                max_turn_deg,
                min_waypoint_spacing_m,
            }
        }
        None => {
            v.fail("uav", "required");
            UavMsg {
                speed: 0.0,
                safety_distance: 0.0,
                start_time: None,
                max_turn_deg: None,
                min_waypoint_spacing_m: None,
            }
        }
    }
}

/// The UAV as a wire message.
pub(crate) fn uav_out(u: UavMsg) -> pb::Uav {
    let UavMsg {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        min_waypoint_spacing_m,
    } = u;
    pb::Uav {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        min_waypoint_spacing_m,
    }
}

/// A path point's source as its wire number.
pub(crate) fn source_out(s: SourceMsg) -> i32 {
    (match s {
        SourceMsg::Global => pb::Source::Global,
        SourceMsg::Local => pb::Source::Local,
    }) as i32
}

/// A wire source; `None` for 0 or an unknown number.
pub(crate) fn source_in(raw: i32) -> Option<SourceMsg> {
    match pb::Source::try_from(raw) {
        Ok(pb::Source::Global) => Some(SourceMsg::Global),
        Ok(pb::Source::Local) => Some(SourceMsg::Local),
        Ok(pb::Source::Unspecified) | Err(_) => None,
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

pub(crate) fn bad(field: impl Into<String>, message: impl Into<String>) -> ResponseError {
    ResponseError {
        field: field.into(),
        message: message.into(),
    }
}

pub(crate) fn path_point_out(p: PathPointMsg) -> pb::PathPoint {
    let PathPointMsg { x, y, t, source } = p;
    pb::PathPoint {
        x,
        y,
        t,
        source: source_out(source),
    }
}
