//! The planning pipeline (SPEC §1): predict, decide, and for each conflict window run the
//! avoidance operator and the GA, splice, and check the whole result again — a detour
//! delays the rest of the flight, which can create new conflicts with moving obstacles.

use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::cost::LocalProblem;
use super::decision::{ConflictWindow, decide};
use super::field::{FieldInput, ObstacleField};
use super::ga::{self, GaParams, GenerationStat, StopReason};
use super::operator::{avoidance_detours, refine};
use super::splice::{LabeledPoint, Source, simplify, splice};
use super::timing::Flight;
use crate::geometry::{Aabb, Polygon, point_at_arc_length, polyline_length};
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::prediction::{
    Motion, MotionClass, PredictedPosition, Prediction, Track, TrackingParams,
};

/// One obstacle of a validated request.
#[derive(Debug, Clone)]
pub struct ObstacleInput {
    /// Caller's id.
    pub id: String,
    /// World polygon without a track, else relative to the tracked reference point.
    pub polygon: Polygon,
    /// Observation history (may be empty).
    pub track: Track,
    /// Requested motion class.
    pub motion: Motion,
}

/// Planner settings after presets and overrides are resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerParams {
    /// The GA.
    pub ga: GaParams,
    /// Interior waypoints of each local path (raised when the operator needs more).
    pub waypoints: usize,
    /// Wall-clock budget for the whole plan.
    pub time_budget: Option<Duration>,
    /// RNG seed.
    pub seed: u64,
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
    /// Filter tuning.
    pub tracking: TrackingParams,
    /// Planner settings.
    pub planner: PlannerParams,
}

/// The outcome class (SPEC §6.1).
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
    /// Position.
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
    /// Why.
    pub reason: String,
    /// Whether it threatened the global path.
    pub threat: bool,
    /// Smallest distance from the global path (negative: penetration).
    pub min_clearance_global: Metres,
    /// Smallest distance from the returned path (`None` when infeasible).
    pub min_clearance: Option<Metres>,
    /// Predicted positions over the flight.
    pub predicted: Vec<PredictedPosition>,
}

