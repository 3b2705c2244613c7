//! Conversions of the geographic front end's messages (DESIGN §9) between protobuf and the
//! core's JSON messages, in both directions, in the manner of [`super::convert`]: every
//! message destructured without `..`.

use super::convert::{
    self, ResponseError, Violations, bad, motion_in, motion_out, planner_in, planner_out, point_in,
    point_out, source_in, source_out, tracking_in, tracking_out,
};
use super::pb;
use veer_core::geo::model::{
    AltitudeBandMsg, FootprintMsg, GeoFixMsg, GeoFleetPlanRequest, GeoFleetPlanResponse,
    GeoFleetUavMsg, GeoFleetUavResultMsg, GeoIntentPointMsg, GeoObstacleMsg,
    GeoObstaclePredictionMsg, GeoObstacleResultMsg, GeoPathPointMsg, GeoPlanRequest,
    GeoPlanResponse, GeoPositionMsg, GeoPredictRequest, GeoPredictResponse, GeoPredictedPointMsg,
    GeoPreviousPlanMsg, GeoUavMsg, GeoWindMsg, OutputMsg,
};
use veer_core::validate::ValidationError;

fn position_in(p: pb::GeoPosition) -> GeoPositionMsg {
    let pb::GeoPosition {
        latitude_deg,
        longitude_deg,
        altitude_m,
    } = p;
    GeoPositionMsg {
        latitude_deg,
        longitude_deg,
        altitude_m,
    }
}

fn position_out(p: GeoPositionMsg) -> pb::GeoPosition {
    let GeoPositionMsg {
        latitude_deg,
        longitude_deg,
        altitude_m,
    } = p;
    pb::GeoPosition {
        latitude_deg,
        longitude_deg,
        altitude_m,
    }
}

fn band_in(b: pb::AltitudeBand) -> AltitudeBandMsg {
    let pb::AltitudeBand { min, max } = b;
    AltitudeBandMsg { min, max }
}

fn band_out(b: AltitudeBandMsg) -> pb::AltitudeBand {
    let AltitudeBandMsg { min, max } = b;
    pb::AltitudeBand { min, max }
}

fn uav_in(v: &mut Violations, uav: Option<pb::GeoUav>) -> GeoUavMsg {
    let Some(u) = uav else {
        v.fail("uav", "required");
        return GeoUavMsg {
            speed: 0.0,
            safety_distance: 0.0,
            start_time: None,
            max_turn_deg: None,
            altitude_m: None,
            vertical_safety_m: None,
        };
    };
    let pb::GeoUav {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
    } = u;
    GeoUavMsg {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
    }
}

fn uav_out(u: GeoUavMsg) -> pb::GeoUav {
    let GeoUavMsg {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
    } = u;
    pb::GeoUav {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
    }
}

fn obstacle_in(v: &mut Violations, i: usize, o: pb::GeoObstacle) -> GeoObstacleMsg {
    let pb::GeoObstacle {
        id,
        polygon,
        footprint,
        track,
        motion,
        altitude_m,
        intent,
        intent_sigma_m,
        intent_sigma_growth_m_s,
    } = o;
    GeoObstacleMsg {
        intent: intent
            .into_iter()
            .map(|q| {
                let pb::GeoIntentPoint {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                } = q;
                GeoIntentPointMsg {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                }
            })
            .collect(),
        intent_sigma_m,
        intent_sigma_growth_m_s,
        altitude_m: altitude_m.map(band_in),
        id,
        polygon: polygon.into_iter().map(position_in).collect(),
        footprint: footprint.map(|f| {
            let pb::Footprint { radius_m, polygon } = f;
            FootprintMsg {
                radius_m,
                polygon: polygon.into_iter().map(point_in).collect(),
            }
        }),
        track: track
            .into_iter()
            .map(|f| {
                let pb::GeoFix {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                    accuracy_h_m,
                    altitude_m,
                    accuracy_v_m,
                    nacp,
                    accuracy_h,
                    heading_deg,
                    horizontal_velocity_m_s,
                    tslc_s,
                } = f;
                GeoFixMsg {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                    accuracy_h_m,
                    altitude_m,
                    accuracy_v_m,
                    nacp,
                    accuracy_h,
                    heading_deg,
                    horizontal_velocity_m_s,
                    tslc_s,
                }
            })
            .collect(),
        motion: motion_in(v, || format!("obstacles[{i}].motion"), motion),
    }
}

