//! The request and response messages (DESIGN §6.1), as serde types. Field names are the wire
//! names; optional fields fall back to the documented defaults during validation.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

/// Reads an optional request field that, when present, must hold a value: `null` is refused
/// (naming the field) as `openapi.yaml`'s schemas say, rather than taken for "absent".
pub(crate) fn present<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    T::deserialize(d).map(Some)
}

/// A point in the local frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Point")]
pub struct PointMsg {
    /// East of the origin, metres.
    pub x: f64,
    /// North of the origin, metres.
    pub y: f64,
}

/// One observation of an obstacle's reference point.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationMsg {
    /// Time, seconds.
    pub t: f64,
    /// East of the origin, metres.
    pub x: f64,
    /// North of the origin, metres.
    pub y: f64,
    /// The sensor's 1-σ position error of this fix, metres per axis (overrides
    /// `tracking.measurement_noise` for it).
    pub sigma: Option<f64>,
    /// The velocity the source reported with this fix, as ADS-B does (DESIGN §3.1).
    pub velocity: Option<VelocityMsg>,
}

/// A reported velocity with its accuracy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "Velocity")]
pub struct VelocityMsg {
    /// East, m/s.
    pub x: f64,
    /// North, m/s.
    pub y: f64,
    /// 1-σ of the error, m/s per axis.
    pub sigma: f64,
}

/// Requested motion model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionMsg {
    /// Classify from the track.
    #[default]
    Auto,
    /// Not moving.
    Static,
    /// Constant velocity.
    Linear,
    /// Maneuvering: predicted by the CTRA unscented Kalman filter (DESIGN §3.2).
    Maneuvering,
}

/// One point of an intent: where the obstacle will be, and when.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntentPointMsg {
    /// East of the origin, metres.
    pub x: f64,
    /// North of the origin, metres.
    pub y: f64,
    /// Time, seconds.
    pub t: f64,
    /// 1-σ of the position here, metres: a prediction that carries its own uncertainty
    /// (DESIGN §3.7). Given on every point or on none; not with `intent_sigma_m`.
    pub sigma_m: Option<f64>,
}

/// An obstacle: polygon and observation history, or the timed path it declared.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleMsg {
    /// Caller's id (default `obstacle-<index>`).
    pub id: Option<String>,
    /// World coordinates without a track or intent, else relative to the reference point.
    pub polygon: Vec<PointMsg>,
    /// Observation history, oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub track: Vec<ObservationMsg>,
    /// Motion model.
    pub motion: Option<MotionMsg>,
    /// The timed path the obstacle declared (DESIGN §3.7): ≥ 2 points, times increasing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub intent: Vec<IntentPointMsg>,
    /// With `intent`: its 1-σ position accuracy, metres (default 0).
    pub intent_sigma_m: Option<f64>,
    /// With `intent`: how fast that σ grows after the intent's first point, m/s (default 0).
    pub intent_sigma_growth_m_s: Option<f64>,
    /// When the obstacle is there (DESIGN §3.10): a static polygon that exists only from
    /// `start` to `end`, as an airspace reservation does (default: always).
    pub time_window: Option<TimeWindowMsg>,
    /// More clearance than the UAV's safety distance this static polygon needs, metres
    /// (default 0; DESIGN §3.10).
    pub clearance_m: Option<f64>,
}

/// A span of time, seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(rename = "TimeWindow")]
pub struct TimeWindowMsg {
    /// From, seconds.
    pub start: f64,
    /// Until, seconds (after `start`).
    pub end: f64,
}

/// The UAV.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavMsg {
    /// Airspeed, m/s.
    pub speed: f64,
    /// Required clearance, metres.
    pub safety_distance: f64,
    /// Time at `global_path[0]` (default 0).
    pub start_time: Option<f64>,
    /// Heading change per waypoint allowed without penalty, degrees (default 120).
    pub max_turn_deg: Option<f64>,
    /// Closest two consecutive waypoints of a replanned answer may be, metres (default 1,
    /// 0 for no bound; DESIGN §5.3).
    pub min_waypoint_spacing_m: Option<f64>,
}

/// Filter tuning (DESIGN §3).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TrackingMsg {
    /// The process noise density q of every model, m²/s³ (default: per model, DESIGN §3.4).
    pub process_noise: Option<f64>,
    /// The measurement noise variance r, m² (default: each fix's own `sigma`, else estimated, DESIGN §3.3).
    pub measurement_noise: Option<f64>,
    /// The initial velocity variance p_v of the filters, m²/s².
    pub initial_velocity_variance: Option<f64>,
    /// The confidence k of the margin safety distance + k·σ (default 2, DESIGN §3.5).
    pub confidence: Option<f64>,
}

