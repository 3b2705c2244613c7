//! What a plan is asked: the validated request in domain types, the planner settings with
//! every default and preset resolved, and how the caller bounds the run.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::ga::GaParams;
use super::rule::SafetyRule;
use super::splice::Source;
use super::timing::Flight;
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::prediction::{ObstacleInput, TrackingParams};

/// Default interior waypoints per local path.
pub const DEFAULT_WAYPOINTS: u32 = 3;
/// Default time budget per plan, ms: far above what either preset needs on the article's
/// scenarios, so that it only bounds pathological requests.
pub const DEFAULT_TIME_BUDGET_MS: u64 = 10_000;
/// Default heading change per waypoint without penalty, degrees.
pub const DEFAULT_MAX_TURN_DEG: Real = 120.0;
/// Share of the time left before the deadline that a `best_effort` plan may search; the rest
/// is kept for the splice and for sending the answer.
pub const BEST_EFFORT_SHARE: f64 = 0.8;

/// What a passed deadline does to a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnDeadline {
    /// The plan fails with [`Interrupt::DeadlineExceeded`].
    #[default]
    Fail,
    /// The search stops early enough to answer the best safe path found by then.
    BestEffort,
}

/// Planner settings after presets, defaults and overrides are resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerParams {
    /// The GA.
    pub ga: GaParams,
    /// Interior waypoints of each local path (raised when the operator needs more).
    pub waypoints: usize,
    /// Wall-clock budget for the whole plan.
    pub time_budget: Duration,
    /// What a passed deadline does.
    pub on_deadline: OnDeadline,
    /// The caller's RNG seed; without one the front end draws a seed and reports it.
    pub seed: Option<u64>,
    /// How much better a new path must be to replace the previous plan (fraction of
    /// flight time).
    pub switch_margin: Real,
    /// How far ahead of the vehicle, seconds, the previous path is kept as it is while it
    /// stays safe.
    pub commit_horizon: Seconds,
    /// How long from the start the hard tier lasts, seconds (DESIGN §3.9).
    pub hard_horizon: Seconds,
    /// The total collision risk allowed beyond it.
    pub max_risk: Real,
    /// How long the vehicle waits at the path's end after arriving, as the rule counts it.
    pub hold_after_arrival: Seconds,
}

/// The default of [`PlannerParams::switch_margin`] (DESIGN §5.6).
pub const DEFAULT_SWITCH_MARGIN: Real = 0.1;
/// The default of [`PlannerParams::commit_horizon`], seconds (DESIGN §5.6).
pub const DEFAULT_COMMIT_HORIZON_S: Seconds = 1.0;
/// The largest [`PlannerParams::commit_horizon`] accepted, seconds.
pub const MAX_COMMIT_HORIZON_S: Seconds = 60.0;

impl PlannerParams {
    /// When the search must stop, for a plan started at `started` under `deadline`: the time
    /// budget, and for [`OnDeadline::BestEffort`] also [`BEST_EFFORT_SHARE`] of the time
    /// left before the deadline, so that the answer is never late.
    #[must_use]
    pub fn search_end(&self, started: Instant, deadline: Option<Instant>) -> Instant {
        let mut budget = self.time_budget;
        if self.on_deadline == OnDeadline::BestEffort
            && let Some(deadline) = deadline
        {
            let left = deadline.saturating_duration_since(started);
            budget = budget.min(Duration::from_secs_f64(
                left.as_secs_f64() * BEST_EFFORT_SHARE,
            ));
        }
        started + budget
    }
}

/// A validated plan request in domain types.
#[derive(Debug, Clone)]
pub struct PlanInput {
    /// The global path, ≥ 2 points.
    pub global_path: Vec<Vec2>,
    /// The obstacles.
    pub obstacles: Vec<ObstacleInput>,
    /// Airspeed and wind.
    pub flight: Flight,
    /// Required clearance, metres.
    pub safety_distance: Metres,
    /// Time at `global_path[0]`.
    pub start_time: Seconds,
    /// Heading change per waypoint allowed without penalty, degrees.
    pub max_turn_deg: Real,
    /// Closest two consecutive waypoints of a replanned answer may be (0: no bound).
    pub min_waypoint_spacing: Metres,
    /// Filter tuning.
    pub tracking: TrackingParams,
    /// Planner settings.
    pub planner: PlannerParams,
    /// The path the vehicle is flying now, timed, with its labels.
    pub previous: Option<Vec<(Vec2, Seconds, Source)>>,
}

impl PlanInput {
    /// The safety rule this request is planned by (DESIGN §3.9).
    #[must_use]
    pub fn rule(&self) -> SafetyRule {
        SafetyRule {
            safety_distance: self.safety_distance,
            confidence: self.tracking.confidence,
            hard_horizon: self.planner.hard_horizon,
            max_risk: self.planner.max_risk,
            hold: self.planner.hold_after_arrival,
        }
    }
}

/// Why planning stopped before it finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Interrupt {
    /// The request's deadline passed.
    #[error("deadline exceeded")]
    DeadlineExceeded,
    /// The caller went away.
    #[error("cancelled")]
    Cancelled,
}

/// How the caller bounds one plan: when it must be answered, and whether anyone still waits.
#[derive(Debug, Clone, Copy, Default)]
pub struct Control<'a> {
    /// The request's deadline.
    pub deadline: Option<Instant>,
    /// Set when the caller went away.
    pub cancelled: Option<&'a AtomicBool>,
}

impl Control<'_> {
    /// No deadline, never cancelled: offline use.
    #[must_use]
    pub fn none() -> Self {
        Control::default()
    }

    /// Whether the run must stop now; polled once per GA generation.
    #[must_use]
    pub fn interrupt(&self) -> Option<Interrupt> {
        if self.cancelled.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Some(Interrupt::Cancelled);
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Some(Interrupt::DeadlineExceeded);
        }
        None
    }
}
