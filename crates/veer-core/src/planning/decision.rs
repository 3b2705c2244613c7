//! Which obstacles threaten the path, and where (DESIGN §4, article Figure 1).

use super::field::{FieldObstacle, ObstacleField};
use crate::geometry::point_at_arc_length;
use crate::math::{Metres, Real, Seconds, Vec2};

/// What the decision found for one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleDecision {
    /// Smallest UAV–obstacle distance along the path (negative: the depth it enters).
    pub min_clearance: Metres,
    /// Whether the required margin is violated anywhere, or the risk beyond the hard
    /// horizon is one the budget cannot carry.
    pub threat: bool,
    /// The collision risk beyond the hard horizon (DESIGN §3.9), the hold at the end
    /// included.
    pub risk: Real,
}

/// A stretch of path, in arc length, that must be replanned.
#[derive(Debug, Clone, PartialEq)]
pub struct ConflictWindow {
    /// Arc length of the entry point P.
    pub s_entry: Metres,
    /// Arc length of the exit point Q.
    pub s_exit: Metres,
    /// Indices of the obstacles that cause it.
    pub obstacles: Vec<usize>,
    /// Arc lengths of the waypoints before and after it: how far it may grow.
    pub leg: (Metres, Metres),
}

/// The arc lengths of the waypoints a path must visit, ascending, from 0 to its length. A
/// conflict window stays within one leg between two of them (DESIGN §5.3), so that a
/// detour never cuts a waypoint off.
#[derive(Debug, Clone, PartialEq)]
pub struct Legs(Vec<Metres>);

impl Legs {
    /// The legs of a path of length `total` with waypoints at arc lengths `arcs`.
    #[must_use]
    pub fn new(mut arcs: Vec<Metres>, total: Metres) -> Self {
        arcs.retain(|s| s.is_finite() && *s > 0.0 && *s < total);
        arcs.push(0.0);
        arcs.push(total.max(0.0));
        arcs.sort_by(Metres::total_cmp);
        Self(arcs)
    }

    /// The leg holding the middle of the stretch from `a` to `b`.
    #[must_use]
    pub fn around(&self, a: Metres, b: Metres) -> (Metres, Metres) {
        let mid = 0.5 * (a + b);
        let i = self
            .0
            .partition_point(|s| *s <= mid)
            .clamp(1, self.0.len() - 1);
        (self.0[i - 1], self.0[i])
    }

    /// The stretch from `a` to `b` cut at every waypoint inside it.
    fn split(&self, a: Metres, b: Metres) -> impl Iterator<Item = (Metres, Metres)> + '_ {
        let cuts: Vec<Metres> = std::iter::once(a)
            .chain(self.0.iter().copied().filter(|s| *s > a && *s < b))
            .chain(std::iter::once(b))
            .collect();
        (0..cuts.len() - 1).map(move |i| (cuts[i], cuts[i + 1]))
    }
}

/// The decision over a whole path.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// One entry per obstacle of the field.
    pub obstacles: Vec<ObstacleDecision>,
    /// Merged conflict windows in path order; empty means `clear`.
    pub windows: Vec<ConflictWindow>,
}

/// Sub-segments are at most this fraction of the safety distance long, so that a window's
/// edge is located to within a fraction of the margin.
const SUBSEGMENTS_PER_SEGMENT_MAX: usize = 2048;

