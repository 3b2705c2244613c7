//! A geographic request converted to the local frame: the frame and epoch it fixes, its
//! path, and the local request the core plans, with every bad field named.

use jiff::Timestamp;

use super::context::{Context, Outputs};
use super::frame::{Frame, LatLon};
use super::intents_in;
use super::model::AltitudeBandMsg;
use super::model::{GeoObstacleMsg, GeoPlanRequest, GeoPositionMsg, GeoPredictRequest, OutputMsg};
use super::obstacles_in::{fence_walls, obstacle, obstacle_band, uav_band};
use super::projector::{GeoChecker, Projector};
use super::qgc_out::{self, MissionWaypoint};
use super::volumes_out::{self, VolumeSpec};
use super::{geojson_in, qgc_in, time};
use crate::math::{Metres, Real, Vec2};
use crate::model::{ObstacleMsg, PlanRequest, PointMsg, PredictRequest, PreviousPlanMsg, UavMsg};
use crate::validate::{Limits, ValidationError};

/// Checks the obstacles' counts against the limits (the local validator's, applied before
/// any projection).
pub(super) fn counts(v: &mut GeoChecker, obstacles: &[GeoObstacleMsg], limits: &Limits) {
    v.count("obstacles", obstacles.len(), limits.max_obstacles);
    for (i, o) in obstacles.iter().enumerate().take(limits.max_obstacles) {
        v.count(
            &format!("obstacles[{i}].polygon"),
            o.polygon.len(),
            limits.max_vertices,
        );
        if let Some(fp) = &o.footprint {
            v.count(
                &format!("obstacles[{i}].footprint.polygon"),
                fp.polygon.len(),
                limits.max_vertices,
            );
        }
        v.count(
            &format!("obstacles[{i}].track"),
            o.track.len(),
            limits.max_track,
        );
    }
}

/// The request's epoch: `epoch` if given, else the latest `time` among the fixes.
pub(super) fn epoch_of(
    v: &mut GeoChecker,
    epoch: Option<&str>,
    obstacles: &[GeoObstacleMsg],
    warnings: &mut Vec<String>,
) -> Option<Timestamp> {
    if let Some(s) = epoch {
        return match time::parse(s) {
            Ok(t) => Some(t),
            Err(e) => {
                v.fail("epoch", e);
                None
            }
        };
    }
    let latest = obstacles
        .iter()
        .flat_map(|o| &o.track)
        .filter_map(|f| f.time.as_deref())
        .filter_map(|s| time::parse(s).ok())
        .max()?;
    warnings.push(format!(
        "no `epoch` given: t = 0 is the latest fix, {}",
        time::format(latest, 0.0).unwrap_or_default()
    ));
    Some(latest)
}

/// The default origin: the first valid position the request names.
pub(super) fn first_position(
    global_path: &[GeoPositionMsg],
    obstacles: &[GeoObstacleMsg],
) -> Option<(Real, Real)> {
    global_path
        .iter()
        .map(|p| (p.latitude_deg, p.longitude_deg))
        .chain(obstacles.iter().flat_map(|o| {
            o.track
                .iter()
                .rev()
                .map(|f| (f.latitude_deg, f.longitude_deg))
                .chain(o.polygon.iter().map(|p| (p.latitude_deg, p.longitude_deg)))
        }))
        .find(|(lat, lon)| LatLon::new(*lat, *lon).is_ok_and(|p| p.lat.abs() < 90.0))
}

pub(super) fn frame_of(
    v: &mut GeoChecker,
    origin: Option<&GeoPositionMsg>,
    fallback: Option<(Real, Real)>,
) -> Option<Frame> {
    let (field, at) = match origin {
        Some(o) => ("origin", v.position("origin", o)?),
        None => {
            let (lat, lon) = fallback?;
            ("global_path[0]", LatLon::new(lat, lon).ok()?)
        }
    };
    match Frame::new(at) {
        Ok(f) => Some(f),
        Err(e) => {
            v.fail(field, e.to_string());
            None
        }
    }
}

