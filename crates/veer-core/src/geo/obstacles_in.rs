//! A geographic request's obstacles in the local frame: polygons, footprints, tracks of
//! fixes with their accuracies, intents, altitude bands and a `.plan`'s fences.

use jiff::Timestamp;

use super::altitude::{MAX_ALTITUDE_M, track_band};
use super::frame::{Frame, LatLon};
use super::model::{AltitudeBandMsg, GeoFixMsg, GeoObstacleMsg, GeoPlanRequest, GeoPositionMsg};
use super::projector::{GeoChecker, Projector};
use super::{accuracy, time};
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::model::{IntentPointMsg, ObservationMsg, ObstacleMsg, PointMsg, VelocityMsg};

/// σ per axis of a 2-D Gaussian whose 95 % circle has radius 1: r95 = σ·√(−2 ln 0.05).
pub(super) const R95_PER_SIGMA: Real = 2.447_746_830_680_816;
/// Sides of the polygon standing in for a circular footprint (it contains the circle).
pub(super) const CIRCLE_SIDES: usize = 16;
/// The longest a fix's position may be older than its time (`tslc_s`), seconds.
pub(super) const MAX_TSLC_S: Real = 3600.0;
/// The fastest ground speed a fix may report, m/s (well past any aircraft near a UAV).
pub(super) const MAX_GROUND_SPEED_M_S: Real = 400.0;
/// How far back a lone report's pseudo-fix lies, seconds.
pub(super) const PSEUDO_FIX_S: Seconds = 5.0;
/// The 1-σ error per axis of a reported velocity, m/s (ADS-B NACv 2: 95 % within 3 m/s).
pub(super) const VELOCITY_SIGMA_M_S: Real = 1.2;

/// One obstacle in the local frame.
pub(super) fn obstacle(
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
    let accuracies: Vec<Option<Real>> = o
        .track
        .iter()
        .enumerate()
        .map(|(i, f)| velocity_r95(v, &format!("{field}.track[{i}]"), f))
        .map(|r95| r95.map(|r| r / R95_PER_SIGMA))
        .collect();
    // A lone report with its velocity (a single ADS-B message) is a constant-velocity
    // track: a pseudo-fix back along the velocity carries it (DESIGN §9.3).
    if let ([only], [Some(velocity)]) = (track.as_slice(), velocities.as_slice()) {
        let velocity_sigma = accuracies[0].unwrap_or(VELOCITY_SIGMA_M_S);
        let sigma = only
            .sigma
            .unwrap_or(0.0)
            .hypot(velocity_sigma * PSEUDO_FIX_S);
        let back = Vec2::new(only.x, only.y) - velocity * PSEUDO_FIX_S;
        track.insert(
            0,
            ObservationMsg {
                t: only.t - PSEUDO_FIX_S,
                x: back.x,
                y: back.y,
                sigma: Some(sigma),
                velocity: None,
            },
        );
    } else if track.len() == o.track.len() {
        // With its accuracy, every fix's velocity goes to the filter (DESIGN §9.3).
        for ((obs, velocity), sigma) in track.iter_mut().zip(&velocities).zip(&accuracies) {
            if let (Some(u), Some(sigma)) = (velocity, sigma) {
                obs.velocity = Some(VelocityMsg {
                    x: u.x,
                    y: u.y,
                    sigma: *sigma,
                });
            }
        }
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
        time_window: None,
        clearance_m: None,
    }
}

/// A time given as RFC 3339 `time` (against `epoch`) or as `t` seconds after it.
pub(super) fn time_of(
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
pub(super) fn intent(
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
                sigma_m: q.sigma_m,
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

pub(super) fn fix(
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
        velocity: None,
    })
}

/// A fix's ground velocity in the local frame (its course turned at its own position), if
/// it reports one.
pub(super) fn fix_velocity(
    v: &mut GeoChecker,
    frame: &Frame,
    field: &str,
    f: &GeoFixMsg,
) -> Option<Vec2> {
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
pub(super) fn horizontal_r95(v: &mut GeoChecker, field: &str, f: &GeoFixMsg) -> Option<Metres> {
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

/// The 95 % bound of a fix's velocity error, m/s, from whichever of `accuracy_velocity_m_s`,
/// `nacv` and `accuracy_speed` it gives (at most one, and only with a velocity).
pub(super) fn velocity_r95(v: &mut GeoChecker, field: &str, f: &GeoFixMsg) -> Option<Real> {
    let given = [
        f.accuracy_velocity_m_s.is_some(),
        f.nacv.is_some(),
        f.accuracy_speed.is_some(),
    ];
    match given.iter().filter(|g| **g).count() {
        0 => return None,
        1 => {}
        _ => {
            v.fail(
                field,
                "give at most one of `accuracy_velocity_m_s`, `nacv` and `accuracy_speed`",
            );
            return None;
        }
    }
    if f.heading_deg.is_none() || f.horizontal_velocity_m_s.is_none() {
        v.fail(
            field,
            "a velocity accuracy needs the velocity: `heading_deg` and `horizontal_velocity_m_s`",
        );
        return None;
    }
    if let Some(r95) = f.accuracy_velocity_m_s {
        if r95.is_finite() && r95 > 0.0 && r95 <= MAX_GROUND_SPEED_M_S {
            return Some(r95);
        }
        v.fail(
            format!("{field}.accuracy_velocity_m_s"),
            format!("must be a finite number in (0, {MAX_GROUND_SPEED_M_S}], got {r95}"),
        );
        return None;
    }
    if let Some(nacv) = f.nacv {
        let r = accuracy::nacv_r95(nacv);
        if r.is_none() {
            v.fail(
                format!("{field}.nacv"),
                format!("must be an ADS-B NACv from 1 to 4 (0 is \"unknown\"), got {nacv}"),
            );
        }
        return r;
    }
    let code = f.accuracy_speed.as_deref()?;
    let r = accuracy::remote_id_speed_r95(code);
    if r.is_none() {
        v.fail(
            format!("{field}.accuracy_speed"),
            format!(
                "must be an ASTM F3411 speed accuracy from SA10mps to SA03mps (SAUnknown bounds \
                 nothing), got {code:?}"
            ),
        );
    }
    r
}

pub(super) fn footprint(
    v: &mut GeoChecker,
    field: &str,
    fp: &super::model::FootprintMsg,
) -> Vec<Vec2> {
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

pub(super) fn altitude(v: &mut GeoChecker, field: &str, a: Real) -> Option<Real> {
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
pub(super) fn uav_band(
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
pub(super) fn obstacle_band(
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
pub(super) fn fence_walls(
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
