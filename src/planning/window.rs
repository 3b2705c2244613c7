//! One conflict window planned (DESIGN §5): P and Q on the working path, the avoidance
//! operator's seeds, the GA, the polish by the minimum search; and when the detour shows
//! that P and Q sat too close to the obstacles, the same window again with P and Q moved
//! out, up to [`WIDENINGS`] attempts.

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use super::cost::LocalProblem;
use super::decision::ConflictWindow;
use super::field::ObstacleField;
use super::ga::{self, StopReason};
use super::input::{Control, Interrupt, PlanInput};
use super::operator::{avoidance_detours, refine};
use super::report::WindowReport;
use super::visibility;
use crate::geometry::Aabb;
use crate::geometry::polyline::{
    locate_arc_length, polyline_length, resample, segment_direction, vertices_between,
};
use crate::math::{Metres, Real, Seconds, Vec2};

/// Attempts per window, each with P and Q moved further out.
pub(super) const WIDENINGS: usize = 4;

/// Time step (s) of the check that the path's end is blocked until the horizon: a gap
/// shorter than this is no arrival a detour could aim for.
const END_CHECK_STEP: Seconds = 0.02;

/// A window's safe detour, ready to splice.
#[derive(Debug, Clone)]
pub(super) struct PlannedWindow {
    /// Arc length of P on the working path.
    pub s_entry: Metres,
    /// Arc length of Q on the working path.
    pub s_exit: Metres,
    /// The detour's interior waypoints, P and Q excluded.
    pub interior: Vec<Vec2>,
    /// What was searched (its `obstacle_ids` are filled in by the caller).
    pub report: WindowReport,
}

/// How a window ended.
#[derive(Debug, Clone)]
pub(super) enum WindowResult {
    /// A safe detour.
    Planned(PlannedWindow),
    /// None was found.
    Failed {
        /// Why, for the caller.
        reason: String,
        /// The last search, if any ran.
        report: Option<WindowReport>,
    },
}

/// The working path a window lies on, with the UAV's arrival time at each vertex.
#[derive(Debug, Clone, Copy)]
pub(super) struct TimedPath<'a> {
    /// Vertices.
    pub positions: &'a [Vec2],
    /// Arrival times, one per vertex.
    pub times: &'a [Seconds],
}

/// What every window of one plan shares.
pub(super) struct WindowPlanner<'a> {
    /// The request.
    pub input: &'a PlanInput,
    /// The obstacles, prepared.
    pub field: &'a ObstacleField,
    /// When the search must stop (the time budget, or best effort before the deadline).
    pub search_end: Instant,
    /// The caller's deadline and cancellation.
    pub control: &'a Control<'a>,
}

/// One attempt over one choice of P and Q.
enum Attempt<'a> {
    /// The start or the end of the path is blocked: no wider window can help.
    Hopeless(String),
    /// P and Q coincide: the path loops back across the window.
    Loop,
    /// The GA ran.
    Searched(Box<Search<'a>>),
}

/// A finished search over one choice of P and Q.
struct Search<'a> {
    planned: PlannedWindow,
    /// The local problem it solved, to judge other detours over the same P and Q.
    problem: LocalProblem<'a>,
    cost: Real,
    safe: bool,
}

