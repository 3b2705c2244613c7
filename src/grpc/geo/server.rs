//! The server's direction: geographic requests read from the wire, answers written to it.

use veer_core::geo::model::{
    GeoFleetPlanRequest, GeoFleetPlanResponse, GeoFleetUavMsg, GeoFleetUavResultMsg,
    GeoObstaclePredictionMsg, GeoObstacleResultMsg, GeoPathPointMsg, GeoPlanRequest,
    GeoPlanResponse, GeoPredictRequest, GeoPredictResponse, GeoPredictedPointMsg,
    GeoPreviousPlanMsg, GeoWindMsg,
};
use veer_core::validate::ValidationError;

use super::f3548::{intents_in, volume4d_out};
use super::parts::{
    band_out, geo_path_point_out, obstacles_in, output_in, position_in, position_out, uav_in,
};
use crate::grpc::convert::{self, Violations, planner_in, source_in, tracking_in};
use crate::grpc::pb;

/// A wire geographic plan request as the core's message.
pub fn plan_request_in(r: pb::GeoPlanRequest) -> Result<GeoPlanRequest, ValidationError> {
    let pb::GeoPlanRequest {
        origin,
        epoch,
        global_path,
        obstacles,
        wind,
        uav,
        tracking,
        planner,
        obstacles_geojson,
        qgc_plan,
        outputs,
        previous_plan,
        operational_intents,
        priority,
    } = r;
    let mut v = Violations::default();
    let operational_intents = intents_in(&mut v, operational_intents);
    let previous_plan = previous_plan.map(|p| GeoPreviousPlanMsg {
        path: p
            .path
            .into_iter()
            .enumerate()
            .filter_map(|(i, q)| {
                let pb::GeoPathPoint {
                    latitude_deg,
                    longitude_deg,
                    t,
                    time,
                    source,
                } = q;
                let source = source_in(source);
                if source.is_none() {
                    v.fail(
                        format!("previous_plan.path[{i}].source"),
                        "must be SOURCE_GLOBAL or SOURCE_LOCAL",
                    );
                }
                Some(GeoPathPointMsg {
                    latitude_deg,
                    longitude_deg,
                    t,
                    time,
                    source: source?,
                })
            })
            .collect(),
    });
    let outputs = outputs
        .into_iter()
        .enumerate()
        .filter_map(|(i, raw)| {
            let out = output_in(raw);
            if out.is_none() {
                v.fail(format!("outputs[{i}]"), format!("unknown output {raw}"));
            }
            out
        })
        .collect();
    let qgc_plan = qgc_plan.and_then(|text| {
        serde_json::from_str(&text)
            .map_err(|e| v.fail("qgc_plan", format!("not JSON: {e}")))
            .ok()
    });
    let obstacles_geojson = obstacles_geojson.and_then(|text| {
        serde_json::from_str(&text)
            .map_err(|e| v.fail("obstacles_geojson", format!("not a FeatureCollection: {e}")))
            .ok()
    });
    let obstacles = obstacles_in(&mut v, obstacles);
    let planner = planner.map(|p| planner_in(&mut v, p));
    let uav = uav_in(&mut v, uav);
    v.finish(GeoPlanRequest {
        origin: origin.map(position_in),
        epoch,
        global_path: global_path.into_iter().map(position_in).collect(),
        qgc_plan,
        obstacles,
        obstacles_geojson,
        wind: wind.map(|w| {
            let pb::GeoWind {
                north_m_s,
                east_m_s,
            } = w;
            GeoWindMsg {
                north_m_s,
                east_m_s,
            }
        }),
        uav,
        tracking: tracking.map(tracking_in),
        planner,
        outputs,
        previous_plan,
        operational_intents,
        priority,
    })
}

/// A wire geographic predict request as the core's message.
pub fn predict_request_in(r: pb::GeoPredictRequest) -> Result<GeoPredictRequest, ValidationError> {
    let pb::GeoPredictRequest {
        origin,
        epoch,
        obstacles,
        tracking,
        times,
    } = r;
    let mut v = Violations::default();
    let obstacles = obstacles_in(&mut v, obstacles);
    v.finish(GeoPredictRequest {
        origin: origin.map(position_in),
        epoch,
        obstacles,
        tracking: tracking.map(tracking_in),
        times,
    })
}

