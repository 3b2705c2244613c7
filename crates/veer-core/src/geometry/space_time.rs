//! Boxes in space and time: an R-tree (the `rstar` crate) of plane boxes, each over a span of
//! time, so that something moving is looked for only where it can be when it can be there
//! (the fleet's traffic, DESIGN §5.7).

use rstar::{AABB, Envelope, RTree, RTreeObject};

use super::Aabb;
use crate::math::{Real, Seconds};

/// A time far enough to stand for "always before" or "always after", seconds: beyond any
/// time a request may carry.
pub const FOREVER_S: Seconds = 1.0e12;

/// One indexed box and what it stands for.
#[derive(Debug, Clone)]
struct Entry {
    id: usize,
    envelope: AABB<[Real; 3]>,
}

impl RTreeObject for Entry {
    type Envelope = AABB<[Real; 3]>;

    fn envelope(&self) -> Self::Envelope {
        self.envelope
    }
}

/// The box in (x, y, t), every bound within ±[`FOREVER_S`] and a bound that is not a number
/// widened to it: a path timed past any request's times (a speed of 10⁻³⁰⁰ m/s) is still
/// indexed, conservatively, and the tree's arithmetic stays finite.
fn envelope(plane: &Aabb, from: Seconds, to: Seconds) -> AABB<[Real; 3]> {
    let span = |lo: Real, hi: Real| {
        let lo = if lo.is_nan() {
            -FOREVER_S
        } else {
            lo.clamp(-FOREVER_S, FOREVER_S)
        };
        let hi = if hi.is_nan() {
            FOREVER_S
        } else {
            hi.clamp(-FOREVER_S, FOREVER_S)
        };
        (lo.min(hi), lo.max(hi))
    };
    let (x, y, t) = (
        span(plane.min.x, plane.max.x),
        span(plane.min.y, plane.max.y),
        span(from.min(to), from.max(to)),
    );
    AABB::from_corners([x.0, y.0, t.0], [x.1, y.1, t.1])
}

/// Plane boxes over spans of time, each with the id of what it bounds.
#[derive(Debug, Default, Clone)]
pub struct SpaceTimeIndex {
    tree: RTree<Entry>,
}

impl SpaceTimeIndex {
    /// The index of every `(id, box, from, to)` at once (bulk-loaded).
    pub fn new(boxes: impl IntoIterator<Item = (usize, Aabb, Seconds, Seconds)>) -> Self {
        let entries = boxes
            .into_iter()
            .map(|(id, plane, from, to)| Entry {
                id,
                envelope: envelope(&plane, from, to),
            })
            .collect();
        SpaceTimeIndex {
            tree: RTree::bulk_load(entries),
        }
    }

    /// Adds `plane` over `from`..`to` for `id`.
    pub fn insert(&mut self, id: usize, plane: Aabb, from: Seconds, to: Seconds) {
        self.tree.insert(Entry {
            id,
            envelope: envelope(&plane, from, to),
        });
    }

    /// Calls `f` with the id of every box that meets `plane` over `from`..`to` (boundaries
    /// included), once per box: an id with several such boxes comes several times.
    pub fn for_each_meeting(
        &self,
        plane: &Aabb,
        from: Seconds,
        to: Seconds,
        mut f: impl FnMut(usize),
    ) {
        for e in self
            .tree
            .locate_in_envelope_intersecting(envelope(plane, from, to))
        {
            f(e.id);
        }
    }

