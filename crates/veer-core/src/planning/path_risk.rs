//! The collision risk a timed path runs, obstacle by obstacle (DESIGN §3.8), the wait at
//! its last point included.

use super::field::ObstacleField;
use crate::geometry::polyline::locate_arc_length;
use crate::math::{Metres, Real, Seconds, Vec2};

/// The risk a path runs against one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleRisk {
    /// The expected number of entries into the polygon grown by the safety distance, which
    /// bounds the probability of coming within the safety distance.
    pub risk: Real,
    /// When the largest contribution is run.
    pub peak_t: Seconds,
}

/// The risk a path runs, per obstacle (request order) and in total.
#[derive(Debug, Clone, PartialEq)]
pub struct PathRisk {
    /// The sum over the obstacles (a bound on the chance of any of them, by the union).
    pub total: Real,
    /// What the risk budget counts (DESIGN §3.9): the moving obstacles' risk beyond the
    /// hard horizon.
    pub beyond_hard_horizon: Real,
    /// Per obstacle, in the request's order.
    pub obstacles: Vec<ObstacleRisk>,
}

/// The risk of flying `path` (positions with arrival times) and then waiting at its last
/// point for `hold` seconds, counted from time `from` on and up to the field's horizon.
#[must_use]
pub(super) fn path_risk(
    field: &ObstacleField,
    path: &[(Vec2, Seconds)],
    hold: Seconds,
    from: Seconds,
) -> PathRisk {
    let mut legs: Vec<((Vec2, Seconds), (Vec2, Seconds))> =
        path.windows(2).map(|w| (w[0], w[1])).collect();
    if let Some(&(end, t)) = path.last() {
        let until = (t + hold).min(field.t_end);
        if until > t {
            legs.push(((end, t), (end, until)));
        }
    }
    let obstacles: Vec<ObstacleRisk> = field
        .obstacles
        .iter()
        .map(|o| {
            let (mut risk, mut peak) = (0.0, (0.0, from));
            for &((a, ta), (b, tb)) in &legs {
                let (r, t) = o.risk_with_peak(a, ta, b, tb.min(field.t_end), from);
                risk += r;
                if r > peak.0 {
                    peak = (r, t);
                }
            }
            ObstacleRisk {
                risk,
                peak_t: peak.1,
            }
        })
        .collect();
    let beyond_hard_horizon = legs
        .iter()
        .map(|&((a, ta), (b, tb))| field.soft_risk(a, ta, b, tb))
        .sum();
    PathRisk {
        total: obstacles.iter().map(|o| o.risk).sum(),
        beyond_hard_horizon,
        obstacles,
    }
}

/// The risk beyond the hard horizon (DESIGN §3.9) that the timed path `positions`, `times`
/// runs outside the stretch between arc lengths `s_from` and `s_to`, the hold at its end
/// included when the stretch does not reach it: what a window's detour cannot change.
#[must_use]
pub(super) fn soft_risk_outside(
    field: &ObstacleField,
    positions: &[Vec2],
    times: &[Seconds],
    s_from: Metres,
    s_to: Metres,
) -> Real {
    let entry = locate_arc_length(positions, s_from);
    let exit = locate_arc_length(positions, s_to);
    let (p, t_p) = (entry.point, entry.interpolate(times));
    let (q, t_q) = (exit.point, exit.interpolate(times));
    let mut risk = 0.0;
    let mut segment = |a: Vec2, ta: Seconds, b: Vec2, tb: Seconds| {
        if tb > ta || (b - a).norm() > 0.0 {
            risk += field.soft_risk(a, ta, b, tb);
        }
    };
    for i in 0..entry.segment {
        segment(positions[i], times[i], positions[i + 1], times[i + 1]);
    }
    if entry.segment < positions.len() - 1 {
        segment(positions[entry.segment], times[entry.segment], p, t_p);
    }
    let after = exit.segment + 1;
    if after < positions.len() {
        segment(q, t_q, positions[after], times[after]);
        for i in after..positions.len() - 1 {
            segment(positions[i], times[i], positions[i + 1], times[i + 1]);
        }
        let last = positions.len() - 1;
        let until = (times[last] + field.rule.hold).min(field.t_end);
        segment(
            positions[last],
            times[last],
            positions[last],
            until.max(times[last]),
        );
    }
    risk
}

/// Whether the timed path keeps the rule (DESIGN §3.9): every margin along it and while
/// it waits at its end, and a risk beyond the hard horizon within the budget.
#[must_use]
pub(super) fn keeps_rule(field: &ObstacleField, positions: &[Vec2], times: &[Seconds]) -> bool {
    let clear = positions
        .windows(2)
        .zip(times.windows(2))
        .all(|(p, t)| field.is_clear(p[0], t[0], p[1], t[1]));
    let (Some(&end), Some(&t)) = (positions.last(), times.last()) else {
        return clear;
    };
    let until = (t + field.rule.hold).min(field.t_end).max(t);
    if !clear || !field.is_clear(end, t, end, until) {
        return false;
    }
    let timed: Vec<(Vec2, Seconds)> = positions
        .iter()
        .copied()
        .zip(times.iter().copied())
        .collect();
    path_risk(field, &timed, field.rule.hold, field.hard_until).beyond_hard_horizon
        <= field.rule.max_risk
}
