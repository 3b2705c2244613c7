//! One attempt over one choice of P and Q: the ends checked, the operator's, the
//! visibility graph's and the previous plan's seeds, the GA, the best candidate kept.

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use super::parts::{
    Attempt, PlannedWindow, Search, TimedPath, WindowPlanner, at_inner_waypoints, doubles_back,
    is_exact,
};
use crate::geometry::Aabb;
use crate::geometry::polyline::{locate_arc_length, polyline_length, resample, segment_direction};
use crate::math::{Metres, Real, Seconds, Vec2, cross};
use crate::planning::answer::WindowReport;
use crate::planning::cost::{Evaluation, LocalProblem};
use crate::planning::decision::ConflictWindow;
use crate::planning::ga::{self, StopReason};
use crate::planning::input::Interrupt;
use crate::planning::operator::{Detour, Side, avoidance_detours, refine};
use crate::planning::path_risk::soft_risk_outside;
use crate::planning::previous;

/// Stall limit (generations) of a GA seeded with the visibility graph's shortest path.
const SEEDED_STALL: u32 = 10;

/// Stall limit (generations) of a GA seeded with a safe detour from the previous plan: it
/// starts in the basin it found a second ago (DESIGN §5.6).
const WARM_STALL: u32 = 20;

/// Stall limit (generations) of a GA past moving obstacles, whose answer the next replan
/// replaces: on the truth battery the generations from 30 to 60 without gain leave the
/// median path as it is, for a fifth of the plan time (DESIGN §5.2).
const MOVING_STALL: u32 = 30;

/// Stall limit (generations), once it has a safe candidate, of a GA past obstacles that move
/// along paths known exactly (a fleet's other UAVs), with static ones: the operator's
/// detours round a known path are nearly the answer, and on fleets of 50-200 UAVs the
/// generations from 10 to 30 without gain changed their total path length by 0.02 % at
/// most, for 40 % of the plan time (DESIGN §5.2).
const EXACT_STALL: u32 = 10;

/// A warm seed with more vertices than this many times the operator's is not used: the
/// chromosome would grow with every replan.
const WARM_MAX_GROWTH: usize = 2;

/// Time step (s) of the check that the path's end is blocked until the horizon: a gap
/// shorter than this is no arrival a detour could aim for.
const END_CHECK_STEP: Seconds = 0.02;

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
        cheapest(&self.detours)
    }
}

/// The cheapest of `detours`.
fn cheapest<'a>(detours: impl IntoIterator<Item = &'a Detour>) -> Option<&'a Detour> {
    detours
        .into_iter()
        .min_by(|a, b| a.evaluation.cost.total_cmp(&b.evaluation.cost))
}

/// The safe operator detour on `side` that costs least.
fn cheapest_on(detours: &[Detour], side: Side) -> Option<&Detour> {
    cheapest(
        detours
            .iter()
            .filter(|d| d.side == side && d.evaluation.is_safe()),
    )
}

/// Which side of P → Q the interior waypoints `w` keep to, if all that leave the line keep
/// to one.
fn side_of(p: Vec2, q: Vec2, w: &[Vec2]) -> Option<Side> {
    let d = q - p;
    let scale = d.norm().max(1e-9);
    let (mut left, mut right) = (false, false);
    for x in w {
        let c = cross(d, x - p) / scale;
        left |= c > SIDE_TOLERANCE_M;
        right |= c < -SIDE_TOLERANCE_M;
    }
    match (left, right) {
        (true, false) => Some(Side::Left),
        (false, true) => Some(Side::Right),
        _ => None,
    }
}

/// How far off P → Q a waypoint must be to count for a side, metres.
const SIDE_TOLERANCE_M: Metres = 1e-3;

