//! Geographic requests to local ones and local answers back (DESIGN §9): one frame and one
//! epoch per request, the core run unchanged in between.

use jiff::Timestamp;

use super::accuracy;
use super::altitude::{MAX_ALTITUDE_M, track_band};
use super::frame::{Frame, LatLon, MAX_RANGE_M, WARN_RANGE_M};
use super::geojson_in;
use super::geojson_out::{self, Drawing};
use super::model::{
    AltitudeBandMsg, GeoFixMsg, GeoObstacleMsg, GeoObstaclePredictionMsg, GeoObstacleResultMsg,
    GeoPathPointMsg, GeoPlanRequest, GeoPlanResponse, GeoPositionMsg, GeoPredictRequest,
    GeoPredictResponse, GeoPredictedPointMsg, OutputMsg,
};
use super::qgc_in;
use super::qgc_out::{self, FlownPoint, MissionWaypoint};
use super::time;
use crate::engine::{self, Control};
use crate::error::Error;
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::model::{
    IntentPointMsg, ObservationMsg, ObstacleMsg, PlanRequest, PlanResponse, PointMsg,
    PredictRequest, PredictResponse, PreviousPlanMsg, StatusMsg, UavMsg,
};
use crate::validate::{Limits, ValidationError, Violations};

/// σ per axis of a 2-D Gaussian whose 95 % circle has radius 1: r95 = σ·√(−2 ln 0.05).
const R95_PER_SIGMA: Real = 2.447_746_830_680_816;
/// Sides of the polygon standing in for a circular footprint (it contains the circle).
const CIRCLE_SIDES: usize = 16;
/// The longest a fix's position may be older than its time (`tslc_s`), seconds.
const MAX_TSLC_S: Real = 3600.0;
/// The fastest ground speed a fix may report, m/s (well past any aircraft near a UAV).
const MAX_GROUND_SPEED_M_S: Real = 400.0;
/// How far back a lone report's pseudo-fix lies, seconds.
const PSEUDO_FIX_S: Seconds = 5.0;
/// The 1-σ error per axis of a reported velocity, m/s (ADS-B NACv 2: 95 % within 3 m/s).
const VELOCITY_SIGMA_M_S: Real = 1.2;

