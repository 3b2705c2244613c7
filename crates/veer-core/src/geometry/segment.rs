//! Boxes and segments: exact orientation, segment intersection, point-segment distance.

use crate::math::{Metres, Real, Vec2};

/// An axis-aligned bounding box, used to reject far-away pairs before exact queries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// The smallest box containing every point (an inverted box for no points).
    #[must_use]
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Vec2>) -> Self {
        let mut b = Aabb {
            min: Vec2::new(Real::INFINITY, Real::INFINITY),
            max: Vec2::new(Real::NEG_INFINITY, Real::NEG_INFINITY),
        };
        for p in points {
            b.min = b.min.inf(p);
            b.max = b.max.sup(p);
        }
        b
    }

    /// The box of a segment.
    #[inline]
    #[must_use]
    pub fn of_segment(a: Vec2, b: Vec2) -> Self {
        Aabb {
            min: a.inf(&b),
            max: a.sup(&b),
        }
    }

    /// The box grown by `r` on every side.
    #[must_use]
    pub fn expanded(&self, r: Metres) -> Self {
        let d = Vec2::new(r, r);
        Aabb {
            min: self.min - d,
            max: self.max + d,
        }
    }

    /// The union of two boxes.
    #[must_use]
    pub fn union(&self, other: &Aabb) -> Self {
        Aabb {
            min: self.min.inf(&other.min),
            max: self.max.sup(&other.max),
        }
    }

    /// A lower bound of the distance between anything inside the two boxes (0 if they overlap).
    #[inline]
    #[must_use]
    pub fn distance_to(&self, other: &Aabb) -> Metres {
        let dx = (other.min.x - self.max.x)
            .max(self.min.x - other.max.x)
            .max(0.0);
        let dy = (other.min.y - self.max.y)
            .max(self.min.y - other.max.y)
            .max(0.0);
        (dx * dx + dy * dy).sqrt()
    }
}

/// Orientation of c relative to the line a → b: positive counter-clockwise, negative
/// clockwise, zero exactly when the three points are collinear. Shewchuk's adaptive
/// predicate (the `robust` crate, as georust's `geo` uses): plain floats misjudge nearly
/// collinear points, which is where simplicity of a polygon is decided.
#[inline]
#[must_use]
pub fn orient(a: Vec2, b: Vec2, c: Vec2) -> Real {
    let coord = |p: Vec2| robust::Coord { x: p.x, y: p.y };
    robust::orient2d(coord(a), coord(b), coord(c))
}

fn on_segment(a: Vec2, b: Vec2, p: Vec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether closed segments a–b and c–d share a point (touching counts).
#[must_use]
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

/// Distance from point `p` to segment `a–b`.
#[must_use]
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> Metres {
    point_segment_distance2(p, a, b).sqrt()
}

/// Squared distance from point `p` to segment `a–b`.
#[inline]
#[must_use]
pub fn point_segment_distance2(p: Vec2, a: Vec2, b: Vec2) -> Real {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let f = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * f)).norm_squared()
}
