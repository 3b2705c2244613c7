//! Which obstacles threaten the path, and where (DESIGN §4, article Figure 1).

use super::field::ObstacleField;
use crate::geometry::point_at_arc_length;
use crate::math::{Metres, Real, Seconds, Vec2};

/// What the decision found for one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleDecision {
    /// Smallest UAV–obstacle distance along the path (negative: the depth it enters).
    pub min_clearance: Metres,
    /// Whether the required margin is violated anywhere.
    pub threat: bool,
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

/// Walks the timed path and finds threats and conflict windows, each widened by `widen`
/// on both sides (DESIGN §4 uses the safety distance).
#[must_use]
pub fn decide(path: &[Vec2], times: &[Seconds], field: &ObstacleField, widen: Metres) -> Decision {
    let total: Metres = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let step = (widen.max(total * 1e-4)).max(1e-6);
    let mut obstacles = Vec::with_capacity(field.obstacles.len());
    let mut raw: Vec<ConflictWindow> = Vec::new();
    for (i, obstacle) in field.obstacles.iter().enumerate() {
        let mut min_clearance = Real::INFINITY;
        let mut threat = false;
        let mut current: Option<(Metres, Metres)> = None;
        let mut s = 0.0;
        for (j, w) in path.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let (ta, tb) = (times[j], times[j + 1]);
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
                        raw.push(ConflictWindow {
                            s_entry: lo,
                            s_exit: hi,
                            obstacles: vec![i],
                        });
                    }
                }
            } else if let Some((lo, hi)) = current.take() {
                raw.push(ConflictWindow {
                    s_entry: lo,
                    s_exit: hi,
                    obstacles: vec![i],
                });
            }
            s += len;
        }
        if let Some((lo, hi)) = current.take() {
            raw.push(ConflictWindow {
                s_entry: lo,
                s_exit: hi,
                obstacles: vec![i],
            });
        }
        obstacles.push(ObstacleDecision {
            min_clearance,
            threat,
        });
    }
    // One span per obstacle, from where the path first enters its margin to where it last
    // leaves it: a path that crosses a concave obstacle's arms twice gets one detour around
    // (or through) it, not two tiny windows whose detours double back.
    let raw = coalesce_per_obstacle(raw, path);
    let mut raw = raw;
    for w in &mut raw {
        w.s_entry = (w.s_entry - widen).max(0.0);
        w.s_exit = (w.s_exit + widen).min(total);
    }
    Decision {
        obstacles,
        windows: merge(raw),
    }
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
        match out
            .iter_mut()
            .find(|o| o.obstacles == w.obstacles && stays_near(o.s_exit, w.s_entry))
        {
            Some(o) => {
                o.s_entry = o.s_entry.min(w.s_entry);
                o.s_exit = o.s_exit.max(w.s_exit);
            }
            None => out.push(w),
        }
    }
    out
}

/// Merges overlapping (or touching) windows, uniting their obstacle lists.
#[must_use]
pub fn merge(mut windows: Vec<ConflictWindow>) -> Vec<ConflictWindow> {
    windows.sort_by(|a, b| a.s_entry.total_cmp(&b.s_entry));
    let mut out: Vec<ConflictWindow> = Vec::with_capacity(windows.len());
    for w in windows {
        match out.last_mut() {
            Some(last) if w.s_entry <= last.s_exit => {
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
        };
        let merged = merge(vec![w(5.0, 7.0, 1), w(1.0, 3.0, 0), w(2.5, 4.0, 2)]);
        assert_eq!(merged.len(), 2);
        assert_eq!(
            merged[0],
            ConflictWindow {
                s_entry: 1.0,
                s_exit: 4.0,
                obstacles: vec![0, 2]
            }
        );
        assert_eq!(merged[1].obstacles, vec![1]);
    }
}