/// Plans a geographic request: converts it, runs [`engine::plan`], converts the answer.
pub fn plan(
    req: &GeoPlanRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoPlanResponse, Error> {
    let (local, context) = plan_to_local(req, limits)?;
    let answer = engine::plan(&local, limits, control).map_err(|e| context.fields(e))?;
    context.plan_response(answer)
}

/// Predicts for a geographic request: converts it, runs [`engine::predict`], converts the
/// answer.
pub fn predict(
    req: &GeoPredictRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoPredictResponse, Error> {
    let (local, context) = predict_to_local(req, limits)?;
    let answer = engine::predict(&local, limits, control).map_err(|e| context.fields(e))?;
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
    /// Per request obstacle, in order: its id, its band, and why it was left out of the
    /// local problem (`None`: planned against).
    altitudes: Vec<(String, Option<AltitudeBandMsg>, Option<String>)>,
    uav_band: Option<AltitudeBandMsg>,
    /// Per request obstacle: its field path and whether its outline is a footprint.
    names: Vec<(String, bool)>,
    /// Per local waypoint: its field path (`global_path[i]` or a `.plan` item).
    path_names: Vec<String>,
    /// The inclusion fences the detours were kept inside.
    inclusions: Vec<String>,
    /// What the answer's documents are drawn from.
    outputs: Outputs,
}

/// The documents asked for and what they are made from.
#[derive(Debug, Clone, Default)]
struct Outputs {
    /// The `.plan` to splice the detours into (the request's, or one made from its
    /// `global_path`) and its waypoints in the local frame.
    mission: Option<(serde_json::Value, Vec<MissionWaypoint>)>,
    /// Every obstacle in the local frame, with whether it was planned against.
    obstacles: Vec<(ObstacleMsg, bool)>,
    /// The global path in the local frame.
    global_path: Vec<Vec2>,
    geojson: bool,
    safety_distance: Metres,
    confidence: Real,
}

/// Collects violations with the field paths of the geographic request.
#[derive(Default)]
struct GeoChecker(Violations);

impl GeoChecker {
    fn fail(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.fail(field, message);
    }

    fn position(&mut self, field: &str, p: &GeoPositionMsg) -> Option<LatLon> {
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
        self.0.into_error()
    }

    fn finish<T>(self, value: T) -> Result<T, ValidationError> {
        self.0.finish(value)
    }
}

/// Turns positions into local points, refusing those too far from the origin.
struct Projector<'a> {
    frame: &'a Frame,
    farthest: (Metres, String),
}

impl Projector<'_> {
    fn local(&mut self, v: &mut GeoChecker, field: &str, p: LatLon) -> Vec2 {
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
fn counts(v: &mut GeoChecker, obstacles: &[GeoObstacleMsg], limits: &Limits) {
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
fn first_position(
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

fn frame_of(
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

/// One obstacle in the local frame.
fn obstacle(
    v: &mut GeoChecker,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    field: &str,
    o: &GeoObstacleMsg,
) -> ObstacleMsg {
    let mut track: Vec<ObservationMsg> = o
        .track
        .iter()
        .enumerate()
        .filter_map(|(i, f)| fix(v, p, epoch, &format!("{field}.track[{i}]"), f))
        .collect();
    let velocities: Vec<Option<Vec2>> = o
        .track
        .iter()
        .enumerate()
        .map(|(i, f)| fix_velocity(v, p.frame, &format!("{field}.track[{i}]"), f))
        .collect();
    // A lone report with its velocity (a single ADS-B message) is a constant-velocity
    // track: a pseudo-fix back along the velocity carries it (DESIGN §9.3).
    if let ([only], [Some(velocity)]) = (track.as_slice(), velocities.as_slice()) {
        let sigma = only
            .sigma
            .unwrap_or(0.0)
            .hypot(VELOCITY_SIGMA_M_S * PSEUDO_FIX_S);
        let back = Vec2::new(only.x, only.y) - velocity * PSEUDO_FIX_S;
        track.insert(
            0,
            ObservationMsg {
                t: only.t - PSEUDO_FIX_S,
                x: back.x,
                y: back.y,
                sigma: Some(sigma),
            },
        );
    }
    let outline = |v: &mut GeoChecker, p: &mut Projector<'_>| -> Vec<Vec2> {
        o.polygon
            .iter()
            .enumerate()
            .filter_map(|(i, q)| {
                let f = format!("{field}.polygon[{i}]");
                v.position(&f, q).map(|ll| p.local(v, &f, ll))
            })
            .collect()
    };
    let intent = intent(v, p, epoch, field, o);
    let untracked = o.track.is_empty() && o.intent.is_empty();
    let polygon: Vec<Vec2> = match (&o.footprint, o.polygon.is_empty(), untracked) {
        (Some(_), _, true) => {
            v.fail(
                format!("{field}.footprint"),
                "a footprint is drawn around a tracked point: give `track` or `intent`, or `polygon` in degrees",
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
            // Drawn at the latest fix (or, without a track, at the intent's first point):
            // relative to it.
            let at = match (track.last(), intent.first()) {
                (Some(f), _) => Vec2::new(f.x, f.y),
                (None, Some(q)) => Vec2::new(q.x, q.y),
                (None, None) => Vec2::zeros(),
            };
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
        polygon: polygon
            .iter()
            .map(|q| PointMsg { x: q.x, y: q.y })
            .collect(),
        track,
        motion: o.motion,
        intent,
        intent_sigma_m: o.intent_sigma_m,
        intent_sigma_growth_m_s: o.intent_sigma_growth_m_s,
    }
}

/// A time given as RFC 3339 `time` (against `epoch`) or as `t` seconds after it.
fn time_of(
    v: &mut GeoChecker,
    epoch: Option<Timestamp>,
    field: &str,
    time: Option<&str>,
    t: Option<f64>,
) -> Option<Real> {
    match (time, t, epoch) {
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
        // No epoch: `epoch` was refused (already reported), or no fix's time parses.
        (Some(s), None, None) => {
            if let Err(e) = time::parse(s) {
                v.fail(format!("{field}.time"), e);
            }
            None
        }
        (None, None, _) => {
            v.fail(
                field,
                "needs `time` (RFC 3339) or `t` (seconds after the epoch)",
            );
            None
        }
    }
}

/// An obstacle's intent in the local frame (DESIGN §3.7), checked by the core afterwards.
fn intent(
    v: &mut GeoChecker,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    field: &str,
    o: &GeoObstacleMsg,
) -> Vec<IntentPointMsg> {
    let before = v.0.failures();
    let points: Vec<Option<IntentPointMsg>> = o
        .intent
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let f = format!("{field}.intent[{i}]");
            let t = time_of(v, epoch, &f, q.time.as_deref(), q.t);
            let at = v.lat_lon(&f, q.latitude_deg, q.longitude_deg)?;
            let at = p.local(v, &f, at);
            Some(IntentPointMsg {
                x: at.x,
                y: at.y,
                t: t?,
            })
        })
        .collect();
    if points.iter().any(Option::is_none) && v.0.failures() == before {
        v.fail(
            format!("{field}.intent"),
            "an intent's `time` needs the request's `epoch` (or give `t`)",
        );
    }
    points.into_iter().flatten().collect()
}

fn fix(
    v: &mut GeoChecker,
    p: &mut Projector<'_>,
    epoch: Option<Timestamp>,
    field: &str,
    f: &GeoFixMsg,
) -> Option<ObservationMsg> {
    let t = time_of(v, epoch, field, f.time.as_deref(), f.t);
    let tslc = match f.tslc_s {
        Some(s) if !(s.is_finite() && (0.0..=MAX_TSLC_S).contains(&s)) => {
            v.fail(
                format!("{field}.tslc_s"),
                format!("must be between 0 and {MAX_TSLC_S} seconds, got {s}"),
            );
            0.0
        }
        s => s.unwrap_or(0.0),
    };
    let sigma = horizontal_r95(v, field, f).map(|r95| r95 / R95_PER_SIGMA);
    let at = v.lat_lon(field, f.latitude_deg, f.longitude_deg)?;
    let q = p.local(v, field, at);
    Some(ObservationMsg {
        t: t? - tslc,
        x: q.x,
        y: q.y,
        sigma,
    })
}

/// A fix's ground velocity in the local frame (its course turned at its own position), if
/// it reports one.
fn fix_velocity(v: &mut GeoChecker, frame: &Frame, field: &str, f: &GeoFixMsg) -> Option<Vec2> {
    match (f.heading_deg, f.horizontal_velocity_m_s) {
        (None, None) => None,
        (Some(h), Some(s))
            if h.is_finite()
                && (0.0..=360.0).contains(&h)
                && s.is_finite()
                && (0.0..=MAX_GROUND_SPEED_M_S).contains(&s) =>
        {
            let at = LatLon::new(f.latitude_deg, f.longitude_deg).ok()?;
            Some(frame.vector_to_local(at, h, s))
        }
        (Some(_), Some(_)) => {
            v.fail(
                field,
                format!(
                    "`heading_deg` must be 0-360 and `horizontal_velocity_m_s` 0-{MAX_GROUND_SPEED_M_S}"
                ),
            );
            None
        }
        _ => {
            v.fail(
                field,
                "give `heading_deg` and `horizontal_velocity_m_s` together",
            );
            None
        }
    }
}

/// A fix's 95 % horizontal radius: `accuracy_h_m`, or the bound of its ADS-B NACp or its
/// Remote ID horizontal accuracy category (at most one of the three).
fn horizontal_r95(v: &mut GeoChecker, field: &str, f: &GeoFixMsg) -> Option<Metres> {
    let given = [
        f.accuracy_h_m.is_some(),
        f.nacp.is_some(),
        f.accuracy_h.is_some(),
    ];
    if given.iter().filter(|g| **g).count() > 1 {
        v.fail(
            field,
            "give at most one of `accuracy_h_m`, `nacp` and `accuracy_h`",
        );
        return None;
    }
    if let Some(r95) = f.accuracy_h_m {
        if r95.is_finite() && r95 > 0.0 {
            return Some(r95);
        }
        v.fail(
            format!("{field}.accuracy_h_m"),
            format!("must be a finite number > 0, got {r95}"),
        );
        return None;
    }
    if let Some(nacp) = f.nacp {
        return match accuracy::nacp_r95(nacp) {
            Some(r) => Some(r),
            None => {
                v.fail(
                    format!("{field}.nacp"),
                    format!("must be an ADS-B NACp from 1 to 11 (0 is \"unknown\"), got {nacp}"),
                );
                None
            }
        };
    }
    let code = f.accuracy_h.as_deref()?;
    match accuracy::remote_id_r95(code) {
        Some(r) => Some(r),
        None => {
            v.fail(
                format!("{field}.accuracy_h"),
                format!(
                    "must be an ASTM F3411 horizontal accuracy from HA10NM to HA1m \
                     (HAUnknown and HA10NMPlus bound nothing), got {code:?}"
                ),
            );
            None
        }
    }
}

fn footprint(v: &mut GeoChecker, field: &str, fp: &super::model::FootprintMsg) -> Vec<Vec2> {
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

fn altitude(v: &mut GeoChecker, field: &str, a: Real) -> Option<Real> {
    if a.is_finite() && a.abs() <= MAX_ALTITUDE_M {
        Some(a)
    } else {
        v.fail(
            field,
            format!("must be a finite number within ±{MAX_ALTITUDE_M}, got {a}"),
        );
        None
    }
}

/// The UAV's altitude band: its waypoints' altitudes and `uav.altitude_m`.
fn uav_band(
    v: &mut GeoChecker,
    path: &[(String, GeoPositionMsg)],
    req: &GeoPlanRequest,
) -> Option<AltitudeBandMsg> {
    let mut all: Vec<Real> = path
        .iter()
        .filter_map(|(field, p)| {
            p.altitude_m
                .and_then(|a| altitude(v, &format!("{field}.altitude_m"), a))
        })
        .collect();
    if let Some(a) = req.uav.altitude_m {
        all.extend(altitude(v, "uav.altitude_m", a));
    }
    all.iter()
        .map(|&a| AltitudeBandMsg { min: a, max: a })
        .reduce(AltitudeBandMsg::union)
}

/// An obstacle's altitude band over the plan: its `altitude_m` band and its fixes'.
fn obstacle_band(
    v: &mut GeoChecker,
    field: &str,
    o: &GeoObstacleMsg,
    local: &ObstacleMsg,
    until: Seconds,
) -> Option<AltitudeBandMsg> {
    let given = o.altitude_m.and_then(|b| {
        let min = altitude(v, &format!("{field}.altitude_m.min"), b.min)?;
        let max = altitude(v, &format!("{field}.altitude_m.max"), b.max)?;
        if min > max {
            v.fail(format!("{field}.altitude_m"), "min must not exceed max");
            return None;
        }
        Some(AltitudeBandMsg { min, max })
    });
    for (i, f) in o.track.iter().enumerate() {
        if let Some(a) = f.altitude_m {
            altitude(v, &format!("{field}.track[{i}].altitude_m"), a);
        }
        if let Some(acc) = f.accuracy_v_m
            && !(acc.is_finite() && (0.0..=MAX_ALTITUDE_M).contains(&acc))
        {
            v.fail(
                format!("{field}.track[{i}].accuracy_v_m"),
                format!("must be a finite number ≥ 0, got {acc}"),
            );
        }
    }
    // The fixes' times as the local request has them (those that converted).
    let timed: Vec<(Seconds, &GeoFixMsg)> = local.track.iter().map(|s| s.t).zip(&o.track).collect();
    let tracked = track_band(&timed, until);
    match (given, tracked) {
        (Some(g), Some(t)) => Some(g.union(t)),
        (g, t) => g.or(t),
    }
}

/// Walls that keep a path inside an inclusion fence (DESIGN §9.5): outside each edge a
/// quadrilateral `width` deep. A path that leaves the area crosses an edge, so it touches
/// a wall (at a corner, two), and keeping the safety distance from the walls keeps it that
/// far inside the fence.
fn fence_walls(
    v: &mut GeoChecker,
    frame: &Frame,
    field: &str,
    index: usize,
    ring: &[GeoPositionMsg],
    width: Metres,
) -> Vec<(String, GeoObstacleMsg)> {
    let mut local: Vec<Vec2> = Vec::with_capacity(ring.len());
    for (i, p) in ring.iter().enumerate() {
        let Some(ll) = v.position(&format!("{field}[{i}]"), p) else {
            return Vec::new();
        };
        local.push(frame.to_local(ll));
    }
    if local.len() < 3 {
        v.fail(field, "an inclusion fence needs at least 3 vertices");
        return Vec::new();
    }
    let n = local.len();
    let twice_area: Real = (0..n)
        .map(|i| crate::math::cross(local[i], local[(i + 1) % n]))
        .sum();
    if twice_area < 0.0 {
        local.reverse();
    }
    let degrees = |q: Vec2| {
        let ll = frame.to_geo(q);
        GeoPositionMsg {
            latitude_deg: ll.lat,
            longitude_deg: ll.lon,
            altitude_m: None,
        }
    };
    (0..n)
        .filter_map(|i| {
            let (a, b) = (local[i], local[(i + 1) % n]);
            let e = b - a;
            let len = e.norm();
            if len < 1e-6 {
                return None;
            }
            // Counter-clockwise: the outside is on the right of each edge.
            let out = Vec2::new(e.y, -e.x) * (width / len);
            let wall = [a, b, b + out, a + out].map(degrees).to_vec();
            Some((
                field.to_string(),
                GeoObstacleMsg {
                    id: Some(format!("geofence-inclusion-{index}/{i}")),
                    polygon: wall,
                    footprint: None,
                    track: Vec::new(),
                    motion: None,
                    altitude_m: None,
                    ..GeoObstacleMsg::default()
                },
            ))
        })
        .collect()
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
            names: all
                .iter()
                .map(|(f, o)| (f.clone(), o.footprint.is_some()))
                .collect(),
            path_names: path.into_iter().map(|(f, _)| f).collect(),
            inclusions: mission
                .iter()
                .flat_map(|m| m.inclusions.iter().map(|(f, _)| f.clone()))
                .collect(),
            outputs,
        },
    ))
}

fn predict_to_local(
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
                .map(|(i, o)| (format!("obstacles[{i}]"), o.footprint.is_some()))
                .collect(),
            path_names: Vec::new(),
            inclusions: Vec::new(),
            outputs: Outputs::default(),
        },
    ))
}

