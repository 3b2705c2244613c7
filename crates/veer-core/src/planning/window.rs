//! One conflict window planned (DESIGN §5): P and Q on the working path, the avoidance
//! operator's seeds, the GA, the polish by the minimum search; and when the detour shows
//! that P and Q sat too close to the obstacles, the same window again with P and Q moved
//! out, up to [`WIDENINGS`] attempts.

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use super::answer::WindowReport;
use super::cost::{Evaluation, LocalProblem};
use super::decision::ConflictWindow;
use super::field::ObstacleField;
use super::ga::{self, StopReason};
use super::input::{Control, Interrupt, PlanInput};
use super::operator::{Detour, avoidance_detours, refine};
use super::previous;
use super::visibility::Visibility;
use crate::geometry::Aabb;
use crate::geometry::polyline::{
    locate_arc_length, polyline_length, resample, segment_direction, vertices_between,
    vertices_with_arcs,
};
use crate::math::{Metres, Real, Seconds, Vec2};

/// Attempts per window, each with P and Q moved further out.
pub(super) const WIDENINGS: usize = 4;

/// Stall limit (generations) of a GA seeded with the visibility graph's shortest path.
const SEEDED_STALL: u32 = 10;

/// Stall limit (generations) of a GA seeded with a safe detour from the previous plan: it
/// starts in the basin it found a second ago (DESIGN §5.6).
const WARM_STALL: u32 = 20;

/// A warm seed with more vertices than this many times the operator's is not used: the
/// chromosome would grow with every replan.
const WARM_MAX_GROWTH: usize = 2;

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
pub(super) enum WindowOutcome {
    /// A safe detour.
    Planned(PlannedWindow),
    /// None was found.
    Failed {
        /// Why, for the caller.
        reason: String,
        /// The last search, if any ran.
        report: Option<WindowReport>,
        /// The first attempt whose P or Q sat at a waypoint inside the path, if any did:
        /// attempts past the waypoints start there.
        held_back_from: Option<usize>,
    },
}

/// The working path a window lies on, with the UAV's arrival time at each vertex.
#[derive(Debug, Clone, Copy)]
pub(super) struct TimedPath<'a> {
    /// The path's vertices, in order.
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
    /// The static obstacles' corners, shared by every shortest-path query of the plan.
    pub visibility: Visibility<'a>,
    /// When the search must stop (the time budget, or best effort before the deadline).
    pub search_end: Instant,
    /// The caller's deadline and cancellation.
    pub control: &'a Control<'a>,
    /// The previous plan ahead of the vehicle, if the request sent one: the warm start.
    pub previous: Option<Vec<Vec2>>,
}

/// One attempt over one choice of P and Q.
enum Attempt<'a> {
    /// A waypoint at P or Q lies in a static obstacle's margin: no window within the leg
    /// can help.
    WaypointBlocked(String),
    /// P and Q coincide: the path loops back across the window.
    Loop,
    /// P or Q (not at a waypoint) lies in a static obstacle's margin: the window ended on
    /// a neighbouring conflict, and only a wider one can help.
    EndBlocked,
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
    /// The window's obstacles are static and the visibility graph found a way round: then
    /// opening out over the room finds the best entry and exit.
    static_window: bool,
}

/// The GA's starting points over one choice of P and Q, and where they came from.
struct Seeds {
    /// The avoidance operator's detours, one per side.
    detours: Vec<Detour>,
    /// Cost evaluations the operator spent on them.
    operator_evals: u64,
    /// The visibility graph's shortest path, among static obstacles.
    shortest: Option<Vec<Vec2>>,
    /// The previous plan's detour over this window, scored, at its own length.
    warm: Option<(Evaluation, Vec<Vec2>)>,
    /// The chromosome's length.
    n: usize,
    /// Every seed resampled to `n` waypoints.
    resampled: Vec<Vec<Vec2>>,
}

