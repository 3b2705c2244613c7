//! A window planned within its leg and widened while its detour shows P and Q sat too
//! close to the obstacles; then opened out over the leg's room (DESIGN §5.1, §5.3).

use rand_chacha::ChaCha8Rng;

use super::parts::{
    Attempt, PlannedWindow, Search, TimedPath, WIDENINGS, WindowOutcome, WindowPlanner,
    at_inner_waypoints, doubles_back, is_exact,
};
use crate::geometry::Aabb;
use crate::geometry::polyline::{polyline_length, vertices_with_arcs};
use crate::math::{Metres, Real, Vec2};
use crate::planning::answer::WindowReport;
use crate::planning::decision::ConflictWindow;
use crate::planning::ga::StopReason;
use crate::planning::input::Interrupt;
use crate::planning::operator::refine;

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
    pub(super) fn plan_span(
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
            last_reason = self.why_unsafe(&search);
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

    /// Which part of the rule (DESIGN §3.9) the best detour of an unsafe search breaks: a
    /// margin (safety distance + k·σ up to the hard horizon, the safety distance after), or
    /// the risk budget beyond the hard horizon.
    fn why_unsafe(&self, search: &Search<'_>) -> String {
        let field = self.field;
        let rule = &field.rule;
        if search.shortfall > 0.0 {
            let margins = if field.hard_until < field.t_end {
                format!(
                    "safety distance + k·σ for the first {:.1} s, the safety distance after",
                    rule.hard_horizon
                )
            } else {
                "safety distance + k·σ".to_string()
            };
            format!(
                "no detour keeps the required margin ({margins}): the best falls {:.2} m short",
                search.shortfall
            )
        } else if search.risk > search.problem.risk_budget {
            format!(
                "no detour keeps the collision risk beyond the hard horizon within max_risk \
                 {:.1e}: the best runs {:.2e} there",
                rule.max_risk,
                search.risk + (rule.max_risk - search.problem.risk_budget)
            )
        } else {
            "no safe detour found".to_string()
        }
    }

    /// Lets a planned detour leave and rejoin the working path anywhere within `room`
    /// (DESIGN §5.1): the detour, flown as part of the whole room, polished by the minimum
    /// search with its entry and exit free, and (among static obstacles) the room's
    /// visibility-graph shortest path; the cheapest safe one, with the working path kept
    /// wherever it still follows it.
    pub(super) fn open_out(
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
        // The minimum search cannot beat an exact shortest path (see `attempt`). Past paths
        // known exactly the detour's own polish is all it needs: on fleets of 50 and 100
        // UAVs, polishing over the room shortened their paths by 0.11 % in total for 40 %
        // of the plan time, at 500 UAVs for 80 % (DESIGN §5.1).
        if !exact && !self.field.only_known_motion(&window.obstacles) {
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
}
