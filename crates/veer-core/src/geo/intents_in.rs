//! Other operators' F3548 operational intents in the local frame (DESIGN §9.7): each
//! `Volume4D` an outline that exists in its time window and altitude band, every bad field
//! named as the API spells it.

use jiff::Timestamp;

use super::f3548::{AltitudeMsg, LatLngPointMsg, OperationalIntentMsg, TimeMsg, Volume4DMsg};
use super::model::AltitudeBandMsg;
use super::obstacles_in::CIRCLE_SIDES;
use super::projector::{GeoChecker, Projector};
use super::time;
use super::volumes_out::{CUT_SLACK_S, IntentVolume, VolumeSpec};
use crate::math::{Metres, Real, TimeWindow, Vec2};
use crate::model::{ObstacleMsg, PointMsg, TimeWindowMsg};

/// The F3548 altitude range, metres (`Altitude.value`).
pub(super) const ALTITUDE_RANGE_M: (Real, Real) = (-8000.0, 100_000.0);
/// The largest circle radius taken, metres: past it an outline is no local obstacle.
pub(super) const MAX_RADIUS_M: Metres = 100_000.0;
/// The longest intent id kept, bytes (an obstacle id is at most 128).
const MAX_ID_BYTES: usize = 100;

/// How much farther than its own volumes reach the flight keeps from another operator's
/// intent, metres: what keeps them apart through the round-off of two projections.
const INTENT_CLEARANCE_SLACK_M: Metres = 0.01;

/// One volume as the local problem's obstacle: there in its window widened by the time
/// error and the cut's slack, kept clear by the larger of the safety distance and the reach
/// of the flight's own volumes (DESIGN §9.7); with why it is left out, if it is (a lower
/// priority than the flight's, or altitudes apart by the vertical safety distance or the
/// vertical error, whichever is more).
pub(super) fn as_obstacle(
    iv: &IntentVolume,
    spec: &VolumeSpec,
    own_priority: i64,
    uav_band: Option<AltitudeBandMsg>,
    vertical_safety: Metres,
    safety_distance: Metres,
) -> (ObstacleMsg, Option<String>) {
    let vertical = vertical_safety.max(spec.vertical);
    let cleared = if iv.priority < own_priority {
        Some(format!(
            "priority {} is below this flight's {own_priority}: not kept clear of",
            iv.priority
        ))
    } else {
        uav_band.filter(|u| iv.band.gap(*u) > vertical).map(|u| {
            format!(
                "altitude {:.0}-{:.0} m stays {:.0} m clear of the UAV's {:.0}-{:.0} m \
                 (vertical safety {vertical} m)",
                iv.band.min,
                iv.band.max,
                iv.band.gap(u),
                u.min,
                u.max
            )
        })
    };
    let widen = spec.time + CUT_SLACK_S;
    let local = ObstacleMsg {
        id: Some(iv.id.clone()),
        polygon: iv
            .outline
            .iter()
            .map(|q| PointMsg { x: q.x, y: q.y })
            .collect(),
        time_window: Some(TimeWindowMsg {
            start: iv.window.start - widen,
            end: iv.window.end + widen,
        }),
        clearance_m: Some(
            (spec.outer_radius() + INTENT_CLEARANCE_SLACK_M - safety_distance).max(0.0),
        ),
        ..ObstacleMsg::default()
    };
    (local, cleared)
}

