//! What a plan answers: the outcome, the timed path, and per obstacle and per window what
//! was decided, predicted and searched. `Report` builds both answers, the planned one and
//! the `infeasible` one, from the same pieces.

use super::answer::{
    ObstacleReport, PlanOutput, SafetyReport, Status, TimedWaypoint, WindowReport,
};
use super::decision::Decision;
use super::field::ObstacleField;
use super::input::PlanInput;
use super::path_risk::{PathRisk, path_risk};
use super::planner::obstacle_field_for;
use super::rule::SafetyRule;
use super::spacing::too_close;
use super::splice::Source;
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::prediction::Prediction;

/// Why no safe path was found, and what was tried.
#[derive(Debug, Clone)]
pub(super) struct Refusal {
    /// The reason given to the caller.
    pub reason: String,
    /// Ids of the obstacles of the window that failed.
    pub conflicting: Vec<String>,
    /// The windows planned or tried so far.
    pub windows: Vec<WindowReport>,
}

impl Refusal {
    /// A failure before any window was tried.
    pub fn before_planning(reason: String) -> Self {
        Refusal {
            reason,
            conflicting: Vec::new(),
            windows: Vec::new(),
        }
    }
}

/// A safe path spliced from the global path and the planned windows.
#[derive(Debug, Clone)]
pub(super) struct Spliced {
    /// The path with its arrival times.
    pub path: Vec<TimedWaypoint>,
    /// The decision over that path.
    pub decision: Decision,
    /// The planned windows (empty: the global path was clear).
    pub windows: Vec<WindowReport>,
    /// The caller's waypoints that no safe detour could visit.
    pub skipped: Vec<Vec2>,
}

/// What every answer of one plan shares.
pub(super) struct Report<'a> {
    /// The request.
    pub input: &'a PlanInput,
    /// One per obstacle.
    pub predictions: &'a [Prediction],
    /// Length of the global path.
    pub global_length: Metres,
    /// The seed used.
    pub seed: u64,
    /// Numerical trouble worked around.
    pub warnings: Vec<String>,
}

impl Report<'_> {
    /// The answer for a safe path, judged against the global path's decision, with the risk
    /// it runs among `field`'s obstacles.
    pub fn planned(self, global: &Decision, spliced: Spliced, field: &ObstacleField) -> PlanOutput {
        let Spliced {
            path,
            decision,
            windows,
            skipped,
        } = spliced;
        let mut warnings = self.warnings.clone();
        warnings.extend(skipped.iter().map(|w| {
            format!(
                "waypoint ({:.3}, {:.3}) skipped: no safe detour visits it",
                w.x, w.y
            )
        }));
        if !windows.is_empty() {
            let spacing = self.input.min_waypoint_spacing;
            warnings.extend(too_close(&path, spacing).into_iter().map(|(i, d)| {
                format!(
                    "waypoints {i} and {} are {d:.3} m apart, closer than {spacing} m: no merge of them keeps every margin",
                    i + 1
                )
            }));
        }
        let t0 = self.input.start_time;
        let flight_time = path.last().map_or(t0, |w| w.t) - t0;
        let positions: Vec<Vec2> = path.iter().map(|p| p.position).collect();
        let min_clearance = decision
            .obstacles
            .iter()
            .map(|o| o.min_clearance)
            .reduce(Real::min);
        let timed: Vec<(Vec2, Seconds)> = path.iter().map(|w| (w.position, w.t)).collect();
        let risk = path_risk(field, &timed, field.rule.hold, t0);
        let risk_flown_blind = if field.rule.hard_horizon.is_finite() {
            // Two tiers judge the far error as it will be when the vehicle asks again; a
            // blind flight meets the error as it grows.
            let blind = SafetyRule {
                hard_horizon: Seconds::INFINITY,
                ..field.rule
            };
            let blind_field = obstacle_field_for(self.input, self.predictions, blind, field.t_end);
            path_risk(&blind_field, &timed, field.rule.hold, t0).total
        } else {
            risk.total
        };
        PlanOutput {
            // A kept previous detour has no window of its own, but is one.
            status: if windows.is_empty() && path.iter().all(|w| w.source == Source::Global) {
                Status::Clear
            } else {
                Status::Replanned
            },
            length: crate::geometry::polyline_length(&positions),
            obstacles: self.obstacles(global, Some((&decision, &risk)), t0 + flight_time),
            path,
            windows,
            global_length: self.global_length,
            flight_time,
            min_clearance,
            seed: self.seed,
            reason: None,
            conflicting_obstacles: Vec::new(),
            warnings,
            escape: None,
            continuity: None,
            safety: SafetyReport {
                rule: field.rule,
                prediction_horizon: Some(field.t_end - t0),
                risk: Some(risk),
                risk_flown_blind: Some(risk_flown_blind),
            },
        }
    }

    /// The `infeasible` answer; `global` is the global path's decision once it is known,
    /// `field` the obstacles once they are prepared.
    pub fn infeasible(
        self,
        global: Option<&Decision>,
        why: Refusal,
        field: Option<&ObstacleField>,
    ) -> PlanOutput {
        let Refusal {
            reason,
            conflicting,
            windows,
        } = why;
        let undecided = Decision {
            obstacles: Vec::new(),
            windows: Vec::new(),
        };
        let t_end = self.input.start_time + self.global_length / self.input.flight.speed;
        PlanOutput {
            status: Status::Infeasible,
            path: Vec::new(),
            obstacles: self.obstacles(global.unwrap_or(&undecided), None, t_end),
            windows,
            length: 0.0,
            global_length: self.global_length,
            flight_time: 0.0,
            min_clearance: None,
            seed: self.seed,
            reason: Some(reason),
            conflicting_obstacles: conflicting,
            warnings: self.warnings,
            escape: None,
            continuity: None,
            safety: SafetyReport {
                rule: self.input.rule(),
                prediction_horizon: field.map(|f| f.t_end - self.input.start_time),
                risk: None,
                risk_flown_blind: None,
            },
        }
    }

    /// Per obstacle: class, threat to the global path, clearances and risk along the answer,
    /// and the prediction sampled over the flight (one point for a static obstacle).
    fn obstacles(
        &self,
        global: &Decision,
        answer: Option<(&Decision, &PathRisk)>,
        t_end: Seconds,
    ) -> Vec<ObstacleReport> {
        let t0 = self.input.start_time;
        self.input
            .obstacles
            .iter()
            .zip(self.predictions)
            .enumerate()
            .map(|(i, (o, pred))| {
                let predicted = if pred.is_fixed() {
                    vec![pred.at(t0)]
                } else {
                    let steps = 40;
                    let dt = ((t_end - t0) / Real::from(steps)).max(0.0);
                    (0..=steps)
                        .map(|k| pred.at(t0 + dt * Real::from(k)))
                        .collect()
                };
                ObstacleReport {
                    id: o.id.clone(),
                    class: pred.class,
                    reason: pred.reason.clone(),
                    noise: pred.noise.clone(),
                    threat: global.obstacles.get(i).is_some_and(|d| d.threat),
                    min_clearance_global: global
                        .obstacles
                        .get(i)
                        .map_or(Real::INFINITY, |d| d.min_clearance),
                    min_clearance: answer
                        .and_then(|(d, _)| d.obstacles.get(i))
                        .map(|d| d.min_clearance),
                    predicted,
                    risk: answer.and_then(|(_, r)| r.obstacles.get(i)).copied(),
                }
            })
            .collect()
    }
}
