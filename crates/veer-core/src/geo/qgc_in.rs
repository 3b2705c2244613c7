//! QGroundControl `.plan` documents in (DESIGN §9.5): the mission's coordinate-bearing
//! items as the global path, its planned home as the default origin and altitude
//! reference, its geofence as obstacles (exclusion areas) and walls (inclusion areas).
//! The document itself is JSON; only the parts read here are interpreted. Mission items come
//! in both of QGroundControl's layouts: params 5-7 as the position (mission version 2), or
//! a `coordinate` beside 4 params (version 1). A survey or corridor scan (ComplexItem) is
//! the positioned items it flies.

use serde_json::Value;

use super::frame::geodesic_ring;
use super::model::{GeoObstacleMsg, GeoPositionMsg};
use crate::math::Real;

/// MAV_CMD navigation commands whose params 5-7 are a position: WAYPOINT, LOITER_UNLIM,
/// LOITER_TURNS, LOITER_TIME, LAND, TAKEOFF, LOITER_TO_ALT, SPLINE_WAYPOINT, VTOL_TAKEOFF,
/// VTOL_LAND.
const NAV_WITH_POSITION: [u64; 10] = [16, 17, 18, 19, 21, 22, 31, 82, 84, 85];
/// MAV_FRAME_MISSION: the item has no position.
const FRAME_MISSION: u64 = 2;
/// Sides of the polygons standing in for fence circles.
const CIRCLE_SIDES: usize = 32;

/// What a `.plan` contributes to a plan request.
#[derive(Debug, Default)]
pub struct Mission {
    /// The planned home (altitude AMSL), when the document has one.
    pub home: Option<GeoPositionMsg>,
    /// The coordinate-bearing items in order, with their item index; altitudes AMSL where
    /// the frame allows (absolute, or relative to a home with an altitude).
    pub waypoints: Vec<(usize, GeoPositionMsg)>,
    /// Exclusion areas as static obstacles, with their field paths.
    pub exclusions: Vec<(String, GeoObstacleMsg)>,
    /// Inclusion areas as rings in degrees, with their field paths.
    pub inclusions: Vec<(String, Vec<GeoPositionMsg>)>,
}

/// Reads `doc` (the request field `field`); every problem is a (field, message).
pub fn read(field: &str, doc: &Value) -> Result<Mission, Vec<(String, String)>> {
    let mut bad = Vec::new();
    if doc.get("fileType").and_then(Value::as_str) != Some("Plan") {
        bad.push((format!("{field}.fileType"), "must be \"Plan\"".into()));
    }
    let mut mission = Mission {
        home: doc
            .get("mission")
            .and_then(|m| m.get("plannedHomePosition"))
            .and_then(coordinate),
        ..Mission::default()
    };
    let home_altitude = mission.home.and_then(|h| h.altitude_m);
    match doc
        .get("mission")
        .and_then(|m| m.get("items"))
        .and_then(Value::as_array)
    {
        None => bad.push((
            format!("{field}.mission.items"),
            "a plan needs mission items".into(),
        )),
        Some(items) => {
            for (i, item) in items.iter().enumerate() {
                let at = format!("{field}.mission.items[{i}]");
                match item.get("type").and_then(Value::as_str) {
                    Some("SimpleItem") => match simple_item(item, home_altitude) {
                        Ok(Some(p)) => mission.waypoints.push((i, p)),
                        Ok(None) => {}
                        Err(why) => bad.push((at, why)),
                    },
                    Some("ComplexItem") => match complex_item(item, home_altitude) {
                        Ok(positions) => {
                            mission
                                .waypoints
                                .extend(positions.into_iter().map(|p| (i, p)));
                        }
                        Err(why) => bad.push((at, why)),
                    },
                    _ => bad.push((
                        format!("{at}.type"),
                        "must be \"SimpleItem\" or \"ComplexItem\"".into(),
                    )),
                }
            }
        }
    }
    if let Some(fence) = doc.get("geoFence") {
        geofence(field, fence, &mut mission, &mut bad);
    }
    if bad.is_empty() {
        Ok(mission)
    } else {
        Err(bad)
    }
}

/// `[lat, lon]` or `[lat, lon, alt]`.
fn coordinate(v: &Value) -> Option<GeoPositionMsg> {
    let a = v.as_array()?;
    Some(GeoPositionMsg {
        latitude_deg: a.first()?.as_f64()?,
        longitude_deg: a.get(1)?.as_f64()?,
        altitude_m: a.get(2).and_then(Value::as_f64),
    })
}

/// The flight path of a ComplexItem (survey, corridor scan): the positioned items it
/// flies (`TransectStyleComplexItem.Items`), else its transects' ends
/// (`VisualTransectPoints`, altitudes unknown).
fn complex_item(item: &Value, home_altitude: Option<Real>) -> Result<Vec<GeoPositionMsg>, String> {
    let kind = item
        .get("complexItemType")
        .and_then(Value::as_str)
        .unwrap_or("unnamed");
    let transects = item.get("TransectStyleComplexItem");
    let mut positions = Vec::new();
    for inner in transects
        .and_then(|t| t.get("Items"))
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        if let Some(p) = simple_item(inner, home_altitude)
            .map_err(|why| format!("TransectStyleComplexItem.Items: {why}"))?
        {
            positions.push(p);
        }
    }
    if positions.is_empty() {
        positions = transects
            .and_then(|t| t.get("VisualTransectPoints"))
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .filter_map(coordinate)
            .map(|p| GeoPositionMsg {
                altitude_m: None,
                ..p
            })
            .collect();
    }
    if positions.is_empty() {
        return Err(format!(
            "the {kind} complex item has no flight path in the document \
             (`TransectStyleComplexItem.Items` or `VisualTransectPoints`); plan the legs \
             without it"
        ));
    }
    Ok(positions)
}