/// Walks the timed path and finds threats and conflict windows, each widened by the field's
/// safety distance on both sides (DESIGN §4) within its leg of `legs`.
#[must_use]
pub fn decide(path: &[Vec2], times: &[Seconds], field: &ObstacleField, legs: &Legs) -> Decision {
    let widen = field.safety_distance;
    let total: Metres = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let step = (widen.max(total * 1e-4)).max(1e-6);
    let pieces = timed_pieces(path, times, field);
    let mut obstacles = Vec::with_capacity(field.obstacles.len());
    let mut raw: Vec<(usize, Metres, Metres)> = Vec::new();
    for (i, obstacle) in field.obstacles.iter().enumerate() {
        let mut min_clearance = Real::INFINITY;
        let mut threat = false;
        let mut current: Option<(Metres, Metres)> = None;
        for &(s, a, ta, b, tb) in &pieces {
            let len = (b - a).norm();
            min_clearance = min_clearance.min(obstacle.clearance(a, ta, b, tb));
            if field.check(i, a, ta, b, tb).penetration > 0.0 {
                threat = true;
                let m = ((len / step).ceil() as usize).clamp(1, SUBSEGMENTS_PER_SEGMENT_MAX);
                for k in 0..m {
                    let (f0, f1) = (k as Real / m as Real, (k + 1) as Real / m as Real);
                    let (p0, p1) = (a + (b - a) * f0, a + (b - a) * f1);
                    let (t0, t1) = (ta + (tb - ta) * f0, ta + (tb - ta) * f1);
                    if field.check(i, p0, t0, p1, t1).penetration > 0.0 {
                        let (lo, hi) = (s + len * f0, s + len * f1);
                        current = Some(match current {
                            Some((start, _)) => (start, hi),
                            None => (lo, hi),
                        });
                    } else if let Some((lo, hi)) = current.take() {
                        raw.push((i, lo, hi));
                    }
                }
            } else if let Some((lo, hi)) = current.take() {
                raw.push((i, lo, hi));
            }
        }
        if let Some((lo, hi)) = current.take() {
            raw.push((i, lo, hi));
        }
        obstacles.push(ObstacleDecision {
            min_clearance,
            threat,
            risk: pieces
                .iter()
                .map(|&(_, a, ta, b, tb)| field.soft_risk_of(obstacle, a, ta, b, tb))
                .sum(),
        });
    }
    // Over the budget: the riskiest obstacles' encounters become windows until what is
    // left is at most half the budget, so that their detours have room (DESIGN §3.9).
    let total_risk: Real = obstacles.iter().map(|o| o.risk).sum();
    if total_risk > field.rule.max_risk {
        let mut order: Vec<usize> = (0..obstacles.len()).collect();
        order.sort_by(|a, b| obstacles[*b].risk.total_cmp(&obstacles[*a].risk));
        let mut left = total_risk;
        for i in order {
            if left <= 0.5 * field.rule.max_risk || obstacles[i].risk <= 0.0 {
                break;
            }
            if let Some((lo, hi)) = risky_span(&field.obstacles[i], field, &pieces, step) {
                raw.push((i, lo, hi));
                obstacles[i].threat = true;
            }
            left -= obstacles[i].risk;
        }
    }
    // Each span cut at the waypoints it passes, each piece knowing its leg.
    let raw: Vec<ConflictWindow> = raw
        .into_iter()
        .flat_map(|(i, lo, hi)| {
            legs.split(lo, hi).map(move |(a, b)| ConflictWindow {
                s_entry: a,
                s_exit: b,
                obstacles: vec![i],
                leg: legs.around(a, b),
            })
        })
        .collect();
    // One span per obstacle and leg, from where the path first enters its margin to where
    // it last leaves it: a path that crosses a concave obstacle's arms twice gets one detour
    // around (or through) it, not two tiny windows whose detours double back.
    let mut raw = coalesce_per_obstacle(raw, path);
    for w in &mut raw {
        w.s_entry = (w.s_entry - widen).max(w.leg.0);
        w.s_exit = (w.s_exit + widen).min(w.leg.1);
    }
    Decision {
        obstacles,
        windows: merge(raw),
    }
}

/// The path cut into its segments, each with the arc length it starts at, followed by the
/// wait at its end (DESIGN §3.9) as a piece of no length.
fn timed_pieces(
    path: &[Vec2],
    times: &[Seconds],
    field: &ObstacleField,
) -> Vec<(Metres, Vec2, Seconds, Vec2, Seconds)> {
    let mut out = Vec::with_capacity(path.len());
    let mut s = 0.0;
    for (j, w) in path.windows(2).enumerate() {
        out.push((s, w[0], times[j], w[1], times[j + 1]));
        s += (w[1] - w[0]).norm();
    }
    if let (Some(&end), Some(&t)) = (path.last(), times.last()) {
        let until = (t + field.rule.hold).min(field.t_end);
        if until > t {
            out.push((s, end, t, end, until));
        }
    }
    out
}

/// Where along the path an obstacle's risk beyond the hard horizon is run: from where 1 %
/// of it has accumulated to where 99 % has, in arc length, located to `step`.
fn risky_span(
    obstacle: &FieldObstacle,
    field: &ObstacleField,
    pieces: &[(Metres, Vec2, Seconds, Vec2, Seconds)],
    step: Metres,
) -> Option<(Metres, Metres)> {
    let mut parts: Vec<(Metres, Metres, Real)> = Vec::new();
    for &(s, a, ta, b, tb) in pieces {
        let len = (b - a).norm();
        let m = ((len / step).ceil() as usize).clamp(1, SUBSEGMENTS_PER_SEGMENT_MAX);
        for k in 0..m {
            let (f0, f1) = (k as Real / m as Real, (k + 1) as Real / m as Real);
            let (p0, p1) = (a + (b - a) * f0, a + (b - a) * f1);
            let (t0, t1) = (ta + (tb - ta) * f0, ta + (tb - ta) * f1);
            let r = field.soft_risk_of(obstacle, p0, t0, p1, t1);
            if r > 0.0 {
                parts.push((s + len * f0, s + len * f1, r));
            }
        }
    }
    let total: Real = parts.iter().map(|p| p.2).sum();
    if total <= 0.0 {
        return None;
    }
    let (mut acc, mut lo, mut hi) = (0.0, None, None);
    for &(a, b, r) in &parts {
        acc += r;
        if lo.is_none() && acc >= 0.01 * total {
            lo = Some(a);
        }
        if hi.is_none() && acc >= 0.99 * total {
            hi = Some(b);
        }
    }
    Some((lo?, hi?))
}

