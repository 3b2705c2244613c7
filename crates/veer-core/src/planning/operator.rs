//! The obstacle-avoidance operator and the minimum search method (DESIGN §5.1, article §4).
//!
//! For the stretch P → Q, classify the blocking obstacle's vertices by the sign of the PQ
//! line equation, take the extreme vertex a on one side and propose R at
//! (x_a ± Δx, y_a ± Δy). When P→R or R→Q is still blocked (several obstacles, a concave
//! polygon), the operator is applied again to that leg, so it may insert more than one R.
//! Every R is then refined by the parabolic minimum search (eq. 34) on the path cost.

use super::cost::{Evaluation, LocalProblem, ProbeCache};
use crate::math::{Metres, Real, Seconds, Vec2, cross};

/// Which side of the directed line P → Q a detour passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Left of P → Q (positive cross product).
    Left,
    /// Right of P → Q.
    Right,
}

impl Side {
    fn sign(self) -> Real {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Which vertex counts as "extreme" on a side of the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extreme {
    /// Farthest from the line (the article's reading of the sign classification).
    Farthest,
    /// Largest angle off the line seen from the leg's start (the tangent vertex).
    Tangent,
}

/// An initial local path from the operator.
#[derive(Debug, Clone, PartialEq)]
pub struct Detour {
    /// The side of PQ it passes.
    pub side: Side,
    /// The R points as the operator placed them, before the minimum search.
    pub raw: Vec<Vec2>,
    /// Its interior waypoints (the R points), P and Q excluded.
    pub waypoints: Vec<Vec2>,
    /// Its score.
    pub evaluation: Evaluation,
}

/// The axis of the parabola through (x−Δ, f₋), (x, f₀), (x+Δ, f₊) — eq. 34 (with eq. 33's
/// first line read as f(x − Δ)). `None` when the second difference is not positive, i.e. the
/// parabola has no minimum.
#[must_use]
pub fn parabola_vertex(
    x: Real,
    delta: Real,
    f_minus: Real,
    f0: Real,
    f_plus: Real,
) -> Option<Real> {
    let second = f_minus - 2.0 * f0 + f_plus;
    if second.is_nan() || second <= 0.0 || second.is_infinite() {
        return None;
    }
    Some(x + delta * (f_minus - f_plus) / (2.0 * second))
}

/// The outcome of a minimum search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchResult {
    /// The minimiser found.
    pub x: Real,
    /// f there.
    pub fx: Real,
    /// How many times f was called.
    pub evaluations: u32,
}

/// The minimum search method on one variable: fit the parabola through f(x−Δ), f(x), f(x+Δ)
/// and move to its axis when that improves f; when the parabola opens downwards step towards
/// the smaller side; shrink Δ when nothing improves, until Δ < `tol`. Only improvements are
/// accepted, so a discontinuous cost (the collision penalty) cannot pull x into an obstacle.
pub fn minimize_1d(
    mut f: impl FnMut(Real) -> Real,
    x0: Real,
    delta0: Real,
    tol: Real,
    max_iterations: u32,
) -> SearchResult {
    let mut x = x0;
    let mut fx = f(x);
    let mut evaluations = 1;
    let mut delta = delta0.abs().max(tol);
    for _ in 0..max_iterations {
        if delta < tol {
            break;
        }
        let fm = f(x - delta);
        let fp = f(x + delta);
        evaluations += 2;
        let mut best = (x, fx);
        if fm < best.1 {
            best = (x - delta, fm);
        }
        if fp < best.1 {
            best = (x + delta, fp);
        }
        let mut took_vertex = false;
        if let Some(v) = parabola_vertex(x, delta, fm, fx, fp) {
            // Trust region: the parabola is only a local model.
            let v = v.clamp(x - 4.0 * delta, x + 4.0 * delta);
            let fv = f(v);
            evaluations += 1;
            if fv < best.1 {
                best = (v, fv);
                took_vertex = true;
            }
        }
        if best.1 < fx {
            let stepped_to_edge = !took_vertex;
            x = best.0;
            fx = best.1;
            delta = if stepped_to_edge {
                delta * 2.0
            } else {
                delta * 0.5
            };
        } else {
            delta *= 0.5;
        }
    }
    SearchResult { x, fx, evaluations }
}

/// The minimum search in the plane: alternate one-variable searches along x and y (the
/// article's n-dimensional reduction) until a sweep no longer improves f.
pub fn minimize_point(
    f: impl FnMut(Vec2) -> Real,
    start: Vec2,
    delta0: Real,
    tol: Real,
) -> (Vec2, Real, u32) {
    let axes = [Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)];
    minimize_along(f, start, &axes, delta0, tol, 20)
}

