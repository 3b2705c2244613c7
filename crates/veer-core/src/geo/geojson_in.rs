//! Static traffic and no-fly areas from a GeoJSON FeatureCollection (RFC 7946, DESIGN
//! §9.3): `Polygon` and `MultiPolygon` features, and `Point` features with a
//! `radius_m` property. Positions are `[longitude, latitude(, altitude)]`; either winding is
//! accepted, and a ring's closing repetition of its first position is dropped by the
//! polygon check like any repeated vertex.

use geojson::{Feature, FeatureCollection, GeometryValue, Position, feature::Id};

use super::frame::geodesic_ring;
use super::model::{AltitudeBandMsg, GeoObstacleMsg, GeoPositionMsg};
use crate::math::Real;

/// Sides of the polygon standing in for a circle (it contains the circle).
const CIRCLE_SIDES: usize = 16;

/// The obstacles of `fc`, each with its field path, and what was refused or noticed.
pub struct Converted {
    /// (field path, obstacle), in feature order; a MultiPolygon gives one per part.
    pub obstacles: Vec<(String, GeoObstacleMsg)>,
    /// (field, message) of features that cannot be used.
    pub violations: Vec<(String, String)>,
    /// What was simplified.
    pub warnings: Vec<String>,
}

/// Converts the features of `fc` (the request field `field`).
#[must_use]
pub fn obstacles(field: &str, fc: &FeatureCollection) -> Converted {
    let mut out = Converted {
        obstacles: Vec::new(),
        violations: Vec::new(),
        warnings: Vec::new(),
    };
    for (k, feature) in fc.features.iter().enumerate() {
        feature_obstacles(&format!("{field}.features[{k}]"), k, feature, &mut out);
    }
    out
}

fn position(p: &Position) -> Option<GeoPositionMsg> {
    let s = p.as_slice();
    (s.len() >= 2).then(|| GeoPositionMsg {
        latitude_deg: s[1],
        longitude_deg: s[0],
        altitude_m: s.get(2).copied(),
    })
}

fn number(feature: &Feature, key: &str) -> Option<Real> {
    feature
        .properties
        .as_ref()
        .and_then(|p| p.get(key))
        .and_then(serde_json::Value::as_f64)
}

fn feature_obstacles(field: &str, k: usize, feature: &Feature, out: &mut Converted) {
    let id = match &feature.id {
        Some(Id::String(s)) => s.clone(),
        Some(Id::Number(n)) => n.to_string(),
        None => feature
            .properties
            .as_ref()
            .and_then(|p| p.get("id"))
            .and_then(serde_json::Value::as_str)
            .map_or_else(|| format!("feature-{k}"), str::to_string),
    };
    let band = match (
        number(feature, "altitude_min_m"),
        number(feature, "altitude_max_m"),
    ) {
        (Some(min), Some(max)) => Some(AltitudeBandMsg { min, max }),
        _ => None,
    };
    let obstacle = |id: String, polygon: Vec<GeoPositionMsg>| GeoObstacleMsg {
        id: Some(id),
        polygon,
        footprint: None,
        track: Vec::new(),
        motion: None,
        altitude_m: band,
        ..GeoObstacleMsg::default()
    };
    let Some(geometry) = &feature.geometry else {
        out.violations
            .push((format!("{field}.geometry"), "needs a geometry".into()));
        return;
    };
    let ring = |out: &mut Converted, part: &str, rings: &[Vec<Position>]| {
        let Some(exterior) = rings.first() else {
            out.violations.push((
                format!("{field}.geometry.coordinates{part}"),
                "a polygon needs an exterior ring".into(),
            ));
            return None;
        };
        if rings.len() > 1 {
            out.warnings.push(format!(
                "{field}: holes are not used; the whole exterior ring is avoided"
            ));
        }
        let polygon: Option<Vec<GeoPositionMsg>> = exterior.iter().map(position).collect();
        if polygon.is_none() {
            out.violations.push((
                format!("{field}.geometry.coordinates{part}"),
                "every position needs a longitude and a latitude".into(),
            ));
        }
        polygon
    };
    match &geometry.value {
        GeometryValue::Polygon { coordinates } => {
            if let Some(p) = ring(out, "", coordinates) {
                out.obstacles.push((field.to_string(), obstacle(id, p)));
            }
        }
        GeometryValue::MultiPolygon { coordinates } => {
            for (j, rings) in coordinates.iter().enumerate() {
                if let Some(p) = ring(out, &format!("[{j}]"), rings) {
                    let part = format!("{field}.geometry.coordinates[{j}]");
                    out.obstacles.push((part, obstacle(format!("{id}/{j}"), p)));
                }
            }
        }
        GeometryValue::Point { coordinates } => {
            let radius = number(feature, "radius_m");
            match (position(coordinates), radius) {
                (Some(c), Some(r)) if r.is_finite() && r > 0.0 && r <= 1e5 => {
                    out.obstacles
                        .push((field.to_string(), obstacle(id, containing_circle(c, r))));
                }
                (None, _) => out.violations.push((
                    format!("{field}.geometry.coordinates"),
                    "needs a longitude and a latitude".into(),
                )),
                _ => out.violations.push((
                    format!("{field}.properties.radius_m"),
                    "a PointMsg obstacle needs a radius_m > 0 and ≤ 100000".into(),
                )),
            }
        }
        other => out.violations.push((
            format!("{field}.geometry.type"),
            format!(
                "must be Polygon, MultiPolygon or PointMsg (with properties.radius_m), got {}",
                other.type_name()
            ),
        )),
    }
}

/// The 16-gon around `c` that contains the circle of radius `r` metres, in degrees.
fn containing_circle(c: GeoPositionMsg, r: Real) -> Vec<GeoPositionMsg> {
    let outer = r / (std::f64::consts::PI / CIRCLE_SIDES as Real).cos();
    geodesic_ring(c, outer, CIRCLE_SIDES)
}
