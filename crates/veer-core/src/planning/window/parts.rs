//! A window's planner and what it hands back: the window planned, the path it lies on,
//! one attempt's outcome, and the small geometric tests both steps share.

use std::time::Instant;

use crate::geometry::polyline::vertices_between;
use crate::math::{Metres, Real, Seconds, Vec2};
use crate::planning::answer::WindowReport;
use crate::planning::cost::LocalProblem;
use crate::planning::field::ObstacleField;
use crate::planning::input::{Control, PlanInput};
use crate::planning::visibility::Visibility;

/// Attempts per window, each with P and Q moved further out.
pub(in crate::planning) const WIDENINGS: usize = 4;

/// A window's safe detour, ready to splice.
#[derive(Debug, Clone)]
pub(in crate::planning) struct PlannedWindow {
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
pub(in crate::planning) enum WindowOutcome {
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
pub(in crate::planning) struct TimedPath<'a> {
    /// The path's vertices, in order.
    pub positions: &'a [Vec2],
    /// Arrival times, one per vertex.
    pub times: &'a [Seconds],
    /// The arc-length spans of the conflicts on it still to be planned after this window:
    /// the risk they run is theirs to bring down, not this window's to pay for (DESIGN §3.9).
    pub pending: &'a [(Metres, Metres)],
}

/// What every window of one plan shares.
pub(in crate::planning) struct WindowPlanner<'a> {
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
pub(super) enum Attempt<'a> {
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
pub(super) struct Search<'a> {
    pub(super) planned: PlannedWindow,
    /// The local problem it solved, to judge other detours over the same P and Q.
    pub(super) problem: LocalProblem<'a>,
    pub(super) cost: Real,
    pub(super) safe: bool,
    /// The best detour's shortfall below the margins and its risk beyond the hard horizon.
    pub(super) shortfall: Metres,
    pub(super) risk: Real,
    /// The window's obstacles are static and the visibility graph found a way round: then
    /// opening out over the room finds the best entry and exit.
    pub(super) static_window: bool,
}

impl Search<'_> {
    /// Whether the narrower window's detour `narrow`, flown as part of this search's wider
    /// window (the working path from this P to its P, its detour, then on to this Q), costs
    /// no more than this search's own answer.
    pub(super) fn costs_no_less_than(&self, narrow: &PlannedWindow, path: &[Vec2]) -> bool {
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
pub(super) fn at_inner_waypoints(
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
pub(super) fn is_exact(e: &crate::planning::cost::Evaluation) -> bool {
    e.is_safe() && e.cost <= e.time
}

/// Whether a local path looks like its window began too close to the obstacles: it goes
/// back behind P or on beyond Q along P → Q, or it is more than 1.5 times as long as PQ.
pub(super) fn doubles_back(p: Vec2, q: Vec2, interior: &[Vec2]) -> bool {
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
