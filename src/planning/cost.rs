//! The cost of a local path P → w₁ … wₙ → Q (DESIGN §5.2): flight time under the wind, a
//! smoothness penalty for turns sharper than the UAV allows, and a collision penalty that
//! grows with penetration depth on top of an offset that makes any safe path cheaper than
//! every unsafe one.

use super::field::ObstacleField;
use super::timing::Flight;
use crate::geometry::Aabb;
use crate::math::{LENGTH_EPS, Metres, Real, Seconds, Vec2};

/// Added to the cost of any unsafe or unflyable path; larger than any safe path's cost.
pub const UNSAFE_OFFSET: Real = 1.0e9;
/// Seconds of penalty per metre of penetration, so the GA is led out of obstacles.
const PENETRATION_WEIGHT: Real = 1.0e4;
/// Penalty for a segment that cannot be flown against the wind.
const UNFLYABLE_PENALTY: Real = 1.0e6;

/// One local planning problem: a conflict window's entry P, exit Q and everything needed
/// to score a candidate between them.
#[derive(Debug, Clone)]
pub struct LocalProblem<'a> {
    /// Entry point, on the global path.
    pub p: Vec2,
    /// Exit point, on the global path.
    pub q: Vec2,
    /// Time at P.
    pub t_p: Seconds,
    /// Direction of the path arriving at P (for the turn at P), if any.
    pub dir_in: Option<Vec2>,
    /// Direction of the path leaving Q (for the turn at Q), if any.
    pub dir_out: Option<Vec2>,
    /// Airspeed and wind.
    pub flight: Flight,
    /// Largest heading change without penalty, radians.
    pub max_turn: Real,
    /// The obstacles.
    pub field: &'a ObstacleField,
    /// Where waypoints may go.
    pub bounds: Aabb,
    /// Seconds of penalty per radian of excess turn.
    pub turn_weight: Real,
}

/// A scored candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// The cost to minimise.
    pub cost: Real,
    /// Flight time P → Q (infinite when a segment cannot be flown).
    pub time: Seconds,
    /// Total clearance shortfall (0 when safe).
    pub penetration: Metres,
}

impl Evaluation {
    /// Safe and flyable.
    #[must_use]
    pub fn is_safe(&self) -> bool {
        self.cost < UNSAFE_OFFSET
    }
}

/// What the path costs before obstacles are looked at.
struct Flown {
    /// Arrival time at Q.
    t_end: Seconds,
    /// Radians of turn beyond the limit, summed.
    turn_excess: Real,
    /// Segments that cannot be flown against the wind.
    unflyable: u32,
}