impl WindowPlanner<'_> {
    /// The local problem from P to Q at arc lengths `s_entry` and `s_exit` of `path`, its box
    /// sized for the obstacles `obstacles`.
    pub(super) fn problem(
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
            risk_budget: self.risk_budget(path, s_entry, s_exit),
            hold_at_q: if s_exit >= total - 1e-9 {
                self.field.rule.hold
            } else {
                0.0
            },
        }
    }

    /// What a window from `s_entry` to `s_exit` may run beyond the hard horizon (DESIGN
    /// §3.9): the budget less what the path runs outside it and outside the conflicts still
    /// to be planned, and less what those run now up to half the budget, which is kept for
    /// them.
    fn risk_budget(&self, path: TimedPath<'_>, s_entry: Metres, s_exit: Metres) -> Real {
        let max_risk = self.field.rule.max_risk;
        let outside = |pending: &[(Metres, Metres)]| {
            soft_risk_outside(
                self.field,
                path.positions,
                path.times,
                (s_entry, s_exit),
                pending,
            )
        };
        let rest = outside(path.pending);
        if path.pending.is_empty() {
            return max_risk - rest;
        }
        let pending_now = (outside(&[]) - rest).max(0.0);
        max_risk - rest - pending_now.min(0.5 * max_risk)
    }

    /// Seeds with the operator, runs the GA and polishes its best, over P and Q at arc
    /// lengths `s_entry` and `s_exit`: the ends checked, the seeds drawn, the GA run, the
    /// best candidate kept.
    pub(super) fn attempt(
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
        let outcome = self.search(&problem, &seeds, &window.obstacles, rng)?;
        let initial_detour = seeds
            .best_detour()
            .map(|d| d.waypoints.clone())
            .unwrap_or_default();
        let (operator_evals, static_window) = (seeds.operator_evals, seeds.shortest.is_some());
        let (outcome, kept) = self.best_candidate(&problem, seeds, outcome);
        let report = WindowReport {
            obstacle_ids: Vec::new(),
            entry: problem.p,
            exit: problem.q,
            initial_detour,
            generations: outcome.curve.len() as u32,
            converged_at: outcome.converged_at,
            stop_reason: outcome.stop_reason,
            evaluations: outcome.evaluations + operator_evals + kept,
            convergence: outcome.curve,
        };
        Ok(Attempt::Searched(Box::new(Search {
            cost: outcome.evaluation.cost,
            safe: outcome.evaluation.is_safe(),
            shortfall: outcome.evaluation.penetration,
            risk: outcome.evaluation.risk,
            static_window,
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
        obstacles: &[usize],
        rng: &mut ChaCha8Rng,
    ) -> Result<ga::GaOutcome, Interrupt> {
        // Among static obstacles the visibility seed is the answer up to its arc polygons
        // and the turn penalty: the GA only has to confirm it, so a stall ends it sooner.
        // A safe warm seed is last second's answer: the GA only has to confirm it too.
        let mut params = self.input.planner.ga;
        if seeds.shortest.is_some() {
            params.stall_generations = params.stall_generations.map(|s| s.min(SEEDED_STALL));
        }
        if !self.field.is_static() {
            params.stall_generations = params.stall_generations.map(|s| s.min(MOVING_STALL));
            if self.field.only_known_motion(obstacles) {
                params.safe_stall_generations = Some(EXACT_STALL);
            }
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
        seeds: Seeds,
        mut outcome: ga::GaOutcome,
    ) -> (ga::GaOutcome, u64) {
        let (p, q) = (problem.p, problem.q);
        let Seeds {
            detours,
            shortest,
            warm,
            ..
        } = seeds;
        let shortest = shortest
            .filter(|w| !doubles_back(p, q, w))
            .map(|w| (problem.evaluate(&w), w));
        let shortest_evals = u64::from(shortest.is_some());
        // The answer is never worse than the operator's own detour: the binary coding can
        // only approximate a seed that hugs the margin, and a quantised seed may be unsafe.
        // Nor worse than the warm seed, for the same reason.
        if let Some(d) = cheapest(&detours)
            && d.evaluation.cost < outcome.evaluation.cost
        {
            outcome.waypoints = d.waypoints.clone();
            outcome.evaluation = d.evaluation;
        }
        if let Some((e, w)) = &warm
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
        if let Some((e, w)) = warm.filter(|(e, _)| e.is_safe()) {
            let mut polished = w.clone();
            warm_evals = refine(problem, &mut polished) + 1;
            let polished_eval = problem.evaluate(&polished);
            let (best, candidate) = if polished_eval.is_safe() && polished_eval.cost <= e.cost {
                (polished_eval, polished)
            } else {
                (e, w)
            };
            let within = |cost: Real| {
                cost <= outcome.evaluation.cost * (1.0 + self.input.planner.switch_margin)
            };
            if within(best.cost) {
                outcome.waypoints = candidate;
                outcome.evaluation = best;
            } else if let Some(side) = side_of(p, q, &candidate)
                && side_of(p, q, &outcome.waypoints) != Some(side)
                && let Some(d) = cheapest_on(&detours, side)
                && within(d.evaluation.cost)
            {
                // A previous detour far wider than it need now be is narrowed on its own
                // side, with the operator's detour there, rather than traded for the other.
                outcome.waypoints = d.waypoints.clone();
                outcome.evaluation = d.evaluation;
            }
        }
        (outcome, polish_evals + shortest_evals + warm_evals)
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
    pub(super) fn statically_blocked(&self, w: Vec2) -> bool {
        self.field
            .obstacles
            .iter()
            .filter(|o| !o.is_timed())
            .any(|o| o.polygon.distance_to_point(w) < o.max_margin())
    }

    /// Whether every arrival at the path's end `q`, from the earliest the UAV can make
    /// (straight from the path's start `p`, left at `t_p`, at airspeed plus wind: no
    /// detour, however wide its window, is faster) to the horizon, falls inside some moving
    /// obstacle's required margin, sampled every [`END_CHECK_STEP`]: then no detour can
    /// help, and searching for one only spends the budget.
    pub(super) fn end_blocked_until_horizon(&self, p: Vec2, t_p: Seconds, q: Vec2) -> bool {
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
    pub(super) fn bounds(
        &self,
        obstacles: &[usize],
        p: Vec2,
        q: Vec2,
        t_p: Seconds,
        span: Metres,
    ) -> Aabb {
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
