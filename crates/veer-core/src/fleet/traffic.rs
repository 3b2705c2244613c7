//! The fleet's traffic in space and time (DESIGN §5.7): each UAV's timed path cut into
//! slices of at most [`SLICE_S`], each slice's box over its span of time in a
//! [`SpaceTimeIndex`], so that a path is measured exactly only against the paths that can
//! come within reach of it.

use std::collections::BTreeSet;

use crate::geometry::Aabb;
use crate::geometry::space_time::{FOREVER_S, SpaceTimeIndex};
use crate::math::{Seconds, Vec2};
use crate::model::IntentPointMsg;

/// Longest slice of a path, seconds: short enough that a slice's box stays close to the
/// stretch it bounds (at 15 m/s, 30 m long), long enough that a 1000-UAV fleet's tree stays
/// small.
pub const SLICE_S: f64 = 2.0;

/// Consecutive slices of a path looked for in one walk of the tree: their union spans
/// about 16 s of flight.
const SLICES_PER_QUERY: usize = 8;

/// The most slices one straight stretch is cut into.
const MAX_SLICES: f64 = 256.0;

/// The timed paths of some of a fleet's members, held at their ends (a UAV waits on its pad
/// before its start and at its goal after its arrival, as an intent is held at its ends).
#[derive(Debug, Default)]
pub struct Traffic {
    index: SpaceTimeIndex,
}

impl Traffic {
    /// Every `(member, path)` at once.
    pub fn of<'a>(paths: impl Iterator<Item = (usize, &'a [IntentPointMsg])>) -> Self {
        Traffic {
            index: SpaceTimeIndex::new(paths.flat_map(|(member, path)| {
                held_slices(path).map(move |(plane, from, to)| (member, plane, from, to))
            })),
        }
    }

    /// Adds `member`'s path.
    pub fn insert(&mut self, member: usize, path: &[IntentPointMsg]) {
        for (plane, from, to) in held_slices(path) {
            self.index.insert(member, plane, from, to);
        }
    }

    /// The members whose paths may come within `reach` of `path` while `path` is flown
    /// (from its first time to its last, not held): every member that does is in it, and a
    /// few that only come near the same boxes.
    #[must_use]
    pub fn near(&self, path: &[IntentPointMsg], reach: f64) -> BTreeSet<usize> {
        let mut found = BTreeSet::new();
        let queries: Vec<(Aabb, Seconds, Seconds)> = slices(path)
            .map(|(plane, from, to)| (plane.expanded(reach), from, to))
            .collect();
        for group in queries.chunks(SLICES_PER_QUERY) {
            self.index.for_each_meeting_any(group, |member| {
                found.insert(member);
            });
        }
        found
    }
}

/// The boxes of a path's slices over their spans of time, from its first time to its last.
/// Each straight stretch is cut into pieces of at most [`SLICE_S`]; a straight piece's box
/// is that of its two ends.
fn slices(path: &[IntentPointMsg]) -> impl Iterator<Item = (Aabb, Seconds, Seconds)> + '_ {
    let single = (path.len() == 1).then(|| {
        let p = Vec2::new(path[0].x, path[0].y);
        (Aabb::of_segment(p, p), path[0].t, path[0].t)
    });
    path.windows(2)
        .flat_map(|w| {
            let (a, b) = (w[0], w[1]);
            // A stretch longer than MAX_SLICES slices (or timed past any request's times)
            // gets wider slices: still a bound, and the index stays small.
            let pieces = ((b.t - a.t) / SLICE_S).ceil();
            let pieces = if pieces.is_finite() {
                pieces.clamp(1.0, MAX_SLICES) as usize
            } else {
                1
            };
            let at = move |f: f64| {
                (
                    Vec2::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)),
                    a.t + f * (b.t - a.t),
                )
            };
            (0..pieces).map(move |k| {
                let (p0, t0) = at(k as f64 / pieces as f64);
                let (p1, t1) = at((k + 1) as f64 / pieces as f64);
                (Aabb::of_segment(p0, p1), t0, t1)
            })
        })
        .chain(single)
}

/// [`slices`], and the path's two ends held: its first point from long before, its last
/// until long after.
fn held_slices(path: &[IntentPointMsg]) -> impl Iterator<Item = (Aabb, Seconds, Seconds)> + '_ {
    let ends = path.first().zip(path.last()).map(|(a, b)| {
        let (pa, pb) = (Vec2::new(a.x, a.y), Vec2::new(b.x, b.y));
        [
            (Aabb::of_segment(pa, pa), -FOREVER_S, a.t),
            (Aabb::of_segment(pb, pb), b.t, FOREVER_S),
        ]
    });
    slices(path).chain(ends.into_iter().flatten())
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
    fn only_the_paths_that_come_within_reach_at_the_same_time_are_near() {
        // 0 flies east along y = 0 from 0 to 100 m in 10 s. 1 crosses x = 50 northward at
        // 5 s; 2 crosses the same place at 30 s (0 has long arrived at (100, 0)); 3 flies
        // parallel 40 m north.
        let traffic = Traffic::of(
            [
                (1, vec![p(50.0, -50.0, 0.0), p(50.0, 50.0, 10.0)]),
                (2, vec![p(50.0, -50.0, 25.0), p(50.0, 50.0, 35.0)]),
                (3, vec![p(0.0, 40.0, 0.0), p(100.0, 40.0, 10.0)]),
            ]
            .iter()
            .map(|(m, path)| (*m, path.as_slice())),
        );
        let own = [p(0.0, 0.0, 0.0), p(100.0, 0.0, 10.0)];
        assert_eq!(traffic.near(&own, 5.0), BTreeSet::from([1]));
        assert_eq!(traffic.near(&own, 45.0), BTreeSet::from([1, 3]));
        // Held at its goal until 40 s, 0 is met by 2 there only if it reaches 50 m east of it.
        let waiting = [p(0.0, 0.0, 0.0), p(100.0, 0.0, 10.0), p(100.0, 0.0, 40.0)];
        assert_eq!(traffic.near(&waiting, 5.0), BTreeSet::from([1]));
        assert_eq!(traffic.near(&waiting, 55.0), BTreeSet::from([1, 2, 3]));
    }

    #[test]
    fn a_pad_is_held_until_its_start_and_a_goal_after_its_arrival() {
        let mut traffic = Traffic::default();
        // 7 waits at (0, 0) until 20 s, then flies to (0, 100) by 30 s and stays there.
        traffic.insert(7, &[p(0.0, 0.0, 20.0), p(0.0, 100.0, 30.0)]);
        let over_the_pad = [p(-10.0, 0.0, 0.0), p(10.0, 0.0, 2.0)];
        assert_eq!(traffic.near(&over_the_pad, 1.0), BTreeSet::from([7]));
        let over_the_goal_later = [p(-10.0, 100.0, 500.0), p(10.0, 100.0, 502.0)];
        assert_eq!(traffic.near(&over_the_goal_later, 1.0), BTreeSet::from([7]));
        let elsewhere = [p(-10.0, 50.0, 0.0), p(10.0, 50.0, 2.0)];
        assert!(traffic.near(&elsewhere, 1.0).is_empty());
    }
}
