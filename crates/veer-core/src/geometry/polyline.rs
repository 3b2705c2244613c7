//! Polylines walked by arc length: where a distance along a path falls, and what lies
//! between two such distances.

use crate::math::{Metres, Real, Seconds, Vec2};

/// Total length of a polyline.
#[must_use]
pub fn polyline_length(points: &[Vec2]) -> Metres {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Where an arc length falls on a polyline: the one walk behind every "where is the UAV
/// after s metres" question, for positions and for the times that go with them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcLocation {
    /// The segment (`points[segment]` → `points[segment + 1]`).
    pub segment: usize,
    /// How far along that segment, in [0, 1].
    pub fraction: Real,
    /// The point itself; exactly a vertex at either end of a segment.
    pub point: Vec2,
    /// Whether `s` lay beyond the polyline's length (then `point` is the last vertex).
    pub past_end: bool,
}

impl ArcLocation {
    /// The value at this location of a quantity given per vertex (arrival times, say),
    /// interpolated linearly along the segment; the last value past the end.
    #[must_use]
    pub fn interpolate(&self, per_vertex: &[Real]) -> Real {
        if self.past_end {
            return per_vertex.last().copied().unwrap_or(0.0);
        }
        let (a, b) = (per_vertex[self.segment], per_vertex[self.segment + 1]);
        a + (b - a) * self.fraction
    }
}

/// Locates arc length `s` along a polyline of ≥ 2 points (clamped to its start).
#[must_use]
pub fn locate_arc_length(points: &[Vec2], s: Metres) -> ArcLocation {
    let mut acc = 0.0;
    for (i, w) in points.windows(2).enumerate() {
        let len = (w[1] - w[0]).norm();
        if s <= acc + len {
            let f = if len > 0.0 {
                ((s - acc) / len).clamp(0.0, 1.0)
            } else {
                0.0
            };
            // At an end, the vertex itself: w₀ + (w₁ − w₀)·f need not round to it.
            let point = if f >= 1.0 || s >= acc + len {
                w[1]
            } else if f <= 0.0 || s <= acc {
                w[0]
            } else {
                w[0] + (w[1] - w[0]) * f
            };
            return ArcLocation {
                segment: i,
                fraction: f,
                point,
                past_end: false,
            };
        }
        acc += len;
    }
    let last = points.len().saturating_sub(1);
    ArcLocation {
        segment: last.saturating_sub(1),
        fraction: 1.0,
        point: points.last().copied().unwrap_or_else(Vec2::zeros),
        past_end: true,
    }
}

/// The point at arc length `s` along a polyline (clamped to its ends) and the index of the
/// segment it lies on.
#[must_use]
pub fn point_at_arc_length(points: &[Vec2], s: Metres) -> (Vec2, usize) {
    let at = locate_arc_length(points, s);
    (at.point, at.segment)
}

/// The vertices of `points` strictly between arc lengths `a` and `b`.
#[must_use]
pub fn vertices_between(points: &[Vec2], a: Metres, b: Metres) -> Vec<Vec2> {
    vertices_with_arcs(points, a, b)
        .into_iter()
        .map(|(v, _)| v)
        .collect()
}

/// [`vertices_between`] with each vertex's arc length.
#[must_use]
pub fn vertices_with_arcs(points: &[Vec2], a: Metres, b: Metres) -> Vec<(Vec2, Metres)> {
    let mut out = Vec::new();
    let mut s = 0.0;
    for (i, v) in points.iter().enumerate() {
        if i > 0 {
            s += (points[i] - points[i - 1]).norm();
        }
        if s > a && s < b {
            out.push((*v, s));
        }
    }
    out
}