fn obstacle_out(o: GeoObstacleMsg) -> pb::GeoObstacle {
    let GeoObstacleMsg {
        id,
        polygon,
        footprint,
        track,
        motion,
        altitude_m,
        intent,
        intent_sigma_m,
        intent_sigma_growth_m_s,
    } = o;
    pb::GeoObstacle {
        intent: intent
            .into_iter()
            .map(|q| {
                let GeoIntentPointMsg {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                } = q;
                pb::GeoIntentPoint {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                }
            })
            .collect(),
        intent_sigma_m,
        intent_sigma_growth_m_s,
        altitude_m: altitude_m.map(band_out),
        id,
        polygon: polygon.into_iter().map(position_out).collect(),
        footprint: footprint.map(|f| {
            let FootprintMsg { radius_m, polygon } = f;
            pb::Footprint {
                radius_m,
                polygon: polygon.into_iter().map(point_out).collect(),
            }
        }),
        track: track
            .into_iter()
            .map(|f| {
                let GeoFixMsg {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                    accuracy_h_m,
                    altitude_m,
                    accuracy_v_m,
                    nacp,
                    accuracy_h,
                    heading_deg,
                    horizontal_velocity_m_s,
                    tslc_s,
                } = f;
                pb::GeoFix {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                    accuracy_h_m,
                    altitude_m,
                    accuracy_v_m,
                    nacp,
                    accuracy_h,
                    heading_deg,
                    horizontal_velocity_m_s,
                    tslc_s,
                }
            })
            .collect(),
        motion: motion_out(motion),
    }
}

fn obstacles_in(v: &mut Violations, list: Vec<pb::GeoObstacle>) -> Vec<GeoObstacleMsg> {
    list.into_iter()
        .enumerate()
        .map(|(i, o)| obstacle_in(v, i, o))
        .collect()
}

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
    } = r;
    let mut v = Violations::default();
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
    })
}

fn output_in(raw: i32) -> Option<OutputMsg> {
    match pb::GeoOutput::try_from(raw) {
        Ok(pb::GeoOutput::QgcPlan) => Some(OutputMsg::QgcPlan),
        Ok(pb::GeoOutput::Geojson) => Some(OutputMsg::Geojson),
        Ok(pb::GeoOutput::Unspecified) | Err(_) => None,
    }
}

fn output_out(o: OutputMsg) -> i32 {
    match o {
        OutputMsg::QgcPlan => pb::GeoOutput::QgcPlan.into(),
        OutputMsg::Geojson => pb::GeoOutput::Geojson.into(),
    }
}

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
    } = r;
    pb::GeoPlanRequest {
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
    } = r;
    pb::GeoPlanResponse {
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
                } = o;
                pb::GeoObstacleResult {
                    id,
                    threat,
                    reason,
                    altitude_m: altitude_m.map(band_out),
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

fn geo_path_point_out(p: GeoPathPointMsg) -> pb::GeoPathPoint {
    let GeoPathPointMsg {
        latitude_deg,
        longitude_deg,
        t,
        time,
        source,
    } = p;
    pb::GeoPathPoint {
        latitude_deg,
        longitude_deg,
        t,
        time,
        source: source_out(source),
    }
}

fn geo_path_in(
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
            } = o;
            GeoObstacleResultMsg {
                id,
                threat,
                reason,
                altitude_m: altitude_m.map(band_in),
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
    })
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
    } = r;
    let mut violations = Violations::default();
    let shared = plan_request_in(pb::GeoPlanRequest {
        origin,
        epoch,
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
        }),
        _ => Err(violations.into_error()),
    }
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
        },
        tracking,
        planner,
        outputs: Vec::new(),
        previous_plan: None,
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
                let GeoFleetUavResultMsg { id, order, plan } = u;
                pb::GeoFleetUavResult {
                    id,
                    order,
                    plan: Some(plan_response_out(plan)),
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
            let pb::GeoFleetUavResult { id, order, plan } = u;
            let plan = plan
                .ok_or_else(|| bad(format!("uavs[{i}].plan"), "missing"))
                .and_then(plan_response_in)?;
            Ok(GeoFleetUavResultMsg { id, order, plan })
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