/// One planned window.
#[derive(Debug, Clone)]
pub struct WindowReport {
    /// Ids of the obstacles in it.
    pub obstacle_ids: Vec<String>,
    /// P.
    pub entry: Vec2,
    /// Q.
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

/// Conflict-window rounds before giving up (each round plans one window).
const MAX_ROUNDS: usize = 24;
/// Attempts per window, each with P and Q moved further out.
const WIDENINGS: usize = 4;

/// Plans a validated request. `interrupt` is polled once per GA generation.
pub fn plan(
    input: &PlanInput,
    interrupt: &dyn Fn() -> Option<Interrupt>,
) -> Result<PlanOutput, Interrupt> {
    let started = Instant::now();
    let budget_end = input.planner.time_budget.map(|b| started + b);
    let global = &input.global_path;
    let global_length = polyline_length(global);
    let mut warnings = Vec::new();

    let predictions: Vec<Prediction> = input
        .obstacles
        .iter()
        .map(|o| {
            if o.track.is_empty() {
                Prediction::fixed(Vec2::zeros(), "no track")
            } else {
                Prediction::from_track(&o.track, o.motion, &input.tracking)
            }
        })
        .collect();
    for (o, p) in input.obstacles.iter().zip(&predictions) {
        warnings.extend(p.warnings.iter().map(|w| format!("obstacle {}: {w}", o.id)));
    }

    let base = Output {
        input,
        predictions: &predictions,
        global_length,
    };
    let global_times = match input.flight.arrival_times(global, input.start_time) {
        Ok(t) => t,
        Err(e) => {
            return Ok(base.infeasible(
                format!("global path {e}"),
                Vec::new(),
                None,
                Vec::new(),
                warnings,
            ));
        }
    };
    let global_time = global_times.last().copied().unwrap_or(input.start_time) - input.start_time;
    let horizon = (4.0 * global_time).max(global_time + 60.0);
    let inputs: Vec<FieldInput<'_>> = input
        .obstacles
        .iter()
        .zip(&predictions)
        .map(|(o, p)| FieldInput {
            polygon: &o.polygon,
            prediction: p,
            relative: !o.track.is_empty(),
        })
        .collect();
    let field = ObstacleField::new(
        &inputs,
        input.safety_distance,
        input.tracking.confidence,
        input.start_time,
        input.start_time + horizon,
    );

    let global_decision = decide(global, &global_times, &field, input.safety_distance);
    let mut rng = ChaCha8Rng::seed_from_u64(input.planner.seed);
    let mut working: Vec<LabeledPoint> = simplify(
        global
            .iter()
            .map(|p| LabeledPoint {
                position: *p,
                source: Source::Global,
            })
            .collect(),
    );
    let mut windows = Vec::new();
    let mut decision = global_decision.clone();
    let mut times = global_times.clone();
    let mut rounds = 0;
    while let Some(window) = decision.windows.first().cloned() {
        rounds += 1;
        let ids = |w: &ConflictWindow| {
            w.obstacles
                .iter()
                .map(|i| input.obstacles[*i].id.clone())
                .collect::<Vec<_>>()
        };
        if rounds > MAX_ROUNDS {
            let reason = "conflicts kept reappearing after replanning".to_string();
            return Ok(base.infeasible(
                reason,
                ids(&window),
                Some(&global_decision),
                windows,
                warnings,
            ));
        }
        let positions: Vec<Vec2> = working.iter().map(|p| p.position).collect();
        match plan_window(
            input, &field, &positions, &times, &window, &mut rng, budget_end, interrupt,
        )? {
            WindowResult::Planned {
                s_entry,
                s_exit,
                interior,
                report,
            } => {
                working = splice(&working, s_entry, s_exit, &interior);
                windows.push(WindowReport {
                    obstacle_ids: ids(&window),
                    ..report
                });
            }
            WindowResult::Failed { reason, report } => {
                if let Some(r) = report {
                    windows.push(WindowReport {
                        obstacle_ids: ids(&window),
                        ..r
                    });
                }
                return Ok(base.infeasible(
                    reason,
                    ids(&window),
                    Some(&global_decision),
                    windows,
                    warnings,
                ));
            }
        }
        let positions: Vec<Vec2> = working.iter().map(|p| p.position).collect();
        times = match input.flight.arrival_times(&positions, input.start_time) {
            Ok(t) => t,
            Err(e) => {
                let reason = format!("replanned path {e}");
                return Ok(base.infeasible(
                    reason,
                    ids(&window),
                    Some(&global_decision),
                    windows,
                    warnings,
                ));
            }
        };
        decision = decide(&positions, &times, &field, input.safety_distance);
    }

    let status = if windows.is_empty() {
        Status::Clear
    } else {
        Status::Replanned
    };
    // Never answer a degenerate plan, whatever led to it.
    if status == Status::Replanned && working.len() < 2 {
        return Ok(base.infeasible(
            "the replanned path collapsed to a point".into(),
            Vec::new(),
            Some(&global_decision),
            windows,
            warnings,
        ));
    }
    if status == Status::Clear {
        // `clear` answers the caller's own path, vertex for vertex (found by the
        // `grpc_decode` fuzz target: a nearly straight middle waypoint was dropped).
        working = global
            .iter()
            .map(|p| LabeledPoint {
                position: *p,
                source: Source::Global,
            })
            .collect();
        times = global_times;
    }
    let path: Vec<TimedWaypoint> = working
        .iter()
        .zip(&times)
        .map(|(p, t)| TimedWaypoint {
            position: p.position,
            t: *t,
            source: p.source,
        })
        .collect();
    let positions: Vec<Vec2> = path.iter().map(|p| p.position).collect();
    let flight_time = times.last().copied().unwrap_or(input.start_time) - input.start_time;
    let obstacles = base.reports(
        &global_decision,
        Some(&decision),
        input.start_time + flight_time,
    );
    let min_clearance = decision
        .obstacles
        .iter()
        .map(|o| o.min_clearance)
        .reduce(Real::min);
    Ok(PlanOutput {
        status,
        length: polyline_length(&positions),
        path,
        obstacles,
        windows,
        global_length,
        flight_time,
        min_clearance,
        seed: input.planner.seed,
        reason: None,
        conflicting_obstacles: Vec::new(),
        warnings,
    })
}

enum WindowResult {
    Planned {
        s_entry: Metres,
        s_exit: Metres,
        interior: Vec<Vec2>,
        report: WindowReport,
    },
    Failed {
        reason: String,
        report: Option<WindowReport>,
    },
}

#[allow(
    clippy::too_many_arguments,
    reason = "one call site; a struct would only rename them"
)]
fn plan_window(
    input: &PlanInput,
    field: &ObstacleField,
    path: &[Vec2],
    times: &[Seconds],
    window: &ConflictWindow,
    rng: &mut ChaCha8Rng,
    budget_end: Option<Instant>,
    interrupt: &dyn Fn() -> Option<Interrupt>,
) -> Result<WindowResult, Interrupt> {
    let total = polyline_length(path);
    let margin = input.safety_distance;
    let span = window.s_exit - window.s_entry;
    let mut last_report = None;
    let mut last_reason = String::from("no safe detour found");
    // A safe detour that doubles back behind P or beyond Q, kept while a wider window is
    // tried: its window began too close to the obstacles.
    let mut narrow: Option<(Vec2, Vec2, WindowResult)> = None;
    for attempt in 0..WIDENINGS {
        let widen = attempt as Real * (0.5 * span + 4.0 * margin + 0.02 * total);
        let s_entry = (window.s_entry - widen).max(0.0);
        let s_exit = (window.s_exit + widen).min(total);
        let (p, ip) = point_at_arc_length(path, s_entry);
        let (q, iq) = point_at_arc_length(path, s_exit);
        let t_p = time_at(path, times, s_entry);
        let dir_in = (s_entry > 0.0).then(|| direction(path, ip)).flatten();
        let dir_out = (s_exit < total).then(|| direction(path, iq)).flatten();

        if s_entry <= 0.0 && field.penetration(p, t_p, p, t_p) > 0.0 {
            return Ok(WindowResult::Failed {
                reason: "the start of the path is within the safety margin of an obstacle".into(),
                report: None,
            });
        }
        // The path comes back to where the window began (a loop): a detour from P to Q
        // would drop the loop, which is no detour (found by the `grpc_decode` fuzz target:
        // a replanned "path" of one point).
        if (q - p).norm() <= 1e-6 * total.max(1.0) {
            last_reason =
                "the path returns to the same point across a conflict window (a loop)".into();
            if s_entry <= 0.0 && s_exit >= total {
                break;
            }
            continue;
        }
        let static_end_blocked = field
            .obstacles
            .iter()
            .filter(|o| !o.is_moving())
            .any(|o| o.polygon.distance_to_point(q) < o.max_margin());
        if s_exit >= total && static_end_blocked {
            return Ok(WindowResult::Failed {
                reason: "the end of the path is within the safety margin of an obstacle".into(),
                report: None,
            });
        }

        let bounds = window_bounds(
            field,
            &window.obstacles,
            p,
            q,
            t_p,
            input,
            (s_exit - s_entry).max(1e-3),
        );
        let mut problem = LocalProblem {
            p,
            q,
            t_p,
            dir_in,
            dir_out,
            flight: input.flight,
            max_turn: input.max_turn_deg.to_radians(),
            field,
            bounds,
            turn_weight: (q - p).norm() / input.flight.speed,
        };
        let (detours, operator_evals) = avoidance_detours(&problem);
        // The bounding box must hold the seeds, or the GA could not represent them.
        let seed_box = detours
            .iter()
            .flat_map(|d| d.waypoints.iter())
            .fold(problem.bounds, |b, w| b.union(&Aabb::of_segment(*w, *w)));
        problem.bounds = seed_box;
        let n = detours
            .iter()
            .map(|d| d.waypoints.len())
            .max()
            .unwrap_or(0)
            .max(input.planner.waypoints);
        let seeds: Vec<Vec<Vec2>> = detours
            .iter()
            .map(|d| resample(&d.waypoints, p, q, n))
            .collect();
        let best_detour = detours
            .iter()
            .min_by(|a, b| a.evaluation.cost.total_cmp(&b.evaluation.cost))
            .map(|d| d.waypoints.clone())
            .unwrap_or_default();

        let mut interrupted = None;
        let outcome = ga::run(&problem, &seeds, n, &input.planner.ga, rng, || {
            if let Some(i) = interrupt() {
                interrupted = Some(i);
                return Some(StopReason::Deadline);
            }
            if budget_end.is_some_and(|end| Instant::now() >= end) {
                return Some(StopReason::TimeBudget);
            }
            None
        });
        if let Some(i) = interrupted {
            return Err(i);
        }
        // Polish the GA's best with the minimum search: the GA finds the basin, the
        // parabolic search finds its bottom (and drops waypoints the GA left redundant).
        let mut outcome = outcome;
        let polish_evals = refine(&problem, &mut outcome.waypoints);
        outcome.evaluation = problem.evaluate(&outcome.waypoints);
        // The answer is never worse than the operator's own detour: the binary coding can
        // only approximate a seed that hugs the margin, and a quantised seed may be unsafe.
        if let Some(d) = detours
            .iter()
            .min_by(|a, b| a.evaluation.cost.total_cmp(&b.evaluation.cost))
            && d.evaluation.cost < outcome.evaluation.cost
        {
            outcome.waypoints = d.waypoints.clone();
            outcome.evaluation = d.evaluation;
        }
        let report = WindowReport {
            obstacle_ids: Vec::new(),
            entry: p,
            exit: q,
            initial_detour: best_detour,
            generations: outcome.curve.len() as u32,
            converged_at: outcome.converged_at,
            stop_reason: outcome.stop_reason,
            evaluations: outcome.evaluations + operator_evals + polish_evals,
            convergence: outcome.curve.clone(),
        };
        if outcome.evaluation.is_safe() {
            let whole = s_entry <= 0.0 && s_exit >= total;
            if narrow.is_none()
                && attempt + 1 < WIDENINGS
                && !whole
                && outcome.stop_reason != StopReason::TimeBudget
                && doubles_back(p, q, &outcome.waypoints)
            {
                narrow = Some((
                    p,
                    q,
                    WindowResult::Planned {
                        s_entry,
                        s_exit,
                        interior: outcome.waypoints,
                        report,
                    },
                ));
                continue;
            }
            // Keep the narrow window's answer if it is no worse over this wider window.
            if let Some((
                np,
                nq,
                WindowResult::Planned {
                    s_entry: ns_entry,
                    s_exit: ns_exit,
                    interior: ninterior,
                    report: nreport,
                },
            )) = narrow.take()
            {
                let mut as_wide = vertices_between(path, s_entry, ns_entry);
                as_wide.push(np);
                as_wide.extend_from_slice(&ninterior);
                as_wide.push(nq);
                as_wide.extend(vertices_between(path, ns_exit, s_exit));
                if problem.evaluate(&as_wide).cost <= outcome.evaluation.cost {
                    return Ok(WindowResult::Planned {
                        s_entry: ns_entry,
                        s_exit: ns_exit,
                        interior: ninterior,
                        report: nreport,
                    });
                }
            }
            return Ok(WindowResult::Planned {
                s_entry,
                s_exit,
                interior: outcome.waypoints,
                report,
            });
        }
        if let Some((_, _, planned)) = narrow.take() {
            return Ok(planned);
        }
        if outcome.stop_reason == StopReason::TimeBudget {
            last_reason = "the time budget ran out before a safe detour was found".into();
            last_report = Some(report);
            break;
        }
        last_report = Some(report);
        if s_entry <= 0.0 && s_exit >= total {
            break;
        }
    }
    if let Some((_, _, planned)) = narrow {
        return Ok(planned);
    }
    Ok(WindowResult::Failed {
        reason: last_reason,
        report: last_report,
    })
}