/// The minimum search along the given unit directions in turn, repeated until a sweep no
/// longer improves f or `max_sweeps` sweeps are done.
pub fn minimize_along(
    mut f: impl FnMut(Vec2) -> Real,
    start: Vec2,
    directions: &[Vec2],
    delta0: Real,
    tol: Real,
    max_sweeps: u32,
) -> (Vec2, Real, u32) {
    let mut p = start;
    let mut fp = f(p);
    let mut evaluations = 1;
    for _ in 0..max_sweeps {
        let before = fp;
        for d in directions {
            let origin = p;
            let r = minimize_1d(|u| f(origin + d * u), 0.0, delta0, tol, 60);
            evaluations += r.evaluations;
            if r.fx < fp {
                p = origin + d * r.x;
                fp = r.fx;
            }
        }
        if fp.is_nan() || fp >= before - tol * tol {
            break;
        }
    }
    (p, fp, evaluations)
}

/// How deep the operator may recurse into blocked legs (at most 2⁴ − 1 waypoints).
const MAX_DEPTH: u32 = 4;

/// Builds the operator's detours (each side of PQ, each reading of "extreme") and refines
/// them with the minimum search. Returns them with the evaluations spent.
#[must_use]
pub fn avoidance_detours(problem: &LocalProblem<'_>) -> (Vec<Detour>, u64) {
    let mut evaluations = 0u64;
    let mut out: Vec<Detour> = Vec::with_capacity(4);
    for (side, rule) in [
        (Side::Left, Extreme::Farthest),
        (Side::Right, Extreme::Farthest),
        (Side::Left, Extreme::Tangent),
        (Side::Right, Extreme::Tangent),
    ] {
        let mut waypoints = Vec::new();
        let (p, t_p, q) = (problem.p, problem.t_p, problem.q);
        detour_between(problem, p, t_p, q, side, rule, MAX_DEPTH, &mut waypoints);
        if waypoints.is_empty() || out.iter().any(|d| d.raw == waypoints) {
            continue;
        }
        let raw = waypoints.clone();
        evaluations += refine_to(problem, &mut waypoints, Precision::SEED);
        let evaluation = problem.evaluate(&waypoints);
        evaluations += 1;
        out.push(Detour {
            side,
            raw,
            waypoints,
            evaluation,
        });
    }
    (out, evaluations)
}

/// The minimum search applied to a whole local path: drop redundant waypoints, refine each
/// waypoint in turn with the others held fixed (eq. 34 along x, then y), drop again.
/// Returns the evaluations spent.
pub fn refine(problem: &LocalProblem<'_>, waypoints: &mut Vec<Vec2>) -> u64 {
    refine_to(problem, waypoints, Precision::ANSWER)
}

/// How far the minimum search in [`refine`] goes (DESIGN §5.1).
#[derive(Debug, Clone, Copy)]
struct Precision {
    /// The smallest step, relative to |PQ|.
    step: Real,
    /// Passes over all waypoints before it settles for what it has.
    passes: usize,
}

impl Precision {
    /// For a detour that may be the answer: steps down to 10⁻⁵ |PQ| (1 mm on 100 m).
    const ANSWER: Precision = Precision {
        step: 1e-5,
        passes: 6,
    };
    /// For the operator's detours, which only seed the GA and are polished again if one of
    /// them wins: 1 % of |PQ| finds the basin at a fraction of the evaluations.
    const SEED: Precision = Precision {
        step: 1e-2,
        passes: 2,
    };
}

