//! The geographic front end's messages (DESIGN §9): positions in WGS84 degrees with
//! MAVSDK-style field names, times in RFC 3339 or seconds. Everything that is not a
//! position or a time (the UAV, tracking, planner options) is the local API's own message.

use serde::{Deserialize, Serialize};

use super::f3548::{OperationalIntentMsg, Volume4DMsg};
use crate::model::{
    MotionMsg, PlanResponse, PlannerMsg, PointMsg, PredictResponse, SeparationMsg, SourceMsg,
    TrackingMsg, present,
};

/// A position, degrees (and an altitude, metres, where one is known).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "GeoPosition")]
pub struct GeoPositionMsg {
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Altitude, metres (the mission's own reference; kept, not used for planning yet).
    pub altitude_m: Option<f64>,
}

/// One fix of a tracked obstacle.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "GeoFix")]
pub struct GeoFixMsg {
    /// When, RFC 3339 (needs the request's `epoch`, or sets it; see DESIGN §9.2).
    pub time: Option<String>,
    /// When, seconds after the epoch (instead of `time`).
    pub t: Option<f64>,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Horizontal accuracy: the radius that holds the true position with 95 % probability,
    /// metres (σ per axis = r95 / 2.448).
    pub accuracy_h_m: Option<f64>,
    /// ADS-B Navigation Accuracy Category for Position, 1-11 (instead of `accuracy_h_m`).
    pub nacp: Option<u32>,
    /// Remote ID (ASTM F3411) horizontal accuracy, `HA10NM` … `HA1m` (instead of
    /// `accuracy_h_m`).
    pub accuracy_h: Option<String>,
    /// Altitude, metres, in the request's one vertical reference.
    pub altitude_m: Option<f64>,
    /// Vertical accuracy: the half-width that holds the true altitude with 95 %
    /// probability, metres.
    pub accuracy_v_m: Option<f64>,
    /// Course over ground, degrees clockwise from true north (MAVSDK `AdsbVehicle`), with
    /// `horizontal_velocity_m_s`.
    pub heading_deg: Option<f64>,
    /// Ground speed, m/s, with `heading_deg`.
    pub horizontal_velocity_m_s: Option<f64>,
    /// The velocity's accuracy: the radius that holds the true horizontal velocity with 95 %
    /// probability, m/s (σ per axis = r95 / 2.448). With it, every fix's velocity is used,
    /// not only a lone report's (DESIGN §9.3).
    pub accuracy_velocity_m_s: Option<f64>,
    /// ADS-B Navigation Accuracy Category for Velocity, 1-4 (instead of
    /// `accuracy_velocity_m_s`).
    pub nacv: Option<u32>,
    /// Remote ID (ASTM F3411) speed accuracy, `SA10mps` … `SA03mps` (instead of
    /// `accuracy_velocity_m_s`).
    pub accuracy_speed: Option<String>,
    /// Time since last communication, seconds: the position is this much older than `time`
    /// (or `t`).
    pub tslc_s: Option<f64>,
}

/// An altitude band, metres, in the request's one vertical reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "AltitudeBand")]
pub struct AltitudeBandMsg {
    /// Lowest altitude.
    pub min: f64,
    /// Highest altitude.
    pub max: f64,
}

/// The shape around a tracked point, metres east and north of it.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootprintMsg {
    /// A circle of this radius (drawn as the 16-gon that contains it).
    pub radius_m: Option<f64>,
    /// A polygon around the tracked point.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon: Vec<PointMsg>,
}

/// An obstacle: a polygon in degrees (static), or a track of fixes with a footprint or a
/// polygon in degrees drawn at the latest fix (moving).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoObstacleMsg {
    /// Caller's id (default `obstacle-<index>`).
    pub id: Option<String>,
    /// The outline in degrees: where it is (no track), or where it was at the latest fix.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon: Vec<GeoPositionMsg>,
    /// The outline around the tracked point, metres (instead of `polygon`).
    pub footprint: Option<FootprintMsg>,
    /// Fixes of the tracked point, oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub track: Vec<GeoFixMsg>,
    /// Motion model.
    pub motion: Option<MotionMsg>,
    /// The altitudes it occupies (instead of, or besides, its fixes' altitudes).
    pub altitude_m: Option<AltitudeBandMsg>,
    /// The timed path it declared (DESIGN §3.7), ≥ 2 points, times increasing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub intent: Vec<GeoIntentPointMsg>,
    /// With `intent`: its 1-σ position accuracy, metres (default 0).
    pub intent_sigma_m: Option<f64>,
    /// With `intent`: how fast that σ grows after its first point, m/s (default 0).
    pub intent_sigma_growth_m_s: Option<f64>,
}