    /// Calls `f` with the id of every box that meets any of `queries` (each a plane box over
    /// a span of time, as [`SpaceTimeIndex::for_each_meeting`] takes), once per such box:
    /// the tree is walked once for all of them, with their union.
    pub fn for_each_meeting_any(
        &self,
        queries: &[(Aabb, Seconds, Seconds)],
        mut f: impl FnMut(usize),
    ) {
        let envelopes: Vec<AABB<[Real; 3]>> = queries
            .iter()
            .map(|(plane, from, to)| envelope(plane, *from, *to))
            .collect();
        let Some(union) = envelopes.iter().copied().reduce(|a, b| a.merged(&b)) else {
            return;
        };
        for e in self.tree.locate_in_envelope_intersecting(union) {
            if envelopes.iter().any(|q| e.envelope.intersects(q)) {
                f(e.id);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    fn square(x: Real, y: Real, h: Real) -> Aabb {
        Aabb {
            min: Vec2::new(x - h, y - h),
            max: Vec2::new(x + h, y + h),
        }
    }

    #[test]
    fn a_box_is_met_only_where_and_when_it_is() {
        let mut index = SpaceTimeIndex::new([(0, square(0.0, 0.0, 1.0), 0.0, 10.0)]);
        index.insert(1, square(0.0, 0.0, 1.0), 20.0, 30.0);
        index.insert(2, square(50.0, 0.0, 1.0), -FOREVER_S, FOREVER_S);
        let hits = |plane: Aabb, from, to| {
            let mut ids = Vec::new();
            index.for_each_meeting(&plane, from, to, |id| ids.push(id));
            ids.sort_unstable();
            ids
        };
        assert_eq!(hits(square(0.5, 0.5, 0.1), 5.0, 6.0), [0]);
        assert_eq!(hits(square(0.5, 0.5, 0.1), 12.0, 18.0), Vec::<usize>::new());
        assert_eq!(hits(square(0.5, 0.5, 0.1), 10.0, 20.0), [0, 1]);
        assert_eq!(hits(square(25.0, 0.0, 26.0), 1.0e9, 1.0e9), [2]);
        assert_eq!(
            hits(square(25.0, 0.0, 23.0), 0.0, 100.0),
            Vec::<usize>::new()
        );
    }

    #[test]
    fn one_walk_for_many_queries_finds_what_each_query_finds() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let boxed = |rng: &mut rand_chacha::ChaCha8Rng, h: Real| {
            let (x, y, t) = (
                rng.random_range(0.0..200.0),
                rng.random_range(0.0..200.0),
                rng.random_range(0.0..100.0),
            );
            (
                square(x, y, rng.random_range(0.5..h)),
                t,
                t + rng.random_range(0.0..10.0),
            )
        };
        let index = SpaceTimeIndex::new((0..400).map(|id| {
            let (plane, from, to) = boxed(&mut rng, 10.0);
            (id, plane, from, to)
        }));
        let (mut found, mut missed) = (0, 0);
        for _ in 0..200 {
            let queries: Vec<(Aabb, Seconds, Seconds)> =
                (0..8).map(|_| boxed(&mut rng, 20.0)).collect();
            let mut each = Vec::new();
            for (plane, from, to) in &queries {
                index.for_each_meeting(plane, *from, *to, |id| each.push(id));
            }
            each.sort_unstable();
            each.dedup();
            let mut once = Vec::new();
            index.for_each_meeting_any(&queries, |id| once.push(id));
            once.sort_unstable();
            // Once per box: no id twice, since each id has one box here.
            assert!(once.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(once, each);
            found += each.len();
            // The union of the queries meets boxes that no query does, and those are left out.
            let (lo, hi) =
                queries
                    .iter()
                    .fold(([Real::MAX; 3], [Real::MIN; 3]), |(lo, hi), (p, a, b)| {
                        (
                            [lo[0].min(p.min.x), lo[1].min(p.min.y), lo[2].min(*a)],
                            [hi[0].max(p.max.x), hi[1].max(p.max.y), hi[2].max(*b)],
                        )
                    });
            let union = Aabb {
                min: Vec2::new(lo[0], lo[1]),
                max: Vec2::new(hi[0], hi[1]),
            };
            let mut in_union = 0;
            index.for_each_meeting(&union, lo[2], hi[2], |_| in_union += 1);
            missed += in_union - each.len();
        }
        assert!(
            found > 200 && missed > 200,
            "{found} found, {missed} left out"
        );
    }

    #[test]
    fn a_box_without_finite_bounds_is_indexed_as_reaching_everywhere() {
        let mut index = SpaceTimeIndex::default();
        for k in 0..100u8 {
            index.insert(usize::from(k), square(Real::from(k), 0.0, 1.0), 0.0, 1.0);
        }
        let nowhere = Aabb {
            min: Vec2::new(Real::NAN, 0.0),
            max: Vec2::new(Real::NAN, 0.0),
        };
        index.insert(100, nowhere, Real::INFINITY, Real::NAN);
        let mut ids = Vec::new();
        index.for_each_meeting(&square(-500.0, 0.0, 1.0), 1.0e15, 1.0e15, |id| ids.push(id));
        assert_eq!(ids, [100]);
    }
}