/// The local plan request and the context to convert its answer.
pub(super) fn plan_to_local(
    req: &GeoPlanRequest,
    limits: &Limits,
) -> Result<(PlanRequest, Context), ValidationError> {
    let mut v = GeoChecker::default();
    let mut warnings = Vec::new();
    // Nothing is projected past the limits: a huge request is refused before it costs.
    v.count("global_path", req.global_path.len(), limits.max_path);
    counts(&mut v, &req.obstacles, limits);
    let mut all: Vec<(String, GeoObstacleMsg)> = req
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("obstacles[{i}]"), o.clone()))
        .collect();
    // The path: `global_path`, or a `.plan`'s mission items.
    let mission = req.qgc_plan.as_ref().and_then(|doc| {
        if !req.global_path.is_empty() {
            v.fail(
                "global_path",
                "give either `global_path` or `qgc_plan`, not both",
            );
        }
        qgc_in::read("qgc_plan", doc)
            .map_err(|bad| {
                for (field, message) in bad {
                    v.fail(field, message);
                }
            })
            .ok()
    });
    let path: Vec<(String, GeoPositionMsg)> = match &mission {
        Some(m) => m
            .waypoints
            .iter()
            .map(|(i, p)| (format!("qgc_plan.mission.items[{i}]"), *p))
            .collect(),
        None => req
            .global_path
            .iter()
            .enumerate()
            .map(|(i, p)| (format!("global_path[{i}]"), *p))
            .collect(),
    };
    v.count("qgc_plan.mission.items", path.len(), limits.max_path);
    if let Some(m) = &mission {
        all.extend(m.exclusions.iter().cloned());
    }
    if let Some(fc) = &req.obstacles_geojson {
        v.count(
            "obstacles_geojson.features",
            fc.features.len(),
            limits.max_obstacles,
        );
        if v.0.is_empty() {
            let converted = geojson_in::obstacles("obstacles_geojson", fc);
            for (field, message) in converted.violations {
                v.fail(field, message);
            }
            warnings.extend(converted.warnings);
            all.extend(converted.obstacles);
        }
    }
    let intent_volumes: usize = req
        .operational_intents
        .iter()
        .map(|i| {
            i.details
                .volumes
                .len()
                .max(i.details.off_nominal_volumes.len())
        })
        .sum();
    if all.len() + intent_volumes > limits.max_obstacles && intent_volumes > 0 {
        v.fail(
            "operational_intents",
            format!(
                "with the other obstacles, at most {} obstacles and intent volumes, got {}",
                limits.max_obstacles,
                all.len() + intent_volumes
            ),
        );
    }
    if all.len() > limits.max_obstacles {
        v.fail(
            "obstacles_geojson.features",
            format!(
                "with `obstacles`, at most {} obstacles, got {}",
                limits.max_obstacles,
                all.len()
            ),
        );
    }
    let vertices = all.iter().map(|(_, o)| o.polygon.len()).max().unwrap_or(0);
    if vertices > limits.max_vertices {
        v.fail(
            "obstacles_geojson.features",
            format!("a polygon has more than {} vertices", limits.max_vertices),
        );
    }
    if !v.0.is_empty() {
        return Err(v.into_error());
    }
    let epoch = epoch_of(&mut v, req.epoch.as_deref(), &req.obstacles, &mut warnings);
    let positions: Vec<GeoPositionMsg> = path.iter().map(|(_, p)| *p).collect();
    // A `.plan`'s frame is about its planned home, as the ground station draws it.
    let home = mission.as_ref().and_then(|m| m.home);
    let Some(frame) = frame_of(
        &mut v,
        req.origin.as_ref(),
        first_position(&home.into_iter().chain(positions).collect::<Vec<_>>(), &[]),
    ) else {
        if path.is_empty() {
            v.fail(
                "global_path",
                "must have at least 2 waypoints (or give `qgc_plan`)",
            );
        }
        // Name the bad waypoints too.
        for (field, p) in &path {
            v.position(field, p);
        }
        return Err(v.into_error());
    };
    let mut p = Projector {
        frame: &frame,
        farthest: (0.0, String::new()),
    };
    let global_path: Vec<PointMsg> = path
        .iter()
        .filter_map(|(field, q)| {
            let ll = v.position(field, q)?;
            let l = p.local(&mut v, field, ll);
            Some(PointMsg { x: l.x, y: l.y })
        })
        .collect();
    if let Some(m) = &mission {
        let width = (2.0 * req.uav.safety_distance).max(10.0);
        for (k, (field, ring)) in m.inclusions.iter().enumerate() {
            all.extend(fence_walls(&mut v, &frame, field, k, ring, width));
        }
    }
    let uav_band = uav_band(&mut v, &path, req);
    let vertical_safety = req.uav.vertical_safety_m.unwrap_or(req.uav.safety_distance);
    if !(vertical_safety.is_finite() && vertical_safety >= 0.0) {
        v.fail(
            "uav.vertical_safety_m",
            format!("must be a finite number ≥ 0, got {vertical_safety}"),
        );
    }
    // The plan ends by then, with room for detours: a mover's climb is held that long.
    let global_length: Metres = global_path
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum();
    let until = req.uav.start_time.unwrap_or(0.0) + 2.0 * global_length / req.uav.speed.max(1e-3);
    let mut obstacles = Vec::new();
    let mut altitudes = Vec::new();
    let mut unused_bands = false;
    let want_geojson = req.outputs.contains(&OutputMsg::Geojson);
    let mut drawn = Vec::new();
    for (i, (field, o)) in all.iter().enumerate() {
        let mut local = obstacle(&mut v, &mut p, epoch, field, o);
        // Ids are given here: dropping an obstacle must not renumber the defaults.
        let id = local
            .id
            .get_or_insert_with(|| format!("obstacle-{i}"))
            .clone();
        let band = obstacle_band(&mut v, field, o, &local, until);
        let cleared = match (band, uav_band) {
            (Some(b), Some(u)) if b.gap(u) > vertical_safety => Some(format!(
                "altitude {:.0}-{:.0} m stays {:.0} m clear of the UAV's {:.0}-{:.0} m \
                 (vertical safety {vertical_safety} m)",
                b.min,
                b.max,
                b.gap(u),
                u.min,
                u.max
            )),
            (Some(_), None) => {
                unused_bands = true;
                None
            }
            _ => None,
        };
        if want_geojson {
            drawn.push((local.clone(), cleared.is_none()));
        }
        if cleared.is_none() {
            obstacles.push(local);
        }
        altitudes.push((id, band, cleared));
    }
    let mut names: Vec<(String, Option<String>)> = all
        .iter()
        .map(|(f, o)| {
            (
                f.clone(),
                o.footprint.is_some().then(|| format!("{f}.footprint")),
            )
        })
        .collect();
    // Other operators' intents: each volume an outline there only in its window, kept clear
    // by the lateral error on top of the safety distance (DESIGN §9.7).
    let errors = volumes_out::uav_errors(&mut v, &req.uav);
    let own_priority = req.priority.unwrap_or(0);
    let spec_band = uav_band.unwrap_or(AltitudeBandMsg { min: 0.0, max: 0.0 });
    let mut spec = VolumeSpec {
        lateral: errors.0,
        vertical: errors.1,
        time: errors.2,
        band: spec_band,
        avoided: Vec::new(),
    };
    let intent_volumes = intents_in::volumes(
        &mut v,
        &mut p,
        epoch,
        req.epoch.is_some(),
        &req.operational_intents,
        limits.max_vertices,
    );
    let mut priorities = Vec::new();
    for iv in intent_volumes {
        let (local, cleared) = intents_in::as_obstacle(
            &iv,
            &spec,
            own_priority,
            uav_band,
            vertical_safety,
            req.uav.safety_distance,
        );
        unused_bands |= uav_band.is_none() && cleared.is_none();
        if want_geojson {
            drawn.push((local.clone(), cleared.is_none()));
        }
        if cleared.is_none() {
            obstacles.push(local);
            spec.avoided.push(iv.clone());
        }
        priorities.push((iv.id.clone(), iv.priority));
        altitudes.push((iv.id, Some(iv.band), cleared));
        let outline = format!("{}.volume.{}", iv.field, iv.outline_field);
        names.push((iv.field, Some(outline)));
    }
    let want_volumes = req.outputs.contains(&OutputMsg::F3548Volumes);
    if want_volumes && uav_band.is_none() {
        v.fail(
            "outputs",
            "f3548_volumes need the UAV's altitude: give the waypoints' `altitude_m` or \
             `uav.altitude_m`",
        );
    }
    // Without an epoch the intents have already said so.
    if want_volumes && epoch.is_none() && req.epoch.is_none() && req.operational_intents.is_empty()
    {
        v.fail(
            "epoch",
            "f3548_volumes are timed in UTC: give the request's `epoch` (the instant of t = 0)",
        );
    }
    if unused_bands {
        warnings.push(
            "obstacles have altitudes but the UAV has none (waypoint `altitude_m` or \
             `uav.altitude_m`): every obstacle is planned against"
                .into(),
        );
    }
    // Wind is one vector for the whole problem: taken at the origin, where the frame's axes
    // are exactly true east and north.
    let wind = req.wind.map(|w| PointMsg {
        x: w.east_m_s,
        y: w.north_m_s,
    });
    warnings.extend(p.warnings());
    let mission_out = req.outputs.contains(&OutputMsg::QgcPlan).then(|| {
        let doc = req.qgc_plan.clone().unwrap_or_else(|| {
            let positions: Vec<_> = path
                .iter()
                .map(|(_, q)| {
                    let alt = q.altitude_m.or(req.uav.altitude_m);
                    (q.latitude_deg, q.longitude_deg, alt)
                })
                .collect();
            qgc_out::from_positions(&positions, req.uav.speed)
        });
        let items: Vec<usize> = match &mission {
            Some(m) => m.waypoints.iter().map(|(i, _)| *i).collect(),
            None => (0..path.len()).collect(),
        };
        let waypoints = items
            .into_iter()
            .zip(&global_path)
            .map(|(item, q)| MissionWaypoint {
                item,
                local: Vec2::new(q.x, q.y),
            })
            .collect();
        (doc, waypoints)
    });
    let outputs = Outputs {
        mission: mission_out,
        obstacles: drawn,
        global_path: global_path.iter().map(|q| Vec2::new(q.x, q.y)).collect(),
        geojson: want_geojson,
        safety_distance: req.uav.safety_distance,
        confidence: req
            .tracking
            .and_then(|t| t.confidence)
            .unwrap_or(crate::prediction::DEFAULT_CONFIDENCE),
        f3548: want_volumes.then_some(spec),
    };
    let previous_plan = req.previous_plan.as_ref().map(|prev| PreviousPlanMsg {
        path: prev
            .path
            .iter()
            .enumerate()
            .filter_map(|(i, q)| {
                let field = format!("previous_plan.path[{i}]");
                let ll = v.lat_lon(&field, q.latitude_deg, q.longitude_deg)?;
                let l = p.local(&mut v, &field, ll);
                Some(crate::model::PathPointMsg {
                    x: l.x,
                    y: l.y,
                    t: q.t,
                    source: q.source,
                })
            })
            .collect(),
    });
    let local = PlanRequest {
        global_path,
        obstacles,
        wind,
        uav: UavMsg {
            speed: req.uav.speed,
            safety_distance: req.uav.safety_distance,
            start_time: req.uav.start_time,
            max_turn_deg: req.uav.max_turn_deg,
            min_waypoint_spacing_m: req.uav.min_waypoint_spacing_m,
        },
        tracking: req.tracking,
        planner: req.planner,
        previous_plan,
    };
    v.finish((
        local,
        Context {
            frame,
            epoch,
            warnings,
            altitudes,
            uav_band,
            names,
            priorities,
            path_names: path.into_iter().map(|(f, _)| f).collect(),
            inclusions: mission
                .iter()
                .flat_map(|m| m.inclusions.iter().map(|(f, _)| f.clone()))
                .collect(),
            outputs,
        },
    ))
}