/// Whether a local path looks like its window began too close to the obstacles: it goes
/// back behind P or on beyond Q along P → Q, or it is more than 1.5 times as long as PQ.
fn doubles_back(p: Vec2, q: Vec2, interior: &[Vec2]) -> bool {
    let d = q - p;
    let len = d.norm();
    if len <= 1e-9 {
        return false;
    }
    let u = d / len;
    let mut detour = 0.0;
    let mut prev = p;
    for w in interior.iter().chain(std::iter::once(&q)) {
        detour += (w - prev).norm();
        prev = *w;
    }
    detour > 1.5 * len
        || interior.iter().any(|w| {
            let s = (w - p).dot(&u);
            s < 0.0 || s > len
        })
}

/// The path's vertices strictly between arc lengths `a` and `b`.
fn vertices_between(path: &[Vec2], a: Metres, b: Metres) -> Vec<Vec2> {
    let mut out = Vec::new();
    let mut s = 0.0;
    for (i, v) in path.iter().enumerate() {
        if i > 0 {
            s += (path[i] - path[i - 1]).norm();
        }
        if s > a && s < b {
            out.push(*v);
        }
    }
    out
}

/// The box waypoints may use: P, Q and the window's inflated obstacles while the UAV could
/// be near them, with room to go around.
fn window_bounds(
    field: &ObstacleField,
    obstacles: &[usize],
    p: Vec2,
    q: Vec2,
    t_p: Seconds,
    input: &PlanInput,
    span: Metres,
) -> Aabb {
    let mut b = Aabb::of_segment(p, q);
    let t_span = span / input.flight.speed;
    for &i in obstacles {
        let o = &field.obstacles[i];
        for k in 0..=4 {
            let (poly, m) = o.at(t_p + t_span * 2.0 * Real::from(k) / 4.0);
            if m.is_finite() && m < 1e9 {
                b = b.union(&poly.aabb().expanded(m));
            }
        }
    }
    let size = (b.max - b.min).norm();
    b.expanded((0.25 * size).max(4.0 * input.safety_distance).max(1e-3))
}

