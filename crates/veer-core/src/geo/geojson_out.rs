//! The answer as a GeoJSON FeatureCollection (RFC 7946, DESIGN §9.6): `[lon, lat]`
//! positions rounded to 7 decimals (about 1 cm), closed counter-clockwise rings, flat
//! scalar properties with a `kind` saying what each feature is.

use geojson::{Feature, FeatureCollection, Geometry, GeometryValue, JsonObject, JsonValue};

use crate::math::{Real, Vec2};
use crate::model::{ObstacleMsg, PathPointMsg, PlanResponse, PredictedPointMsg};

/// What the collection is drawn from, besides the local answer.
pub struct Drawing<'a> {
    /// Local metres to (latitude, longitude), degrees.
    pub to_geo: &'a dyn Fn(Vec2) -> (Real, Real),
    /// Seconds after the epoch to RFC 3339, when the request has an epoch.
    pub time: &'a dyn Fn(Real) -> Option<String>,
    /// Every obstacle of the request in the local frame (those cleared by altitude too),
    /// with whether it was planned against.
    pub obstacles: &'a [(ObstacleMsg, bool)],
    /// The request's global path in the local frame.
    pub global_path: &'a [Vec2],
    /// The UAV's safety distance, metres.
    pub safety_distance: Real,
    /// `tracking.confidence`: the margin is safety distance + k·σ.
    pub confidence: Real,
}

/// The collection: `global_path` and `path` (LineStrings), `waypoint`s (Points with `t`, `time`, `source`),
/// each `obstacle` as given and `obstacle_predicted` at the UAV's closest approach with its
/// margin, each `window`'s flown stretch and its `initial_detour`.
#[must_use]
pub fn answer(d: &Drawing<'_>, resp: &PlanResponse) -> FeatureCollection {
    let mut features = Vec::new();
    let at = |p: Vec2| position(d, p);
    if d.global_path.len() >= 2 {
        features.push(feature(
            GeometryValue::new_line_string(d.global_path.iter().map(|&p| at(p))),
            [
                ("kind", JsonValue::from("global_path")),
                ("length_m", rounded(resp.global_length, 3)),
            ],
        ));
    }
    if !resp.path.is_empty() {
        let line = resp.path.iter().map(|q| at(Vec2::new(q.x, q.y)));
        features.push(feature(
            GeometryValue::new_line_string(line),
            [
                ("kind", JsonValue::from("path")),
                ("status", status(resp)),
                ("length_m", rounded(resp.length, 3)),
                ("flight_time_s", rounded(resp.flight_time, 3)),
            ],
        ));
    }
    for (i, q) in resp.path.iter().enumerate() {
        let mut props = vec![
            ("kind", JsonValue::from("waypoint")),
            ("index", JsonValue::from(i)),
            ("t", rounded(q.t, 3)),
            ("source", serde_json::to_value(q.source).unwrap_or_default()),
        ];
        if let Some(time) = (d.time)(q.t) {
            props.push(("time", time.into()));
        }
        features.push(feature(
            GeometryValue::new_point(at(Vec2::new(q.x, q.y))),
            props,
        ));
    }
    for (o, threat) in d.obstacles {
        let id = o.id.clone().unwrap_or_default();
        let result = resp.obstacles.iter().find(|r| r.id == id);
        let reference = o
            .track
            .last()
            .map_or(Vec2::zeros(), |f| Vec2::new(f.x, f.y));
        let outline: Vec<Vec2> = o
            .polygon
            .iter()
            .map(|v| reference + Vec2::new(v.x, v.y))
            .collect();
        let mut props = vec![
            ("kind", JsonValue::from("obstacle")),
            ("id", JsonValue::from(id.clone())),
            (
                "threat",
                JsonValue::from(*threat && result.is_some_and(|r| r.threat)),
            ),
        ];
        if let Some(r) = result {
            props.push(("motion", serde_json::to_value(r.motion).unwrap_or_default()));
        }
        features.push(feature(ring(d, &outline), props));
        let Some(r) = result.filter(|_| !o.track.is_empty()) else {
            continue;
        };
        let Some(p) = closest_approach(&resp.path, &r.predicted) else {
            continue;
        };
        let (sin, cos) = p.rotation.sin_cos();
        let turned: Vec<Vec2> = o
            .polygon
            .iter()
            .map(|v| Vec2::new(p.x + cos * v.x - sin * v.y, p.y + sin * v.x + cos * v.y))
            .collect();
        let mut props = vec![
            ("kind", JsonValue::from("obstacle_predicted")),
            ("id", JsonValue::from(id)),
            ("t", rounded(p.t, 3)),
            ("sigma_m", rounded(p.sigma, 3)),
            (
                "margin_m",
                rounded(d.safety_distance + d.confidence * p.sigma, 3),
            ),
        ];
        if let Some(time) = (d.time)(p.t) {
            props.push(("time", time.into()));
        }
        features.push(feature(ring(d, &turned), props));
    }
    for (i, w) in resp.windows.iter().enumerate() {
        let ids = JsonValue::from(w.obstacle_ids.join(","));
        let entry = Vec2::new(w.entry.x, w.entry.y);
        let exit = Vec2::new(w.exit.x, w.exit.y);
        let flown = stretch(&resp.path, entry, exit);
        if flown.len() >= 2 {
            features.push(feature(
                GeometryValue::new_line_string(flown.into_iter().map(at)),
                [
                    ("kind", JsonValue::from("window")),
                    ("index", JsonValue::from(i)),
                    ("obstacle_ids", ids.clone()),
                    ("generations", JsonValue::from(w.generations)),
                    ("converged_at", JsonValue::from(w.converged_at)),
                    (
                        "stop_reason",
                        serde_json::to_value(w.stop_reason).unwrap_or_default(),
                    ),
                ],
            ));
        }
        let initial = std::iter::once(entry)
            .chain(w.initial_detour.iter().map(|p| Vec2::new(p.x, p.y)))
            .chain(std::iter::once(exit));
        features.push(feature(
            GeometryValue::new_line_string(initial.map(at)),
            [
                ("kind", JsonValue::from("initial_detour")),
                ("index", JsonValue::from(i)),
                ("obstacle_ids", ids),
            ],
        ));
    }
    FeatureCollection::new(features)
}

