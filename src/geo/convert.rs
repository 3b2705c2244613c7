//! Geographic requests to local ones and local answers back (DESIGN §9): one frame and one
//! epoch per request, the core run unchanged in between.

use jiff::Timestamp;

use super::frame::{Frame, LatLon, MAX_RANGE_M, WARN_RANGE_M};
use super::model::{
    GeoFix, GeoObstacleMsg, GeoObstaclePrediction, GeoPathPoint, GeoPlanRequest, GeoPlanResponse,
    GeoPosition, GeoPredictRequest, GeoPredictResponse, GeoPredictedPoint,
};
use super::time;
use crate::engine::{self, Control};
use crate::error::Error;
use crate::math::{Metres, Real, Vec2};
use crate::model::{
    ObservationMsg, ObstacleMsg, PlanRequest, PlanResponse, Point, PredictRequest, PredictResponse,
};
use crate::validate::{FieldViolation, Limits, MAX_VIOLATIONS, ValidationError};

/// σ per axis of a 2-D Gaussian whose 95 % circle has radius 1: r95 = σ·√(−2 ln 0.05).
const R95_PER_SIGMA: Real = 2.447_746_830_680_816;
/// Sides of the polygon standing in for a circular footprint (it contains the circle).
const CIRCLE_SIDES: usize = 16;

/// Plans a geographic request: converts it, runs [`engine::plan`], converts the answer.
pub fn plan(
    req: &GeoPlanRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoPlanResponse, Error> {
    let (local, context) = plan_to_local(req, limits)?;
    let answer = engine::plan(&local, limits, control)?;
    Ok(context.plan_response(answer))
}

/// Predicts for a geographic request: converts it, runs [`engine::predict`], converts the
/// answer.
pub fn predict(
    req: &GeoPredictRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoPredictResponse, Error> {
    let (local, context) = predict_to_local(req, limits)?;
    let answer = engine::predict(&local, limits, control)?;
    Ok(context.predict_response(answer))
}

/// The local request a geographic one becomes (what [`plan`] hands the core).
pub fn local_plan_request(
    req: &GeoPlanRequest,
    limits: &Limits,
) -> Result<PlanRequest, ValidationError> {
    plan_to_local(req, limits).map(|(local, _)| local)
}

/// What a request's conversion fixed: the frame, the epoch and what it noticed.
#[derive(Debug, Clone)]
pub struct Context {
    frame: Frame,
    epoch: Option<Timestamp>,
    warnings: Vec<String>,
}

/// Collects violations with the field paths of the geographic request.
#[derive(Default)]
struct Violations(Vec<FieldViolation>);

impl Violations {
    fn fail(&mut self, field: impl Into<String>, message: impl Into<String>) {
        if self.0.len() < MAX_VIOLATIONS {
            self.0.push(FieldViolation {
                field: field.into(),
                message: message.into(),
            });
        }
    }

    fn position(&mut self, field: &str, p: &GeoPosition) -> Option<LatLon> {
        self.lat_lon(field, p.latitude_deg, p.longitude_deg)
    }

    fn lat_lon(&mut self, field: &str, lat: Real, lon: Real) -> Option<LatLon> {
        match LatLon::new(lat, lon) {
            Ok(p) => Some(p),
            Err(e) => {
                let which = if matches!(e, super::frame::FrameError::Latitude(_)) {
                    "latitude_deg"
                } else {
                    "longitude_deg"
                };
                self.fail(format!("{field}.{which}"), e.to_string());
                None
            }
        }
    }

    fn count(&mut self, field: &str, n: usize, limit: usize) {
        if n > limit {
            self.fail(
                field,
                format!("must have at most {limit} elements, got {n}"),
            );
        }
    }

    fn into_error(self) -> ValidationError {
        ValidationError { violations: self.0 }
    }

    fn finish<T>(self, value: T) -> Result<T, ValidationError> {
        if self.0.is_empty() {
            Ok(value)
        } else {
            Err(ValidationError { violations: self.0 })
        }
    }
}

/// Turns positions into local points, refusing those too far from the origin.
struct Projector<'a> {
    frame: &'a Frame,
    farthest: (Metres, String),
}

impl Projector<'_> {
    fn local(&mut self, v: &mut Violations, field: &str, p: LatLon) -> Vec2 {
        let range = self.frame.range(p);
        if range > MAX_RANGE_M {
            v.fail(
                field,
                format!(
                    "is {:.1} km from the frame's origin; the limit is {:.0} km (plan in \
                     parts, or set `origin` nearer)",
                    range / 1000.0,
                    MAX_RANGE_M / 1000.0
                ),
            );
        } else if range > self.farthest.0 {
            self.farthest = (range, field.to_string());
        }
        self.frame.to_local(p)
    }

    fn warnings(&self) -> Vec<String> {
        let (range, field) = &self.farthest;
        if *range > WARN_RANGE_M {
            vec![format!(
                "{field} is {:.1} km from the frame's origin: past {:.0} km the local \
                 frame's scale error exceeds 1e-5 (1 cm per km)",
                range / 1000.0,
                WARN_RANGE_M / 1000.0
            )]
        } else {
            Vec::new()
        }
    }
}