/// Exactly `n` interior points along P → `seed` → Q: the seed's own points, plus points
/// added at the middle of the longest legs.
fn resample(seed: &[Vec2], p: Vec2, q: Vec2, n: usize) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = std::iter::once(p)
        .chain(seed.iter().copied())
        .chain(std::iter::once(q))
        .collect();
    while pts.len() < n + 2 {
        let (i, _) = pts
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i, (w[1] - w[0]).norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0));
        let mid = (pts[i] + pts[i + 1]) * 0.5;
        pts.insert(i + 1, mid);
    }
    pts[1..pts.len() - 1].to_vec()
}

fn direction(path: &[Vec2], segment: usize) -> Option<Vec2> {
    let d = path.get(segment + 1)? - path.get(segment)?;
    let len = d.norm();
    (len > 0.0).then(|| d / len)
}

/// Arrival time at arc length `s`, interpolated along its segment.
fn time_at(path: &[Vec2], times: &[Seconds], s: Metres) -> Seconds {
    let mut acc = 0.0;
    for (i, w) in path.windows(2).enumerate() {
        let len = (w[1] - w[0]).norm();
        if s <= acc + len {
            let f = if len > 0.0 {
                ((s - acc) / len).clamp(0.0, 1.0)
            } else {
                0.0
            };
            return times[i] + (times[i + 1] - times[i]) * f;
        }
        acc += len;
    }
    times.last().copied().unwrap_or(0.0)
}