/// Where a local field path points in the geographic request: the request's obstacle
/// (obstacles left out by altitude shift the local indices, GeoJSON features have their own
/// paths), the position itself for a local `.x` or `.y`, a footprint for a tracked
/// obstacle's polygon.
fn geo_field(
    local: &str,
    kept: &[usize],
    names: &[(String, bool)],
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
    let Some((name, footprint)) = j
        .parse::<usize>()
        .ok()
        .and_then(|j| kept.get(j))
        .and_then(|&i| names.get(i))
    else {
        return field.to_string();
    };
    if *footprint && tail.starts_with(".polygon") {
        format!("{name}.footprint")
    } else {
        format!("{name}{tail}")
    }
}

/// The request obstacles the local problem kept, by local index.
fn kept_indices(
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
    fn fields(&self, e: Error) -> Error {
        match e {
            Error::Invalid(v) => Error::Invalid(self.field_names(v)),
            other => other,
        }
    }

    fn position(&self, x: Real, y: Real) -> (Real, Real) {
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

    fn geo_path(&self, path: &[crate::model::PathPointMsg]) -> Vec<GeoPathPointMsg> {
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
                let (threat, reason) = match cleared {
                    Some(why) => (false, why.clone()),
                    None => match local.obstacles.iter().find(|o| &o.id == id) {
                        Some(o) if o.threat => (
                            true,
                            "within the safety distance of the path: planned against".into(),
                        ),
                        Some(_) => (false, "clear of the path horizontally".into()),
                        None => (false, "not in the local answer".into()),
                    },
                };
                GeoObstacleResultMsg {
                    id: id.clone(),
                    threat,
                    reason,
                    altitude_m: *band,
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
        Ok(GeoPlanResponse {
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

    fn predict_response(self, local: PredictResponse) -> GeoPredictResponse {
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
