//! Collision risk of a flight past one obstacle (DESIGN §3.8): the expected number of times
//! the vehicle enters the obstacle's polygon grown by the safety distance, under the
//! obstacle's Gaussian prediction, by Rice's formula for the entries of a Gaussian process
//! into a convex set.
//!
//! In the obstacle's predicted frame the vehicle is at r(t) and the obstacle's error is
//! e(t) ~ N(0, Σ(t)); the vehicle is inside when z = r − e lies in K, the convex hull of the
//! polygon grown by the safety distance. Every collision starts with an entry, so the
//! expected number of entries bounds the probability of a collision from above, and is
//! close to it when entries are rare and a sample that enters stays in: one encounter
//! counts once, however long the vehicle stays near, because a sample is counted where it
//! crosses ∂K, not at every instant it is inside. The entry rate is the flux through ∂K:
//!
//!   ∮ E[((ė − ṙ)·n)⁺ | e = r − x] φ_Σ(r − x) ds(x),
//!
//! with ė given e Gaussian: mean ½Σ̇Σ⁻¹e (the regression of a process whose position and
//! velocity errors have a symmetric cross-covariance, exact for e = e₀ + e_v·t), variance
//! ½Σ̈ − ¼Σ̇Σ⁻¹Σ̇ (½Σ̈ is the velocity error's variance for the same process; with an
//! acceleration error it is larger, which only raises the bound). The polygon and its
//! grown outline are integrated with Gauss–Legendre nodes along each edge and each corner's
//! arc.

use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::sync::LazyLock;

use nalgebra::Matrix2;
use parry2d_f64::transformation::convex_hull_idx;
use statrs::function::erf::erfc;

use crate::geometry::Polygon;
use crate::math::{Metres, Real, Seconds, Vec2, to_parry};
use crate::prediction::smallest_sigma;

/// Whitened distance beyond which a boundary point's density is left out: e^(−36/2) of the
/// peak, below any risk worth a decision.
pub const FAR_Z: Real = 6.0;
/// σ below which an obstacle is taken to be where it is predicted: its risk is 0 and only
/// the margin decides.
pub const CERTAIN_SIGMA: Metres = 1.0e-3;