pub(super) fn predict_to_local(
    req: &GeoPredictRequest,
    limits: &Limits,
) -> Result<(PredictRequest, Context), ValidationError> {
    let mut v = GeoChecker::default();
    counts(&mut v, &req.obstacles, limits);
    if !v.0.is_empty() {
        return Err(v.into_error());
    }
    let mut warnings = Vec::new();
    let epoch = epoch_of(&mut v, req.epoch.as_deref(), &req.obstacles, &mut warnings);
    let Some(frame) = frame_of(
        &mut v,
        req.origin.as_ref(),
        first_position(&[], &req.obstacles),
    ) else {
        v.fail("origin", "needs an `origin` or an obstacle with a position");
        return Err(v.into_error());
    };
    let mut p = Projector {
        frame: &frame,
        farthest: (0.0, String::new()),
    };
    let obstacles: Vec<ObstacleMsg> = req
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| obstacle(&mut v, &mut p, epoch, &format!("obstacles[{i}]"), o))
        .collect();
    warnings.extend(p.warnings());
    let local = PredictRequest {
        obstacles,
        tracking: req.tracking,
        times: req.times.clone(),
    };
    v.finish((
        local,
        Context {
            frame,
            epoch,
            warnings,
            altitudes: Vec::new(),
            uav_band: None,
            names: req
                .obstacles
                .iter()
                .enumerate()
                .map(|(i, o)| {
                    let f = format!("obstacles[{i}]");
                    let outline = o.footprint.is_some().then(|| format!("{f}.footprint"));
                    (f, outline)
                })
                .collect(),
            priorities: Vec::new(),
            path_names: Vec::new(),
            inclusions: Vec::new(),
            outputs: Outputs::default(),
        },
    ))
}