/// Planner preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PresetMsg {
    /// Tuned by measurement (BENCHMARKS.md).
    #[default]
    Default,
    /// The article's settings (DESIGN §5.2).
    Paper,
}

/// Chromosome coding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EncodingMsg {
    /// Fixed-point bits.
    Binary,
    /// Floating point.
    Real,
}

/// What to answer when the request's deadline comes before the plan is finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum OnDeadlineMsg {
    /// Answer 504 / DEADLINE_EXCEEDED.
    #[default]
    Fail,
    /// Stop searching before the deadline and answer the best safe path found by then.
    BestEffort,
}

/// Planner options; every value overrides the preset's.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlannerMsg {
    /// Preset (default `default`).
    pub preset: Option<PresetMsg>,
    /// RNG seed; drawn at random and returned when absent.
    pub seed: Option<u64>,
    /// Population size.
    pub population: Option<u32>,
    /// Generation limit.
    pub generations: Option<u32>,
    /// Initial crossover rate.
    pub crossover_rate: Option<f64>,
    /// Initial mutation rate.
    pub mutation_rate: Option<f64>,
    /// Simulated-annealing iterations.
    pub sa_iterations: Option<u32>,
    /// Initial annealing temperature.
    pub sa_temperature: Option<f64>,
    /// Interior waypoints per local path.
    pub waypoints: Option<u32>,
    /// Chromosome coding.
    pub encoding: Option<EncodingMsg>,
    /// Generations without improvement before stopping; 0 never stops early.
    pub stall_generations: Option<u32>,
    /// Wall-clock budget for the whole plan, ms.
    pub time_budget_ms: Option<u64>,
    /// What to answer when the request's deadline passes first (default `fail`).
    pub on_deadline: Option<OnDeadlineMsg>,
    /// With `previous_plan`: how much better (a fraction of flight time) a new path must be
    /// to replace the previous one (default 0.1).
    pub switch_margin: Option<f64>,
    /// With `previous_plan`: seconds ahead of the vehicle within which the previous path
    /// is kept as it is while it stays safe (default 1).
    pub commit_horizon_s: Option<f64>,
    /// Seconds from the start during which the margin safety distance + k·σ is kept
    /// (DESIGN §3.9; default: the whole horizon).
    pub hard_horizon_s: Option<f64>,
    /// The total collision risk allowed beyond the hard horizon (default 1e-3).
    pub max_risk: Option<f64>,
    /// Seconds the vehicle is taken to wait at the path's end after arriving (default 0).
    pub hold_after_arrival_s: Option<f64>,
}

/// The path the vehicle is flying now (DESIGN §5.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PreviousPlanMsg {
    /// As veer answered it, with its times: ≥ 2 points, times not decreasing.
    pub path: Vec<PathPointMsg>,
}

/// What became of the previous plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContinuityKindMsg {
    /// The answer is the previous path from where the vehicle is.
    Kept,
    /// The previous path was replaced (the reason says why).
    Switched,
    /// The previous path could not be compared (the reason says why).
    New,
}

/// Whether the answer keeps the previous plan, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuityMsg {
    /// Kept, switched or new.
    pub kind: ContinuityKindMsg,
    /// Why, as a class.
    pub cause: ContinuityCauseMsg,
    /// Why, in words a person reads (the statistics used are in it).
    pub reason: String,
}

/// Why the previous plan was kept or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContinuityCauseMsg {
    /// Kept: still safe, and no new path beats it by the switch margin.
    StillSafe,
    /// Kept: still safe, and the new search found no safe path.
    NothingBetter,
    /// Switched: a new path is faster by more than the switch margin.
    Faster,
    /// Switched: a new path passes every obstacle on the same side and is faster.
    Refined,
    /// Switched: it no longer keeps the new prediction's margins.
    Unsafe,
    /// Switched: it cannot be flown in this wind.
    Unflyable,
    /// New: it is not a path for this mission from here.
    NotComparable,
}