impl Seeds {
    /// The operator's cheapest detour.
    fn best_detour(&self) -> Option<&Detour> {
        self.detours
            .iter()
            .min_by(|a, b| a.evaluation.cost.total_cmp(&b.evaluation.cost))
    }
}

impl WindowPlanner<'_> {
    /// Plans `window` of `path` within its leg, then lets its detour leave and rejoin the
    /// path anywhere in the leg before the next of the `later` conflicts that it does not
    /// already cover, where that makes it cheaper. Only when no detour within the leg is
    /// safe may the window grow past its waypoints (DESIGN §5.3): the caller then skips them.
    pub fn plan(
        &self,
        path: TimedPath<'_>,
        window: &ConflictWindow,
        later: &[ConflictWindow],
        rng: &mut ChaCha8Rng,
    ) -> Result<WindowOutcome, Interrupt> {
        let result = match self.plan_span(path, window, 0, true, rng)? {
            WindowOutcome::Planned(planned) => {
                // Not into a conflict of its own: that one merges with this if it reaches in.
                let end = later
                    .iter()
                    .filter(|n| n.leg == window.leg && n.s_entry >= planned.s_exit)
                    .map(|n| n.s_entry)
                    .fold(window.leg.1, Metres::min);
                let room = (window.leg.0, end);
                return Ok(WindowOutcome::Planned(
                    self.open_out(path, window, room, planned),
                ));
            }
            failed => failed,
        };
        // Only the attempts a waypoint held back are worth repeating without the waypoints.
        let WindowOutcome::Failed {
            held_back_from: Some(first),
            ..
        } = result
        else {
            return Ok(result);
        };
        let across = ConflictWindow {
            leg: (0.0, polyline_length(path.positions)),
            ..window.clone()
        };
        Ok(match self.plan_span(path, &across, first, false, rng)? {
            planned @ WindowOutcome::Planned(_) => planned,
            WindowOutcome::Failed { .. } => result,
        })
    }

    /// Plans `window` of `path` between P and Q on it, from attempt `first_attempt` on. A
    /// safe detour that doubles back behind P or beyond Q is kept while a wider window
    /// (within the window's leg) is tried: its window began too close to the obstacles;
    /// not among static obstacles when the answer `opens_out` afterwards, which finds the
    /// entry and exit over the whole room.
    fn plan_span(
        &self,
        path: TimedPath<'_>,
        window: &ConflictWindow,
        first_attempt: usize,
        opens_out: bool,
        rng: &mut ChaCha8Rng,
    ) -> Result<WindowOutcome, Interrupt> {
        let total = polyline_length(path.positions);
        let margin = self.input.safety_distance;
        let span = window.s_exit - window.s_entry;
        let (leg_start, leg_end) = window.leg;
        let mut last_report = None;
        let mut last_reason = String::from("no safe detour found");
        let mut narrow: Option<PlannedWindow> = None;
        let mut held_back_from = None;
        let mut tried: Option<(Metres, Metres)> = None;
        for attempt in first_attempt..WIDENINGS {
            let widen = attempt as Real * (0.5 * span + 4.0 * margin + 0.02 * total);
            let s_entry = (window.s_entry - widen).max(leg_start);
            let s_exit = (window.s_exit + widen).min(leg_end);
            // A window that already (nearly) filled its leg cannot grow: the same search
            // again would only spend the budget.
            let same = 1e-3 * (s_exit - s_entry);
            if tried.is_some_and(|(e, x)| (s_entry - e).abs() <= same && (s_exit - x).abs() <= same)
            {
                break;
            }
            tried = Some((s_entry, s_exit));
            let whole = s_entry <= leg_start && s_exit >= leg_end;
            // P or Q at a waypoint inside the path: past it the attempt would differ.
            let (entry_held, exit_held) = at_inner_waypoints(window.leg, s_entry, s_exit, total);
            if (entry_held || exit_held) && held_back_from.is_none() {
                held_back_from = Some(attempt);
            }
            let search = match self.attempt(path, window, s_entry, s_exit, rng)? {
                Attempt::WaypointBlocked(reason) => {
                    last_reason = reason;
                    break;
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
                Attempt::EndBlocked => {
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
                    && !(opens_out && search.static_window)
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
                    return Ok(WindowOutcome::Planned(n));
                }
                return Ok(WindowOutcome::Planned(search.planned));
            }
            if let Some(n) = narrow.take() {
                return Ok(WindowOutcome::Planned(n));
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
            return Ok(WindowOutcome::Planned(n));
        }
        Ok(WindowOutcome::Failed {
            reason: last_reason,
            report: last_report,
            held_back_from,
        })
    }

    /// The local problem from P to Q at arc lengths `s_entry` and `s_exit` of `path`, its box
    /// sized for the obstacles `obstacles`.
    fn problem(
        &self,
        path: TimedPath<'_>,
        obstacles: &[usize],
        s_entry: Metres,
        s_exit: Metres,
    ) -> LocalProblem<'_> {
        let input = self.input;
        let total = polyline_length(path.positions);
        let entry = locate_arc_length(path.positions, s_entry);
        let exit = locate_arc_length(path.positions, s_exit);
        let (p, q) = (entry.point, exit.point);
        let t_p = entry.interpolate(path.times);
        let dir_in = (s_entry > 0.0)
            .then(|| segment_direction(path.positions, entry.segment))
            .flatten();
        // At a vertex the location names the segment that ends there; the path goes on
        // along the next one.
        let out_segment = exit.segment + usize::from(exit.fraction >= 1.0);
        let dir_out = (s_exit < total)
            .then(|| segment_direction(path.positions, out_segment))
            .flatten();
        LocalProblem {
            p,
            q,
            t_p,
            dir_in,
            dir_out,
            flight: input.flight,
            max_turn: input.max_turn_deg.to_radians(),
            field: self.field,
            bounds: self.bounds(obstacles, p, q, t_p, (s_exit - s_entry).max(1e-3)),
            turn_weight: (q - p).norm() / input.flight.speed,
        }
    }

    /// Seeds with the operator, runs the GA and polishes its best, over P and Q at arc
    /// lengths `s_entry` and `s_exit`: the ends checked, the seeds drawn, the GA run, the
    /// best candidate kept.
    fn attempt(
        &self,
        path: TimedPath<'_>,
        window: &ConflictWindow,
        s_entry: Metres,
        s_exit: Metres,
        rng: &mut ChaCha8Rng,
    ) -> Result<Attempt<'_>, Interrupt> {
        let total = polyline_length(path.positions);
        let mut problem = self.problem(path, &window.obstacles, s_entry, s_exit);
        if let Some(blocked) = self.blocked_ends(&problem, window.leg, s_entry, s_exit, total) {
            return Ok(blocked);
        }
        let seeds = self.seeds(&mut problem, &window.obstacles);
        let outcome = self.search(&problem, &seeds, rng)?;
        let (outcome, kept) = self.best_candidate(&problem, &seeds, outcome);
        let best_detour = seeds.best_detour();
        let report = WindowReport {
            obstacle_ids: Vec::new(),
            entry: problem.p,
            exit: problem.q,
            initial_detour: best_detour.map(|d| d.waypoints.clone()).unwrap_or_default(),
            generations: outcome.curve.len() as u32,
            converged_at: outcome.converged_at,
            stop_reason: outcome.stop_reason,
            evaluations: outcome.evaluations + seeds.operator_evals + kept,
            convergence: outcome.curve,
        };
        Ok(Attempt::Searched(Box::new(Search {
            cost: outcome.evaluation.cost,
            safe: outcome.evaluation.is_safe(),
            static_window: seeds.shortest.is_some(),
            planned: PlannedWindow {
                s_entry,
                s_exit,
                interior: outcome.waypoints,
                report,
            },
            problem,
        })))
    }

    /// Why no search over P and Q can help, if none can: the path loops back across the
    /// window, or P or Q lies in a static obstacle's margin (at one of the caller's
    /// waypoints, or not).
    fn blocked_ends(
        &self,
        problem: &LocalProblem<'_>,
        leg: (Metres, Metres),
        s_entry: Metres,
        s_exit: Metres,
        total: Metres,
    ) -> Option<Attempt<'static>> {
        let (p, q) = (problem.p, problem.q);
        // The path comes back to where the window began (a loop): a detour from P to Q
        // would drop the loop, which is no detour (found by the `grpc_decode` fuzz target:
        // a replanned "path" of one point).
        if (q - p).norm() <= 1e-6 * total.max(1.0) {
            return Some(Attempt::Loop);
        }
        // A waypoint inside a static obstacle's margin: no detour that visits it helps (the
        // path's own start and end are `hopeless` before any window).
        let (entry_held, exit_held) = at_inner_waypoints(leg, s_entry, s_exit, total);
        let ends = [
            (entry_held, p, self.statically_blocked(p)),
            (exit_held, q, self.statically_blocked(q)),
        ];
        for (at_waypoint, w, blocked) in ends {
            if at_waypoint && blocked {
                return Some(Attempt::WaypointBlocked(format!(
                    "the waypoint at ({:.3}, {:.3}) is within the safety margin of an obstacle",
                    w.x, w.y
                )));
            }
        }
        ends.iter()
            .any(|(_, _, blocked)| *blocked)
            .then_some(Attempt::EndBlocked)
    }

    /// The GA's starting points over `problem`: the operator's detours, the visibility
    /// graph's shortest path among static obstacles and the previous plan's detour, all
    /// resampled to one chromosome length; `problem`'s box grows to hold them.
    fn seeds(&self, problem: &mut LocalProblem<'_>, obstacles: &[usize]) -> Seeds {
        let (p, q) = (problem.p, problem.q);
        let (detours, operator_evals) = avoidance_detours(problem);
        // Among static obstacles the visibility graph's shortest path is nearly the answer
        // (DESIGN §5.1): a seed beside the operator's, and a candidate after the GA.
        // Obstacles outside the window's box can close every way round inside it: the graph
        // then looks over all the static corners, and the box grows to hold what it finds
        // (else the window would be widened until its box reaches round them).
        let shortest = self
            .visibility
            .shortest_detour(problem, obstacles)
            .or_else(|| {
                let mut anywhere = problem.clone();
                anywhere.bounds = problem.bounds.union(&self.visibility.extent());
                self.visibility.shortest_detour(&anywhere, obstacles)
            });
        // The shortest path's many arc corners do not set the chromosome's length: it is
        // resampled like the others, and kept whole as the candidate after the GA.
        let base_n = detours
            .iter()
            .map(|d| d.waypoints.len())
            .max()
            .unwrap_or(0)
            .max(self.input.planner.waypoints);
        // The previous plan's detour over this window, where it fits the box and does not
        // grow the chromosome much: the GA starts where it ended a second ago.
        let warm = self
            .previous
            .as_deref()
            .and_then(|ahead| previous::warm_seed(ahead, p, q))
            .filter(|w| w.len() <= WARM_MAX_GROWTH * base_n)
            .map(|w| {
                let n = base_n.max(w.len());
                let w = resample(&w, p, q, n);
                (problem.evaluate(&w), w)
            });
        // The bounding box must hold the seeds, or the GA could not represent them.
        problem.bounds = detours
            .iter()
            .flat_map(|d| d.waypoints.iter())
            .chain(shortest.iter().flatten())
            .chain(warm.iter().flat_map(|(_, w)| w.iter()))
            .fold(problem.bounds, |b, w| b.union(&Aabb::of_segment(*w, *w)));
        let n = base_n.max(warm.as_ref().map_or(0, |(_, w)| w.len()));
        let resampled = detours
            .iter()
            .map(|d| d.waypoints.as_slice())
            .chain(shortest.as_deref())
            .chain(warm.as_ref().map(|(_, w)| w.as_slice()))
            .map(|w| resample(w, p, q, n))
            .collect();
        Seeds {
            detours,
            operator_evals,
            shortest,
            warm,
            n,
            resampled,
        }
    }

    /// The GA from `seeds`, stopped by the caller's deadline or cancellation (an error) or
    /// by the search's time budget. A seed that is nearly the answer (the shortest path
    /// among static obstacles, a safe warm seed) shortens the stall limit.
    fn search(
        &self,
        problem: &LocalProblem<'_>,
        seeds: &Seeds,
        rng: &mut ChaCha8Rng,
    ) -> Result<ga::GaOutcome, Interrupt> {
        // Among static obstacles the visibility seed is the answer up to its arc polygons
        // and the turn penalty: the GA only has to confirm it, so a stall ends it sooner.
        // A safe warm seed is last second's answer: the GA only has to confirm it too.
        let mut params = self.input.planner.ga;
        if seeds.shortest.is_some() {
            params.stall_generations = params.stall_generations.map(|s| s.min(SEEDED_STALL));
        }
        if seeds.warm.as_ref().is_some_and(|(e, _)| e.is_safe()) {
            params.stall_generations = params.stall_generations.map(|s| s.min(WARM_STALL));
        }
        let mut interrupted = None;
        let outcome = ga::run(problem, &seeds.resampled, seeds.n, &params, rng, || {
            if let Some(i) = self.control.interrupt() {
                interrupted = Some(i);
                return Some(StopReason::Deadline);
            }
            if Instant::now() >= self.search_end {
                return Some(StopReason::TimeBudget);
            }
            None
        });
        match interrupted {
            Some(i) => Err(i),
            None => Ok(outcome),
        }
    }

    /// The best of the GA's answer and the other candidates over the same P and Q, and the
    /// evaluations spent choosing: never worse than the operator's detour or the warm seed,
    /// polished by the minimum search, replaced by the shortest path where that is
    /// cheaper, and the previous detour kept within the switch margin.
    fn best_candidate(
        &self,
        problem: &LocalProblem<'_>,
        seeds: &Seeds,
        mut outcome: ga::GaOutcome,
    ) -> (ga::GaOutcome, u64) {
        let (p, q) = (problem.p, problem.q);
        let shortest = seeds
            .shortest
            .clone()
            .filter(|w| !doubles_back(p, q, w))
            .map(|w| (problem.evaluate(&w), w));
        let shortest_evals = u64::from(shortest.is_some());
        // The answer is never worse than the operator's own detour: the binary coding can
        // only approximate a seed that hugs the margin, and a quantised seed may be unsafe.
        // Nor worse than the warm seed, for the same reason.
        if let Some(d) = seeds.best_detour()
            && d.evaluation.cost < outcome.evaluation.cost
        {
            outcome.waypoints = d.waypoints.clone();
            outcome.evaluation = d.evaluation;
        }
        if let Some((e, w)) = &seeds.warm
            && e.cost < outcome.evaluation.cost
        {
            outcome.waypoints = w.clone();
            outcome.evaluation = *e;
        }
        // Polish the better of the two with the minimum search: the GA (or the operator's
        // seed-grade search) finds the basin, the parabolic search finds its bottom (and
        // drops waypoints left redundant). Not when the shortest path beats it anyway: safe
        // and without a turn penalty, that is the answer up to its arc polygons. Nor when it
        // is unsafe: polishing found the bottom of a colliding basin, never a way out of it.
        let polish_evals = if !outcome.evaluation.is_safe()
            || shortest
                .as_ref()
                .is_some_and(|(e, _)| is_exact(e) && e.cost <= outcome.evaluation.cost)
        {
            0
        } else {
            let evals = refine(problem, &mut outcome.waypoints);
            outcome.evaluation = problem.evaluate(&outcome.waypoints);
            evals
        };
        if let Some((evaluation, w)) = shortest
            && evaluation.cost < outcome.evaluation.cost
        {
            outcome.waypoints = w;
            outcome.evaluation = evaluation;
        }
        // Hysteresis per window (DESIGN §5.6): the previous detour, polished, stays the
        // answer unless the search beat it by more than the switch margin; a fresh best a
        // few per cent better on the other side of an obstacle is how a vehicle weaves.
        let mut warm_evals = 0;
        if let Some((e, w)) = seeds.warm.clone().filter(|(e, _)| e.is_safe()) {
            let mut polished = w.clone();
            warm_evals = refine(problem, &mut polished) + 1;
            let polished_eval = problem.evaluate(&polished);
            let (best, candidate) = if polished_eval.is_safe() && polished_eval.cost <= e.cost {
                (polished_eval, polished)
            } else {
                (e, w)
            };
            if best.cost <= outcome.evaluation.cost * (1.0 + self.input.planner.switch_margin) {
                outcome.waypoints = candidate;
                outcome.evaluation = best;
            }
        }
        (outcome, polish_evals + shortest_evals + warm_evals)
    }

    /// Lets a planned detour leave and rejoin the working path anywhere within `room`
    /// (DESIGN §5.1): the detour, flown as part of the whole room, polished by the minimum
    /// search with its entry and exit free, and (among static obstacles) the room's
    /// visibility-graph shortest path; the cheapest safe one, with the working path kept
    /// wherever it still follows it.
    fn open_out(
        &self,
        path: TimedPath<'_>,
        window: &ConflictWindow,
        room: (Metres, Metres),
        planned: PlannedWindow,
    ) -> PlannedWindow {
        let lo = room.0.min(planned.s_entry);
        let hi = room.1.max(planned.s_exit);
        let mut problem = self.problem(path, &window.obstacles, lo, hi);
        // Every point of the detour flown over the room, with its arc length on the working
        // path where it lies on it.
        let before = vertices_with_arcs(path.positions, lo, planned.s_entry);
        let after = vertices_with_arcs(path.positions, planned.s_exit, hi);
        let flown: Vec<(Vec2, Option<Metres>)> = before
            .iter()
            .map(|&(v, s)| (v, Some(s)))
            .chain(std::iter::once((
                planned.report.entry,
                Some(planned.s_entry),
            )))
            .chain(planned.interior.iter().map(|&v| (v, None)))
            .chain(std::iter::once((planned.report.exit, Some(planned.s_exit))))
            .chain(after.iter().map(|&(v, s)| (v, Some(s))))
            .collect();
        let as_planned: Vec<Vec2> = flown.iter().map(|(v, _)| *v).collect();
        problem.bounds = as_planned
            .iter()
            .fold(problem.bounds, |b, w| b.union(&Aabb::of_segment(*w, *w)));
        let base = problem.evaluate(&as_planned);
        if !base.is_safe() {
            return planned;
        }
        let mut best = (base.cost, as_planned.clone());
        let mut evaluations = 1;
        let mut exact = false;
        if let Some(w) = self.visibility.shortest_detour(&problem, &window.obstacles) {
            let e = problem.evaluate(&w);
            evaluations += 1;
            exact = is_exact(&e);
            if e.is_safe() && e.cost < best.0 {
                best = (e.cost, w);
            }
        }
        // The minimum search cannot beat an exact shortest path (see `attempt`).
        if !exact {
            let mut polished = as_planned.clone();
            evaluations += refine(&problem, &mut polished) + 1;
            let e = problem.evaluate(&polished);
            if e.is_safe() && e.cost < best.0 {
                best = (e.cost, polished);
            }
        }
        let opened = best.1;
        // Keep the working path where the answer still follows it: P and Q move only as far
        // out as the answer leaves the path.
        let n = opened.len();
        let head = opened
            .iter()
            .zip(&as_planned)
            .take(before.len() + 1)
            .take_while(|(a, b)| a == b)
            .count();
        let tail = opened
            .iter()
            .rev()
            .zip(as_planned.iter().rev())
            .take(after.len() + 1)
            .take_while(|(a, b)| a == b)
            .count()
            .min(n - head);
        let (entry, s_entry) = match head.checked_sub(1).and_then(|i| flown.get(i)) {
            Some(&(v, Some(s))) => (v, s),
            _ => (problem.p, lo),
        };
        let (exit, s_exit) = match flown.len().checked_sub(tail).and_then(|i| flown.get(i)) {
            Some(&(v, Some(s))) if tail > 0 => (v, s),
            _ => (problem.q, hi),
        };
        PlannedWindow {
            s_entry,
            s_exit,
            interior: opened[head..n - tail].to_vec(),
            report: WindowReport {
                entry,
                exit,
                evaluations: planned.report.evaluations + evaluations,
                ..planned.report
            },
        }
    }

    /// Why no detour of any window can make the path from `start` (left at `t0`) to `end`
    /// safe, if that is so: checked once, before any window is planned.
    pub fn hopeless(&self, start: Vec2, t0: Seconds, end: Vec2) -> Option<String> {
        if self.field.penetration(start, t0, start, t0) > 0.0 {
            return Some("the start of the path is within the safety margin of an obstacle".into());
        }
        if self.statically_blocked(end) {
            return Some("the end of the path is within the safety margin of an obstacle".into());
        }
        self.end_blocked_until_horizon(start, t0, end).then(|| {
            "the end of the path stays within the required margin (safety distance + k·σ) \
             of a moving obstacle from the earliest possible arrival to the prediction \
             horizon: the track cannot tell where the obstacle will be; ask again with \
             more observations"
                .into()
        })
    }

    /// Whether `w` lies within a static obstacle's margin, where no timing makes it safe.
    fn statically_blocked(&self, w: Vec2) -> bool {
        self.field
            .obstacles
            .iter()
            .filter(|o| !o.is_moving())
            .any(|o| o.polygon.distance_to_point(w) < o.max_margin())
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

/// Whether P (at arc length `s_entry`) and Q (at `s_exit`) sit at the ends of their `leg`
/// where those are waypoints inside a path of length `total`, not its start or end.
fn at_inner_waypoints(
    leg: (Metres, Metres),
    s_entry: Metres,
    s_exit: Metres,
    total: Metres,
) -> (bool, bool) {
    (
        s_entry <= leg.0 && leg.0 > 0.0,
        s_exit >= leg.1 && leg.1 < total,
    )
}

/// Whether a shortest path's evaluation leaves nothing to polish: safe, and its cost is its
/// flight time (no turn penalty).
fn is_exact(e: &super::cost::Evaluation) -> bool {
    e.is_safe() && e.cost <= e.time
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

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: Real, y: Real) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn a_detour_doubles_back_when_it_goes_behind_p_or_past_q_or_is_long() {
        let (p, q) = (v(0.0, 0.0), v(10.0, 0.0));
        // 2·√29 ≈ 10.8 m against PQ's 10 m: within 1.5 × |PQ|, and never behind P.
        assert!(!doubles_back(p, q, &[v(5.0, 2.0)]));
        assert!(doubles_back(p, q, &[v(-1.0, 1.0)]), "behind P");
        assert!(doubles_back(p, q, &[v(11.0, 1.0)]), "past Q");
        // 2·√125 ≈ 22.4 m: more than 1.5 × 10 m.
        assert!(doubles_back(p, q, &[v(5.0, 10.0)]), "long");
        assert!(
            !doubles_back(p, p, &[v(5.0, 10.0)]),
            "no direction to double back along"
        );
    }

    #[test]
    fn p_or_q_is_held_at_a_waypoint_only_inside_the_path() {
        // A leg from 2 m to 8 m of a 10 m path: its ends are waypoints inside it.
        assert_eq!(at_inner_waypoints((2.0, 8.0), 2.0, 8.0, 10.0), (true, true));
        assert_eq!(
            at_inner_waypoints((2.0, 8.0), 3.0, 7.0, 10.0),
            (false, false)
        );
        // The path's own start and end are no inner waypoints.
        assert_eq!(
            at_inner_waypoints((0.0, 10.0), 0.0, 10.0, 10.0),
            (false, false)
        );
    }
}
