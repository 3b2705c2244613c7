//! What a closed-loop run reports: each replan, the summary, the flown trail.

use std::collections::BTreeMap;

use serde::Serialize;
use veer_core::model::{PlanRequest, StatusMsg};

use super::truth::{Truth, Xy};

/// What one replan asked and answered.
#[derive(Debug, Clone, Serialize)]
pub struct Replan {
    /// When, seconds.
    pub t: f64,
    /// Where the vehicle was.
    pub position: Xy,
    /// The answer's status.
    pub status: StatusMsg,
    /// Why, when infeasible.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// What the vehicle flew until the next replan: `plan`, `escape` or `previous`.
    pub flew: &'static str,
    /// The escape's shortfall below the margins, when it flew one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub escape_shortfall_m: Option<f64>,
    /// Planning time, ms (wall clock: the only number of a run that is not deterministic).
    pub elapsed_ms: f64,
    /// Per obstacle the answer detours around: +1 passing it on the left, −1 on the right.
    pub sides: BTreeMap<String, i8>,
    /// The smallest true clearance until the next replan, metres.
    pub min_true_clearance_m: f64,
    /// The closest two consecutive waypoints of a `replanned` answer are, metres, from its
    /// first waypoint on (its start is the vehicle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closest_waypoints_m: Option<f64>,
    /// With a previous plan: `kept`, `switched` or `new`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity: Option<veer_core::model::ContinuityKindMsg>,
    /// Why, as a class.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity_cause: Option<veer_core::model::ContinuityCauseMsg>,
    /// Why, in words.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity_reason: Option<String>,
}

/// The run's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Whether the vehicle reached the mission's last waypoint.
    pub arrived: bool,
    /// When it got there (or the run stopped), seconds.
    pub end_time_s: f64,
    /// Whether it ever touched an obstacle's true outline.
    pub collided: bool,
    /// The smallest true clearance of the run, metres.
    pub min_true_clearance_m: f64,
    /// Time spent closer to an obstacle than the safety distance, seconds.
    pub time_inside_safety_s: f64,
    /// How many times the vehicle asked for a plan.
    pub replans: usize,
    /// Answers by status.
    pub statuses: BTreeMap<String, usize>,
    /// Replans after which the vehicle flew an escape.
    pub escapes_flown: usize,
    /// The smallest true clearance while flying escapes, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub escape_min_true_clearance_m: Option<f64>,
    /// `replanned` answers with two consecutive waypoints closer than the UAV's
    /// `min_waypoint_spacing_m` (1 m by default).
    pub waypoints_too_close: usize,
    /// Obstacles that some answer detoured around.
    pub encounters: usize,
    /// Changes of the side of passing between consecutive answers, over all encounters.
    pub side_switches: usize,
    /// Of those, the ones the vehicle had no plan to keep for: the previous path no longer
    /// kept the margins (the answer says so), or the vehicle was flying an escape.
    pub forced_switches: usize,
    /// Length flown, metres.
    pub flown_length_m: f64,
    /// The mission's length, metres.
    pub global_length_m: f64,
    /// Planning time, ms: median, 99th percentile, largest.
    pub plan_ms_p50: f64,
    /// 99th percentile.
    pub plan_ms_p99: f64,
    /// The slowest plan, milliseconds.
    pub plan_ms_max: f64,
    /// Of the points flown on a plan (every 50 ms), the fraction inside that plan's own F3548
    /// volumes (default lateral and time errors; DESIGN §9.7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volumes_hold_flown: Option<f64>,
    /// The same inside the first plan's volumes: how long one published intent would do.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_volumes_hold_flown: Option<f64>,
    /// The first plan's volumes' area × time over that of the one box in space and time that
    /// holds them all.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_volumes_vs_extent: Option<f64>,
}

/// A finished run: its summary, its replans, and what the figures draw.
#[derive(Debug, Clone)]
pub struct Run {
    /// The outcome.
    pub summary: Summary,
    /// One entry per replan.
    pub log: Vec<Replan>,
    /// The vehicle's flown positions with their times.
    pub flown: Vec<(f64, Xy)>,
    /// True clearance per obstacle over time (time, clearance).
    pub clearance: Vec<(String, Vec<(f64, f64)>)>,
    /// The obstacles' truths, for drawing.
    pub truths: Vec<(String, Truth)>,
    /// The requests the vehicle sent, in order: a real client's traffic, to replay
    /// against a deployment.
    pub requests: Vec<PlanRequest>,
}