/// Every volume the intents fly: `volumes` for an Accepted or Activated intent (and for one
/// given without a reference), `off_nominal_volumes` for a Nonconforming or Contingent one.
pub(super) fn volumes(
    v: &mut GeoChecker,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    epoch_given: bool,
    intents: &[OperationalIntentMsg],
    max_vertices: usize,
) -> Vec<IntentVolume> {
    if intents.is_empty() {
        return Vec::new();
    }
    // A given `epoch` that does not parse is already named.
    if epoch.is_none() && !epoch_given {
        v.fail(
            "epoch",
            "operational intents are timed in UTC: give the request's `epoch` (the instant of t = 0)",
        );
    }
    let mut out = Vec::new();
    for (i, intent) in intents.iter().enumerate() {
        let field = format!("operational_intents[{i}]");
        let (id, nominal) = match &intent.reference {
            None => (format!("intent-{i}"), true),
            Some(r) => {
                if r.id.is_empty() || r.id.len() > MAX_ID_BYTES {
                    v.fail(
                        format!("{field}.reference.id"),
                        format!("must be 1 to {MAX_ID_BYTES} bytes"),
                    );
                }
                if let Some(a) = r.uss_availability.as_deref()
                    && !matches!(a, "Unknown" | "Normal" | "Down")
                {
                    v.fail(
                        format!("{field}.reference.uss_availability"),
                        format!("must be Unknown, Normal or Down, got {a:?}"),
                    );
                }
                if let Some(n) = r.version
                    && i32::try_from(n).is_err()
                {
                    v.fail(
                        format!("{field}.reference.version"),
                        format!("must be a 32-bit integer, got {n}"),
                    );
                }
                if let Some(ovn) = r.ovn.as_deref()
                    && !(16..=128).contains(&ovn.chars().count())
                {
                    v.fail(
                        format!("{field}.reference.ovn"),
                        "must be 16 to 128 characters",
                    );
                }
                for (name, t) in [("time_start", &r.time_start), ("time_end", &r.time_end)] {
                    if let Some(t) = t {
                        instant(v, &format!("{field}.reference.{name}"), t);
                    }
                }
                let nominal = match r.state.as_str() {
                    "Accepted" | "Activated" => true,
                    "Nonconforming" | "Contingent" => false,
                    other => {
                        v.fail(
                            format!("{field}.reference.state"),
                            format!(
                                "must be Accepted, Activated, Nonconforming or Contingent, got {other:?}"
                            ),
                        );
                        true
                    }
                };
                (r.id.clone(), nominal)
            }
        };
        let (name, list) = if nominal {
            ("volumes", &intent.details.volumes)
        } else {
            ("off_nominal_volumes", &intent.details.off_nominal_volumes)
        };
        if list.is_empty() {
            v.fail(
                format!("{field}.details.{name}"),
                format!("the intent's state flies its `{name}`: give at least one Volume4D there"),
            );
        }
        let priority = intent.details.priority.unwrap_or(0);
        for (j, volume) in list.iter().enumerate() {
            let vf = format!("{field}.details.{name}[{j}]");
            if let Some((outline, band, window)) = volume4d(v, p, epoch, &vf, volume, max_vertices)
            {
                let outline_field = if volume.volume.outline_circle.is_some() {
                    "outline_circle"
                } else {
                    "outline_polygon"
                };
                out.push(IntentVolume {
                    field: vf,
                    id: format!("{id}/{name}[{j}]"),
                    priority,
                    outline,
                    outline_field,
                    band,
                    window,
                });
            }
        }
    }
    out
}

/// A `Volume4D` in the local frame: its outline, band and window.
fn volume4d(
    v: &mut GeoChecker,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    field: &str,
    volume: &Volume4DMsg,
    max_vertices: usize,
) -> Option<(Vec<Vec2>, AltitudeBandMsg, TimeWindow)> {
    let before = v.0.failures();
    let shape = &volume.volume;
    let outline = match (&shape.outline_circle, &shape.outline_polygon) {
        (Some(circle), None) => {
            let f = format!("{field}.volume.outline_circle");
            let centre = match &circle.center {
                Some(c) => point(v, p, &format!("{f}.center"), c),
                None => {
                    v.fail(format!("{f}.center"), "a circle needs its centre");
                    None
                }
            };
            let radius = match &circle.radius {
                Some(r) => {
                    if r.units != "M" {
                        v.fail(
                            format!("{f}.radius.units"),
                            format!("must be \"M\" (metres), got {:?}", r.units),
                        );
                    }
                    if !(r.value.is_finite() && r.value > 0.0 && r.value <= MAX_RADIUS_M) {
                        v.fail(
                            format!("{f}.radius.value"),
                            format!("must be > 0 and ≤ {MAX_RADIUS_M} m, got {}", r.value),
                        );
                    }
                    Some(r.value)
                }
                None => {
                    v.fail(format!("{f}.radius"), "a circle needs its radius");
                    None
                }
            };
            // The polygon whose sides touch the circle contains it.
            let (centre, radius) = (centre?, radius?);
            let out = radius / (std::f64::consts::PI / CIRCLE_SIDES as Real).cos();
            (0..CIRCLE_SIDES)
                .map(|k| {
                    let a = k as Real * std::f64::consts::TAU / CIRCLE_SIDES as Real;
                    centre + Vec2::new(out * a.cos(), out * a.sin())
                })
                .collect()
        }
        (None, Some(polygon)) => {
            let f = format!("{field}.volume.outline_polygon.vertices");
            let n = polygon.vertices.len();
            if n < 3 {
                v.fail(&f, format!("needs at least 3 vertices, got {n}"));
            } else if n > max_vertices {
                v.fail(
                    &f,
                    format!("must have at most {max_vertices} elements, got {n}"),
                );
            }
            for (k, q) in polygon.vertices.iter().enumerate().take(max_vertices) {
                if let Some(m) = polygon.vertices[..k].iter().position(|r| r == q) {
                    v.fail(
                        format!("{f}[{k}]"),
                        format!(
                            "repeats vertex {m}: F3548 polygons name each vertex once (the last \
                             is not the first again)"
                        ),
                    );
                }
            }
            polygon
                .vertices
                .iter()
                .enumerate()
                .take(max_vertices)
                .filter_map(|(k, q)| point(v, p, &format!("{f}[{k}]"), q))
                .collect()
        }
        _ => {
            v.fail(
                format!("{field}.volume"),
                "give exactly one of `outline_circle` and `outline_polygon`",
            );
            Vec::new()
        }
    };
    let lower = altitude(
        v,
        &format!("{field}.volume.altitude_lower"),
        shape.altitude_lower.as_ref(),
    );
    let upper = altitude(
        v,
        &format!("{field}.volume.altitude_upper"),
        shape.altitude_upper.as_ref(),
    );
    if let (Some(lo), Some(hi)) = (lower, upper)
        && hi < lo
    {
        v.fail(
            format!("{field}.volume.altitude_upper"),
            format!("must not be below `altitude_lower` ({lo} m), got {hi} m"),
        );
    }
    let start = timed(v, epoch, &format!("{field}.time_start"), &volume.time_start);
    let end = timed(v, epoch, &format!("{field}.time_end"), &volume.time_end);
    if let (Some(s), Some(e)) = (start, end)
        && e < s
    {
        v.fail(
            format!("{field}.time_end"),
            "must not be before `time_start`",
        );
    }
    if v.0.failures() > before {
        return None;
    }
    Some((
        outline,
        AltitudeBandMsg {
            min: lower?,
            max: upper?,
        },
        TimeWindow {
            start: start?,
            end: end?,
        },
    ))
}

