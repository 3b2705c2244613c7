//! The local answer in the geographic request's terms: positions in degrees, times in RFC
//! 3339, field paths as the request spelled them, and the documents asked for.

use super::context::Context;
use super::f3548::{AltitudeMsg, LatLngPointMsg, PolygonMsg, TimeMsg, Volume3DMsg, Volume4DMsg};
use super::geojson_out::{self, Drawing};
use super::model::{
    AltitudeBandMsg, GeoObstaclePredictionMsg, GeoObstacleResultMsg, GeoPathPointMsg,
    GeoPlanResponse, GeoPositionMsg, GeoPredictResponse, GeoPredictedPointMsg,
};
use super::qgc_out::{self, FlownPoint};
use super::time;
use super::volumes_out::{self, PathVolume, VolumeSpec};
use crate::error::Error;
use crate::math::{Real, Vec2};
use crate::model::{PlanResponse, PredictResponse, StatusMsg};
use crate::validate::ValidationError;

/// Where a local field path points in the geographic request: the request's obstacle
/// (obstacles left out by altitude shift the local indices, GeoJSON features have their own
/// paths), the position itself for a local `.x` or `.y`, the field the outline was given in
/// (a tracked obstacle's footprint, an intent volume's outline) for its polygon.
pub(super) fn geo_field(
    local: &str,
    kept: &[usize],
    names: &[(String, Option<String>)],
    path_names: &[String],
) -> String {
    let field = local
        .strip_suffix(".x")
        .or_else(|| local.strip_suffix(".y"))
        .unwrap_or(local);
    if let Some((k, tail)) = field
        .strip_prefix("global_path[")
        .and_then(|r| r.split_once(']'))
        && let Some(name) = k.parse::<usize>().ok().and_then(|k| path_names.get(k))
    {
        return format!("{name}{tail}");
    }
    let Some(rest) = field.strip_prefix("obstacles[") else {
        return field.to_string();
    };
    let Some((j, tail)) = rest.split_once(']') else {
        return field.to_string();
    };
    let Some((name, outline)) = j
        .parse::<usize>()
        .ok()
        .and_then(|j| kept.get(j))
        .and_then(|&i| names.get(i))
    else {
        return field.to_string();
    };
    match outline {
        Some(outline) if tail.starts_with(".polygon") => outline.clone(),
        _ => format!("{name}{tail}"),
    }
}

/// The request obstacles the local problem kept, by local index.
pub(super) fn kept_indices(
    altitudes: &[(String, Option<AltitudeBandMsg>, Option<String>)],
    n: usize,
) -> Vec<usize> {
    if altitudes.is_empty() {
        return (0..n).collect();
    }
    altitudes
        .iter()
        .enumerate()
        .filter(|(_, (_, _, cleared))| cleared.is_none())
        .map(|(i, _)| i)
        .collect()
}

impl Context {
    /// The core's violations with their field paths in the geographic request's terms.
    pub(super) fn field_names(&self, mut v: ValidationError) -> ValidationError {
        let kept = kept_indices(&self.altitudes, self.names.len());
        for f in &mut v.violations {
            f.field = geo_field(&f.field, &kept, &self.names, &self.path_names);
        }
        v
    }

    /// The UAV's altitude band, when known.
    pub(super) fn uav_band(&self) -> Option<AltitudeBandMsg> {
        self.uav_band
    }

    /// The core's error with its field paths in the geographic request's terms.
    pub(super) fn fields(&self, e: Error) -> Error {
        match e {
            Error::Invalid(v) => Error::Invalid(self.field_names(v)),
            other => other,
        }
    }

    pub(super) fn position(&self, x: Real, y: Real) -> (Real, Real) {
        let ll = self.frame.to_geo(Vec2::new(x, y));
        (ll.lat, ll.lon)
    }

    pub(super) fn origin(&self) -> GeoPositionMsg {
        let o = self.frame.origin();
        GeoPositionMsg {
            latitude_deg: o.lat,
            longitude_deg: o.lon,
            altitude_m: None,
        }
    }

    pub(super) fn time(&self, t: Real) -> Option<String> {
        self.epoch.and_then(|e| time::format(e, t))
    }

    pub(super) fn geo_path(&self, path: &[crate::model::PathPointMsg]) -> Vec<GeoPathPointMsg> {
        path.iter()
            .map(|q| {
                let (lat, lon) = self.position(q.x, q.y);
                GeoPathPointMsg {
                    latitude_deg: lat,
                    longitude_deg: lon,
                    t: q.t,
                    time: self.time(q.t),
                    source: q.source,
                }
            })
            .collect()
    }