/// The position of a SimpleItem, if it has one: params 5-7 (mission version 2), or
/// `coordinate` beside 4 params (version 1).
fn simple_item(
    item: &Value,
    home_altitude: Option<Real>,
) -> Result<Option<GeoPositionMsg>, String> {
    let command = item
        .get("command")
        .and_then(Value::as_u64)
        .ok_or("needs a numeric `command`")?;
    let frame = item
        .get("frame")
        .and_then(Value::as_u64)
        .ok_or("needs a numeric `frame`")?;
    let params = item
        .get("params")
        .and_then(Value::as_array)
        .filter(|p| p.len() == 7 || p.len() == 4)
        .ok_or("needs `params`, 7 numbers or nulls (or 4 beside a `coordinate`)")?;
    let place: Vec<&Value> = if params.len() == 7 {
        params[4..].iter().collect()
    } else {
        item.get("coordinate")
            .and_then(Value::as_array)
            .filter(|c| c.len() == 3)
            .ok_or("needs a `coordinate` [lat, lon, alt] beside 4 params")?
            .iter()
            .collect()
    };
    if !NAV_WITH_POSITION.contains(&command) || frame == FRAME_MISSION {
        return Ok(None);
    }
    let (Some(lat), Some(lon)) = (place[0].as_f64(), place[1].as_f64()) else {
        return Ok(None);
    };
    // MAVLink's "here": a takeoff or landing at 0, 0 happens wherever the vehicle is.
    if lat == 0.0 && lon == 0.0 {
        return Ok(None);
    }
    let altitude = place[2].as_f64().and_then(|a| match frame {
        // MAV_FRAME_GLOBAL and its _INT twin: metres above mean sea level.
        0 | 5 => Some(a),
        // MAV_FRAME_GLOBAL_RELATIVE_ALT (and _INT): above home.
        3 | 6 => home_altitude.map(|h| h + a),
        // Above terrain, or anything else: not comparable with traffic altitudes.
        _ => None,
    });
    Ok(Some(GeoPositionMsg {
        latitude_deg: lat,
        longitude_deg: lon,
        altitude_m: altitude,
    }))
}

fn geofence(field: &str, fence: &Value, mission: &mut Mission, bad: &mut Vec<(String, String)>) {
    let at = format!("{field}.geoFence");
    let ring = |v: Option<&Value>| -> Option<Vec<GeoPositionMsg>> {
        v?.as_array()?.iter().map(coordinate).collect()
    };
    // Version 1 had one inclusion polygon, empty when there is no fence (as QGroundControl
    // writes it).
    if let Some(p) = fence
        .get("polygon")
        .filter(|p| p.as_array().is_none_or(|a| !a.is_empty()))
    {
        match ring(Some(p)) {
            Some(r) => mission.inclusions.push((format!("{at}.polygon"), r)),
            None => bad.push((format!("{at}.polygon"), "must be [[lat, lon], …]".into())),
        }
    }
    for (i, p) in fence
        .get("polygons")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
    {
        let f = format!("{at}.polygons[{i}]");
        let inclusion = p.get("inclusion").and_then(Value::as_bool).unwrap_or(true);
        match ring(p.get("polygon")) {
            Some(r) if inclusion => mission.inclusions.push((f, r)),
            Some(r) => mission
                .exclusions
                .push((f, fence_obstacle(format!("geofence-polygon-{i}"), r))),
            None => bad.push((format!("{f}.polygon"), "must be [[lat, lon], …]".into())),
        }
    }
    for (i, c) in fence
        .get("circles")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
    {
        let f = format!("{at}.circles[{i}]");
        let inclusion = c.get("inclusion").and_then(Value::as_bool).unwrap_or(true);
        let centre = c
            .get("circle")
            .and_then(|c| c.get("center"))
            .and_then(coordinate);
        let radius = c
            .get("circle")
            .and_then(|c| c.get("radius"))
            .and_then(Value::as_f64)
            .filter(|r| r.is_finite() && *r > 0.0 && *r <= 1e5);
        let (Some(centre), Some(radius)) = (centre, radius) else {
            bad.push((
                format!("{f}.circle"),
                "needs a center [lat, lon] and a radius > 0 and ≤ 100000".into(),
            ));
            continue;
        };
        if centre.latitude_deg.abs() > 90.0 || !centre.longitude_deg.is_finite() {
            bad.push((format!("{f}.circle.center"), "must be a position".into()));
            continue;
        }
        if inclusion {
            // Inside the circle: the polygon through points on it.
            mission
                .inclusions
                .push((f, geodesic_ring(centre, radius, CIRCLE_SIDES)));
        } else {
            // Around it: the polygon that contains it.
            let outer = radius / (std::f64::consts::PI / CIRCLE_SIDES as Real).cos();
            mission.exclusions.push((
                f,
                fence_obstacle(
                    format!("geofence-circle-{i}"),
                    geodesic_ring(centre, outer, CIRCLE_SIDES),
                ),
            ));
        }
    }
}

fn fence_obstacle(id: String, polygon: Vec<GeoPositionMsg>) -> GeoObstacleMsg {
    GeoObstacleMsg {
        id: Some(id),
        polygon,
        footprint: None,
        track: Vec::new(),
        motion: None,
        altitude_m: None,
        ..GeoObstacleMsg::default()
    }
}