/// One point of a geographic intent: where the obstacle will be, and when.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "GeoIntentPoint")]
pub struct GeoIntentPointMsg {
    /// When, RFC 3339 (needs the request's `epoch`, or a fix's time that sets it).
    pub time: Option<String>,
    /// When, seconds after the epoch (instead of `time`).
    pub t: Option<f64>,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// 1-σ of the position here, metres (DESIGN §3.7): on every point or on none.
    pub sigma_m: Option<f64>,
}

/// The UAV: the local API's, with its altitude.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoUavMsg {
    /// Airspeed, m/s.
    pub speed: f64,
    /// Required horizontal clearance, metres.
    pub safety_distance: f64,
    /// Seconds after the epoch at `global_path[0]` (default 0).
    pub start_time: Option<f64>,
    /// Heading change per waypoint allowed without penalty, degrees (default 120).
    pub max_turn_deg: Option<f64>,
    /// The altitude it flies at, metres, where the waypoints give none.
    pub altitude_m: Option<f64>,
    /// Required vertical clearance, metres (default: `safety_distance`).
    pub vertical_safety_m: Option<f64>,
    /// Closest two consecutive waypoints of a replanned answer may be, metres (default 1,
    /// 0 for no bound).
    pub min_waypoint_spacing_m: Option<f64>,
    /// How far it may stray from its path sideways (navigation and flight-technical error),
    /// metres (default 10; DESIGN §9.7): its F3548 volumes are that wide.
    pub lateral_error_m: Option<f64>,
    /// How far it may stray from its altitude, metres (default 10).
    pub vertical_error_m: Option<f64>,
    /// How far ahead of or behind its plan's times it may run, seconds (default 5).
    pub time_error_s: Option<f64>,
}

/// Whether an obstacle was planned against, and why not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "GeoObstacleResult")]
pub struct GeoObstacleResultMsg {
    /// Caller's id.
    pub id: String,
    /// Planned against (the local answer's decision), or cleared by altitude.
    pub threat: bool,
    /// Why (for an obstacle cleared by altitude, the two bands).
    pub reason: String,
    /// The altitudes it occupies over the plan, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<AltitudeBandMsg>,
    /// An operational intent's priority (for its volumes only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub priority: Option<i64>,
}

/// Wind, by its north and east components (the direction it blows towards).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "GeoWind")]
pub struct GeoWindMsg {
    /// Towards north, m/s.
    pub north_m_s: f64,
    /// Towards east, m/s.
    pub east_m_s: f64,
}

/// `POST /v1/geo/plan` body.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoPlanRequest {
    /// The frame's origin (default: the first waypoint).
    pub origin: Option<GeoPositionMsg>,
    /// The instant of t = 0, RFC 3339 (default: the latest fix's `time`, if any).
    pub epoch: Option<String>,
    /// The global path, ≥ 2 waypoints (or `qgc_plan`).
    #[serde(default)]
    pub global_path: Vec<GeoPositionMsg>,
    /// A QGroundControl `.plan` document instead of `global_path`: its mission's
    /// coordinate-bearing items are the path, its geofence obstacles and walls.
    pub qgc_plan: Option<serde_json::Value>,
    /// Obstacles (default none: a `.plan`'s fence may be all there is).
    #[serde(default)]
    pub obstacles: Vec<GeoObstacleMsg>,
    /// More static obstacles as a GeoJSON FeatureCollection: Polygon, MultiPolygon, and
    /// Point features with a `radius_m` property (`altitude_min_m` and `altitude_max_m`
    /// give a band).
    pub obstacles_geojson: Option<geojson::FeatureCollection>,
    /// Wind (default calm).
    pub wind: Option<GeoWindMsg>,
    /// The UAV.
    pub uav: GeoUavMsg,
    /// Filter tuning, as in the local API.
    pub tracking: Option<TrackingMsg>,
    /// Planner options, as in the local API.
    pub planner: Option<PlannerMsg>,
    /// Documents to add to the answer.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<OutputMsg>,
    /// The path the vehicle is flying now, as the last answer's `path` (DESIGN §5.6).
    pub previous_plan: Option<GeoPreviousPlanMsg>,
    /// Other operators' ASTM F3548 operational intents (DESIGN §9.7).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub operational_intents: Vec<OperationalIntentMsg>,
    /// This flight's F3548 priority (default 0): it keeps clear of the intents of its own
    /// priority and higher.
    pub priority: Option<i64>,
}