/// The arc length of the point of a polyline of ≥ 2 points nearest to `q` (the first such
/// point where several are equally near).
#[must_use]
pub fn nearest_arc_length(points: &[Vec2], q: Vec2) -> Metres {
    let mut best = (Real::INFINITY, 0.0);
    let mut s = 0.0;
    for w in points.windows(2) {
        let d = w[1] - w[0];
        let len2 = d.norm_squared();
        let f = if len2 > 0.0 {
            ((q - w[0]).dot(&d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let gap = (w[0] + d * f - q).norm();
        if gap < best.0 {
            best = (gap, s + f * len2.sqrt());
        }
        s += len2.sqrt();
    }
    best.1
}

/// The unit direction of segment `segment`, if it exists and has a length.
#[must_use]
pub fn segment_direction(points: &[Vec2], segment: usize) -> Option<Vec2> {
    let d = points.get(segment + 1)? - points.get(segment)?;
    let len = d.norm();
    (len > 0.0).then(|| d / len)
}

/// Exactly `n` interior points along `p` → `interior` → `q`: the given points, plus points
/// added at the middle of the longest legs.
#[must_use]
pub fn resample(interior: &[Vec2], p: Vec2, q: Vec2, n: usize) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = std::iter::once(p)
        .chain(interior.iter().copied())
        .chain(std::iter::once(q))
        .collect();
    while pts.len() < n + 2 {
        let (i, _) = pts
            .windows(2)
            .enumerate()
            .map(|(i, w)| (i, (w[1] - w[0]).norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0));
        let mid = (pts[i] + pts[i + 1]) * 0.5;
        pts.insert(i + 1, mid);
    }
    pts[1..pts.len() - 1].to_vec()
}

/// Where a timed path is at `t`: linearly between the two points whose times bracket it,
/// held at its ends (before its first point it has not left, after its last it has
/// arrived). `time` and `place` read a point's time and position; `None` for an empty path.
/// The times must not decrease.
pub fn position_at_time<T>(
    path: &[T],
    t: Seconds,
    time: impl Fn(&T) -> Seconds,
    place: impl Fn(&T) -> Vec2,
) -> Option<Vec2> {
    let (first, last) = (path.first()?, path.last()?);
    if t <= time(first) {
        return Some(place(first));
    }
    if t >= time(last) {
        return Some(place(last));
    }
    // The first point after t; t lies strictly between the first and the last time here.
    let i = path
        .partition_point(|p| time(p) <= t)
        .clamp(1, path.len() - 1);
    let (a, b) = (&path[i - 1], &path[i]);
    let (pa, pb) = (place(a), place(b));
    Some(pa + (pb - pa) * ((t - time(a)) / (time(b) - time(a))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn a_timed_path_is_held_at_its_ends_and_linear_between_its_points() {
        // (0, 0) at 0 s, (4, 0) at 2 s, (4, 3) at 5 s.
        let path = [(0.0, v(0.0, 0.0)), (2.0, v(4.0, 0.0)), (5.0, v(4.0, 3.0))];
        let at = |t| position_at_time(&path, t, |p| p.0, |p| p.1);
        assert_eq!(at(-1.0), Some(v(0.0, 0.0)));
        assert_eq!(at(0.5), Some(v(1.0, 0.0)));
        // At a point's own time, that point exactly (not the end of the stretch before).
        assert_eq!(at(2.0), Some(v(4.0, 0.0)));
        assert_eq!(at(4.0), Some(v(4.0, 2.0)));
        assert_eq!(at(9.0), Some(v(4.0, 3.0)));
        let empty: [(f64, Vec2); 0] = [];
        assert_eq!(position_at_time(&empty, 1.0, |p| p.0, |p| p.1), None);
    }

    #[test]
    fn arc_length_ends_are_the_vertices_exactly() {
        let path = [
            v(0.0, 0.0),
            v(4.0, -1.8),
            v(10.2, -1.4),
            v(16.1, -1.0),
            v(20.0, 0.0),
        ];
        let total = polyline_length(&path);
        assert_eq!(point_at_arc_length(&path, total).0, v(20.0, 0.0));
        assert_eq!(point_at_arc_length(&path, 0.0).0, v(0.0, 0.0));
        assert_eq!(point_at_arc_length(&path, 1e9).0, v(20.0, 0.0));
    }

    #[test]
    fn times_interpolate_along_the_same_walk() {
        let path = [v(0., 0.), v(2., 0.), v(2., 2.)];
        let times = [10.0, 12.0, 16.0];
        assert_eq!(locate_arc_length(&path, 1.0).interpolate(&times), 11.0);
        assert_eq!(locate_arc_length(&path, 3.0).interpolate(&times), 14.0);
        assert_eq!(locate_arc_length(&path, 4.0).interpolate(&times), 16.0);
        let past = locate_arc_length(&path, 5.0);
        assert!(past.past_end);
        assert_eq!(past.interpolate(&times), 16.0);
        assert_eq!(vertices_between(&path, 1.0, 4.0), vec![v(2., 0.)]);
        assert_eq!(
            resample(&[], v(0., 0.), v(4., 0.), 3),
            vec![v(1., 0.), v(2., 0.), v(3., 0.)]
        );
    }

    #[test]
    fn arc_length_points() {
        let path = [v(0., 0.), v(2., 0.), v(2., 2.)];
        assert_eq!(polyline_length(&path), 4.0);
        assert_eq!(point_at_arc_length(&path, 3.0), (v(2., 1.), 1));
        assert_eq!(point_at_arc_length(&path, 9.0).0, v(2., 2.));
        assert_eq!(nearest_arc_length(&path, v(1.0, -3.0)), 1.0);
        assert_eq!(nearest_arc_length(&path, v(5.0, 1.5)), 3.5);
        assert_eq!(nearest_arc_length(&path, v(-1.0, 0.0)), 0.0);
    }
}
