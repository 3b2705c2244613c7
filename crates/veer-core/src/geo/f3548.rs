//! ASTM F3548-21 (UTM) messages, spelled as the USS-USS API spells them (DESIGN §9.7): other
//! operators' operational intents in, the plan's own volumes out. Every field keeps the API's
//! name and JSON shape; what the API leaves as a string with one allowed value (`W84`, `M`,
//! `RFC3339`, the states) stays a string here and is checked where the intent is converted,
//! so that both transports say the same thing about a bad one.

use serde::{Deserialize, Serialize};

use crate::model::present;

/// A point on the earth, degrees (F3548 `LatLngPoint`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "LatLngPoint")]
pub struct LatLngPointMsg {
    /// Degrees north, −90 to 90.
    pub lat: f64,
    /// Degrees east, −180 to 180.
    pub lng: f64,
}

/// An altitude (F3548 `Altitude`): metres (`units` `M`) above the WGS84 ellipsoid
/// (`reference` `W84`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Altitude")]
pub struct AltitudeMsg {
    /// −8000 to 100000.
    pub value: f64,
    /// `W84`.
    pub reference: String,
    /// `M`.
    pub units: String,
}

/// A radius (F3548 `Radius`), metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Radius")]
pub struct RadiusMsg {
    /// More than 0.
    pub value: f64,
    /// `M`.
    pub units: String,
}

/// An instant (F3548 `Time`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Time")]
pub struct TimeMsg {
    /// RFC 3339 in UTC (`Z`).
    pub value: String,
    /// `RFC3339`.
    pub format: String,
}

/// A circle on the earth (F3548 `Circle`).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Circle")]
pub struct CircleMsg {
    /// Its centre.
    pub center: Option<LatLngPointMsg>,
    /// Its radius.
    pub radius: Option<RadiusMsg>,
}

/// A polygon on the earth (F3548 `Polygon`): at least 3 vertices, none repeated (the last is
/// not the first again).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Polygon")]
pub struct PolygonMsg {
    /// Its vertices.
    pub vertices: Vec<LatLngPointMsg>,
}

/// An outline extruded between two altitudes (F3548 `Volume3D`): exactly one outline.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Volume3D")]
pub struct Volume3DMsg {
    /// A circular outline.
    pub outline_circle: Option<CircleMsg>,
    /// A polygonal outline.
    pub outline_polygon: Option<PolygonMsg>,
    /// Its floor.
    pub altitude_lower: Option<AltitudeMsg>,
    /// Its ceiling.
    pub altitude_upper: Option<AltitudeMsg>,
}

/// A volume over a span of time (F3548 `Volume4D`).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Volume4D")]
pub struct Volume4DMsg {
    /// Where.
    pub volume: Volume3DMsg,
    /// From.
    pub time_start: Option<TimeMsg>,
    /// Until.
    pub time_end: Option<TimeMsg>,
}

/// What the DSS knows of an operational intent (F3548 `OperationalIntentReference`).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "OperationalIntentReference")]
pub struct OperationalIntentReferenceMsg {
    /// Its id (a UUID in the API; here any 1 to 100 bytes).
    pub id: String,
    /// The USS that manages it.
    pub manager: Option<String>,
    /// `Unknown`, `Normal` or `Down`.
    pub uss_availability: Option<String>,
    /// Its version.
    pub version: Option<i64>,
    /// `Accepted`, `Activated`, `Nonconforming` or `Contingent`.
    pub state: String,
    /// Its opaque version number.
    pub ovn: Option<String>,
    /// When it begins.
    pub time_start: Option<TimeMsg>,
    /// When it ends.
    pub time_end: Option<TimeMsg>,
    /// Its USS's base URL.
    pub uss_base_url: Option<String>,
    /// The subscription that keeps its manager informed.
    pub subscription_id: Option<String>,
}

/// Where and when an operational intent flies (F3548 `OperationalIntentDetails`).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "OperationalIntentDetails")]
pub struct OperationalIntentDetailsMsg {
    /// The volumes of an Accepted or Activated intent.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub volumes: Vec<Volume4DMsg>,
    /// The volumes of a Nonconforming or Contingent one.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub off_nominal_volumes: Vec<Volume4DMsg>,
    /// Its priority (default 0): a flight keeps clear of intents of its own priority and
    /// higher.
    pub priority: Option<i64>,
}

/// Another operator's flight (F3548 `OperationalIntent`): the reference may be left out, and
/// the details' `volumes` are then flown as an Accepted intent's.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "OperationalIntent")]
pub struct OperationalIntentMsg {
    /// Its reference.
    pub reference: Option<OperationalIntentReferenceMsg>,
    /// Its volumes and priority.
    pub details: OperationalIntentDetailsMsg,
}