/// Gauss–Legendre nodes and weights on [0, 1], four points.
const NODES: [(Real, Real); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// One quadrature point of ∂K: where, its outward normal, and the arc length it stands for.
#[derive(Debug, Clone, Copy)]
struct Node {
    x: Vec2,
    n: Vec2,
    ds: Metres,
}

/// The boundary of a polygon's convex hull grown by a distance, ready for the flux integral.
#[derive(Debug, Clone)]
pub struct Outline {
    nodes: Vec<Node>,
    /// The same boundary lumped by its normal's direction into [`NORMAL_BINS`] bins, each at
    /// the mean position and normal of its part: where the error's density hardly changes
    /// across a bin's part (σ well above [`Outline::lump_extent`]), one node per bin does.
    lumped: Vec<Node>,
    /// How far any node lies from its bin's lumped node.
    lump_extent: Metres,
    /// How far ∂K reaches from the polygon's own origin.
    pub radius: Metres,
}

/// Normal directions the lumped boundary is binned into.
const NORMAL_BINS: usize = 32;

/// σ over [`Outline::lump_extent`] from which the lumped boundary is used: the density's
/// linear change across a bin's part integrates to nothing about its mean, and the rest is
/// second order in extent / σ.
const LUMP_FROM: Real = 4.0;

/// Arc points per corner per radian (at least one).
const ARC_NODES_PER_RAD: Real = 3.0;

impl Outline {
    /// The outline of `polygon`'s convex hull grown by `grow` (the safety distance), in the
    /// polygon's own coordinates.
    #[must_use]
    pub fn new(polygon: &Polygon, grow: Metres) -> Self {
        let pts: Vec<_> = polygon.vertices().iter().map(|v| to_parry(*v)).collect();
        let hull: Vec<Vec2> = convex_hull_idx(&pts)
            .into_iter()
            .map(|i| polygon.vertices()[i])
            .collect();
        let mut nodes = Vec::new();
        let m = hull.len();
        let normal = |i: usize| {
            let d = hull[(i + 1) % m] - hull[i];
            // Counter-clockwise: the outward normal is the edge turned clockwise.
            Vec2::new(d.y, -d.x) / d.norm()
        };
        for i in 0..m {
            let (a, b) = (hull[i], hull[(i + 1) % m]);
            let n = normal(i);
            let len = (b - a).norm();
            for (u, w) in NODES {
                nodes.push(Node {
                    x: a + (b - a) * u + n * grow,
                    n,
                    ds: len * w,
                });
            }
            // The corner at b, from this edge's normal to the next one's.
            let next = normal((i + 1) % m);
            let from = n.y.atan2(n.x);
            let mut turn = next.y.atan2(next.x) - from;
            if turn < 0.0 {
                turn += 2.0 * PI;
            }
            if grow > 0.0 && turn > 0.0 {
                let count = (turn * ARC_NODES_PER_RAD).ceil().max(1.0) as usize;
                let piece = turn / count as Real;
                for j in 0..count {
                    for (u, w) in NODES {
                        let angle = from + piece * (j as Real + u);
                        let n = Vec2::new(angle.cos(), angle.sin());
                        nodes.push(Node {
                            x: b + n * grow,
                            n,
                            ds: grow * piece * w,
                        });
                    }
                }
            }
        }
        let radius = hull.iter().map(|v| v.norm()).fold(0.0, Real::max) + grow;
        let bin_of = |n: Vec2| {
            let angle = n.y.atan2(n.x).rem_euclid(2.0 * PI);
            ((angle / (2.0 * PI) * NORMAL_BINS as Real) as usize).min(NORMAL_BINS - 1)
        };
        let mut sums = vec![(0.0, Vec2::zeros(), Vec2::zeros()); NORMAL_BINS];
        for node in &nodes {
            let sum = &mut sums[bin_of(node.n)];
            sum.0 += node.ds;
            sum.1 += node.x * node.ds;
            sum.2 += node.n * node.ds;
        }
        let lumped: Vec<Node> = sums
            .iter()
            .filter(|(l, _, n)| *l > 0.0 && n.norm() > 0.0)
            .map(|(l, x, n)| Node {
                x: x / *l,
                n: n / n.norm(),
                ds: *l,
            })
            .collect();
        let lump_extent = nodes
            .iter()
            .map(|node| {
                let (l, x, _) = sums[bin_of(node.n)];
                (node.x - x / l).norm()
            })
            .fold(0.0, Real::max);
        Outline {
            nodes,
            lumped,
            lump_extent,
            radius,
        }
    }

    /// The rate (per second) at which a vehicle at `r` moving at `r_dot` (both in the
    /// polygon's frame) enters K, when the obstacle's error has covariance `cov` changing at
    /// `cov_dot` and `cov_ddot` per second.
    #[must_use]
    pub fn entry_rate(
        &self,
        r: Vec2,
        r_dot: Vec2,
        cov: &Matrix2<Real>,
        cov_dot: &Matrix2<Real>,
        cov_ddot: &Matrix2<Real>,
    ) -> Real {
        let Some(inv) = cov.try_inverse() else {
            return 0.0;
        };
        let det = cov.determinant();
        if det.is_nan() || det <= 0.0 {
            return 0.0;
        }
        let gain = 0.5 * cov_dot * inv;
        let spread = 0.5 * cov_ddot - 0.25 * cov_dot * inv * cov_dot;
        let peak = 1.0 / (2.0 * PI * det.sqrt());
        let far = FAR_Z * FAR_Z;
        let nodes = self.nodes_for(cov);
        let mut rate = 0.0;
        for node in nodes {
            let e = r - node.x;
            let q = e.dot(&(inv * e));
            if q > far {
                continue;
            }
            let density = peak * (-0.5 * q).exp();
            let mean = node.n.dot(&(gain * e)) - node.n.dot(&r_dot);
            let var = node.n.dot(&(spread * node.n)).max(0.0);
            rate += node.ds * density * positive_part_mean(mean, var.sqrt());
        }
        rate
    }

    /// The expected number of entries into K of a vehicle that starts at `r0` and moves at
    /// `v` for `duration` seconds (in the polygon's frame) while the obstacle's error keeps
    /// the covariance `cov`, and when, after the start, the largest contribution is run.
    ///
    /// With a constant error the flux through a boundary node x integrates over time in
    /// closed form: along the line d(t) = r0 − x + v·t the whitened square distance is
    /// q(t) = a·t² + 2b·t + c (a = vᵀΣ⁻¹v, b = (r0 − x)ᵀΣ⁻¹v, c = (r0 − x)ᵀΣ⁻¹(r0 − x)), so
    ///
    ///   ∫₀ᵀ φ_Σ(d(t)) dt = φ-peak · e^(−(c − b²/a)/2) · √(2π/a) · [Φ((aT + b)/√a) − Φ(b/√a)],
    ///
    /// and the node contributes that times its length and (−v·n)⁺. Exact for a straight
    /// pass: no time steps, and the nodes the vehicle moves away from cost nothing.
    #[must_use]
    pub fn straight_pass(
        &self,
        r0: Vec2,
        v: Vec2,
        duration: Seconds,
        cov: &Matrix2<Real>,
    ) -> (Real, Seconds) {
        let Some(inv) = cov.try_inverse() else {
            return (0.0, 0.0);
        };
        let det = cov.determinant();
        if det.is_nan() || det <= 0.0 || duration <= 0.0 {
            return (0.0, 0.0);
        }
        let w = inv * v;
        let a = v.dot(&w);
        // Still against a still error: nothing crosses ∂K.
        if a.is_nan() || a <= 1e-300 {
            return (0.0, 0.0);
        }
        let root_a = a.sqrt();
        let far = FAR_Z * FAR_Z;
        let nodes = self.nodes_for(cov);
        let table = &*NORMAL_CDF;
        let cdf = |z: Real| normal_cdf_tabled(table, z);
        let (mut total, mut peak) = (0.0, (0.0, 0.0));
        for node in nodes {
            let toward = -node.n.dot(&v);
            if toward <= 0.0 {
                continue;
            }
            let d = r0 - node.x;
            let b = d.dot(&w);
            let closest = (d.dot(&(inv * d)) - b * b / a).max(0.0);
            if closest > far {
                continue;
            }
            let (z0, z1) = (b / root_a, b / root_a + root_a * duration);
            if z1 <= -TABLE_Z || z0 >= TABLE_Z {
                continue;
            }
            // The difference of the smaller tails, which keeps its digits where both Φ are
            // near 1.
            let mass = if z0 > 0.0 {
                cdf(-z0) - cdf(-z1)
            } else {
                cdf(z1) - cdf(z0)
            };
            let here = node.ds * toward * (-0.5 * closest).exp() * mass;
            total += here;
            if here > peak.0 {
                peak = (here, (-b / a).clamp(0.0, duration));
            }
        }
        let scale = (2.0 * PI / a).sqrt() / (2.0 * PI * det.sqrt());
        (total * scale, peak.1)
    }

    /// The boundary nodes fit for an error of covariance `cov`: the lumped ones where its
    /// smallest σ is wide against their extent.
    fn nodes_for(&self, cov: &Matrix2<Real>) -> &[Node] {
        if smallest_sigma(cov) >= LUMP_FROM * self.lump_extent {
            &self.lumped
        } else {
            &self.nodes
        }
    }

    /// An upper bound on the chance that a vehicle at `r` (in the polygon's frame) is inside
    /// K when the obstacle's error has covariance `cov`: K lies within each of its supporting
    /// half-planes, so the chance is at most the least of theirs, Φ(−n·(r − x)/√(nᵀΣn)) at
    /// each boundary node x with outward normal n. 1 when the covariance is not finite.
    #[must_use]
    pub fn inside_bound(&self, r: Vec2, cov: &Matrix2<Real>) -> Real {
        if !cov.iter().all(|c| c.is_finite()) {
            return 1.0;
        }
        // Φ is increasing: the least chance is at the largest whitened distance.
        let z = self
            .nodes
            .iter()
            .map(|node| {
                let sd = node
                    .n
                    .dot(&(cov * node.n))
                    .max(0.0)
                    .sqrt()
                    .max(CERTAIN_SIGMA);
                node.n.dot(&(r - node.x)) / sd
            })
            .fold(Real::NEG_INFINITY, Real::max);
        normal_cdf(-z).min(1.0)
    }
}

/// E[max(0, X)] for X ~ N(mean, sd²): sd·g(mean/sd), g(z) = zΦ(z) + φ(z).
#[must_use]
pub fn positive_part_mean(mean: Real, sd: Real) -> Real {
    if sd <= 1e-12 * mean.abs().max(1e-300) {
        return mean.max(0.0);
    }
    sd * positive_part(mean / sd)
}

/// g(z) = zΦ(z) + φ(z) = E[max(0, z + N(0, 1))], exactly.
fn positive_part_exact(z: Real) -> Real {
    z * normal_cdf(z) + (-0.5 * z * z).exp() / (2.0 * PI).sqrt()
}

/// Where [`positive_part`] is tabulated: below −[`TABLE_Z`] g is under 1e-24, above it g(z)
/// is z to within as little.
const TABLE_Z: Real = 10.0;
/// The table's spacing: cubic Hermite interpolation of g with its derivative Φ errs by at
/// most h⁴/384·max|g''''|, about 1e-9 of φ's peak and 1e-5 of g itself at z = −8.
const TABLE_STEP: Real = 1.0 / 32.0;

/// g and its derivative Φ at every [`TABLE_STEP`] over [−[`TABLE_Z`], [`TABLE_Z`]]: the flux
/// integral calls g at every boundary node of every step, and the error function is most of
/// the risk's cost when computed each time.
static POSITIVE_PART: LazyLock<Vec<(Real, Real)>> =
    LazyLock::new(|| tabulate(TABLE_STEP, |z| (positive_part_exact(z), normal_cdf(z))));

/// A function and its derivative, `f(z)`, at every `step` over [−[`TABLE_Z`], [`TABLE_Z`]].
fn tabulate(step: Real, f: impl Fn(Real) -> (Real, Real)) -> Vec<(Real, Real)> {
    let n = (2.0 * TABLE_Z / step).round() as usize;
    (0..=n).map(|i| f(-TABLE_Z + step * i as Real)).collect()
}

/// The function of `table` (spaced `step`, from [`tabulate`]) at `z` within
/// (−[`TABLE_Z`], [`TABLE_Z`]), by cubic Hermite interpolation.
#[inline]
fn interpolate_table(table: &[(Real, Real)], step: Real, z: Real) -> Real {
    // u > 0 here, so truncation is the floor.
    let u = (z + TABLE_Z) / step;
    let i = (u as usize).min(table.len() - 2);
    hermite(table[i], table[i + 1], u - i as Real, step)
}

/// g(z) = zΦ(z) + φ(z), interpolated from [`POSITIVE_PART`].
fn positive_part(z: Real) -> Real {
    if z.is_nan() {
        return Real::NAN;
    }
    if z <= -TABLE_Z {
        return 0.0;
    }
    if z >= TABLE_Z {
        return z;
    }
    interpolate_table(&POSITIVE_PART, TABLE_STEP, z)
}

/// Spacing of [`NORMAL_CDF`]: cubic Hermite interpolation of Φ with its derivative φ errs
/// by at most h⁴/384·max|φ'''|, under 1e-10.
const CDF_STEP: Real = 1.0 / 64.0;

/// Φ and φ at every [`CDF_STEP`] over [−[`TABLE_Z`], [`TABLE_Z`]]: the straight pass calls
/// Φ twice at every boundary node, and the error function would be most of its cost.
static NORMAL_CDF: LazyLock<Vec<(Real, Real)>> = LazyLock::new(|| {
    tabulate(CDF_STEP, |z| {
        (normal_cdf(z), (-0.5 * z * z).exp() / (2.0 * PI).sqrt())
    })
});

/// Φ(z), interpolated from `table`, [`NORMAL_CDF`] (0 and 1 beyond it, within 1e-23).
#[inline]
fn normal_cdf_tabled(table: &[(Real, Real)], z: Real) -> Real {
    if z.is_nan() {
        return Real::NAN;
    }
    if z <= -TABLE_Z {
        return 0.0;
    }
    if z >= TABLE_Z {
        return 1.0;
    }
    interpolate_table(table, CDF_STEP, z)
}

/// The cubic through values `v0`, `v1` with slopes `d0`, `d1` at the ends of a step `h`,
/// at the fraction `f` of it.
#[inline]
fn hermite((v0, d0): (Real, Real), (v1, d1): (Real, Real), f: Real, h: Real) -> Real {
    let (f2, f3) = (f * f, f * f * f);
    v0 * (2.0 * f3 - 3.0 * f2 + 1.0)
        + d0 * h * (f3 - 2.0 * f2 + f)
        + v1 * (-2.0 * f3 + 3.0 * f2)
        + d1 * h * (f3 - f2)
}

/// Φ(z), the standard normal distribution function.
#[must_use]
pub fn normal_cdf(z: Real) -> Real {
    0.5 * erfc(-z * FRAC_1_SQRT_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(h: Real) -> Polygon {
        Polygon::new(&[
            Vec2::new(-h, -h),
            Vec2::new(h, -h),
            Vec2::new(h, h),
            Vec2::new(-h, h),
        ])
        .expect("a square")
    }

    /// The outline's length is the hull's perimeter plus the grown circle's, whatever the
    /// vertex order or a concave notch.
    #[test]
    fn the_outline_is_the_hull_grown_by_a_circle() {
        let notched = Polygon::new(&[
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(4.0, 3.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(0.0, 3.0),
        ])
        .expect("a notched polygon");
        let o = Outline::new(&notched, 2.0);
        let length: Real = o.nodes.iter().map(|n| n.ds).sum();
        assert!((length - (4.0 + 3.0 + 4.0 + 3.0 + 2.0 * PI * 2.0)).abs() < 1e-9);
        for n in &o.nodes {
            assert!((n.n.norm() - 1.0).abs() < 1e-12);
        }
    }

    /// The tabulated g(z) = zΦ(z) + φ(z) agrees with the formula to 1e-6 of itself wherever
    /// it is above 1e-300, and to 1e-12 absolutely; the tabulated Φ to 1e-10.
    #[test]
    fn the_positive_part_table_is_the_formula() {
        let mut z = -9.99;
        while z < 9.99 {
            let (got, want) = (positive_part(z), positive_part_exact(z));
            assert!(
                (got - want).abs() <= 1e-6 * want + 1e-12,
                "g({z}) = {got} against {want}"
            );
            z += 0.0137;
        }
        let mut z = -9.99;
        while z < 9.99 {
            let (got, want) = (normal_cdf_tabled(&NORMAL_CDF, z), normal_cdf(z));
            assert!((got - want).abs() <= 1e-10, "Φ({z}) = {got} against {want}");
            z += 0.0137;
        }
        assert_eq!(positive_part(-10.5), 0.0);
        assert_eq!(positive_part(10.5), 10.5);
        assert!((positive_part_mean(2.0, 0.0) - 2.0).abs() < 1e-15);
    }

    /// Facing one edge of a grown square, the tightest supporting half-plane is that edge's:
    /// the bound is the half-plane's chance Φ(−(D − h − g)/σ) at distance D from the centre,
    /// and at the centre it is at least Φ((h + g)/σ).
    #[test]
    fn the_inside_bound_is_the_facing_half_plane() {
        let (h, g, sigma) = (3.0, 2.0, 4.0);
        let outline = Outline::new(&square(h), g);
        let cov = Matrix2::identity() * sigma * sigma;
        for d in [6.0, 10.0, 20.0] {
            let bound = outline.inside_bound(Vec2::new(d, 0.0), &cov);
            let exact = normal_cdf(-(d - h - g) / sigma);
            assert!(
                (bound - exact).abs() < 1e-12,
                "{bound} against {exact} at {d}"
            );
        }
        let centre = outline.inside_bound(Vec2::zeros(), &cov);
        assert!((centre - normal_cdf((h + g) / sigma)).abs() < 1e-12);
        // A certain obstacle: 0 outside, 1 inside.
        let zero = Matrix2::zeros();
        assert!(outline.inside_bound(Vec2::new(5.1, 0.0), &zero) < 1e-12);
        assert!(outline.inside_bound(Vec2::new(4.9, 0.0), &zero) > 1.0 - 1e-12);
    }

    /// A straight pass at constant speed past a thin set with a frozen error (Σ constant):
    /// the entries are the error vectors that put the set across the line, a strip as wide
    /// as the set seen along the motion, so the rate integrated over the pass is
    /// Φ((m + w)/σ) − Φ((m − w)/σ) for a square of half-width w at miss distance m.
    #[test]
    fn a_straight_pass_with_a_frozen_error_integrates_to_the_strip_probability() {
        let (h, sigma, miss, speed) = (3.0, 4.0, 5.0, 10.0);
        let outline = Outline::new(&square(h), 0.0);
        let cov = Matrix2::identity() * sigma * sigma;
        let zero = Matrix2::zeros();
        let (t0, t1, steps) = (-6.0, 6.0, 6000);
        let dt = (t1 - t0) / Real::from(steps);
        let mut total = 0.0;
        for i in 0..steps {
            let t = t0 + (Real::from(i) + 0.5) * dt;
            let r = Vec2::new(speed * t, miss);
            total += outline.entry_rate(r, Vec2::new(speed, 0.0), &cov, &zero, &zero) * dt;
        }
        let exact = normal_cdf((miss + h) / sigma) - normal_cdf((miss - h) / sigma);
        assert!(
            (total - exact).abs() < 1e-3 * exact,
            "{total} against {exact}"
        );
    }

    /// The closed-form straight pass is the strip probability of the test above (up to the
    /// edges' quadrature, which the time steps share), and twins
    /// the entry rate integrated in fine time steps for any start, motion, duration and
    /// anisotropic error, the lumped boundary included.
    #[test]
    fn a_straight_pass_in_closed_form_twins_the_integrated_entry_rate() {
        use rand::{RngExt, SeedableRng};
        let (h, sigma, miss, speed) = (3.0, 4.0, 5.0, 10.0);
        let cov = Matrix2::identity() * sigma * sigma;
        let (whole, _) = Outline::new(&square(h), 0.0).straight_pass(
            Vec2::new(-60.0, miss),
            Vec2::new(speed, 0.0),
            12.0,
            &cov,
        );
        let exact = normal_cdf((miss + h) / sigma) - normal_cdf((miss - h) / sigma);
        // What remains is the edges' four-point quadrature.
        assert!(
            (whole - exact).abs() < 1e-5 * exact,
            "{whole} against {exact}"
        );

        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let zero = Matrix2::zeros();
        for _ in 0..100 {
            let outline = Outline::new(
                &square(rng.random_range(1.0..6.0)),
                rng.random_range(0.0..6.0),
            );
            let (s1, s2) = (rng.random_range(0.5..40.0), rng.random_range(0.5..40.0));
            let tilt: Real = rng.random_range(0.0..PI);
            let (sn, cs) = tilt.sin_cos();
            let turn = Matrix2::new(cs, -sn, sn, cs);
            let cov = turn * Matrix2::new(s1 * s1, 0.0, 0.0, s2 * s2) * turn.transpose();
            let spread = 3.0 * s1.max(s2) + 10.0;
            let r0 = Vec2::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            );
            let v = Vec2::new(rng.random_range(-25.0..25.0), rng.random_range(-25.0..25.0));
            let duration = rng.random_range(0.1..12.0);
            let (closed, peak) = outline.straight_pass(r0, v, duration, &cov);
            let steps = 20_000;
            let dt = duration / Real::from(steps);
            let stepped: Real = (0..steps)
                .map(|i| {
                    let t = (Real::from(i) + 0.5) * dt;
                    outline.entry_rate(r0 + v * t, v, &cov, &zero, &zero) * dt
                })
                .sum();
            assert!(
                (closed - stepped).abs() <= 1e-4 * stepped + 1e-9,
                "{closed} against {stepped}"
            );
            assert!((0.0..=duration).contains(&peak));
        }
    }

    /// A vehicle holding still beside an obstacle known to be at rest now, whose velocity is
    /// unknown, N(0, s²) per axis: the obstacle reaches the vehicle's disc of radius ρ at
    /// distance D when its velocity points into the disc's angle and it is fast enough,
    /// which over an unbounded time is the disc's angular share 2·asin(ρ/D)/(2π).
    #[test]
    fn a_hold_beside_an_obstacle_of_unknown_velocity_integrates_to_the_angle_it_subtends() {
        let (rho, dist, s): (Real, Real, Real) = (2.0, 20.0, 1.0);
        let point = Polygon::new(&[
            Vec2::new(-1e-4, -1e-4),
            Vec2::new(1e-4, -1e-4),
            Vec2::new(0.0, 1e-4),
        ])
        .expect("a speck");
        let outline = Outline::new(&point, rho);
        let r = Vec2::new(dist, 0.0);
        let mut total = 0.0;
        let (mut t, dt): (Real, Real) = (1e-3, 0.01);
        while t < 2000.0 {
            let tm = t + 0.5 * dt;
            let cov = Matrix2::identity() * (s * tm).powi(2);
            let cov_dot = Matrix2::identity() * (2.0 * s * s * tm);
            let cov_ddot = Matrix2::identity() * (2.0 * s * s);
            total += outline.entry_rate(r, Vec2::zeros(), &cov, &cov_dot, &cov_ddot) * dt;
            t += dt;
        }
        let exact = (rho / dist).asin() / PI;
        assert!(
            (total - exact).abs() < 0.02 * exact,
            "{total} against {exact}"
        );
    }

    /// Where σ is wide against the boundary's bins, one node per bin gives the entry rate of
    /// every node, to 3 %, for any position within 4σ, motion and growth of the error (the
    /// rest is the normals' spread within a bin, which σ does not shrink).
    #[test]
    fn the_lumped_boundary_twins_the_full_one_where_sigma_is_wide() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let outline = Outline::new(&square(4.0), 5.0);
        for _ in 0..200 {
            let sigma = rng.random_range(LUMP_FROM..2.0 * LUMP_FROM) * outline.lump_extent;
            let cov = Matrix2::new(
                sigma * sigma,
                0.0,
                0.0,
                sigma * sigma * rng.random_range(1.0..3.0),
            );
            let growth = Matrix2::identity() * rng.random_range(0.0..4.0) * sigma;
            let curve = Matrix2::identity() * rng.random_range(0.0..2.0);
            let r = Vec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)) * sigma;
            let v = Vec2::new(rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0));
            let lumped = outline.entry_rate(r, v, &cov, &growth, &curve);
            let inv = cov.try_inverse().expect("positive definite");
            let gain = 0.5 * growth * inv;
            let spread = 0.5 * curve - 0.25 * growth * inv * growth;
            let peak = 1.0 / (2.0 * PI * cov.determinant().sqrt());
            let full: Real = outline
                .nodes
                .iter()
                .map(|n| {
                    let e = r - n.x;
                    let density = peak * (-0.5 * e.dot(&(inv * e))).exp();
                    let mean = n.n.dot(&(gain * e)) - n.n.dot(&v);
                    let sd = n.n.dot(&(spread * n.n)).max(0.0).sqrt();
                    n.ds * density * positive_part_mean(mean, sd)
                })
                .sum();
            assert!(
                (lumped - full).abs() <= 0.03 * full + 1e-300,
                "{lumped} against {full}"
            );
        }
    }

    #[test]
    fn the_positive_part_of_a_normal_matches_its_limits() {
        assert!((positive_part_mean(0.0, 1.0) - 1.0 / (2.0 * PI).sqrt()).abs() < 1e-15);
        assert!((positive_part_mean(5.0, 1e-20) - 5.0).abs() < 1e-12);
        assert_eq!(positive_part_mean(-5.0, 0.0), 0.0);
        assert!((positive_part_mean(30.0, 1.0) - 30.0).abs() < 1e-9);
    }
}