/// Checks the obstacles' counts against the limits (the local validator's, applied before
/// any projection).
fn counts(v: &mut Violations, obstacles: &[GeoObstacleMsg], limits: &Limits) {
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
fn epoch_of(
    v: &mut Violations,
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
fn first_position(
    global_path: &[GeoPosition],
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

fn frame_of(
    v: &mut Violations,
    origin: Option<&GeoPosition>,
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

/// One obstacle in the local frame.
fn obstacle(
    v: &mut Violations,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    field: &str,
    o: &GeoObstacleMsg,
) -> ObstacleMsg {
    let track: Vec<ObservationMsg> = o
        .track
        .iter()
        .enumerate()
        .filter_map(|(i, f)| fix(v, p, epoch, &format!("{field}.track[{i}]"), f))
        .collect();
    let outline = |v: &mut Violations, p: &mut Projector<'_>| -> Vec<Vec2> {
        o.polygon
            .iter()
            .enumerate()
            .filter_map(|(i, q)| {
                let f = format!("{field}.polygon[{i}]");
                v.position(&f, q).map(|ll| p.local(v, &f, ll))
            })
            .collect()
    };
    let polygon: Vec<Vec2> = match (&o.footprint, o.polygon.is_empty(), o.track.is_empty()) {
        (Some(_), _, true) => {
            v.fail(
                format!("{field}.footprint"),
                "a footprint is drawn around a tracked point: give `track`, or `polygon` in degrees",
            );
            Vec::new()
        }
        (Some(_), false, false) => {
            v.fail(
                format!("{field}.footprint"),
                "give either `footprint` (metres around the tracked point) or `polygon` (degrees), not both",
            );
            Vec::new()
        }
        (Some(fp), true, false) => footprint(v, &format!("{field}.footprint"), fp),
        (None, _, true) => outline(v, p),
        (None, false, false) => {
            // Drawn at the latest fix: relative to it.
            let at = track.last().map_or(Vec2::zeros(), |f| Vec2::new(f.x, f.y));
            outline(v, p).into_iter().map(|q| q - at).collect()
        }
        (None, true, false) => {
            v.fail(
                field,
                "a tracked obstacle needs `footprint` (metres around the tracked point) or `polygon` (degrees at the latest fix)",
            );
            Vec::new()
        }
    };
    ObstacleMsg {
        id: o.id.clone(),
        polygon: polygon.iter().map(|q| Point { x: q.x, y: q.y }).collect(),
        track,
        motion: o.motion,
    }
}

fn fix(
    v: &mut Violations,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    field: &str,
    f: &GeoFix,
) -> Option<ObservationMsg> {
    let t = match (&f.time, f.t, epoch) {
        (Some(_), Some(_), _) => {
            v.fail(field, "give either `time` or `t`, not both");
            None
        }
        (None, Some(t), _) => Some(t),
        (Some(s), None, Some(epoch)) => match time::parse(s) {
            Ok(at) => Some(time::seconds_after(epoch, at)),
            Err(e) => {
                v.fail(format!("{field}.time"), e);
                None
            }
        },
        // Only when `epoch` itself was refused: that is already reported.
        (Some(_), None, None) => None,
        (None, None, _) => {
            v.fail(
                field,
                "needs `time` (RFC 3339) or `t` (seconds after the epoch)",
            );
            None
        }
    };
    let sigma = f.accuracy_h_m.and_then(|r95| {
        if r95.is_finite() && r95 > 0.0 {
            Some(r95 / R95_PER_SIGMA)
        } else {
            v.fail(
                format!("{field}.accuracy_h_m"),
                format!("must be a finite number > 0, got {r95}"),
            );
            None
        }
    });
    let at = v.lat_lon(field, f.latitude_deg, f.longitude_deg)?;
    let q = p.local(v, field, at);
    Some(ObservationMsg {
        t: t?,
        x: q.x,
        y: q.y,
        sigma,
    })
}

fn footprint(v: &mut Violations, field: &str, fp: &super::model::FootprintMsg) -> Vec<Vec2> {
    match (fp.radius_m, fp.polygon.is_empty()) {
        (Some(r), true) => {
            if !(r.is_finite() && r > 0.0 && r <= 1e5) {
                v.fail(
                    format!("{field}.radius_m"),
                    format!("must be > 0 and ≤ 100000, got {r}"),
                );
                return Vec::new();
            }
            // The circumscribed polygon: every point of the circle is inside it.
            let step = std::f64::consts::TAU / CIRCLE_SIDES as Real;
            let outer = r / (0.5 * step).cos();
            (0..CIRCLE_SIDES)
                .map(|k| {
                    let a = step * k as Real;
                    Vec2::new(outer * a.cos(), outer * a.sin())
                })
                .collect()
        }
        (None, false) => fp.polygon.iter().map(|q| Vec2::new(q.x, q.y)).collect(),
        _ => {
            v.fail(field, "give exactly one of `radius_m` and `polygon`");
            Vec::new()
        }
    }
}

/// The local plan request and the context to convert its answer.
fn plan_to_local(
    req: &GeoPlanRequest,
    limits: &Limits,
) -> Result<(PlanRequest, Context), ValidationError> {
    let mut v = Violations::default();
    // Nothing is projected past the limits: a huge request is refused before it costs.
    v.count("global_path", req.global_path.len(), limits.max_path);
    counts(&mut v, &req.obstacles, limits);
    if !v.0.is_empty() {
        return Err(v.into_error());
    }
    let mut warnings = Vec::new();
    let epoch = epoch_of(&mut v, req.epoch.as_deref(), &req.obstacles, &mut warnings);
    let Some(frame) = frame_of(
        &mut v,
        req.origin.as_ref(),
        first_position(&req.global_path, &[]),
    ) else {
        if req.global_path.is_empty() {
            v.fail("global_path", "must have at least 2 waypoints");
        }
        // Name the bad waypoints too.
        for (i, p) in req.global_path.iter().enumerate() {
            v.position(&format!("global_path[{i}]"), p);
        }
        return Err(v.into_error());
    };
    let mut p = Projector {
        frame: &frame,
        farthest: (0.0, String::new()),
    };
    let global_path: Vec<Point> = req
        .global_path
        .iter()
        .enumerate()
        .filter_map(|(i, q)| {
            let field = format!("global_path[{i}]");
            let ll = v.position(&field, q)?;
            let l = p.local(&mut v, &field, ll);
            Some(Point { x: l.x, y: l.y })
        })
        .collect();
    let obstacles: Vec<ObstacleMsg> = req
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| obstacle(&mut v, &mut p, epoch, &format!("obstacles[{i}]"), o))
        .collect();
    // Wind is one vector for the whole problem: taken at the origin, where the frame's axes
    // are exactly true east and north.
    let wind = req.wind.map(|w| Point {
        x: w.east_m_s,
        y: w.north_m_s,
    });
    warnings.extend(p.warnings());
    let local = PlanRequest {
        global_path,
        obstacles,
        wind,
        uav: req.uav,
        tracking: req.tracking,
        planner: req.planner,
    };
    v.finish((
        local,
        Context {
            frame,
            epoch,
            warnings,
        },
    ))
}

fn predict_to_local(
    req: &GeoPredictRequest,
    limits: &Limits,
) -> Result<(PredictRequest, Context), ValidationError> {
    let mut v = Violations::default();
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
        },
    ))
}

