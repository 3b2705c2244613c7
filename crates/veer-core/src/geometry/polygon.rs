//! Simple polygons, stored counter-clockwise with their triangulation and bounding box.
//!
//! The planner's hot queries do not go through the triangles: a segment is at distance 0
//! from a simple polygon when it crosses the boundary or starts inside, and otherwise at the
//! smallest edge-to-segment distance, which is closed-form. That is exact for concave shapes
//! too, allocates nothing, and is several times faster than parry's GJK per triangle, which
//! is kept as [`Polygon::distance_to_segment_gjk`], the reference the tests compare against.

use parry2d_f64::math::Pose;
use parry2d_f64::query::PointQuery;
use parry2d_f64::query::details::distance_support_map_support_map;
use parry2d_f64::shape::{Segment, TriMesh, Triangle};

use super::segment::{Aabb, point_segment_distance, point_segment_distance2, segments_intersect};
use crate::math::{LENGTH_EPS, Metres, Real, Vec2, cross, to_parry};

/// Why a vertex list is not a usable polygon.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three distinct, non-collinear vertices.
    #[error("a polygon needs at least 3 distinct vertices, got {0}")]
    TooFewVertices(usize),
    /// All vertices on one line, or an area too small to matter.
    #[error("polygon has zero area")]
    ZeroArea,
    /// Two non-adjacent edges touch or cross.
    #[error("polygon is not simple: edge {0} intersects edge {1}")]
    SelfIntersecting(usize, usize),
    /// A coordinate is not finite, or so large that its area or extent overflows.
    #[error("polygon coordinates are not finite or too large")]
    NotFinite,
    /// Ear clipping failed (only for pathological near-degenerate input).
    #[error("polygon could not be triangulated")]
    Triangulation,
}

/// A simple polygon (either orientation on input, stored counter-clockwise), with its
/// bounding box precomputed so that queries do no allocation. Its triangulation is checked
/// once by [`Polygon::new`] and not carried: no hot query reads triangles, and moving a
/// polygon ([`Polygon::translated`]) then copies only its vertices.
#[derive(Debug, Clone)]
pub struct Polygon {
    vertices: Vec<Vec2>,
    aabb: Aabb,
    area: Real,
}