fn status(resp: &PlanResponse) -> JsonValue {
    serde_json::to_value(resp.status).unwrap_or_default()
}

fn rounded(x: Real, decimals: i32) -> JsonValue {
    let scale = 10f64.powi(decimals);
    JsonValue::from((x * scale).round() / scale)
}

/// `[lon, lat]`, 7 decimals.
fn position(d: &Drawing<'_>, p: Vec2) -> [Real; 2] {
    let (lat, lon) = (d.to_geo)(p);
    let r = |x: Real| (x * 1e7).round() / 1e7;
    [r(lon), r(lat)]
}

/// A closed, counter-clockwise ring (RFC 7946 §3.1.6) through `outline`.
fn ring(d: &Drawing<'_>, outline: &[Vec2]) -> GeometryValue {
    let mut ring: Vec<[Real; 2]> = outline.iter().map(|&p| position(d, p)).collect();
    let twice_area: Real = (0..ring.len())
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    if twice_area < 0.0 {
        ring.reverse();
    }
    if let Some(&first) = ring.first() {
        ring.push(first);
    }
    GeometryValue::new_polygon([ring])
}

fn feature<'k>(
    geometry: GeometryValue,
    props: impl IntoIterator<Item = (&'k str, JsonValue)>,
) -> Feature {
    let properties: JsonObject = props.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    Feature {
        geometry: Some(Geometry::new(geometry)),
        properties: Some(properties),
        ..Feature::default()
    }
}

/// Where the UAV is at `t` along its timed path.
fn uav_at(path: &[PathPointMsg], t: Real) -> Option<Vec2> {
    crate::model::position_at(path, t).map(|(x, y)| Vec2::new(x, y))
}

/// The prediction sample nearest the UAV at its own time (the answer samples each mover
/// 41 times over the flight; the reference point stands for the polygon).
fn closest_approach(
    path: &[PathPointMsg],
    predicted: &[PredictedPointMsg],
) -> Option<PredictedPointMsg> {
    predicted
        .iter()
        .filter_map(|p| Some((*p, (uav_at(path, p.t)? - Vec2::new(p.x, p.y)).norm())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| p)
}

/// The path's points from `entry` to `exit`, both included.
fn stretch(path: &[PathPointMsg], entry: Vec2, exit: Vec2) -> Vec<Vec2> {
    let pts: Vec<Vec2> = path.iter().map(|q| Vec2::new(q.x, q.y)).collect();
    let nearest = |target: Vec2, from: usize| {
        (from..pts.len()).min_by(|&a, &b| {
            (pts[a] - target)
                .norm()
                .total_cmp(&(pts[b] - target).norm())
        })
    };
    let Some(a) = nearest(entry, 0) else {
        return Vec::new();
    };
    let Some(b) = nearest(exit, a) else {
        return Vec::new();
    };
    pts[a..=b].to_vec()
}
