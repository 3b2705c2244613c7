//! What a geographic request's conversion fixed (the frame, the epoch, the field paths, the
//! documents asked for), which converting the answer back needs.

use jiff::Timestamp;

use super::frame::Frame;
use super::model::AltitudeBandMsg;
use super::qgc_out::MissionWaypoint;
use super::volumes_out::VolumeSpec;
use crate::math::{Metres, Real, Vec2};
use crate::model::ObstacleMsg;

/// What a request's conversion fixed: the frame, the epoch and what it noticed.
#[derive(Debug, Clone)]
pub struct Context {
    pub(super) frame: Frame,
    pub(super) epoch: Option<Timestamp>,
    pub(super) warnings: Vec<String>,
    /// Per request obstacle, in order: its id, its band, and why it was left out of the
    /// local problem (`None`: planned against).
    pub(super) altitudes: Vec<(String, Option<AltitudeBandMsg>, Option<String>)>,
    pub(super) uav_band: Option<AltitudeBandMsg>,
    /// Per request obstacle (then per intent volume): its field path, and the field its
    /// outline was given in when that is not its `polygon` (a footprint, an intent's outline).
    pub(super) names: Vec<(String, Option<String>)>,
    /// Per intent volume: its id and its intent's priority.
    pub(super) priorities: Vec<(String, i64)>,
    /// Per local waypoint: its field path (`global_path[i]` or a `.plan` item).
    pub(super) path_names: Vec<String>,
    /// The inclusion fences the detours were kept inside.
    pub(super) inclusions: Vec<String>,
    /// What the answer's documents are drawn from.
    pub(super) outputs: Outputs,
}

/// The documents asked for and what they are made from.
#[derive(Debug, Clone, Default)]
pub(super) struct Outputs {
    /// The `.plan` to splice the detours into (the request's, or one made from its
    /// `global_path`) and its waypoints in the local frame.
    pub(super) mission: Option<(serde_json::Value, Vec<MissionWaypoint>)>,
    /// Every obstacle in the local frame, with whether it was planned against.
    pub(super) obstacles: Vec<(ObstacleMsg, bool)>,
    /// The global path in the local frame.
    pub(super) global_path: Vec<Vec2>,
    pub(super) geojson: bool,
    pub(super) safety_distance: Metres,
    pub(super) confidence: Real,
    /// What to draw the F3548 volumes with, when asked for.
    pub(super) f3548: Option<VolumeSpec>,
}