/// The core's geographic plan answer as a wire message.
#[must_use]
pub fn plan_response_out(r: GeoPlanResponse) -> pb::GeoPlanResponse {
    let GeoPlanResponse {
        origin,
        epoch,
        path,
        obstacles,
        altitude_m,
        local,
        warnings,
        qgc_plan,
        geojson,
        escape,
        f3548_volumes,
    } = r;
    pb::GeoPlanResponse {
        f3548_volumes: f3548_volumes.into_iter().map(volume4d_out).collect(),
        escape: escape.into_iter().map(geo_path_point_out).collect(),
        qgc_plan: qgc_plan.map(|doc| doc.to_string()),
        geojson: geojson.map(|fc| fc.to_string()),
        obstacles: obstacles
            .into_iter()
            .map(|o| {
                let GeoObstacleResultMsg {
                    id,
                    threat,
                    reason,
                    altitude_m,
                    priority,
                } = o;
                pb::GeoObstacleResult {
                    id,
                    threat,
                    reason,
                    altitude_m: altitude_m.map(band_out),
                    priority,
                }
            })
            .collect(),
        altitude_m: altitude_m.map(band_out),
        origin: Some(position_out(origin)),
        epoch,
        path: path.into_iter().map(geo_path_point_out).collect(),
        local: Some(convert::plan_response_out(local)),
        warnings,
    }
}

/// The core's geographic predict answer as a wire message.
#[must_use]
pub fn predict_response_out(r: GeoPredictResponse) -> pb::GeoPredictResponse {
    let GeoPredictResponse {
        origin,
        epoch,
        obstacles,
        local,
        warnings,
    } = r;
    pb::GeoPredictResponse {
        origin: Some(position_out(origin)),
        epoch,
        obstacles: obstacles
            .into_iter()
            .map(|o| {
                let GeoObstaclePredictionMsg { id, predicted } = o;
                pb::GeoObstaclePrediction {
                    id,
                    predicted: predicted
                        .into_iter()
                        .map(|p| {
                            let GeoPredictedPointMsg {
                                t,
                                time,
                                latitude_deg,
                                longitude_deg,
                                sigma_m,
                            } = p;
                            pb::GeoPredictedPoint {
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
        local: Some(convert::predict_response_out(local)),
        warnings,
    }
}

/// A wire geographic fleet request as the core's message: each UAV's part read as a
/// geographic plan request of its own (its violations under `uavs[i].`), the shared part as
/// one with the shared fields.
pub fn fleet_request_in(
    r: pb::GeoFleetPlanRequest,
) -> Result<GeoFleetPlanRequest, ValidationError> {
    let pb::GeoFleetPlanRequest {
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
    let mut violations = Violations::default();
    let shared = plan_request_in(pb::GeoPlanRequest {
        origin,
        epoch,
        operational_intents,
        obstacles,
        obstacles_geojson,
        wind,
        tracking,
        planner,
        uav: Some(pb::GeoUav::default()),
        ..Default::default()
    });
    let shared = match shared {
        Ok(s) => Some(s),
        Err(e) => {
            for v in e.violations {
                violations.fail(v.field, v.message);
            }
            None
        }
    };
    let mut out = Vec::with_capacity(uavs.len());
    for (i, u) in uavs.into_iter().enumerate() {
        let pb::GeoFleetUav {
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
        match plan_request_in(pb::GeoPlanRequest {
            global_path,
            qgc_plan,
            uav,
            previous_plan,
            outputs,
            ..Default::default()
        }) {
            Ok(own) => out.push(GeoFleetUavMsg {
                id,
                global_path: own.global_path,
                qgc_plan: own.qgc_plan,
                uav: own.uav,
                priority,
                footprint_radius_m,
                previous_plan: own.previous_plan,
                outputs: own.outputs,
                max_delay_s,
                min_speed,
            }),
            Err(e) => {
                for v in e.violations {
                    violations.fail(format!("uavs[{i}].{}", v.field), v.message);
                }
            }
        }
    }
    match shared {
        Some(s) if violations.is_empty() => Ok(GeoFleetPlanRequest {
            origin: s.origin,
            epoch: s.epoch,
            uavs: out,
            obstacles: s.obstacles,
            obstacles_geojson: s.obstacles_geojson,
            wind: s.wind,
            tracking: s.tracking,
            planner: s.planner,
            operational_intents: s.operational_intents,
        }),
        _ => Err(violations.into_error()),
    }
}

/// The core's geographic fleet answer on the wire.
#[must_use]
pub fn fleet_response_out(r: GeoFleetPlanResponse) -> pb::GeoFleetPlanResponse {
    let GeoFleetPlanResponse {
        origin,
        epoch,
        uavs,
        separations,
        deconflicted,
        seed,
        elapsed_ms,
    } = r;
    pb::GeoFleetPlanResponse {
        origin: Some(position_out(origin)),
        epoch,
        uavs: uavs
            .into_iter()
            .map(|u| {
                let GeoFleetUavResultMsg {
                    id,
                    order,
                    plan,
                    delay_s,
                    speed,
                } = u;
                pb::GeoFleetUavResult {
                    id,
                    order,
                    plan: Some(plan_response_out(plan)),
                    delay_s,
                    speed,
                }
            })
            .collect(),
        separations: separations
            .into_iter()
            .map(convert::separation_out)
            .collect(),
        deconflicted,
        seed,
        elapsed_ms,
    }
}
