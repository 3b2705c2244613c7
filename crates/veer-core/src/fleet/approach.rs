//! Timed paths and how close two of them come (DESIGN §5.7). Between consecutive times of
//! either path both move in straight lines, so each stretch's least distance has a closed
//! form: the measure is exact, not sampled.

use crate::geometry::polyline::position_at_time;
use crate::math::Vec2;
use crate::model::{IntentPointMsg, PathPointMsg, PlanRequest, PlanResponse};

/// Where UAV `u` will be, as veer answered it: its path, or the escape of an `infeasible`
/// answer (what the README tells it to fly), or else its global path at its airspeed (what it
/// flies without a new plan). Times strictly increase; at least two points.
#[must_use]
pub fn timed_path(resp: &PlanResponse, u: &PlanRequest) -> Vec<IntentPointMsg> {
    let from = |path: &[PathPointMsg]| -> Vec<IntentPointMsg> {
        path.iter()
            .map(|p| IntentPointMsg {
                x: p.x,
                y: p.y,
                t: p.t,
                sigma_m: None,
            })
            .collect()
    };
    let mut points = if !resp.path.is_empty() {
        from(&resp.path)
    } else if let Some(e) = resp.escape.as_ref().filter(|e| !e.path.is_empty()) {
        from(&e.path)
    } else {
        let mut t = u.uav.start_time.unwrap_or(0.0);
        let mut prev: Option<Vec2> = None;
        u.global_path
            .iter()
            .map(|p| {
                let here = Vec2::new(p.x, p.y);
                if let Some(q) = prev {
                    t += (here - q).norm() / u.uav.speed;
                }
                prev = Some(here);
                IntentPointMsg {
                    x: p.x,
                    y: p.y,
                    t,
                    sigma_m: None,
                }
            })
            .collect()
    };
    points.dedup_by(|b, a| b.t <= a.t);
    if points.len() == 1 {
        let p = points[0];
        points.push(IntentPointMsg { t: p.t + 1.0, ..p });
    }
    points
}

/// `path` and a wait of `hold` seconds at its end: how long the planner keeps a path's goal
/// clear after the arrival (the answer's `safety.hold_after_arrival_s`).
#[must_use]
pub fn with_hold(mut path: Vec<IntentPointMsg>, hold: f64) -> Vec<IntentPointMsg> {
    if let Some(&last) = path.last()
        && hold > 0.0
    {
        path.push(IntentPointMsg {
            t: last.t + hold,
            ..last
        });
    }
    path
}

/// Where `p` (not empty) is at `t`: interpolated in time, held at its ends.
fn at(p: &[IntentPointMsg], t: f64) -> Vec2 {
    position_at_time(p, t, |q| q.t, |q| Vec2::new(q.x, q.y)).unwrap_or_else(Vec2::zeros)
}

/// The least distance between two timed paths (neither empty, each held at its ends) from
/// `first` to `last`, and when; `None` when `first > last`.
#[must_use]
pub fn closest_between(
    a: &[IntentPointMsg],
    b: &[IntentPointMsg],
    first: f64,
    last: f64,
) -> Option<(f64, f64)> {
    if first > last || a.is_empty() || b.is_empty() {
        return None;
    }
    let mut times: Vec<f64> = a
        .iter()
        .chain(b)
        .map(|p| p.t)
        .filter(|t| (first..=last).contains(t))
        .chain([first, last])
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let gap = |t: f64| at(a, t) - at(b, t);
    let mut best = (f64::INFINITY, first);
    for &t in &times {
        let d = gap(t).norm();
        if d < best.0 {
            best = (d, t);
        }
    }
    for w in times.windows(2) {
        let (d0, d1) = (gap(w[0]), gap(w[1]));
        let v = d1 - d0;
        let vv = v.norm_squared();
        if vv > 0.0 {
            let f = (-d0.dot(&v) / vv).clamp(0.0, 1.0);
            let d = (d0 + v * f).norm();
            if d < best.0 {
                best = (d, w[0] + f * (w[1] - w[0]));
            }
        }
    }
    Some(best)
}

/// The smallest distance between two timed paths while both are flown (from the later
/// start to the earlier arrival: before its start a UAV is on its pad, after its arrival it
/// is done) and when; `None` when the flights do not overlap.
#[must_use]
pub fn closest_approach(a: &[IntentPointMsg], b: &[IntentPointMsg]) -> Option<(f64, f64)> {
    let (fa, la) = (a.first()?, a.last()?);
    let (fb, lb) = (b.first()?, b.last()?);
    closest_between(a, b, fa.t.max(fb.t), la.t.min(lb.t))
}

/// The least distance from `own` while it is flown (from its first time to its last) to
/// `other` held at its ends (on its pad before it leaves, at its goal after it arrives):
/// what a plan against `other` as an intent keeps.
#[must_use]
pub fn closest_to_held(own: &[IntentPointMsg], other: &[IntentPointMsg]) -> Option<(f64, f64)> {
    closest_between(own, other, own.first()?.t, own.last()?.t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, t: f64) -> IntentPointMsg {
        IntentPointMsg {
            x,
            y,
            t,
            sigma_m: None,
        }
    }

    #[test]
    fn the_closest_approach_falls_between_waypoints_in_closed_form() {
        // Relative position (50 − 10t, −60 + 10t): closest at t = 5.5, √50 apart.
        let a = [p(0.0, 0.0, 0.0), p(100.0, 0.0, 10.0)];
        let b = [p(50.0, -60.0, 0.0), p(50.0, 140.0, 20.0)];
        let (d, t) = closest_approach(&a, &b).expect("overlapping flights");
        assert!((t - 5.5).abs() < 1e-12 && (d - 50f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_held_end_counts_for_the_plan_but_not_while_both_fly() {
        // b waits on its pad at (50, 3) until 20 s; a passes over it at 5 s.
        let a = [p(0.0, 0.0, 0.0), p(100.0, 0.0, 10.0)];
        let b = [p(50.0, 3.0, 20.0), p(50.0, 200.0, 40.0)];
        assert_eq!(closest_approach(&a, &b), None);
        let (d, t) = closest_to_held(&a, &b).expect("a is flown");
        assert!((d - 3.0).abs() < 1e-12 && (t - 5.0).abs() < 1e-12);
        // b2 crosses a's goal at 25 s, long after a arrived: not while both fly, but
        // within the 30 s that a's plan keeps its goal clear.
        let b2 = [p(100.0, -50.0, 20.0), p(100.0, 50.0, 30.0)];
        assert_eq!(closest_approach(&a, &b2), None);
        let waiting = with_hold(a.to_vec(), 30.0);
        assert_eq!(waiting.len(), 3);
        let (d, t) = closest_to_held(&waiting, &b2).expect("a is flown");
        assert!(d.abs() < 1e-12 && (t - 25.0).abs() < 1e-12, "{d} at {t}");
    }
}