/// Joins the spans of one obstacle, unless the path goes away between them: a path that
/// leaves an obstacle, makes an excursion (to a waypoint, around a loop) and passes it again
/// keeps two windows, or the joined detour would cut the excursion off.
fn coalesce_per_obstacle(raw: Vec<ConflictWindow>, path: &[Vec2]) -> Vec<ConflictWindow> {
    let stays_near = |from: Metres, to: Metres| {
        if to <= from {
            return true;
        }
        let chord = (point_at_arc_length(path, to).0 - point_at_arc_length(path, from).0).norm();
        to - from <= 1.5 * chord + 1e-9
    };
    let mut out: Vec<ConflictWindow> = Vec::with_capacity(raw.len());
    for w in raw {
        match out.iter_mut().find(|o| {
            o.obstacles == w.obstacles && o.leg == w.leg && stays_near(o.s_exit, w.s_entry)
        }) {
            Some(o) => {
                o.s_entry = o.s_entry.min(w.s_entry);
                o.s_exit = o.s_exit.max(w.s_exit);
            }
            None => out.push(w),
        }
    }
    out
}

/// Merges overlapping (or touching) windows of one leg, uniting their obstacle lists.
#[must_use]
pub fn merge(mut windows: Vec<ConflictWindow>) -> Vec<ConflictWindow> {
    windows.sort_by(|a, b| a.s_entry.total_cmp(&b.s_entry));
    let mut out: Vec<ConflictWindow> = Vec::with_capacity(windows.len());
    for w in windows {
        match out.last_mut() {
            Some(last) if w.leg == last.leg && w.s_entry <= last.s_exit => {
                last.s_exit = last.s_exit.max(w.s_exit);
                for o in w.obstacles {
                    if !last.obstacles.contains(&o) {
                        last.obstacles.push(o);
                    }
                }
                last.obstacles.sort_unstable();
            }
            _ => out.push(w),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_obstacle_crossed_twice_gives_one_window() {
        let w = |a, b, o| ConflictWindow {
            s_entry: a,
            s_exit: b,
            obstacles: vec![o],
            leg: (0.0, 20.0),
        };
        let straight = [Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)];
        let raw = vec![w(1.0, 2.0, 0), w(6.0, 7.0, 1), w(3.0, 4.0, 0)];
        let spans = coalesce_per_obstacle(raw.clone(), &straight);
        assert_eq!(spans, vec![w(1.0, 4.0, 0), w(6.0, 7.0, 1)]);
        // Between s = 2 and s = 3 this path goes 0.5 out and back: 1 along it, 0 apart.
        let excursion = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 0.5),
            Vec2::new(2.0, 0.0),
            Vec2::new(9.0, 0.0),
        ];
        let spans = coalesce_per_obstacle(raw, &excursion);
        assert_eq!(spans.len(), 3, "{spans:?}");
    }

    #[test]
    fn merges_overlapping_windows() {
        let w = |a, b, o| ConflictWindow {
            s_entry: a,
            s_exit: b,
            obstacles: vec![o],
            leg: (0.0, 20.0),
        };
        let merged = merge(vec![w(5.0, 7.0, 1), w(1.0, 3.0, 0), w(2.5, 4.0, 2)]);
        assert_eq!(merged.len(), 2);
        assert_eq!(
            merged[0],
            ConflictWindow {
                s_entry: 1.0,
                s_exit: 4.0,
                obstacles: vec![0, 2],
                leg: (0.0, 20.0),
            }
        );
        assert_eq!(merged[1].obstacles, vec![1]);
    }

    #[test]
    fn windows_stop_at_waypoints() {
        let legs = Legs::new(vec![0.0, 5.0, 12.0, 20.0], 20.0);
        assert_eq!(legs.around(5.0, 12.0), (5.0, 12.0));
        assert_eq!(legs.around(11.0, 14.0), (12.0, 20.0));
        let pieces: Vec<_> = legs.split(3.0, 14.0).collect();
        assert_eq!(pieces, vec![(3.0, 5.0), (5.0, 12.0), (12.0, 14.0)]);
        let w = |a, b, leg| ConflictWindow {
            s_entry: a,
            s_exit: b,
            obstacles: vec![0],
            leg,
        };
        // Touching at the waypoint s = 5: two legs, two windows.
        let merged = merge(vec![w(3.0, 5.0, (0.0, 5.0)), w(5.0, 7.0, (5.0, 12.0))]);
        assert_eq!(merged.len(), 2);
    }
}