/// The path the vehicle is flying now, in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoPreviousPlanMsg {
    /// As veer answered it (`t` is read; `time` is informative).
    pub path: Vec<GeoPathPointMsg>,
}

/// A document the answer can carry besides its path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputMsg {
    /// The mission as a QGroundControl `.plan` with the detours spliced in.
    QgcPlan,
    /// The answer as a GeoJSON FeatureCollection.
    Geojson,
    /// The answer's path as ASTM F3548 `Volume4D`s (DESIGN §9.7).
    F3548Volumes,
}

/// A waypoint of the answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "GeoPathPoint")]
pub struct GeoPathPointMsg {
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Arrival, seconds after the epoch.
    pub t: f64,
    /// Arrival, RFC 3339 (when the request has an epoch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// Global path or detour.
    pub source: SourceMsg,
}

/// `POST /v1/geo/plan` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeoPlanResponse {
    /// The frame's origin: send it back to share the frame between calls.
    pub origin: GeoPositionMsg,
    /// The instant of t = 0, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epoch: Option<String>,
    /// The answer's path in degrees.
    pub path: Vec<GeoPathPointMsg>,
    /// Every obstacle, in request order: planned against, or cleared by its altitude.
    pub obstacles: Vec<GeoObstacleResultMsg>,
    /// The UAV's altitude band (lowest and highest altitude of the mission), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<AltitudeBandMsg>,
    /// The local answer, unchanged: metres east and north of `origin`, without the
    /// obstacles cleared by altitude.
    pub local: PlanResponse,
    /// What the conversion noticed (the local answer has its own).
    pub warnings: Vec<String>,
    /// The mission with the detours spliced in (when asked for in `outputs` and the answer
    /// has a path).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qgc_plan: Option<serde_json::Value>,
    /// The answer as GeoJSON (when asked for in `outputs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geojson: Option<geojson::FeatureCollection>,
    /// When infeasible: the escape move of `local.escape` in degrees (not a safe path).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub escape: Vec<GeoPathPointMsg>,
    /// The path as F3548 volumes (when asked for in `outputs` and the answer has a path).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub f3548_volumes: Vec<Volume4DMsg>,
}

/// `POST /v1/geo/predict` body.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoPredictRequest {
    /// The frame's origin (default: the first obstacle's latest fix).
    pub origin: Option<GeoPositionMsg>,
    /// The instant of t = 0, RFC 3339 (default: the latest fix's `time`, if any).
    pub epoch: Option<String>,
    /// Obstacles with tracks.
    pub obstacles: Vec<GeoObstacleMsg>,
    /// Filter tuning.
    pub tracking: Option<TrackingMsg>,
    /// Times to predict at, seconds after the epoch.
    pub times: Vec<f64>,
}

/// A predicted position in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "GeoPredictedPoint")]
pub struct GeoPredictedPointMsg {
    /// Seconds after the epoch.
    pub t: f64,
    /// RFC 3339, when the request has an epoch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// 1-σ position uncertainty per axis, metres.
    pub sigma_m: f64,
}

/// One obstacle's predictions in degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "GeoObstaclePrediction")]
pub struct GeoObstaclePredictionMsg {
    /// Caller's id.
    pub id: String,
    /// Predicted positions at the requested times.
    pub predicted: Vec<GeoPredictedPointMsg>,
}