fn refine_to(problem: &LocalProblem<'_>, waypoints: &mut Vec<Vec2>, precision: Precision) -> u64 {
    let scale = (problem.q - problem.p).norm().max(1e-3);
    let mut evaluations = shortcut(problem, waypoints);
    let mut delta0 = (scale * 0.05).max(1e-3);
    let mut cost = problem.evaluate(waypoints).cost;
    let mut cache = ProbeCache::default();
    let mut buf = Vec::with_capacity(waypoints.len());
    for _ in 0..precision.passes {
        let before = cost;
        for j in 0..waypoints.len() {
            // Besides x and y, search along the chord between the neighbours (a waypoint
            // pressed against an obstacle can slide along it) and across it (pull taut).
            let prev = if j == 0 { problem.p } else { waypoints[j - 1] };
            let next = waypoints.get(j + 1).copied().unwrap_or(problem.q);
            let chord = next - prev;
            let mut directions = [
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::zeros(),
                Vec2::zeros(),
            ];
            let mut n_directions = 2;
            if chord.norm() > 1e-12 {
                let u = chord / chord.norm();
                directions[2] = u;
                directions[3] = Vec2::new(-u.y, u.x);
                n_directions = 4;
            }
            buf.clear();
            buf.extend_from_slice(waypoints);
            problem.fill_probe_cache(waypoints, &mut cache);
            // Probes only need exact costs when they beat the best so far (`cost_below`).
            let mut best_so_far = cost;
            let (best, c, evals) = minimize_along(
                |r| {
                    buf[j] = r;
                    let c = problem.cost_below(&buf, best_so_far, Some((j, &cache)));
                    best_so_far = best_so_far.min(c);
                    c
                },
                waypoints[j],
                &directions[..n_directions],
                delta0,
                scale * precision.step,
                REFINE_SWEEPS,
            );
            evaluations += u64::from(evals);
            if c < cost {
                waypoints[j] = best;
                cost = c;
            }
        }
        if cost >= before - scale * 1e-9 {
            break;
        }
        // Later passes only adjust: start their searches with smaller steps.
        delta0 = (delta0 * 0.25).max(scale * 1e-5);
    }
    evaluations + shortcut(problem, waypoints)
}

/// Direction sweeps per waypoint and pass in [`refine`]; the passes revisit it anyway.
const REFINE_SWEEPS: u32 = 3;

/// Drops waypoints whose removal lowers the cost (a recursion often inserts a detour
/// around a corner that a later R already clears). Returns the evaluations made.
fn shortcut(problem: &LocalProblem<'_>, waypoints: &mut Vec<Vec2>) -> u64 {
    let mut evaluations = 1;
    let mut cost = problem.evaluate(waypoints).cost;
    let mut j = 0;
    while j < waypoints.len() && waypoints.len() > 1 {
        let removed = waypoints.remove(j);
        let c = problem.evaluate(waypoints).cost;
        evaluations += 1;
        if c < cost {
            cost = c;
        } else {
            waypoints.insert(j, removed);
            j += 1;
        }
    }
    evaluations
}

