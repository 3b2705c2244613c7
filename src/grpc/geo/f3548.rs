//! The ASTM F3548 messages (DESIGN §9.7) between protobuf and the core's, both directions.
//! A message field the API requires and the wire left out is named as missing.

use veer_core::geo::f3548::{
    AltitudeMsg, CircleMsg, LatLngPointMsg, OperationalIntentDetailsMsg, OperationalIntentMsg,
    OperationalIntentReferenceMsg, PolygonMsg, RadiusMsg, TimeMsg, Volume3DMsg, Volume4DMsg,
};

use crate::grpc::convert::Violations;
use crate::grpc::pb;

fn point_in(p: pb::LatLngPoint) -> LatLngPointMsg {
    let pb::LatLngPoint { lat, lng } = p;
    LatLngPointMsg { lat, lng }
}

fn point_out(p: LatLngPointMsg) -> pb::LatLngPoint {
    let LatLngPointMsg { lat, lng } = p;
    pb::LatLngPoint { lat, lng }
}

fn altitude_in(a: pb::Altitude) -> AltitudeMsg {
    let pb::Altitude {
        value,
        reference,
        units,
    } = a;
    AltitudeMsg {
        value,
        reference,
        units,
    }
}

fn altitude_out(a: AltitudeMsg) -> pb::Altitude {
    let AltitudeMsg {
        value,
        reference,
        units,
    } = a;
    pb::Altitude {
        value,
        reference,
        units,
    }
}

fn time_in(t: pb::Time) -> TimeMsg {
    let pb::Time { value, format } = t;
    TimeMsg { value, format }
}

fn time_out(t: TimeMsg) -> pb::Time {
    let TimeMsg { value, format } = t;
    pb::Time { value, format }
}

fn volume4d_in(v: &mut Violations, field: &str, m: pb::Volume4D) -> Volume4DMsg {
    let pb::Volume4D {
        volume,
        time_start,
        time_end,
    } = m;
    let volume = match volume {
        Some(shape) => {
            let pb::Volume3D {
                outline_circle,
                outline_polygon,
                altitude_lower,
                altitude_upper,
            } = shape;
            Volume3DMsg {
                outline_circle: outline_circle.map(|c| {
                    let pb::Circle { center, radius } = c;
                    CircleMsg {
                        center: center.map(point_in),
                        radius: radius.map(|r| {
                            let pb::Radius { value, units } = r;
                            RadiusMsg { value, units }
                        }),
                    }
                }),
                outline_polygon: outline_polygon.map(|p| {
                    let pb::Polygon { vertices } = p;
                    PolygonMsg {
                        vertices: vertices.into_iter().map(point_in).collect(),
                    }
                }),
                altitude_lower: altitude_lower.map(altitude_in),
                altitude_upper: altitude_upper.map(altitude_in),
            }
        }
        None => {
            v.fail(format!("{field}.volume"), "required");
            Volume3DMsg {
                outline_circle: None,
                outline_polygon: None,
                altitude_lower: None,
                altitude_upper: None,
            }
        }
    };
    Volume4DMsg {
        volume,
        time_start: time_start.map(time_in),
        time_end: time_end.map(time_in),
    }
}

/// A volume of the answer on the wire.
pub(super) fn volume4d_out(m: Volume4DMsg) -> pb::Volume4D {
    let Volume4DMsg {
        volume,
        time_start,
        time_end,
    } = m;
    let Volume3DMsg {
        outline_circle,
        outline_polygon,
        altitude_lower,
        altitude_upper,
    } = volume;
    pb::Volume4D {
        volume: Some(pb::Volume3D {
            outline_circle: outline_circle.map(|c| {
                let CircleMsg { center, radius } = c;
                pb::Circle {
                    center: center.map(point_out),
                    radius: radius.map(|r| {
                        let RadiusMsg { value, units } = r;
                        pb::Radius { value, units }
                    }),
                }
            }),
            outline_polygon: outline_polygon.map(|p| {
                let PolygonMsg { vertices } = p;
                pb::Polygon {
                    vertices: vertices.into_iter().map(point_out).collect(),
                }
            }),
            altitude_lower: altitude_lower.map(altitude_out),
            altitude_upper: altitude_upper.map(altitude_out),
        }),
        time_start: time_start.map(time_out),
        time_end: time_end.map(time_out),
    }
}

