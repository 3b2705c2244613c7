//! The geographic pieces both directions share: positions, altitude bands, the UAV,
//! obstacles with their fixes and intents, outputs.

use veer_core::geo::model::{
    AltitudeBandMsg, FootprintMsg, GeoFixMsg, GeoIntentPointMsg, GeoObstacleMsg, GeoPathPointMsg,
    GeoPositionMsg, GeoUavMsg, OutputMsg,
};

use crate::grpc::convert::{Violations, motion_in, motion_out, point_in, point_out, source_out};
use crate::grpc::pb;

pub(super) fn position_in(p: pb::GeoPosition) -> GeoPositionMsg {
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

pub(super) fn position_out(p: GeoPositionMsg) -> pb::GeoPosition {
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

pub(super) fn band_in(b: pb::AltitudeBand) -> AltitudeBandMsg {
    let pb::AltitudeBand { min, max } = b;
    AltitudeBandMsg { min, max }
}

pub(super) fn band_out(b: AltitudeBandMsg) -> pb::AltitudeBand {
    let AltitudeBandMsg { min, max } = b;
    pb::AltitudeBand { min, max }
}

pub(super) fn uav_in(v: &mut Violations, uav: Option<pb::GeoUav>) -> GeoUavMsg {
    let Some(u) = uav else {
        v.fail("uav", "required");
        return GeoUavMsg {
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
        };
    };
    let pb::GeoUav {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
        min_waypoint_spacing_m,
        lateral_error_m,
        vertical_error_m,
        time_error_s,
    } = u;
    GeoUavMsg {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
        min_waypoint_spacing_m,
        lateral_error_m,
        vertical_error_m,
        time_error_s,
    }
}

pub(super) fn uav_out(u: GeoUavMsg) -> pb::GeoUav {
    let GeoUavMsg {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
        min_waypoint_spacing_m,
        lateral_error_m,
        vertical_error_m,
        time_error_s,
    } = u;
    pb::GeoUav {
        speed,
        safety_distance,
        start_time,
        max_turn_deg,
        altitude_m,
        vertical_safety_m,
        min_waypoint_spacing_m,
        lateral_error_m,
        vertical_error_m,
        time_error_s,
    }
}

pub(super) fn obstacle_in(v: &mut Violations, i: usize, o: pb::GeoObstacle) -> GeoObstacleMsg {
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
                    sigma_m,
                } = q;
                GeoIntentPointMsg {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                    sigma_m,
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
                    accuracy_velocity_m_s,
                    nacv,
                    accuracy_speed,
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
                    accuracy_velocity_m_s,
                    nacv,
                    accuracy_speed,
                }
            })
            .collect(),
        motion: motion_in(v, || format!("obstacles[{i}].motion"), motion),
    }
}

pub(super) fn obstacle_out(o: GeoObstacleMsg) -> pb::GeoObstacle {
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
                    sigma_m,
                } = q;
                pb::GeoIntentPoint {
                    time,
                    t,
                    latitude_deg,
                    longitude_deg,
                    sigma_m,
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
                    accuracy_velocity_m_s,
                    nacv,
                    accuracy_speed,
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
                    accuracy_velocity_m_s,
                    nacv,
                    accuracy_speed,
                }
            })
            .collect(),
        motion: motion_out(motion),
    }
}

pub(super) fn obstacles_in(v: &mut Violations, list: Vec<pb::GeoObstacle>) -> Vec<GeoObstacleMsg> {
    list.into_iter()
        .enumerate()
        .map(|(i, o)| obstacle_in(v, i, o))
        .collect()
}

pub(super) fn output_in(raw: i32) -> Option<OutputMsg> {
    match pb::GeoOutput::try_from(raw) {
        Ok(pb::GeoOutput::QgcPlan) => Some(OutputMsg::QgcPlan),
        Ok(pb::GeoOutput::Geojson) => Some(OutputMsg::Geojson),
        Ok(pb::GeoOutput::F3548Volumes) => Some(OutputMsg::F3548Volumes),
        Ok(pb::GeoOutput::Unspecified) | Err(_) => None,
    }
}

pub(super) fn output_out(o: OutputMsg) -> i32 {
    match o {
        OutputMsg::QgcPlan => pb::GeoOutput::QgcPlan.into(),
        OutputMsg::Geojson => pb::GeoOutput::Geojson.into(),
        OutputMsg::F3548Volumes => pb::GeoOutput::F3548Volumes.into(),
    }
}

pub(super) fn geo_path_point_out(p: GeoPathPointMsg) -> pb::GeoPathPoint {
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