/// Appends to `out` the R points that lead from `a` (reached at `ta`) to `b` safely on
/// `side`, recursing into legs that are still blocked.
#[allow(
    clippy::too_many_arguments,
    reason = "recursive helper; the arguments are its state"
)]
fn detour_between(
    problem: &LocalProblem<'_>,
    a: Vec2,
    ta: Seconds,
    b: Vec2,
    side: Side,
    rule: Extreme,
    depth: u32,
    out: &mut Vec<Vec2>,
) {
    let field = problem.field;
    let leg_time = |from: Vec2, to: Vec2| {
        problem
            .flight
            .segment_time(from, to)
            .unwrap_or((to - from).norm() / problem.flight.speed)
    };
    let tb = ta + leg_time(a, b);
    let worst = (0..field.obstacles.len())
        .map(|i| (i, field.check(i, a, ta, b, tb).penetration))
        .filter(|(_, pen)| *pen > 0.0)
        .max_by(|x, y| x.1.total_cmp(&y.1));
    let Some((blocking, _)) = worst else { return };
    if depth == 0 {
        return;
    }
    let obstacle = &field.obstacles[blocking];
    // The obstacle where the leg comes closest to it (its position then, if it moves).
    let (polygon, margin) = (0..=16)
        .map(|k| {
            let f = k as Real / 16.0;
            let t = ta + (tb - ta) * f;
            let (poly, m) = obstacle.at(t);
            let excess = poly.distance_to_point(a + (b - a) * f) - m;
            (excess, poly, m)
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, p, m)| (p, m))
        .unwrap_or_else(|| obstacle.at(ta));
    let ab = b - a;
    let len = ab.norm().max(1e-12);
    let s = side.sign();
    // The vertices are classified by the sign of the line equation of a → b (eq. 33's
    // setting); "extreme" is either the farthest from the line (the article's reading) or the
    // one seen from `a` at the largest angle off the line (the tangent vertex, whose leg
    // a → R clears the obstacle's hull — better inside concave shapes).
    let offset_of = |v: &Vec2| match rule {
        Extreme::Farthest => s * cross(ab, v - a) / len,
        Extreme::Tangent => s * cross(ab, v - a).atan2(ab.dot(&(v - a))),
    };
    let Some(apex) = polygon
        .vertices()
        .iter()
        .copied()
        .max_by(|x, y| offset_of(x).total_cmp(&offset_of(y)))
    else {
        return;
    };
    let first_delta: Metres = (margin * 1.5).max(len * 0.02).max(1e-3);
    let mut delta = first_delta;
    let mut chosen = None;
    for _ in 0..6 {
        // The article's four candidates around a, plus points on the circumscribed arc
        // between the tangents from a and from b to the inflated vertex: the polyline that
        // hugs the margin around it (with one point, the corner where the tangents meet).
        let diagonal = [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
            .map(|(sx, sy)| apex + Vec2::new(sx * delta, sy * delta))
            .into_iter()
            .filter(|r| offset_of(r) >= offset_of(&apex))
            .map(|r| vec![r]);
        let radius = margin * (1.0 + 1e-3) + 1e-6 + (delta - first_delta);
        let arc = tangent_arc(a, b, apex, radius, side);
        chosen = diagonal
            .chain(arc)
            .filter(|pts| {
                let b = &problem.bounds;
                pts.iter()
                    .all(|r| r.x >= b.min.x && r.x <= b.max.x && r.y >= b.min.y && r.y <= b.max.y)
            })
            .filter(|pts| {
                let mut t = ta;
                let mut prev = a;
                pts.iter().all(|r| {
                    t += leg_time(prev, *r);
                    prev = *r;
                    field.penetration(*r, t, *r, t) == 0.0
                })
            })
            .map(|pts| (polyline_cost(problem, a, ta, &pts, b), pts))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, pts)| pts);
        if chosen.is_some() {
            break;
        }
        delta *= 2.0;
    }
    let Some(pts) = chosen else { return };
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    let start = out.len();
    detour_between(problem, a, ta, first, side, rule, depth - 1, out);
    out.extend_from_slice(&pts);
    // Time at the last inserted point along what was actually inserted.
    let mut t = ta;
    let mut prev = a;
    for p in &out[start..] {
        t += leg_time(prev, *p);
        prev = *p;
    }
    detour_between(problem, last, t, b, side, rule, depth - 1, out);
}

