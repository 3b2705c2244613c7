//! The client's direction: geographic requests written to the wire, answers read from it.

use veer_core::geo::model::{
    GeoFleetPlanRequest, GeoFleetPlanResponse, GeoFleetUavMsg, GeoFleetUavResultMsg,
    GeoObstaclePredictionMsg, GeoObstacleResultMsg, GeoPathPointMsg, GeoPlanRequest,
    GeoPlanResponse, GeoPredictRequest, GeoPredictResponse, GeoPredictedPointMsg, GeoUavMsg,
    GeoWindMsg,
};

use super::f3548::{intents_out, volume4d_back};
use super::parts::{
    band_in, geo_path_point_out, obstacle_out, output_out, position_in, position_out, uav_out,
};
use crate::grpc::convert::{self, ResponseError, bad, planner_out, source_in, tracking_out};
use crate::grpc::pb;

/// The core's geographic plan request as a wire message (for clients).
#[must_use]
pub fn plan_request_out(r: GeoPlanRequest) -> pb::GeoPlanRequest {
    let GeoPlanRequest {
        origin,
        epoch,
        global_path,
        qgc_plan,
        obstacles,
        obstacles_geojson,
        wind,
        uav,
        tracking,
        planner,
        outputs,
        previous_plan,
        operational_intents,
        priority,
    } = r;
    pb::GeoPlanRequest {
        operational_intents: intents_out(operational_intents),
        priority,
        previous_plan: previous_plan.map(|p| pb::GeoPreviousPlan {
            path: p.path.into_iter().map(geo_path_point_out).collect(),
        }),
        origin: origin.map(position_out),
        epoch,
        global_path: global_path.into_iter().map(position_out).collect(),
        obstacles: obstacles.into_iter().map(obstacle_out).collect(),
        wind: wind.map(|w| {
            let GeoWindMsg {
                north_m_s,
                east_m_s,
            } = w;
            pb::GeoWind {
                north_m_s,
                east_m_s,
            }
        }),
        uav: Some(uav_out(uav)),
        tracking: tracking.map(tracking_out),
        planner: planner.map(planner_out),
        obstacles_geojson: obstacles_geojson.map(|fc| fc.to_string()),
        outputs: outputs.into_iter().map(output_out).collect(),
        qgc_plan: qgc_plan.map(|doc| doc.to_string()),
    }
}

/// The core's geographic predict request as a wire message (for clients).
#[must_use]
pub fn predict_request_out(r: GeoPredictRequest) -> pb::GeoPredictRequest {
    let GeoPredictRequest {
        origin,
        epoch,
        obstacles,
        tracking,
        times,
    } = r;
    pb::GeoPredictRequest {
        origin: origin.map(position_out),
        epoch,
        obstacles: obstacles.into_iter().map(obstacle_out).collect(),
        tracking: tracking.map(tracking_out),
        times,
    }
}

pub(super) fn geo_path_in(
    field: &str,
    path: Vec<pb::GeoPathPoint>,
) -> Result<Vec<GeoPathPointMsg>, ResponseError> {
    path.into_iter()
        .enumerate()
        .map(|(i, p)| {
            let pb::GeoPathPoint {
                latitude_deg,
                longitude_deg,
                t,
                time,
                source,
            } = p;
            Ok(GeoPathPointMsg {
                latitude_deg,
                longitude_deg,
                t,
                time,
                source: source_in(source).ok_or_else(|| {
                    bad(
                        format!("{field}[{i}].source"),
                        format!("enum value {source}"),
                    )
                })?,
            })
        })
        .collect()
}

/// A wire geographic plan answer as the core's message (for clients).
pub fn plan_response_in(r: pb::GeoPlanResponse) -> Result<GeoPlanResponse, ResponseError> {
    let pb::GeoPlanResponse {
        origin,
        epoch,
        path,
        local,
        warnings,
        obstacles,
        altitude_m,
        qgc_plan,
        geojson,
        escape,
        f3548_volumes,
    } = r;
    let qgc_plan = qgc_plan
        .map(|text| serde_json::from_str(&text))
        .transpose()
        .map_err(|e| bad("qgc_plan", format!("not JSON: {e}")))?;
    let geojson = geojson
        .map(|text| serde_json::from_str(&text))
        .transpose()
        .map_err(|e| bad("geojson", format!("not a FeatureCollection: {e}")))?;
    let obstacles = obstacles
        .into_iter()
        .map(|o| {
            let pb::GeoObstacleResult {
                id,
                threat,
                reason,
                altitude_m,
                priority,
            } = o;
            GeoObstacleResultMsg {
                id,
                threat,
                reason,
                altitude_m: altitude_m.map(band_in),
                priority,
            }
        })
        .collect();
    let path = geo_path_in("path", path)?;
    let escape = geo_path_in("escape", escape)?;
    Ok(GeoPlanResponse {
        origin: position_in(origin.ok_or_else(|| bad("origin", "missing"))?),
        epoch,
        path,
        obstacles,
        altitude_m: altitude_m.map(band_in),
        local: convert::plan_response_in(local.ok_or_else(|| bad("local", "missing"))?)?,
        warnings,
        qgc_plan,
        geojson,
        escape,
        f3548_volumes: f3548_volumes.into_iter().map(volume4d_back).collect(),
    })
}

