//! What a plan answers, in the core's own types: the outcome, the timed path, per obstacle
//! and per window what was decided, predicted and searched, the escape of an `infeasible`
//! answer and what became of the previous plan. A leaf: it names no step of the pipeline.

use super::ga::{GenerationStat, StopReason};
use super::path_risk::{ObstacleRisk, PathRisk};
use super::rule::SafetyRule;
use super::splice::Source;
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::prediction::{MeasurementNoise, MotionClass, PredictedPosition};

/// The outcome class (DESIGN §6.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Nothing threatens the global path.
    Clear,
    /// A safe detour was spliced in.
    Replanned,
    /// No safe path was found.
    Infeasible,
}

/// A waypoint of the answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedWaypoint {
    /// Where, in the local frame.
    pub position: Vec2,
    /// Arrival time.
    pub t: Seconds,
    /// Global or local.
    pub source: Source,
}

/// What was decided and predicted for one obstacle.
#[derive(Debug, Clone)]
pub struct ObstacleReport {
    /// Caller's id.
    pub id: String,
    /// Class used.
    pub class: MotionClass,
    /// Why, in words a person reads (the statistics used are in it).
    pub reason: String,
    /// The measurement noise its track was filtered with.
    pub noise: Option<MeasurementNoise>,
    /// Whether it threatened the global path.
    pub threat: bool,
    /// Smallest distance from the global path (negative: penetration).
    pub min_clearance_global: Metres,
    /// Smallest distance from the returned path (`None` when infeasible).
    pub min_clearance: Option<Metres>,
    /// Predicted positions over the flight.
    pub predicted: Vec<PredictedPosition>,
    /// The collision risk the returned path runs against it (`None` when infeasible).
    pub risk: Option<ObstacleRisk>,
}

/// One planned window.
#[derive(Debug, Clone)]
pub struct WindowReport {
    /// Ids of the obstacles in it.
    pub obstacle_ids: Vec<String>,
    /// Where the detour leaves the path (P, DESIGN §5.1).
    pub entry: Vec2,
    /// Where the detour rejoins the path (Q, DESIGN §5.1).
    pub exit: Vec2,
    /// The operator's best initial detour (interior points).
    pub initial_detour: Vec<Vec2>,
    /// Generations run.
    pub generations: u32,
    /// First generation within 0.1 % of the final best.
    pub converged_at: u32,
    /// Why the GA stopped.
    pub stop_reason: StopReason,
    /// Cost evaluations (operator and GA).
    pub evaluations: u64,
    /// Best and mean cost per generation.
    pub convergence: Vec<GenerationStat>,
}

/// The planner's answer.
#[derive(Debug, Clone)]
pub struct PlanOutput {
    /// Outcome class.
    pub status: Status,
    /// The path (empty when infeasible).
    pub path: Vec<TimedWaypoint>,
    /// Per-obstacle decisions and predictions.
    pub obstacles: Vec<ObstacleReport>,
    /// Planned windows.
    pub windows: Vec<WindowReport>,
    /// Length of `path`.
    pub length: Metres,
    /// Length of the global path.
    pub global_length: Metres,
    /// Flight time of `path`.
    pub flight_time: Seconds,
    /// Smallest obstacle distance along `path`.
    pub min_clearance: Option<Metres>,
    /// The seed used.
    pub seed: u64,
    /// Why it is infeasible.
    pub reason: Option<String>,
    /// Obstacles that made it infeasible.
    pub conflicting_obstacles: Vec<String>,
    /// Numerical trouble worked around.
    pub warnings: Vec<String>,
    /// When infeasible: the best move there is (DESIGN §5.5).
    pub escape: Option<Escape>,
    /// With a previous plan: whether the answer keeps it (DESIGN §5.6).
    pub continuity: Option<Continuity>,
    /// The rule the answer keeps and the risk its path runs.
    pub safety: SafetyReport,
}

/// What an answer promises (DESIGN §3.9): the rule it was planned by, over which horizon,
/// and the collision risk its path runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyReport {
    /// The rule.
    pub rule: SafetyRule,
    /// How far ahead predictions were trusted, seconds from the start (`None` when the
    /// request could not be timed).
    pub prediction_horizon: Option<Seconds>,
    /// The risk of the returned path, the hold at its end included (`None` when
    /// infeasible).
    pub risk: Option<PathRisk>,
    /// The same path's total risk if it were flown to its end without asking again: the
    /// error growing to the horizon, as under one tier (`None` when infeasible).
    pub risk_flown_blind: Option<Real>,
}

impl SafetyReport {
    /// How long the hard tier lasted, seconds from the start: the rule's hard horizon, at
    /// most the prediction horizon.
    #[must_use]
    pub fn hard_horizon(&self) -> Option<Seconds> {
        let h = self.rule.hard_horizon;
        match self.prediction_horizon {
            Some(p) => Some(h.min(p)),
            None => h.is_finite().then_some(h),
        }
    }
}

/// The best move the vehicle has when no safe path is known.
#[derive(Debug, Clone)]
pub struct Escape {
    /// From the start, timed; `local` waypoints.
    pub path: Vec<TimedWaypoint>,
    /// How far ahead it was judged, seconds.
    pub horizon: Seconds,
    /// The worst shortfall of clearance below the required margin along it (0: it keeps
    /// every margin over the horizon, though no safe path goes on from there).
    pub shortfall: Metres,
    /// The smallest distance to any obstacle along it (negative: inside one).
    pub min_clearance: Metres,
    /// The collision risk it runs over the horizon (DESIGN §5.5).
    pub risk: Real,
}

/// What became of the previous plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContinuityKind {
    /// The answer is the previous path from where the vehicle is.
    Kept,
    /// The previous path was replaced.
    Switched,
    /// The previous path could not be compared with a new one.
    New,
}

/// Why the previous plan was kept or not, for a client to act on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContinuityCause {
    /// Kept: still safe, and no new path beats it by the switch margin.
    StillSafe,
    /// Kept: still safe, and the new search found no safe path.
    NothingBetter,
    /// Switched: a new path is faster by more than the switch margin.
    Faster,
    /// Switched: a new path passes every obstacle on the same side and is faster by more
    /// than `continuity::REFINE_MARGIN`.
    Refined,
    /// Switched: the previous path no longer keeps the new prediction's margins.
    Unsafe,
    /// Switched: the previous path cannot be flown in this wind.
    Unflyable,
    /// New: the previous path is not a path for this mission from here.
    NotComparable,
}

impl ContinuityCause {
    /// What the cause makes of the previous plan.
    #[must_use]
    pub fn kind(self) -> ContinuityKind {
        match self {
            ContinuityCause::StillSafe | ContinuityCause::NothingBetter => ContinuityKind::Kept,
            ContinuityCause::Faster
            | ContinuityCause::Refined
            | ContinuityCause::Unsafe
            | ContinuityCause::Unflyable => ContinuityKind::Switched,
            ContinuityCause::NotComparable => ContinuityKind::New,
        }
    }
}

/// Whether the answer keeps the previous plan, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuity {
    /// Kept, switched or new.
    pub kind: ContinuityKind,
    /// Why, as a class.
    pub cause: ContinuityCause,
    /// Why, in words.
    pub reason: String,
}

impl Continuity {
    /// The same, said of an answer whose first `horizon` seconds are the previous path's.
    pub(super) fn committed(self, horizon: Seconds) -> Self {
        Continuity {
            reason: format!(
                "{}; its first {horizon:.1} s kept as committed",
                self.reason
            ),
            ..self
        }
    }
}