impl Polygon {
    /// Validates and prepares a polygon: duplicate and collinear vertices are dropped, then
    /// it must keep ≥ 3 vertices, a non-zero area and no crossing edges (DESIGN §2, §6.3).
    pub fn new(raw: &[Vec2]) -> Result<Self, PolygonError> {
        if raw.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
            return Err(PolygonError::NotFinite);
        }
        let vertices = clean_ring(raw);
        if vertices.len() < 3 {
            return Err(PolygonError::TooFewVertices(vertices.len()));
        }
        let signed = signed_area(&vertices);
        let aabb = Aabb::from_points(&vertices);
        let extent = (aabb.max - aabb.min).norm();
        // Squares of coordinates near f64::MAX overflow; parry's ear clipping would then
        // meet NaN.
        if !signed.is_finite() || !(extent * extent).is_finite() {
            return Err(PolygonError::NotFinite);
        }
        // Relative test: a sliver whose area is round-off of its extent is no polygon.
        if signed.abs() <= 1e-12 * extent * extent {
            return Err(PolygonError::ZeroArea);
        }
        let mut vertices = vertices;
        if signed < 0.0 {
            vertices.reverse();
        }
        if let Some((i, j)) = first_self_intersection(&vertices) {
            return Err(PolygonError::SelfIntersecting(i, j));
        }
        if triangulate(&vertices).is_none() {
            return Err(PolygonError::Triangulation);
        }
        Ok(Polygon {
            vertices,
            aabb,
            area: signed.abs(),
        })
    }

    /// The vertices, counter-clockwise.
    #[must_use]
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// The bounding box.
    #[must_use]
    pub fn aabb(&self) -> &Aabb {
        &self.aabb
    }

    /// The (positive) area.
    #[must_use]
    pub fn area(&self) -> Real {
        self.area
    }

    /// The area centroid.
    #[must_use]
    pub fn centroid(&self) -> Vec2 {
        let n = self.vertices.len();
        let mut c = Vec2::zeros();
        let mut a2 = 0.0;
        for i in 0..n {
            let p = self.vertices[i];
            let q = self.vertices[(i + 1) % n];
            let w = cross(p, q);
            a2 += w;
            c += (p + q) * w;
        }
        c / (3.0 * a2)
    }

    /// The same polygon moved by `offset`.
    #[must_use]
    pub fn translated(&self, offset: Vec2) -> Polygon {
        Polygon {
            vertices: self.vertices.iter().map(|v| v + offset).collect(),
            aabb: Aabb {
                min: self.aabb.min + offset,
                max: self.aabb.max + offset,
            },
            area: self.area,
        }
    }

    /// The same polygon turned by `angle` radians counter-clockwise about the origin (a
    /// tracked polygon's reference point).
    #[must_use]
    pub fn rotated(&self, angle: Real) -> Polygon {
        let (s, c) = angle.sin_cos();
        let vertices: Vec<Vec2> = self
            .vertices
            .iter()
            .map(|v| Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y))
            .collect();
        Polygon {
            aabb: Aabb::from_points(&vertices),
            vertices,
            area: self.area,
        }
    }

    /// The largest distance of a vertex from the origin: how far a turn about the reference
    /// point can move any point of the polygon, per radian.
    #[must_use]
    pub fn radius(&self) -> Metres {
        self.vertices.iter().map(|v| v.norm()).fold(0.0, Real::max)
    }

    /// Distance from a point to the polygon: 0 inside or on the boundary (DESIGN §2).
    #[must_use]
    pub fn distance_to_point(&self, p: Vec2) -> Metres {
        self.distance_to_segment_within(p, p, Real::INFINITY)
    }

    /// Whether the point is inside or on the polygon.
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        self.distance_to_point(p) <= 0.0
    }

    /// Signed distance: positive outside, minus the depth (distance to the boundary) inside.
    #[must_use]
    pub fn signed_distance(&self, p: Vec2) -> Metres {
        let d = self.distance_to_point(p);
        if d > 0.0 {
            return d;
        }
        let n = self.vertices.len();
        let depth = (0..n)
            .map(|i| point_segment_distance(p, self.vertices[i], self.vertices[(i + 1) % n]))
            .fold(Real::INFINITY, Real::min);
        -depth
    }

    /// Distance from the segment `a–b` to the polygon, 0 when they touch or overlap.
    #[must_use]
    pub fn distance_to_segment(&self, a: Vec2, b: Vec2) -> Metres {
        self.distance_to_segment_within(a, b, Real::INFINITY)
    }

    /// Like [`Polygon::distance_to_segment`] but any result above `limit` may be reported as
    /// `limit`: edges whose box is farther than `limit` are skipped, which is what makes the
    /// planner's collision tests cheap (most candidate segments are far from most obstacles).
    #[must_use]
    pub fn distance_to_segment_within(&self, a: Vec2, b: Vec2, limit: Metres) -> Metres {
        let sbox = Aabb::of_segment(a, b);
        if sbox.distance_to(&self.aabb) > limit {
            return limit;
        }
        let v = &self.vertices;
        let mut best2 = limit * limit;
        // Crossing number of `a`: if no edge meets the segment, it is inside exactly when
        // `a` is.
        let mut a_inside = false;
        let mut c = v[v.len() - 1];
        for &d in v {
            if (c.y > a.y) != (d.y > a.y) && a.x < c.x + (d.x - c.x) * (a.y - c.y) / (d.y - c.y) {
                a_inside = !a_inside;
            }
            let edge_gap = box_gap2(&sbox, c, d);
            if edge_gap < best2 {
                // Segments can only meet when their boxes do.
                if edge_gap == 0.0 && segments_intersect(a, b, c, d) {
                    return 0.0;
                }
                // Two disjoint segments are closest at an endpoint of one of them; `d` is
                // the next edge's `c`, so each vertex is measured against a–b once.
                best2 = best2
                    .min(point_segment_distance2(a, c, d))
                    .min(point_segment_distance2(b, c, d))
                    .min(point_segment_distance2(c, a, b));
            }
            c = d;
        }
        if a_inside {
            return 0.0;
        }
        best2.sqrt().min(limit)
    }

    /// The segment distance computed with parry's GJK on each triangle: the slower reference
    /// that [`Polygon::distance_to_segment`] is tested against.
    #[must_use]
    pub fn distance_to_segment_gjk(&self, a: Vec2, b: Vec2) -> Metres {
        let degenerate = (b - a).norm_squared() <= LENGTH_EPS * LENGTH_EPS;
        let seg = Segment::new(to_parry(a), to_parry(b));
        self.triangles()
            .iter()
            .map(|t| {
                if degenerate {
                    t.distance_to_local_point(seg.a, true)
                } else {
                    distance_support_map_support_map(&Pose::IDENTITY, &seg, t)
                }
            })
            .fold(Real::INFINITY, Real::min)
            .max(0.0)
    }

    /// The triangles of the polygon's ear-clipping triangulation (parry's), computed anew.
    #[must_use]
    fn triangles(&self) -> Vec<Triangle> {
        triangulate(&self.vertices).unwrap_or_default()
    }
}