impl LocalProblem<'_> {
    /// Waypoint `i` of P → `interior` → Q (0 is P, `interior.len() + 1` is Q).
    fn point(&self, interior: &[Vec2], i: usize) -> Vec2 {
        match i {
            0 => self.p,
            i if i <= interior.len() => interior[i - 1],
            _ => self.q,
        }
    }

    /// Flies P → `interior` → Q once: arrival times, flyability and turns, calling
    /// `segment(i, a, t_a, b, t_b)` for each segment. Every scorer walks the path here.
    fn fly(
        &self,
        interior: &[Vec2],
        mut segment: impl FnMut(usize, Vec2, Seconds, Vec2, Seconds),
    ) -> Flown {
        // Turns within the limit (cosine test) need no angle, which saves an atan2 per
        // waypoint in the GA's inner loop.
        let cos_limit = self.max_turn.cos();
        let excess = |u: Vec2, v: Vec2| {
            if u.dot(&v) >= cos_limit {
                0.0
            } else {
                (turn_angle(u, v) - self.max_turn).max(0.0)
            }
        };
        let mut t = self.t_p;
        let mut unflyable = 0u32;
        let mut turn_excess = 0.0;
        let mut prev_dir = self.dir_in;
        for i in 0..=interior.len() {
            let (a, b) = (self.point(interior, i), self.point(interior, i + 1));
            let d = b - a;
            let len = d.norm();
            let dt = match self.flight.segment_time(a, b) {
                Some(dt) => dt,
                None => {
                    unflyable += 1;
                    len / self.flight.speed
                }
            };
            segment(i, a, t, b, t + dt);
            t += dt;
            if len > LENGTH_EPS {
                let dir = d / len;
                if let Some(p) = prev_dir {
                    turn_excess += excess(p, dir);
                }
                prev_dir = Some(dir);
            }
        }
        if let (Some(p), Some(out)) = (prev_dir, self.dir_out) {
            turn_excess += excess(p, out);
        }
        Flown {
            t_end: t,
            turn_excess,
            unflyable,
        }
    }

    /// Flight time plus the turn penalty: the cost of a safe, flyable path.
    fn base_cost(&self, flown: &Flown) -> Real {
        flown.t_end - self.t_p + self.turn_weight * flown.turn_excess
    }

    /// The full cost, with the unsafe offset and penalties when they apply.
    fn total_cost(&self, flown: &Flown, penetration: Metres) -> Real {
        let mut cost = self.base_cost(flown);
        if penetration > 0.0 || flown.unflyable > 0 {
            cost += UNSAFE_OFFSET
                + PENETRATION_WEIGHT * penetration
                + UNFLYABLE_PENALTY * Real::from(flown.unflyable);
        }
        cost
    }

    /// Scores the path P → `interior` → Q without allocating.
    #[must_use]
    pub fn evaluate(&self, interior: &[Vec2]) -> Evaluation {
        let mut penetration = 0.0;
        let flown = self.fly(interior, |_, a, ta, b, tb| {
            penetration += self.field.penetration(a, ta, b, tb);
        });
        let time = if flown.unflyable > 0 {
            Real::INFINITY
        } else {
            flown.t_end - self.t_p
        };
        Evaluation {
            cost: self.total_cost(&flown, penetration),
            time,
            penetration,
        }
    }

    /// Each segment's penetration for the path P → `interior` → Q, into `out` (cleared
    /// first): the cache [`cost_below`](Self::cost_below) reuses.
    pub fn segment_penetrations(&self, interior: &[Vec2], out: &mut Vec<Metres>) {
        out.clear();
        self.fly(interior, |_, a, ta, b, tb| {
            out.push(self.field.penetration(a, ta, b, tb));
        });
    }

    /// The cost of P → `interior` → Q, exactly, when it is below `bound`; otherwise some value
    /// ≥ `bound`. Equal to [`evaluate`](Self::evaluate)`.cost` below the bound.
    ///
    /// The minimum search only needs to know whether a probe beats the best so far, and
    /// flight time and turns (no obstacle queries) already rule most probes out. With
    /// `moved = Some((j, cache))`, `interior` differs from the path `cache` was computed for
    /// only in waypoint `j`, and segments that did not change are not checked again: those
    /// before the waypoint always, those after it too when no obstacle moves.
    #[must_use]
    pub fn cost_below(
        &self,
        interior: &[Vec2],
        bound: Real,
        moved: Option<(usize, &[Metres])>,
    ) -> Real {
        let n = interior.len();
        if n + 2 > MAX_PROBE_POINTS {
            return self.evaluate(interior).cost;
        }
        // Pass 1, no obstacle queries.
        let mut times = [0.0; MAX_PROBE_POINTS];
        times[0] = self.t_p;
        let flown = self.fly(interior, |i, _, _, _, tb| times[i + 1] = tb);
        // A lower bound: penetration only adds.
        let floor = self.total_cost(&flown, 0.0);
        if floor >= bound {
            return floor;
        }
        // Pass 2: penetration, reusing what did not change.
        let reuse_after = self.field.is_static();
        let mut penetration = 0.0;
        for i in 0..=n {
            let cached = moved.and_then(|(j, cache)| {
                let unchanged = i < j || (reuse_after && i > j + 1);
                if unchanged {
                    cache.get(i).copied()
                } else {
                    None
                }
            });
            penetration += match cached {
                Some(pen) => pen,
                None => self.field.penetration(
                    self.point(interior, i),
                    times[i],
                    self.point(interior, i + 1),
                    times[i + 1],
                ),
            };
        }
        self.total_cost(&flown, penetration)
    }
}

/// Longest path [`LocalProblem::cost_below`] scores on the stack; longer ones fall back to
/// [`LocalProblem::evaluate`].
const MAX_PROBE_POINTS: usize = 48;

/// The heading change between two unit directions, radians in [0, π].
#[inline]
#[must_use]
pub fn turn_angle(u: Vec2, v: Vec2) -> Real {
    crate::math::cross(u, v).atan2(u.dot(&v)).abs()
}