struct Output<'a> {
    input: &'a PlanInput,
    predictions: &'a [Prediction],
    global_length: Metres,
}

impl Output<'_> {
    fn reports(
        &self,
        global: &super::decision::Decision,
        final_decision: Option<&super::decision::Decision>,
        t_end: Seconds,
    ) -> Vec<ObstacleReport> {
        let t0 = self.input.start_time;
        self.input
            .obstacles
            .iter()
            .zip(self.predictions)
            .enumerate()
            .map(|(i, (o, pred))| {
                let predicted = if pred.class == MotionClass::Static {
                    vec![pred.at(t0)]
                } else {
                    let steps = 40;
                    let dt = ((t_end - t0) / Real::from(steps)).max(0.0);
                    (0..=steps)
                        .map(|k| pred.at(t0 + dt * Real::from(k)))
                        .collect()
                };
                let predicted = if o.track.is_empty() {
                    // World-coordinate polygon: report its centroid as the reference point.
                    let c = o.polygon.centroid();
                    predicted
                        .into_iter()
                        .map(|p| PredictedPosition { position: c, ..p })
                        .collect()
                } else {
                    predicted
                };
                ObstacleReport {
                    id: o.id.clone(),
                    class: pred.class,
                    reason: pred.reason.clone(),
                    threat: global.obstacles.get(i).is_some_and(|d| d.threat),
                    min_clearance_global: global
                        .obstacles
                        .get(i)
                        .map_or(Real::INFINITY, |d| d.min_clearance),
                    min_clearance: final_decision
                        .and_then(|d| d.obstacles.get(i))
                        .map(|d| d.min_clearance),
                    predicted,
                }
            })
            .collect()
    }

    fn infeasible(
        &self,
        reason: String,
        conflicting: Vec<String>,
        global: Option<&super::decision::Decision>,
        windows: Vec<WindowReport>,
        warnings: Vec<String>,
    ) -> PlanOutput {
        let empty = super::decision::Decision {
            obstacles: Vec::new(),
            windows: Vec::new(),
        };
        let t_end = self.input.start_time + self.global_length / self.input.flight.speed;
        PlanOutput {
            status: Status::Infeasible,
            path: Vec::new(),
            obstacles: self.reports(global.unwrap_or(&empty), None, t_end),
            windows,
            length: 0.0,
            global_length: self.global_length,
            flight_time: 0.0,
            min_clearance: None,
            seed: self.input.planner.seed,
            reason: Some(reason),
            conflicting_obstacles: conflicting,
            warnings,
        }
    }
}