/// `POST /v1/plan` body.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    /// The global path, ≥ 2 waypoints.
    pub global_path: Vec<PointMsg>,
    /// Obstacles (default none).
    #[serde(default)]
    pub obstacles: Vec<ObstacleMsg>,
    /// Wind, m/s (default calm).
    pub wind: Option<PointMsg>,
    /// The UAV.
    pub uav: UavMsg,
    /// Filter tuning.
    pub tracking: Option<TrackingMsg>,
    /// Planner options.
    pub planner: Option<PlannerMsg>,
    /// The path the vehicle is flying now: kept unless a new one is better by
    /// `planner.switch_margin` or it is no longer safe (DESIGN §5.6).
    pub previous_plan: Option<PreviousPlanMsg>,
}

/// Plan outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StatusMsg {
    /// The global path is safe.
    Clear,
    /// A detour was spliced in.
    Replanned,
    /// No safe path exists or was found.
    Infeasible,
}

/// Where a waypoint comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceMsg {
    /// On the global path.
    Global,
    /// Part of a detour.
    Local,
}

/// A waypoint of the answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename = "PathPoint")]
pub struct PathPointMsg {
    /// East of the origin, metres.
    pub x: f64,
    /// North of the origin, metres.
    pub y: f64,
    /// Arrival time.
    pub t: f64,
    /// Whether the caller's global path (`global`) or a planned detour (`local`) put it there.
    pub source: SourceMsg,
}

/// Where a timed path is at time `t`, `(x, y)`: interpolated between its waypoints, held
/// at its ends; `None` for an empty path.
#[must_use]
pub fn position_at(path: &[PathPointMsg], t: f64) -> Option<(f64, f64)> {
    crate::geometry::polyline::position_at_time(path, t, |p| p.t, |p| Vec2::new(p.x, p.y))
        .map(|p| (p.x, p.y))
}

/// A predicted reference-point position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename = "PredictedPoint")]
pub struct PredictedPointMsg {
    /// Time, seconds.
    pub t: f64,
    /// East of the origin, metres.
    pub x: f64,
    /// North of the origin, metres.
    pub y: f64,
    /// √(largest eigenvalue of the position covariance).
    pub sigma: f64,
    /// Predicted heading change since the last observation, radians counter-clockwise: the
    /// polygon is turned by it about the reference point (maneuvering model; else 0).
    pub rotation: f64,
    /// 1-σ of that heading change, radians.
    pub rotation_sigma: f64,
}

/// Where a track's measurement noise came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseSourceMsg {
    /// The request gave it, as `tracking.measurement_noise`.
    Given,
    /// The observations' `sigma`.
    PerObservation,
    /// Estimated from the track's residuals.
    Estimated,
    /// Track too short to estimate: the documented default.
    Default,
}

/// The measurement noise a track was filtered with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeasurementNoiseMsg {
    /// 1-σ per axis, metres (the root of the mean variance over the track).
    pub sigma: f64,
    /// Where it came from.
    pub source: NoiseSourceMsg,
    /// Degrees of freedom of the estimate (`estimated` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dof: Option<u32>,
}

/// Motion class used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionClassMsg {
    /// Not moving.
    Static,
    /// Constant velocity.
    Linear,
    /// Maneuvering: predicted by the CTRA unscented Kalman filter (DESIGN §3.2).
    Maneuvering,
    /// Its declared timed path.
    Intent,
}

/// What was decided for one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "ObstacleResult")]
pub struct ObstacleResultMsg {
    /// Caller's id.
    pub id: String,
    /// Class used.
    pub motion: MotionClassMsg,
    /// Why, in words a person reads (the statistics used are in it).
    pub reason: String,
    /// The measurement noise used (tracked obstacles only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurement_noise: Option<MeasurementNoiseMsg>,
    /// Whether it threatened the global path.
    pub threat: bool,
    /// Smallest distance from the global path (negative: penetration depth).
    pub min_clearance_global: Option<f64>,
    /// Smallest distance from the returned path.
    pub min_clearance: Option<f64>,
    /// Predicted positions.
    pub predicted: Vec<PredictedPointMsg>,
    /// The collision risk the returned path runs against it (DESIGN §3.8): the expected
    /// number of times it comes within the safety distance, under veer's prediction, the
    /// hold at the end included (none when infeasible).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub risk: Option<f64>,
    /// When the largest part of that risk is run, seconds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub risk_peak_t: Option<f64>,
}