/// A volume read back from the wire (for clients).
pub(super) fn volume4d_back(m: pb::Volume4D) -> Volume4DMsg {
    // A server's answer always carries the volume: nothing to name.
    volume4d_in(&mut Violations::default(), "f3548_volumes", m)
}

/// The request's intents from the wire, `operational_intents[i]…` named where one lacks a
/// message the API requires.
pub(super) fn intents_in(
    v: &mut Violations,
    list: Vec<pb::OperationalIntent>,
) -> Vec<OperationalIntentMsg> {
    list.into_iter()
        .enumerate()
        .map(|(i, m)| {
            let field = format!("operational_intents[{i}]");
            let pb::OperationalIntent { reference, details } = m;
            let details = match details {
                Some(d) => {
                    let pb::OperationalIntentDetails {
                        volumes,
                        off_nominal_volumes,
                        priority,
                    } = d;
                    let mut list = |name: &str, l: Vec<pb::Volume4D>| -> Vec<Volume4DMsg> {
                        l.into_iter()
                            .enumerate()
                            .map(|(j, x)| {
                                volume4d_in(v, &format!("{field}.details.{name}[{j}]"), x)
                            })
                            .collect()
                    };
                    OperationalIntentDetailsMsg {
                        volumes: list("volumes", volumes),
                        off_nominal_volumes: list("off_nominal_volumes", off_nominal_volumes),
                        priority,
                    }
                }
                None => {
                    v.fail(format!("{field}.details"), "required");
                    OperationalIntentDetailsMsg::default()
                }
            };
            OperationalIntentMsg {
                reference: reference.map(|r| {
                    let pb::OperationalIntentReference {
                        id,
                        manager,
                        uss_availability,
                        version,
                        state,
                        ovn,
                        time_start,
                        time_end,
                        uss_base_url,
                        subscription_id,
                    } = r;
                    OperationalIntentReferenceMsg {
                        id,
                        manager,
                        uss_availability,
                        version,
                        state,
                        ovn,
                        time_start: time_start.map(time_in),
                        time_end: time_end.map(time_in),
                        uss_base_url,
                        subscription_id,
                    }
                }),
                details,
            }
        })
        .collect()
}

/// The request's intents on the wire (for clients).
pub(super) fn intents_out(list: Vec<OperationalIntentMsg>) -> Vec<pb::OperationalIntent> {
    list.into_iter()
        .map(|m| {
            let OperationalIntentMsg { reference, details } = m;
            let OperationalIntentDetailsMsg {
                volumes,
                off_nominal_volumes,
                priority,
            } = details;
            pb::OperationalIntent {
                reference: reference.map(|r| {
                    let OperationalIntentReferenceMsg {
                        id,
                        manager,
                        uss_availability,
                        version,
                        state,
                        ovn,
                        time_start,
                        time_end,
                        uss_base_url,
                        subscription_id,
                    } = r;
                    pb::OperationalIntentReference {
                        id,
                        manager,
                        uss_availability,
                        version,
                        state,
                        ovn,
                        time_start: time_start.map(time_out),
                        time_end: time_end.map(time_out),
                        uss_base_url,
                        subscription_id,
                    }
                }),
                details: Some(pb::OperationalIntentDetails {
                    volumes: volumes.into_iter().map(volume4d_out).collect(),
                    off_nominal_volumes: off_nominal_volumes
                        .into_iter()
                        .map(volume4d_out)
                        .collect(),
                    priority,
                }),
            }
        })
        .collect()
}