impl WindowPlanner<'_> {
    /// Plans `window` of `path`. A safe detour that doubles back behind P or beyond Q is
    /// kept while a wider window is tried: its window began too close to the obstacles.
    pub fn plan(
        &self,
        path: TimedPath<'_>,
        window: &ConflictWindow,
        rng: &mut ChaCha8Rng,
    ) -> Result<WindowResult, Interrupt> {
        let total = polyline_length(path.positions);
        let margin = self.input.safety_distance;
        let span = window.s_exit - window.s_entry;
        let mut last_report = None;
        let mut last_reason = String::from("no safe detour found");
        let mut narrow: Option<PlannedWindow> = None;
        for attempt in 0..WIDENINGS {
            let widen = attempt as Real * (0.5 * span + 4.0 * margin + 0.02 * total);
            let s_entry = (window.s_entry - widen).max(0.0);
            let s_exit = (window.s_exit + widen).min(total);
            let whole = s_entry <= 0.0 && s_exit >= total;
            let search = match self.attempt(path, window, s_entry, s_exit, rng)? {
                Attempt::Hopeless(reason) => {
                    return Ok(WindowResult::Failed {
                        reason,
                        report: None,
                    });
                }
                Attempt::Loop => {
                    last_reason =
                        "the path returns to the same point across a conflict window (a loop)"
                            .into();
                    if whole {
                        break;
                    }
                    continue;
                }
                Attempt::Searched(search) => *search,
            };
            let stop_reason = search.planned.report.stop_reason;
            if search.safe {
                let planned = &search.planned;
                if narrow.is_none()
                    && attempt + 1 < WIDENINGS
                    && !whole
                    && stop_reason != StopReason::TimeBudget
                    && doubles_back(planned.report.entry, planned.report.exit, &planned.interior)
                {
                    narrow = Some(search.planned);
                    continue;
                }
                // Keep the narrow window's answer if it is no worse over this wider window.
                if let Some(n) = narrow.take()
                    && search.costs_no_less_than(&n, path.positions)
                {
                    return Ok(WindowResult::Planned(n));
                }
                return Ok(WindowResult::Planned(search.planned));
            }
            if let Some(n) = narrow.take() {
                return Ok(WindowResult::Planned(n));
            }
            last_report = Some(search.planned.report);
            if stop_reason == StopReason::TimeBudget {
                last_reason = "the time budget ran out before a safe detour was found".into();
                break;
            }
            if whole {
                break;
            }
        }
        if let Some(n) = narrow {
            return Ok(WindowResult::Planned(n));
        }
        Ok(WindowResult::Failed {
            reason: last_reason,
            report: last_report,
        })
    }

    /// Seeds with the operator, runs the GA and polishes its best, over P and Q at arc
    /// lengths `s_entry` and `s_exit`.
    fn attempt(
        &self,
        path: TimedPath<'_>,
        window: &ConflictWindow,
        s_entry: Metres,
        s_exit: Metres,
        rng: &mut ChaCha8Rng,
    ) -> Result<Attempt<'_>, Interrupt> {
        let input = self.input;
        let field = self.field;
        let total = polyline_length(path.positions);
        let entry = locate_arc_length(path.positions, s_entry);
        let exit = locate_arc_length(path.positions, s_exit);
        let (p, q) = (entry.point, exit.point);
        let t_p = entry.interpolate(path.times);
        let dir_in = (s_entry > 0.0)
            .then(|| segment_direction(path.positions, entry.segment))
            .flatten();
        let dir_out = (s_exit < total)
            .then(|| segment_direction(path.positions, exit.segment))
            .flatten();

        if s_entry <= 0.0 && field.penetration(p, t_p, p, t_p) > 0.0 {
            return Ok(Attempt::Hopeless(
                "the start of the path is within the safety margin of an obstacle".into(),
            ));
        }
        // The path comes back to where the window began (a loop): a detour from P to Q
        // would drop the loop, which is no detour (found by the `grpc_decode` fuzz target:
        // a replanned "path" of one point).
        if (q - p).norm() <= 1e-6 * total.max(1.0) {
            return Ok(Attempt::Loop);
        }
        let static_end_blocked = field
            .obstacles
            .iter()
            .filter(|o| !o.is_moving())
            .any(|o| o.polygon.distance_to_point(q) < o.max_margin());
        if s_exit >= total && static_end_blocked {
            return Ok(Attempt::Hopeless(
                "the end of the path is within the safety margin of an obstacle".into(),
            ));
        }
        if s_exit >= total && self.end_blocked_until_horizon(path.positions[0], path.times[0], q) {
            return Ok(Attempt::Hopeless(
                "the end of the path stays within the required margin (safety distance + k·σ) \
                 of a moving obstacle from the earliest possible arrival to the prediction \
                 horizon: the track cannot tell where the obstacle will be; ask again with \
                 more observations"
                    .into(),
            ));
        }

        let bounds = self.bounds(&window.obstacles, p, q, t_p, (s_exit - s_entry).max(1e-3));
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
        // Among static obstacles the visibility graph's shortest path is nearly the answer
        // (DESIGN §5.1): a seed beside the operator's, and a candidate after the GA.
        let shortest = visibility::shortest_detour(&problem, &window.obstacles);
        // The bounding box must hold the seeds, or the GA could not represent them.
        problem.bounds = detours
            .iter()
            .flat_map(|d| d.waypoints.iter())
            .chain(shortest.iter().flatten())
            .fold(problem.bounds, |b, w| b.union(&Aabb::of_segment(*w, *w)));
        // The shortest path's many arc corners do not set the chromosome's length: it is
        // resampled like the others, and kept whole as the candidate after the GA.
        let n = detours
            .iter()
            .map(|d| d.waypoints.len())
            .max()
            .unwrap_or(0)
            .max(input.planner.waypoints);
        let seeds: Vec<Vec<Vec2>> = detours
            .iter()
            .map(|d| d.waypoints.as_slice())
            .chain(shortest.as_deref())
            .map(|w| resample(w, p, q, n))
            .collect();
        let best_detour = detours
            .iter()
            .min_by(|a, b| a.evaluation.cost.total_cmp(&b.evaluation.cost));

        let mut interrupted = None;
        let mut outcome = ga::run(&problem, &seeds, n, &input.planner.ga, rng, || {
            if let Some(i) = self.control.interrupt() {
                interrupted = Some(i);
                return Some(StopReason::Deadline);
            }
            if Instant::now() >= self.search_end {
                return Some(StopReason::TimeBudget);
            }
            None
        });
        if let Some(i) = interrupted {
            return Err(i);
        }
        // Polish the GA's best with the minimum search: the GA finds the basin, the
        // parabolic search finds its bottom (and drops waypoints the GA left redundant).
        let polish_evals = refine(&problem, &mut outcome.waypoints);
        outcome.evaluation = problem.evaluate(&outcome.waypoints);
        // The answer is never worse than the operator's own detour: the binary coding can
        // only approximate a seed that hugs the margin, and a quantised seed may be unsafe.
        if let Some(d) = best_detour
            && d.evaluation.cost < outcome.evaluation.cost
        {
            outcome.waypoints = d.waypoints.clone();
            outcome.evaluation = d.evaluation;
        }
        let shortest = shortest.filter(|w| !doubles_back(p, q, w));
        let shortest_evals = u64::from(shortest.is_some());
        if let Some(w) = shortest {
            let evaluation = problem.evaluate(&w);
            if evaluation.cost < outcome.evaluation.cost {
                outcome.waypoints = w;
                outcome.evaluation = evaluation;
            }
        }
        let report = WindowReport {
            obstacle_ids: Vec::new(),
            entry: p,
            exit: q,
            initial_detour: best_detour.map(|d| d.waypoints.clone()).unwrap_or_default(),
            generations: outcome.curve.len() as u32,
            converged_at: outcome.converged_at,
            stop_reason: outcome.stop_reason,
            evaluations: outcome.evaluations + operator_evals + polish_evals + shortest_evals,
            convergence: outcome.curve,
        };
        Ok(Attempt::Searched(Box::new(Search {
            cost: outcome.evaluation.cost,
            safe: outcome.evaluation.is_safe(),
            planned: PlannedWindow {
                s_entry,
                s_exit,
                interior: outcome.waypoints,
                report,
            },
            problem,
        })))
    }

    /// Whether every arrival at the path's end `q`, from the earliest the UAV can make
    /// (straight from the path's start `p`, left at `t_p`, at airspeed plus wind: no
    /// detour, however wide its window, is faster) to the horizon, falls inside some moving
    /// obstacle's required margin, sampled every [`END_CHECK_STEP`]: then no detour can
    /// help, and searching for one only spends the budget.
    fn end_blocked_until_horizon(&self, p: Vec2, t_p: Seconds, q: Vec2) -> bool {
        let field = self.field;
        if field.is_static() {
            return false;
        }
        let flight = &self.input.flight;
        let earliest = t_p + (q - p).norm() / (flight.speed + flight.wind.norm());
        let steps = ((field.t_end - earliest) / END_CHECK_STEP).ceil();
        if !(steps.is_finite() && steps >= 1.0) || steps > 1e6 {
            return false;
        }
        (0..=steps as usize).all(|i| {
            let t = (earliest + i as Real * END_CHECK_STEP).min(field.t_end);
            field.penetration(q, t, q, t) > 0.0
        })
    }

    /// The box waypoints may use: P, Q and the window's inflated obstacles while the UAV
    /// could be near them, with room to go around.
    fn bounds(&self, obstacles: &[usize], p: Vec2, q: Vec2, t_p: Seconds, span: Metres) -> Aabb {
        let mut b = Aabb::of_segment(p, q);
        let t_span = span / self.input.flight.speed;
        for &i in obstacles {
            let o = &self.field.obstacles[i];
            for k in 0..=4 {
                let (aabb, m) = o.aabb_at(t_p + t_span * 2.0 * Real::from(k) / 4.0);
                if m.is_finite() && m < 1e9 {
                    b = b.union(&aabb.expanded(m));
                }
            }
        }
        let size = (b.max - b.min).norm();
        b.expanded(
            (0.25 * size)
                .max(4.0 * self.input.safety_distance)
                .max(1e-3),
        )
    }
}

impl Search<'_> {
    /// Whether the narrower window's detour `narrow`, flown as part of this search's wider
    /// window (the working path from this P to its P, its detour, then on to this Q), costs
    /// no more than this search's own answer.
    fn costs_no_less_than(&self, narrow: &PlannedWindow, path: &[Vec2]) -> bool {
        let mut as_wide = vertices_between(path, self.planned.s_entry, narrow.s_entry);
        as_wide.push(narrow.report.entry);
        as_wide.extend_from_slice(&narrow.interior);
        as_wide.push(narrow.report.exit);
        as_wide.extend(vertices_between(path, narrow.s_exit, self.planned.s_exit));
        self.problem.evaluate(&as_wide).cost <= self.cost
    }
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