/// What an answer promises (DESIGN §3.9): the rule it was planned by and the risk its path
/// runs under it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Safety")]
pub struct SafetyMsg {
    /// The safety distance kept from every obstacle throughout, metres.
    pub safety_distance_m: f64,
    /// k of the margin safety distance + k·σ kept within the hard horizon.
    pub confidence: f64,
    /// How long after the start that margin was kept, seconds (at most the prediction
    /// horizon; none when the request could not be timed).
    pub hard_horizon_s: Option<f64>,
    /// How far ahead the predictions were trusted, seconds after the start.
    pub prediction_horizon_s: Option<f64>,
    /// The largest risk allowed beyond the hard horizon.
    pub max_risk: f64,
    /// How long the vehicle is taken to wait at the path's end, seconds.
    pub hold_after_arrival_s: f64,
    /// The path's total collision risk from the start, the hold included (none when
    /// infeasible): a bound on the chance of coming within the safety distance of any
    /// obstacle, under veer's prediction.
    pub risk: Option<f64>,
    /// The part of it the budget counts: moving obstacles beyond the hard horizon.
    pub risk_beyond_hard_horizon: Option<f64>,
    /// The path's total risk if it were flown to its end without asking again, the error
    /// growing to the horizon (`risk` itself under one tier; none when infeasible).
    pub risk_flown_blind: Option<f64>,
}

/// Why a GA stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReasonMsg {
    /// Generation limit.
    Generations,
    /// The best cost stopped improving for the stall limit of generations.
    Stall,
    /// Time budget.
    TimeBudget,
    /// The request's deadline or time budget stopped the search.
    Deadline,
}

/// Best and mean cost of one generation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename = "ConvergencePoint")]
pub struct ConvergencePointMsg {
    /// The generation, from 0.
    pub generation: u32,
    /// Best cost.
    pub best: f64,
    /// Mean cost.
    pub mean: f64,
}

/// One planned conflict window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "WindowResult")]
pub struct WindowMsg {
    /// Obstacles in it.
    pub obstacle_ids: Vec<String>,
    /// Where the detour leaves the path (P, DESIGN §5.1).
    pub entry: PointMsg,
    /// Where the detour rejoins the path (Q, DESIGN §5.1).
    pub exit: PointMsg,
    /// The operator's initial detour.
    pub initial_detour: Vec<PointMsg>,
    /// Generations run.
    pub generations: u32,
    /// First generation within 0.1 % of the final best.
    pub converged_at: u32,
    /// Why the GA stopped.
    pub stop_reason: StopReasonMsg,
    /// Cost evaluations.
    pub evaluations: u64,
    /// The GA's convergence curve.
    pub convergence: Vec<ConvergencePointMsg>,
}

/// `POST /v1/plan` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResponse {
    /// `clear`, `replanned` or `infeasible`.
    pub status: StatusMsg,
    /// The path (empty when infeasible).
    pub path: Vec<PathPointMsg>,
    /// Per-obstacle decisions.
    pub obstacles: Vec<ObstacleResultMsg>,
    /// Planned windows.
    pub windows: Vec<WindowMsg>,
    /// Path length.
    pub length: f64,
    /// Global path length.
    pub global_length: f64,
    /// Flight time of the path.
    pub flight_time: f64,
    /// Smallest obstacle distance along the path.
    pub min_clearance: Option<f64>,
    /// Seed used.
    pub seed: u64,
    /// Planning time, ms.
    pub elapsed_ms: f64,
    /// Why infeasible.
    pub reason: Option<String>,
    /// Obstacles that made it infeasible.
    pub conflicting_obstacles: Vec<String>,
    /// Numerical trouble worked around.
    pub warnings: Vec<String>,
    /// When infeasible: the best move there is, which does not keep every margin (DESIGN
    /// §5.5). Fly it rather than a path veer found unsafe, and ask again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub escape: Option<EscapeMsg>,
    /// With `previous_plan`: whether the answer keeps it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuity: Option<ContinuityMsg>,
    /// The rule the answer keeps and the risk its path runs.
    pub safety: SafetyMsg,
}

/// The escape move of an `infeasible` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EscapeMsg {
    /// From the start, timed.
    pub path: Vec<PathPointMsg>,
    /// How far ahead it was judged, seconds.
    pub horizon_s: f64,
    /// Its worst shortfall of clearance below the required margin, metres (0: it keeps
    /// every margin over the horizon, but no safe path was found from there).
    pub shortfall_m: f64,
    /// Its smallest distance to any obstacle, metres (negative: inside one).
    pub min_clearance_m: Option<f64>,
    /// The collision risk it runs over the horizon, by which it was chosen.
    pub risk: f64,
}

/// `POST /v1/predict` body.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictRequest {
    /// Obstacles with tracks.
    pub obstacles: Vec<ObstacleMsg>,
    /// Filter tuning.
    pub tracking: Option<TrackingMsg>,
    /// Times to predict at.
    pub times: Vec<f64>,
}