/// A vertex or centre in the local frame, its bad coordinate named `.lat` or `.lng`.
fn point(
    v: &mut GeoChecker,
    p: &mut Projector<'_>,
    field: &str,
    q: &LatLngPointMsg,
) -> Option<Vec2> {
    let at = v.coordinates(field, q.lat, q.lng, ["lat", "lng"])?;
    Some(p.local(v, field, at))
}

/// An F3548 altitude: W84 metres within the API's range.
fn altitude(v: &mut GeoChecker, field: &str, a: Option<&AltitudeMsg>) -> Option<Real> {
    let Some(a) = a else {
        v.fail(
            field,
            "each volume of an intent needs its lower and upper altitude",
        );
        return None;
    };
    if a.reference != "W84" {
        v.fail(
            format!("{field}.reference"),
            format!(
                "must be \"W84\" (above the WGS84 ellipsoid), got {:?}",
                a.reference
            ),
        );
    }
    if a.units != "M" {
        v.fail(
            format!("{field}.units"),
            format!("must be \"M\" (metres), got {:?}", a.units),
        );
    }
    let (lo, hi) = ALTITUDE_RANGE_M;
    if !(a.value.is_finite() && (lo..=hi).contains(&a.value)) {
        v.fail(
            format!("{field}.value"),
            format!("must be within [{lo}, {hi}] m, got {}", a.value),
        );
        return None;
    }
    Some(a.value)
}

/// An F3548 instant: RFC 3339 in UTC (`Z`).
fn instant(v: &mut GeoChecker, field: &str, t: &TimeMsg) -> Option<Timestamp> {
    if t.format != "RFC3339" {
        v.fail(
            format!("{field}.format"),
            format!("must be \"RFC3339\", got {:?}", t.format),
        );
    }
    if !t.value.ends_with('Z') {
        v.fail(
            format!("{field}.value"),
            "F3548 times are in UTC: the time zone must be `Z`",
        );
        return None;
    }
    match time::parse(&t.value) {
        Ok(at) => Some(at),
        Err(e) => {
            v.fail(format!("{field}.value"), e);
            None
        }
    }
}

/// A volume's start or end, seconds after the epoch.
fn timed(
    v: &mut GeoChecker,
    epoch: Option<Timestamp>,
    field: &str,
    t: &Option<TimeMsg>,
) -> Option<Real> {
    let Some(t) = t else {
        v.fail(
            field,
            "each volume of an intent needs its start and end time",
        );
        return None;
    };
    let at = instant(v, field, t)?;
    Some(time::seconds_after(epoch?, at))
}