    /// The local answer in degrees, with the documents asked for.
    pub(super) fn plan_response(self, local: PlanResponse) -> Result<GeoPlanResponse, Error> {
        let path = self.geo_path(&local.path);
        let escape = local
            .escape
            .as_ref()
            .map_or_else(Vec::new, |e| self.geo_path(&e.path));
        let obstacles = self
            .altitudes
            .iter()
            .map(|(id, band, cleared)| {
                let priority = self
                    .priorities
                    .iter()
                    .find(|(p, _)| p == id)
                    .map(|(_, p)| *p);
                let (threat, reason) = match cleared {
                    Some(why) => (false, why.clone()),
                    None => match local.obstacles.iter().find(|o| &o.id == id) {
                        Some(o) if o.threat => (
                            true,
                            "within the safety distance of the path: planned against".into(),
                        ),
                        Some(_) if priority.is_some() => {
                            (false, "the path stays clear of it while it is there".into())
                        }
                        Some(_) => (false, "clear of the path horizontally".into()),
                        None => (false, "not in the local answer".into()),
                    },
                };
                GeoObstacleResultMsg {
                    id: id.clone(),
                    threat,
                    reason,
                    altitude_m: *band,
                    priority,
                }
            })
            .collect();
        let mut warnings = self.warnings.clone();
        if local.status == StatusMsg::Infeasible && !self.inclusions.is_empty() {
            warnings.push(format!(
                "detours had to stay inside the inclusion fence ({}) by the safety distance",
                self.inclusions.join(", ")
            ));
        }
        let qgc_plan = match &self.outputs.mission {
            Some(_) if local.path.is_empty() => {
                warnings.push("no `qgc_plan` in the answer: it has no path to fly".into());
                None
            }
            Some((doc, waypoints)) => {
                let flown: Vec<FlownPoint> = local
                    .path
                    .iter()
                    .zip(&path)
                    .map(|(q, g): (_, &GeoPathPointMsg)| FlownPoint {
                        local: Vec2::new(q.x, q.y),
                        latitude_deg: g.latitude_deg,
                        longitude_deg: g.longitude_deg,
                        global: q.source == crate::model::SourceMsg::Global,
                    })
                    .collect();
                let field = if self
                    .path_names
                    .first()
                    .is_some_and(|f| f.starts_with("qgc_plan"))
                {
                    "qgc_plan"
                } else {
                    "global_path"
                };
                match qgc_out::replanned(field, doc, waypoints, &flown) {
                    Ok(plan) => Some(plan),
                    Err((field, message)) => {
                        return Err(Error::Invalid(ValidationError::single(field, message)));
                    }
                }
            }
            None => None,
        };
        let geojson = self.outputs.geojson.then(|| {
            let to_geo = |p: Vec2| self.position(p.x, p.y);
            let time = |t: Real| self.time(t);
            geojson_out::answer(
                &Drawing {
                    to_geo: &to_geo,
                    time: &time,
                    obstacles: &self.outputs.obstacles,
                    global_path: &self.outputs.global_path,
                    safety_distance: self.outputs.safety_distance,
                    confidence: self.outputs.confidence,
                },
                &local,
            )
        });
        let f3548_volumes = match &self.outputs.f3548 {
            Some(_) if local.path.is_empty() => {
                warnings.push("no `f3548_volumes` in the answer: it has no path to fly".into());
                Vec::new()
            }
            Some(spec) => {
                let timed: Vec<(Vec2, Real)> = local
                    .path
                    .iter()
                    .map(|q| (Vec2::new(q.x, q.y), q.t))
                    .collect();
                volumes_out::volumes(&timed, spec)
                    .iter()
                    .map(|v| self.volume4d(v, spec))
                    .collect()
            }
            None => Vec::new(),
        };
        Ok(GeoPlanResponse {
            f3548_volumes,
            origin: self.origin(),
            epoch: self.time(0.0),
            path,
            obstacles,
            altitude_m: self.uav_band,
            local,
            warnings,
            qgc_plan,
            geojson,
            escape,
        })
    }

    /// A local volume as F3548 spells it.
    fn volume4d(&self, v: &PathVolume, spec: &VolumeSpec) -> Volume4DMsg {
        let band = spec.volume_band();
        let altitude = |value: Real| AltitudeMsg {
            value,
            reference: "W84".into(),
            units: "M".into(),
        };
        let time = |t: Real| {
            self.time(t).map(|value| TimeMsg {
                value,
                format: "RFC3339".into(),
            })
        };
        Volume4DMsg {
            volume: Volume3DMsg {
                outline_circle: None,
                outline_polygon: Some(PolygonMsg {
                    vertices: v
                        .outline
                        .iter()
                        .map(|q| {
                            let (lat, lng) = self.position(q.x, q.y);
                            LatLngPointMsg { lat, lng }
                        })
                        .collect(),
                }),
                altitude_lower: Some(altitude(band.min)),
                altitude_upper: Some(altitude(band.max)),
            },
            time_start: time(v.window.start),
            time_end: time(v.window.end),
        }
    }

    pub(super) fn predict_response(self, local: PredictResponse) -> GeoPredictResponse {
        let obstacles = local
            .obstacles
            .iter()
            .map(|o| GeoObstaclePredictionMsg {
                id: o.id.clone(),
                predicted: o
                    .predicted
                    .iter()
                    .map(|q| {
                        let (lat, lon) = self.position(q.x, q.y);
                        GeoPredictedPointMsg {
                            t: q.t,
                            time: self.time(q.t),
                            latitude_deg: lat,
                            longitude_deg: lon,
                            sigma_m: q.sigma,
                        }
                    })
                    .collect(),
            })
            .collect();
        GeoPredictResponse {
            origin: self.origin(),
            epoch: self.time(0.0),
            obstacles,
            local,
            warnings: self.warnings,
        }
    }
}