/// Points on the polygon circumscribed about the circle of radius `r` around `c`, between
/// the tangent from `a` and the tangent from `b`, passing the circle on `side` of a → b:
/// a → points → b never comes closer than `r` to `c`. One point (the corner where the two
/// tangents meet) for a slight bend, up to three for a sharp one. `None` when a or b is
/// inside the circle or the path would wind half-way round it.
#[must_use]
pub fn tangent_arc(a: Vec2, b: Vec2, c: Vec2, r: Metres, side: Side) -> Option<Vec<Vec2>> {
    let s = side.sign();
    // Angle (around c) of the point where the tangent from `from` touches the circle; the
    // circle is on the right of the path for Left (s = +1), on its left for Right.
    let touch = |from: Vec2, leaving: bool| -> Option<Real> {
        let d = from - c;
        let dist = d.norm();
        if dist <= r {
            return None;
        }
        let base = d.y.atan2(d.x);
        let offset = (r / dist).acos();
        // Leaving a with the circle on the right touches it clockwise of a's bearing from
        // c; arriving at b, anticlockwise — and the other way round for Right.
        let turn = if leaving { -s } else { s };
        Some(base + turn * offset)
    };
    let phi1 = touch(a, true)?;
    let phi2 = touch(b, false)?;
    // Travel with the circle on the right goes clockwise around it (negative sweep).
    let mut sweep = crate::math::wrap_angle(phi2 - phi1);
    if s > 0.0 && sweep > 0.0 {
        sweep -= std::f64::consts::TAU;
    } else if s < 0.0 && sweep < 0.0 {
        sweep += std::f64::consts::TAU;
    }
    if sweep.abs() >= std::f64::consts::PI - 1e-6 {
        return None;
    }
    let k = if sweep.abs() > 30f64.to_radians() {
        3
    } else if sweep.abs() > 10f64.to_radians() {
        2
    } else {
        1
    };
    let step = sweep / Real::from(k);
    let radius = r / (step / 2.0).cos();
    Some(
        (0..k)
            .map(|i| {
                let phi = phi1 + (Real::from(i) + 0.5) * step;
                c + Vec2::new(phi.cos(), phi.sin()) * radius
            })
            .collect(),
    )
}

/// Time plus collision shortfall of a → `pts` → b, used to choose among candidates.
fn polyline_cost(problem: &LocalProblem<'_>, a: Vec2, ta: Seconds, pts: &[Vec2], b: Vec2) -> Real {
    let mut t = ta;
    let mut pen = 0.0;
    let mut prev = a;
    for p in pts.iter().chain(std::iter::once(&b)) {
        let Some(dt) = problem.flight.segment_time(prev, *p) else {
            return Real::INFINITY;
        };
        pen += problem.field.penetration(prev, t, *p, t + dt);
        t += dt;
        prev = *p;
    }
    t - ta + 1.0e4 * pen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::testing;

    #[test]
    fn the_operator_gives_one_safe_detour_per_side_mirrored_about_the_path() {
        // The box is centred on the path, so the two sides are mirror images.
        let input = testing::boxed(0.0, 1);
        let field = testing::field(&input, 120.0);
        let (p, q) = (Vec2::new(4.0, 0.0), Vec2::new(16.0, 0.0));
        let problem = testing::problem(&input, &field, p, q, 6.0);
        let (detours, evaluations) = avoidance_detours(&problem);
        assert!(evaluations > 0);
        let left = detours.iter().find(|d| d.side == Side::Left).expect("left");
        let right = detours
            .iter()
            .find(|d| d.side == Side::Right)
            .expect("right");
        for d in [left, right] {
            assert!(d.evaluation.is_safe(), "{:?}", d.evaluation);
            // Everything the detour flies stays within the window's box.
            assert!(d.waypoints.iter().all(|w| w.x > p.x && w.x < q.x));
        }
        // Left of P → Q is +y: past the box's top (y = 1) by the safety distance.
        let top = left.waypoints.iter().map(|w| w.y).fold(f64::MIN, f64::max);
        let bottom = right.waypoints.iter().map(|w| w.y).fold(f64::MAX, f64::min);
        assert!(top >= 1.5 - 1e-6 && bottom <= -1.5 + 1e-6, "{top} {bottom}");
        let relative = (left.evaluation.cost - right.evaluation.cost).abs() / left.evaluation.cost;
        assert!(
            relative < 1e-3,
            "{} against {}",
            left.evaluation.cost,
            right.evaluation.cost
        );
    }
}
