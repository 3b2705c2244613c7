//! The collision risk a timed path runs, obstacle by obstacle (DESIGN §3.8), the wait at
//! its last point included.

use super::field::ObstacleField;
use crate::geometry::polyline::{locate_arc_length, polyline_length};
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

/// The soft risk (beyond the hard horizon) of the path flown at `times` outside the window
/// `window` (arc lengths from P to Q) and outside the spans `pending` of the conflicts still
/// to be planned after it, and the wait at the end as the path now flies it: what a
/// window's detour must leave room for (DESIGN §3.9).
pub(super) fn soft_risk_outside(
    field: &ObstacleField,
    positions: &[Vec2],
    times: &[Seconds],
    window: (Metres, Metres),
    pending: &[(Metres, Metres)],
) -> Real {
    let total = polyline_length(positions);
    let mut covered: Vec<(Metres, Metres)> = std::iter::once(window)
        .chain(pending.iter().copied())
        .map(|(a, b)| (a.max(0.0), b.min(total)))
        .filter(|(a, b)| b >= a)
        .collect();
    covered.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut risk = 0.0;
    let mut from = 0.0;
    for (a, b) in covered {
        if a > from {
            risk += soft_risk_between(field, positions, times, from, a);
        }
        from = from.max(b);
    }
    if from < total {
        risk += soft_risk_between(field, positions, times, from, total);
    }
    {
        let last = positions.len() - 1;
        let until = (times[last] + field.rule.hold).min(field.t_end);
        risk += field.soft_risk(
            positions[last],
            times[last],
            positions[last],
            until.max(times[last]),
        );
    }
    risk
}

/// The soft risk of the path flown at `times` between arc lengths `s_from` and `s_to`.
fn soft_risk_between(
    field: &ObstacleField,
    positions: &[Vec2],
    times: &[Seconds],
    s_from: Metres,
    s_to: Metres,
) -> Real {
    let entry = locate_arc_length(positions, s_from);
    let exit = locate_arc_length(positions, s_to);
    let mut points = vec![(entry.point, entry.interpolate(times))];
    // The vertices between the two ends: those that end the entry's segment up to the one
    // that starts the exit's.
    for i in entry.segment + 1..=exit.segment {
        points.push((positions[i], times[i]));
    }
    points.push((exit.point, exit.interpolate(times)));
    points
        .windows(2)
        .filter(|w| w[1].1 > w[0].1 || (w[1].0 - w[0].0).norm() > 0.0)
        .map(|w| field.soft_risk(w[0].0, w[0].1, w[1].0, w[1].1))
        .sum()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::testing::{field, input};
    use serde_json::json;

    #[test]
    fn a_pending_conflict_s_risk_is_left_to_it_and_the_rest_is_counted_once() {
        // A 300 m path at 10 m/s along y = 25; a target tracked at 3 m of noise flies north
        // along x = 200 and crosses it 5 s after the UAV passes there: its risk beyond the
        // 3 s hard horizon is there.
        let track: Vec<serde_json::Value> = (-9..=0)
            .map(|k| {
                let t = f64::from(k);
                json!({"t": t, "x": 200.0, "y": -225.0 + 10.0 * t, "sigma": 3.0})
            })
            .collect();
        let input = input(json!({
            "global_path": [{"x": 0, "y": 25}, {"x": 300, "y": 25}],
            "obstacles": [{"id": "t", "polygon": [{"x": -3, "y": -3}, {"x": 3, "y": -3},
                {"x": 3, "y": 3}, {"x": -3, "y": 3}], "track": track}],
            "uav": {"speed": 10, "safety_distance": 5},
            "planner": {"hold_after_arrival_s": 0}
        }));
        let field = field(&input, 120.0);
        let positions = [Vec2::new(0.0, 25.0), Vec2::new(300.0, 25.0)];
        let times = [0.0, 30.0];
        let whole = soft_risk_outside(&field, &positions, &times, (0.0, 0.0), &[]);
        assert!(whole > 1e-6, "{whole}");
        // A window at the start pays nothing for a pass a later conflict covers.
        let left = soft_risk_outside(&field, &positions, &times, (0.0, 50.0), &[(150.0, 250.0)]);
        assert!(left < 1e-3 * whole, "{left} of {whole}");
        // Pieces add up: outside [0, 120] and outside [120, 300] make the whole once (to
        // the closed form's splitting of a stretch).
        let a = soft_risk_outside(&field, &positions, &times, (0.0, 120.0), &[]);
        let b = soft_risk_outside(&field, &positions, &times, (120.0, 300.0), &[]);
        assert!(
            (a + b - whole).abs() <= 1e-5 * whole,
            "{a} + {b} vs {whole}"
        );
    }
}