/// parry's ear-clipping triangulation of a simple counter-clockwise ring; `None` when it
/// fails or yields nothing (only for pathological near-degenerate input).
fn triangulate(vertices: &[Vec2]) -> Option<Vec<Triangle>> {
    let mesh = TriMesh::from_polygon(vertices.iter().map(|p| to_parry(*p)).collect())?;
    let triangles: Vec<Triangle> = mesh.triangles().collect();
    (!triangles.is_empty()).then_some(triangles)
}

/// Squared distance between a box and the box of segment c–d (0 when they overlap).
#[inline]
fn box_gap2(b: &Aabb, c: Vec2, d: Vec2) -> Real {
    let dx = (c.x.min(d.x) - b.max.x)
        .max(b.min.x - c.x.max(d.x))
        .max(0.0);
    let dy = (c.y.min(d.y) - b.max.y)
        .max(b.min.y - c.y.max(d.y))
        .max(0.0);
    dx * dx + dy * dy
}

/// Drops repeated points (including a closing copy of the first) and vertices that lie on
/// the line through their neighbours, so that "square with a midpoint on one side" is valid.
fn clean_ring(raw: &[Vec2]) -> Vec<Vec2> {
    let mut pts: Vec<Vec2> = Vec::with_capacity(raw.len());
    for p in raw {
        if pts
            .last()
            .is_none_or(|q: &Vec2| (p - q).norm() > LENGTH_EPS)
        {
            pts.push(*p);
        }
    }
    while pts.len() > 1 && (pts[0] - pts[pts.len() - 1]).norm() <= LENGTH_EPS {
        pts.pop();
    }
    // Remove collinear vertices until none is left (each pass may expose new ones).
    loop {
        let n = pts.len();
        if n < 3 {
            return pts;
        }
        let keep: Vec<bool> = (0..n)
            .map(|i| {
                let prev = pts[(i + n - 1) % n];
                let next = pts[(i + 1) % n];
                let u = pts[i] - prev;
                let v = next - pts[i];
                let scale = u.norm() * v.norm();
                // A vertex is kept unless it is collinear and the ring goes straight through it.
                !(cross(u, v).abs() <= 1e-12 * scale && u.dot(&v) > 0.0)
            })
            .collect();
        if keep.iter().all(|k| *k) {
            return pts;
        }
        pts = pts
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(p, _)| *p)
            .collect();
    }
}

/// Twice-signed area / 2 (positive counter-clockwise), by the shoelace formula.
fn signed_area(v: &[Vec2]) -> Real {
    let n = v.len();
    (0..n).map(|i| cross(v[i], v[(i + 1) % n])).sum::<Real>() / 2.0
}