/// `POST /v1/geo/predict` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeoPredictResponse {
    /// The frame's origin.
    pub origin: GeoPositionMsg,
    /// The instant of t = 0, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epoch: Option<String>,
    /// One entry per obstacle, in degrees.
    pub obstacles: Vec<GeoObstaclePredictionMsg>,
    /// The local answer, unchanged.
    pub local: PredictResponse,
    /// What the conversion noticed.
    pub warnings: Vec<String>,
}

/// One UAV of a geographic fleet: its own part of a [`GeoPlanRequest`].
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoFleetUavMsg {
    /// The caller's id, unique in the fleet.
    pub id: String,
    /// Its global path, ≥ 2 waypoints (or `qgc_plan`).
    #[serde(default)]
    pub global_path: Vec<GeoPositionMsg>,
    /// Its mission as a QGroundControl `.plan` instead of `global_path`.
    pub qgc_plan: Option<serde_json::Value>,
    /// Its speed, safety distances, start time and altitude.
    pub uav: GeoUavMsg,
    /// Higher plans first (default 0; ties in request order).
    pub priority: Option<i64>,
    /// The radius of its body, metres (default 0): added to every separation it needs.
    pub footprint_radius_m: Option<f64>,
    /// The path it is flying now, as its last answer's `path`.
    pub previous_plan: Option<GeoPreviousPlanMsg>,
    /// How much later than `uav.start_time` it may leave, seconds, when no detour keeps its
    /// separation (DESIGN §5.7; default none; not with `previous_plan`).
    pub max_delay_s: Option<f64>,
    /// The slowest it may fly, m/s, when no detour keeps its separation (DESIGN §5.7;
    /// default none: only `uav.speed`).
    pub min_speed: Option<f64>,
    /// Documents to add to its answer.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<OutputMsg>,
}

/// `POST /v1/geo/fleet/plan` body (DESIGN §5.7, §9).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoFleetPlanRequest {
    /// The frame's origin, one for the whole fleet (default: the first UAV's first
    /// waypoint).
    pub origin: Option<GeoPositionMsg>,
    /// The instant of t = 0, RFC 3339 (default: the latest fix's `time`, if any).
    pub epoch: Option<String>,
    /// The UAVs, at least one.
    pub uavs: Vec<GeoFleetUavMsg>,
    /// Obstacles every UAV avoids (may be empty), each cleared by altitude per UAV.
    #[serde(default)]
    pub obstacles: Vec<GeoObstacleMsg>,
    /// More static obstacles as a GeoJSON FeatureCollection.
    pub obstacles_geojson: Option<geojson::FeatureCollection>,
    /// Wind (default calm).
    pub wind: Option<GeoWindMsg>,
    /// Filter tuning, as in the local API.
    pub tracking: Option<TrackingMsg>,
    /// Planner options, the same for every UAV (one seed for all).
    pub planner: Option<PlannerMsg>,
    /// Other operators' F3548 operational intents: each UAV keeps clear of those of its
    /// `priority` and higher.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub operational_intents: Vec<OperationalIntentMsg>,
}

/// One UAV's answer in a geographic fleet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "GeoFleetUavResult")]
pub struct GeoFleetUavResultMsg {
    /// Its id.
    pub id: String,
    /// Its place in the planning order (0 first).
    pub order: u32,
    /// Its plan, made against the obstacles and the UAVs planned before it (the UAVs are in
    /// its `obstacles` as `uav:<id>`).
    pub plan: GeoPlanResponse,
    /// The later departure it was given, seconds (only when `max_delay_s` was used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_s: Option<f64>,
    /// The lower speed it was given, m/s (only when `min_speed` was used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

/// `POST /v1/geo/fleet/plan` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GeoFleetPlanResponse {
    /// The frame's origin, the one of every UAV's local answer.
    pub origin: GeoPositionMsg,
    /// The instant of t = 0, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epoch: Option<String>,
    /// One per UAV, in request order.
    pub uavs: Vec<GeoFleetUavResultMsg>,
    /// Every pair's closest approach in metres, the least spare separation first.
    pub separations: Vec<SeparationMsg>,
    /// Whether every pair keeps its required separation (or its altitudes keep it apart)
    /// and no UAV is `infeasible`.
    pub deconflicted: bool,
    /// The seed every UAV was planned with.
    pub seed: u64,
    /// Wall time, ms.
    pub elapsed_ms: f64,
}