/// A wire geographic predict answer as the core's message (for clients).
pub fn predict_response_in(r: pb::GeoPredictResponse) -> Result<GeoPredictResponse, ResponseError> {
    let pb::GeoPredictResponse {
        origin,
        epoch,
        obstacles,
        local,
        warnings,
    } = r;
    Ok(GeoPredictResponse {
        origin: position_in(origin.ok_or_else(|| bad("origin", "missing"))?),
        epoch,
        obstacles: obstacles
            .into_iter()
            .map(|o| {
                let pb::GeoObstaclePrediction { id, predicted } = o;
                GeoObstaclePredictionMsg {
                    id,
                    predicted: predicted
                        .into_iter()
                        .map(|p| {
                            let pb::GeoPredictedPoint {
                                t,
                                time,
                                latitude_deg,
                                longitude_deg,
                                sigma_m,
                            } = p;
                            GeoPredictedPointMsg {
                                t,
                                time,
                                latitude_deg,
                                longitude_deg,
                                sigma_m,
                            }
                        })
                        .collect(),
                }
            })
            .collect(),
        local: convert::predict_response_in(local.ok_or_else(|| bad("local", "missing"))?)?,
        warnings,
    })
}

/// The core's geographic fleet request on the wire (for clients).
#[must_use]
pub fn fleet_request_out(r: GeoFleetPlanRequest) -> pb::GeoFleetPlanRequest {
    let GeoFleetPlanRequest {
        origin,
        epoch,
        uavs,
        obstacles,
        obstacles_geojson,
        wind,
        tracking,
        planner,
        operational_intents,
    } = r;
    let shared = plan_request_out(GeoPlanRequest {
        origin,
        epoch,
        global_path: Vec::new(),
        qgc_plan: None,
        obstacles,
        obstacles_geojson,
        wind,
        uav: GeoUavMsg {
            speed: 0.0,
            safety_distance: 0.0,
            start_time: None,
            max_turn_deg: None,
            altitude_m: None,
            vertical_safety_m: None,
            min_waypoint_spacing_m: None,
            lateral_error_m: None,
            vertical_error_m: None,
            time_error_s: None,
        },
        tracking,
        planner,
        outputs: Vec::new(),
        previous_plan: None,
        operational_intents,
        priority: None,
    });
    pb::GeoFleetPlanRequest {
        uavs: uavs
            .into_iter()
            .map(|u| {
                let GeoFleetUavMsg {
                    id,
                    global_path,
                    qgc_plan,
                    uav,
                    priority,
                    footprint_radius_m,
                    previous_plan,
                    outputs,
                    max_delay_s,
                    min_speed,
                } = u;
                pb::GeoFleetUav {
                    id,
                    global_path: global_path.into_iter().map(position_out).collect(),
                    qgc_plan: qgc_plan.map(|doc| doc.to_string()),
                    uav: Some(uav_out(uav)),
                    priority,
                    footprint_radius_m,
                    previous_plan: previous_plan.map(|p| pb::GeoPreviousPlan {
                        path: p.path.into_iter().map(geo_path_point_out).collect(),
                    }),
                    outputs: outputs.into_iter().map(output_out).collect(),
                    max_delay_s,
                    min_speed,
                }
            })
            .collect(),
        origin: shared.origin,
        epoch: shared.epoch,
        obstacles: shared.obstacles,
        obstacles_geojson: shared.obstacles_geojson,
        wind: shared.wind,
        tracking: shared.tracking,
        planner: shared.planner,
        operational_intents: shared.operational_intents,
    }
}

/// A wire geographic fleet answer as the core's message (for clients and tests).
pub fn fleet_response_in(
    r: pb::GeoFleetPlanResponse,
) -> Result<GeoFleetPlanResponse, ResponseError> {
    let pb::GeoFleetPlanResponse {
        origin,
        epoch,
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
            let pb::GeoFleetUavResult {
                id,
                order,
                plan,
                delay_s,
                speed,
            } = u;
            let plan = plan
                .ok_or_else(|| bad(format!("uavs[{i}].plan"), "missing"))
                .and_then(plan_response_in)?;
            Ok(GeoFleetUavResultMsg {
                id,
                order,
                plan,
                delay_s,
                speed,
            })
        })
        .collect::<Result<Vec<_>, ResponseError>>()?;
    Ok(GeoFleetPlanResponse {
        origin: position_in(origin.ok_or_else(|| bad("origin", "missing"))?),
        epoch,
        uavs,
        separations: separations
            .into_iter()
            .map(convert::separation_in)
            .collect(),
        deconflicted,
        seed,
        elapsed_ms,
    })
}