/// The first pair of edges (i, j) that intersect although they are not neighbours, or
/// neighbours that fold back onto each other. O(n²): vertex counts are bounded by validation.
fn first_self_intersection(v: &[Vec2]) -> Option<(usize, usize)> {
    let n = v.len();
    for i in 0..n {
        let (a, b) = (v[i], v[(i + 1) % n]);
        for j in (i + 1)..n {
            let (c, d) = (v[j], v[(j + 1) % n]);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Neighbours share one vertex; they are bad only if they overlap along a line.
                let (shared, other_a, other_b) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                let u = other_a - shared;
                let w = other_b - shared;
                if cross(u, w).abs() <= 1e-12 * u.norm() * w.norm() && u.dot(&w) > 0.0 {
                    return Some((i, j));
                }
            } else if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn square_distances() {
        let sq = Polygon::new(&[v(0., 0.), v(1., 0.), v(1., 1.), v(0., 1.)]).unwrap();
        assert_eq!(sq.distance_to_point(v(0.5, 0.5)), 0.0);
        assert!((sq.distance_to_point(v(2., 0.5)) - 1.0).abs() < 1e-12);
        assert!((sq.distance_to_point(v(2., 2.)) - 2f64.sqrt()).abs() < 1e-12);
        assert!((sq.distance_to_segment(v(-1., 3.), v(2., 3.)) - 2.0).abs() < 1e-9);
        assert_eq!(sq.distance_to_segment(v(-1., 0.5), v(2., 0.5)), 0.0);
        assert!((sq.area() - 1.0).abs() < 1e-12);
        assert!((sq.centroid() - v(0.5, 0.5)).norm() < 1e-12);
        assert!((sq.signed_distance(v(0.5, 0.25)) + 0.25).abs() < 1e-12);
        assert!((sq.signed_distance(v(1.5, 0.5)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn concave_polygon_is_exact_not_hull() {
        // A "U": the notch between x = 1 and x = 2 is outside the polygon.
        let u = Polygon::new(&[
            v(0., 0.),
            v(3., 0.),
            v(3., 3.),
            v(2., 3.),
            v(2., 1.),
            v(1., 1.),
            v(1., 3.),
            v(0., 3.),
        ])
        .unwrap();
        assert!((u.distance_to_point(v(1.5, 2.5)) - 0.5).abs() < 1e-9);
        // A vertical segment down the notch stops 1.5 m above... it reaches y = 1.5.
        assert!((u.distance_to_segment(v(1.5, 4.), v(1.5, 1.5)) - 0.5).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_polygons() {
        assert_eq!(
            Polygon::new(&[v(0., 0.), v(1., 0.)]).unwrap_err(),
            PolygonError::TooFewVertices(2)
        );
        assert_eq!(
            Polygon::new(&[v(0., 0.), v(1., 0.), v(2., 0.)]).unwrap_err(),
            PolygonError::TooFewVertices(2)
        );
        let bow = Polygon::new(&[v(0., 0.), v(3., 1.), v(3., 0.), v(0., 2.)]);
        assert!(matches!(bow, Err(PolygonError::SelfIntersecting(_, _))));
        // Found by schemathesis: coordinates near f64::MAX made parry's ear clipping panic.
        for huge in [
            vec![v(f64::NAN, 0.), v(1., 0.), v(0., 1.)],
            vec![v(-1.2e308, 4e16), v(-9e307, -1.6e16), v(-6e16, -1.4e308)],
            vec![v(0., 0.), v(1e160, 0.), v(0., 1e160)],
        ] {
            assert_eq!(Polygon::new(&huge).unwrap_err(), PolygonError::NotFinite);
        }
    }

    #[test]
    fn a_vertex_exactly_on_an_edge_is_refused_though_plain_floats_miss_it() {
        // b lies exactly on the edge a → c: (c − a) × (b − a) = 0 in exact rational
        // arithmetic (checked with Python's fractions), but the plain floating-point cross
        // product is +4.5e-13, so a float predicate saw b a hair to the left of a → c, on
        // the same side as x and y, and took this pinched ring for a simple polygon.
        let a = v(3.1752724093721957e-14, 1.9051634456233174e-14);
        let b = v(15.227464806678954, 9.136478884007373);
        let c = v(242.65879972948667, 145.595279837692);
        let (x, y) = (v(200., 300.), v(0., 100.));
        let plain = cross(c - a, b - a);
        assert!(
            plain > 0.0,
            "plain floats must misjudge this triple: {plain}"
        );
        assert!(matches!(
            Polygon::new(&[a, c, x, b, y]),
            Err(PolygonError::SelfIntersecting(_, _))
        ));
        assert_eq!(super::super::segment::orient(a, c, b), 0.0);
        // Moved off the edge towards x and y by a micrometre, the ring is simple.
        let lifted = b + v(-0.6, 1.0) * 1e-6;
        assert!(Polygon::new(&[a, c, x, lifted, y]).is_ok());
    }

    #[test]
    fn clockwise_input_is_accepted() {
        let cw = Polygon::new(&[v(0., 0.), v(0., 1.), v(1., 1.), v(1., 0.)]).unwrap();
        assert!((cw.area() - 1.0).abs() < 1e-12);
        assert_eq!(cw.distance_to_point(v(0.2, 0.2)), 0.0);
    }
}