/// A filter estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimateMsg {
    /// Time of the estimate.
    pub t: Option<f64>,
    /// Names of the state components.
    pub labels: Vec<String>,
    /// The filter's state at the last fix (its model's variables, in the model's order).
    pub state: Vec<f64>,
    /// Covariance, row-major rows.
    pub covariance: Vec<Vec<f64>>,
}

/// Prediction for one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "ObstaclePrediction")]
pub struct ObstaclePredictionMsg {
    /// Caller's id.
    pub id: String,
    /// Class used.
    pub motion: MotionClassMsg,
    /// Why, in words a person reads (the statistics used are in it).
    pub reason: String,
    /// The measurement noise used (tracked obstacles only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurement_noise: Option<MeasurementNoiseMsg>,
    /// Current estimate.
    pub estimate: EstimateMsg,
    /// Predicted positions at the requested times.
    pub predicted: Vec<PredictedPointMsg>,
}

/// `POST /v1/predict` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictResponse {
    /// One entry per obstacle.
    pub obstacles: Vec<ObstaclePredictionMsg>,
    /// Numerical trouble worked around.
    pub warnings: Vec<String>,
}

/// One UAV of a fleet request.
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetUavMsg {
    /// The caller's id, unique in the fleet.
    pub id: String,
    /// Its global path, ≥ 2 waypoints.
    pub global_path: Vec<PointMsg>,
    /// Its speed, safety distance and start time.
    pub uav: UavMsg,
    /// Higher plans first (default 0; ties in request order).
    pub priority: Option<i64>,
    /// The radius of its body, metres (default 0): added to every separation it needs.
    pub footprint_radius_m: Option<f64>,
    /// The path it is flying now (DESIGN §5.6).
    pub previous_plan: Option<PreviousPlanMsg>,
    /// How much later than `uav.start_time` it may leave, seconds, when no detour keeps its
    /// separation (DESIGN §5.7; default none; not with `previous_plan`).
    pub max_delay_s: Option<f64>,
    /// The slowest it may fly, m/s, when no detour keeps its separation (DESIGN §5.7;
    /// default none: only `uav.speed`).
    pub min_speed: Option<f64>,
}

/// `POST /v1/fleet/plan` body (DESIGN §5.7).
#[serde_with::apply(Option => #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "present")])]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetPlanRequest {
    /// The UAVs, at least one.
    pub uavs: Vec<FleetUavMsg>,
    /// Obstacles every UAV avoids (may be empty).
    #[serde(default)]
    pub obstacles: Vec<ObstacleMsg>,
    /// Wind, m/s (default calm).
    pub wind: Option<PointMsg>,
    /// Filter tuning.
    pub tracking: Option<TrackingMsg>,
    /// Planner options, the same for every UAV (one seed for all).
    pub planner: Option<PlannerMsg>,
}

/// One UAV's answer in a fleet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "FleetUavResult")]
pub struct FleetUavResultMsg {
    /// Its id.
    pub id: String,
    /// Its place in the planning order (0 first).
    pub order: u32,
    /// Its plan, made against the obstacles and the UAVs planned before it.
    pub plan: PlanResponse,
    /// The later departure it was given, seconds (only when `max_delay_s` was used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_s: Option<f64>,
    /// The lower speed it was given, m/s (only when `min_speed` was used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

/// The closest two UAVs' final paths come, in time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeparationMsg {
    /// One UAV's id.
    pub a: String,
    /// The other's.
    pub b: String,
    /// Their smallest distance while both fly, metres (none when their flights do not
    /// overlap in time).
    pub min_distance_m: Option<f64>,
    /// When, seconds.
    pub t: Option<f64>,
    /// What they need: the sum of their safety distances and footprints, metres.
    pub required_m: f64,
    /// Why they cannot meet whatever their paths, when their altitude bands keep them apart
    /// (geographic fleets only): such a pair is not planned against each other.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clear_by_altitude: Option<String>,
}

/// `POST /v1/fleet/plan` answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetPlanResponse {
    /// One per UAV, in request order.
    pub uavs: Vec<FleetUavResultMsg>,
    /// Every pair's closest approach, closest first.
    pub separations: Vec<SeparationMsg>,
    /// Whether every pair keeps its required separation and no UAV is `infeasible`.
    pub deconflicted: bool,
    /// The seed every UAV was planned with.
    pub seed: u64,
    /// Wall time, ms.
    pub elapsed_ms: f64,
}