impl Context {
    fn position(&self, x: Real, y: Real) -> (Real, Real) {
        let ll = self.frame.to_geo(Vec2::new(x, y));
        (ll.lat, ll.lon)
    }

    fn origin(&self) -> GeoPosition {
        let o = self.frame.origin();
        GeoPosition {
            latitude_deg: o.lat,
            longitude_deg: o.lon,
            altitude_m: None,
        }
    }

    fn time(&self, t: Real) -> Option<String> {
        self.epoch.and_then(|e| time::format(e, t))
    }

    fn plan_response(self, local: PlanResponse) -> GeoPlanResponse {
        let path = local
            .path
            .iter()
            .map(|q| {
                let (lat, lon) = self.position(q.x, q.y);
                GeoPathPoint {
                    latitude_deg: lat,
                    longitude_deg: lon,
                    t: q.t,
                    time: self.time(q.t),
                    source: q.source,
                }
            })
            .collect();
        GeoPlanResponse {
            origin: self.origin(),
            epoch: self.time(0.0),
            path,
            local,
            warnings: self.warnings,
        }
    }

    fn predict_response(self, local: PredictResponse) -> GeoPredictResponse {
        let obstacles = local
            .obstacles
            .iter()
            .map(|o| GeoObstaclePrediction {
                id: o.id.clone(),
                predicted: o
                    .predicted
                    .iter()
                    .map(|q| {
                        let (lat, lon) = self.position(q.x, q.y);
                        GeoPredictedPoint {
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
