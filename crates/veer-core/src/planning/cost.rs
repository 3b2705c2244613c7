//! The cost of a local path P → w₁ … wₙ → Q (DESIGN §5.2): flight time under the wind, a
//! smoothness penalty for turns sharper than the UAV allows, and a collision penalty that
//! grows with penetration depth on top of an offset that makes any safe path cheaper than
//! every unsafe one.

use super::field::ObstacleField;
use super::rule::RISK_WEIGHT_S;
use super::timing::Flight;
use crate::geometry::Aabb;
use crate::math::{LENGTH_EPS, Metres, Real, Seconds, Vec2};

/// Added to the cost of any unsafe or unflyable path; larger than any safe path's cost.
pub const UNSAFE_OFFSET: Real = 1.0e9;
/// Seconds of penalty per metre of penetration, so the GA is led out of obstacles.
const PENETRATION_WEIGHT: Real = 1.0e4;
/// Penalty for a segment that cannot be flown against the wind.
const UNFLYABLE_PENALTY: Real = 1.0e6;
/// Seconds of penalty per unit of risk beyond the budget, so the GA is led down to it.
const RISK_EXCESS_WEIGHT: Real = 1.0e7;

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
    /// The collision risk beyond the hard horizon this stretch may run (DESIGN §3.9): the
    /// plan's budget less what the rest of the path runs.
    pub risk_budget: Real,
    /// How long the UAV waits at Q after arriving, when Q is the path's end (0 otherwise).
    pub hold_at_q: Seconds,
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
    /// Collision risk beyond the hard horizon.
    pub risk: Real,
}

impl Evaluation {
    /// Safe and flyable.
    #[must_use]
    pub fn is_safe(&self) -> bool {
        self.cost < UNSAFE_OFFSET
    }
}

/// What the path costs before obstacles are looked at.
#[derive(Debug, Clone, Copy)]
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
        let cos_limit = self.max_turn.cos();
        let excess = |u: Vec2, v: Vec2| excess_turn(u, v, cos_limit, self.max_turn);
        let mut t = self.t_p;
        let mut unflyable = 0u32;
        let mut turn_excess = 0.0;
        let mut prev_dir = self.dir_in;
        for i in 0..=interior.len() {
            let (a, b) = (self.point(interior, i), self.point(interior, i + 1));
            let d = b - a;
            let len = d.norm();
            let (dt, bad) = self.segment_time_or_penalised(a, b, len);
            unflyable += u32::from(bad);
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

    /// The full cost, with the risk's price, and the unsafe offset and penalties when they
    /// apply.
    fn total_cost(&self, flown: &Flown, penetration: Metres, risk: Real) -> Real {
        let mut cost = self.base_cost(flown) + RISK_WEIGHT_S * risk;
        let excess = risk - self.risk_budget;
        if penetration > 0.0 || flown.unflyable > 0 || excess > 0.0 {
            cost += UNSAFE_OFFSET
                + PENETRATION_WEIGHT * penetration
                + UNFLYABLE_PENALTY * Real::from(flown.unflyable)
                + RISK_EXCESS_WEIGHT * excess.max(0.0);
        }
        cost
    }

    /// The shortfall and risk of waiting at Q from `t_q` (nothing unless Q ends the path).
    fn hold_score(&self, t_q: Seconds) -> (Metres, Real) {
        if self.hold_at_q <= 0.0 {
            return (0.0, 0.0);
        }
        let until = (t_q + self.hold_at_q).min(self.field.t_end).max(t_q);
        (
            self.field.penetration(self.q, t_q, self.q, until),
            self.field.soft_risk(self.q, t_q, self.q, until),
        )
    }

    /// Scores the path P → `interior` → Q without allocating.
    #[must_use]
    pub fn evaluate(&self, interior: &[Vec2]) -> Evaluation {
        let (mut penetration, mut risk) = (0.0, 0.0);
        let flown = self.fly(interior, |_, a, ta, b, tb| {
            penetration += self.field.penetration(a, ta, b, tb);
            risk += self.field.soft_risk(a, ta, b, tb);
        });
        let (hold_pen, hold_risk) = self.hold_score(flown.t_end);
        penetration += hold_pen;
        risk += hold_risk;
        let time = if flown.unflyable > 0 {
            Real::INFINITY
        } else {
            flown.t_end - self.t_p
        };
        Evaluation {
            cost: self.total_cost(&flown, penetration, risk),
            time,
            penetration,
            risk,
        }
    }

    /// The cost of P → `interior` → Q, [`evaluate`](Self::evaluate)'s to the bit, when
    /// `keep` keeps it; otherwise `None`. `keep` sees lower bounds of the cost on the way
    /// (everything but the risk not yet added) and the cost itself last, and must say no to
    /// any cost above one it said no to: then the risk, the dear part, is only added until
    /// the answer is known.
    pub fn evaluate_kept(
        &self,
        interior: &[Vec2],
        mut keep: impl FnMut(Real) -> bool,
    ) -> Option<Real> {
        let mut penetration = 0.0;
        let flown = self.fly(interior, |_, a, ta, b, tb| {
            penetration += self.field.penetration(a, ta, b, tb);
        });
        let (hold_pen, hold_risk) = self.hold_score(flown.t_end);
        penetration += hold_pen;
        let (mut risk, mut rejected) = (0.0, false);
        self.fly(interior, |_, a, ta, b, tb| {
            rejected = rejected || !keep(self.total_cost(&flown, penetration, risk));
            if !rejected {
                risk += self.field.soft_risk(a, ta, b, tb);
            }
        });
        if rejected {
            return None;
        }
        risk += hold_risk;
        let cost = self.total_cost(&flown, penetration, risk);
        keep(cost).then_some(cost)
    }

    /// Scores P → `interior` → Q segment by segment into `out`: the cache
    /// [`cost_below`](Self::cost_below) reuses when a probe moves one waypoint.
    pub fn fill_probe_cache(&self, interior: &[Vec2], out: &mut ProbeCache) {
        out.segments.clear();
        out.turns.clear();
        out.degenerate = false;
        let mut dirs: Vec<Option<Vec2>> = Vec::with_capacity(interior.len() + 1);
        let flown = self.fly(interior, |_, a, ta, b, tb| {
            let d = b - a;
            let len = d.norm();
            out.degenerate |= len <= LENGTH_EPS;
            dirs.push((len > LENGTH_EPS).then(|| d / len));
            let (dt, unflyable) = self.segment_time_or_penalised(a, b, len);
            out.segments.push(SegmentScore {
                dt,
                unflyable,
                penetration: self.field.penetration(a, ta, b, tb),
                risk: self.field.soft_risk(a, ta, b, tb),
                start: ta,
            });
        });
        if !out.degenerate {
            for v in 0..=dirs.len() {
                let before = if v == 0 { self.dir_in } else { dirs[v - 1] };
                let after = dirs.get(v).copied().unwrap_or(self.dir_out);
                out.turns.push(self.turn_excess(before, after));
            }
        }
        out.hold_penetration = self.hold_score(flown.t_end).0;
        out.flown = flown;
        out.penetration =
            out.segments.iter().map(|s| s.penetration).sum::<Metres>() + out.hold_penetration;
    }

    /// A segment's flight time and whether it cannot be flown against the wind (then it
    /// counts at airspeed, as [`fly`](Self::fly) does).
    fn segment_time_or_penalised(&self, a: Vec2, b: Vec2, len: Metres) -> (Seconds, bool) {
        match self.flight.segment_time(a, b) {
            Some(dt) => (dt, false),
            None => (len / self.flight.speed, true),
        }
    }

    /// Radians of turn beyond the limit from direction `u` to `v` (0 if either is absent).
    fn turn_excess(&self, u: Option<Vec2>, v: Option<Vec2>) -> Real {
        match (u, v) {
            (Some(u), Some(v)) => excess_turn(u, v, self.max_turn.cos(), self.max_turn),
            _ => 0.0,
        }
    }

    /// The cost of P → `interior` → Q when it is below `bound`; otherwise some value
    /// ≥ `bound`. Equal to [`evaluate`](Self::evaluate)`.cost` below the bound, up to the
    /// rounding of sums taken in another order.
    ///
    /// The minimum search only needs to know whether a probe beats the best so far, and
    /// flight time and turns (no obstacle queries) already rule most probes out. With
    /// `moved = Some((j, cache))`, `interior` differs from the path `cache` was filled for
    /// only in waypoint `j`: then only the two segments and three turns around it are
    /// scored again, whatever the path's length, and obstacles are queried for those two
    /// segments alone when none moves (after them too when one does: the UAV reaches them
    /// at other times).
    #[must_use]
    pub fn cost_below(
        &self,
        interior: &[Vec2],
        bound: Real,
        moved: Option<(usize, &ProbeCache)>,
    ) -> Real {
        let n = interior.len();
        let Some((j, cache)) = moved.filter(|(j, c)| {
            !c.degenerate && c.segments.len() == n + 1 && c.turns.len() == n + 2 && *j < n
        }) else {
            return self.evaluate(interior).cost;
        };
        // Segments j (into waypoint j) and j + 1 (out of it) change.
        let (a, w, b) = (
            self.point(interior, j),
            interior[j],
            self.point(interior, j + 2),
        );
        let (d_in, d_out) = (w - a, b - w);
        let (l_in, l_out) = (d_in.norm(), d_out.norm());
        if l_in <= LENGTH_EPS || l_out <= LENGTH_EPS {
            return self.evaluate(interior).cost;
        }
        let (dt_in, bad_in) = self.segment_time_or_penalised(a, w, l_in);
        let (dt_out, bad_out) = self.segment_time_or_penalised(w, b, l_out);
        let (old_in, old_out) = (&cache.segments[j], &cache.segments[j + 1]);
        let t_end = cache.flown.t_end - old_in.dt - old_out.dt + dt_in + dt_out;
        let unflyable = cache.flown.unflyable + u32::from(bad_in) + u32::from(bad_out)
            - u32::from(old_in.unflyable)
            - u32::from(old_out.unflyable);
        // Turns at waypoint j's neighbours and at itself.
        let dir_before = if j == 0 {
            self.dir_in
        } else {
            let prev = self.point(interior, j - 1);
            Some((a - prev) / (a - prev).norm())
        };
        let dir_after = if j + 2 > n {
            self.dir_out
        } else {
            let next = self.point(interior, j + 3);
            Some((next - b) / (next - b).norm())
        };
        let (u_in, u_out) = (Some(d_in / l_in), Some(d_out / l_out));
        let turn_excess =
            cache.flown.turn_excess - cache.turns[j] - cache.turns[j + 1] - cache.turns[j + 2]
                + self.turn_excess(dir_before, u_in)
                + self.turn_excess(u_in, u_out)
                + self.turn_excess(u_out, dir_after);
        let flown = Flown {
            t_end,
            turn_excess: turn_excess.max(0.0),
            unflyable,
        };
        // A lower bound: penetration and risk only add.
        let floor = self.total_cost(&flown, 0.0, 0.0);
        if floor >= bound {
            return floor;
        }
        let (penetration, risk) = if self.field.is_static() {
            // Nothing moves: nothing runs a risk, and the hold is where it was.
            let (hold, _) = self.hold_score(t_end);
            (
                cache.penetration - old_in.penetration - old_out.penetration
                    + self.field.penetration(a, 0.0, w, 0.0)
                    + self.field.penetration(w, 0.0, b, 0.0)
                    - cache.hold_penetration
                    + hold,
                0.0,
            )
        } else {
            // Before waypoint j nothing changed; from it on, the times did.
            let mut pen: Metres = cache.segments[..j].iter().map(|s| s.penetration).sum();
            let mut risk: Real = cache.segments[..j].iter().map(|s| s.risk).sum();
            // The segments from waypoint j on, timed anew: walked twice, not collected, since
            // this runs for every probe.
            let timed = || {
                (j..=n).scan(old_in.start, |t, i| {
                    let dt = match i {
                        i if i == j => dt_in,
                        i if i == j + 1 => dt_out,
                        i => cache.segments[i].dt,
                    };
                    let piece = (
                        self.point(interior, i),
                        *t,
                        self.point(interior, i + 1),
                        *t + dt,
                    );
                    *t += dt;
                    Some(piece)
                })
            };
            let mut arrival = old_in.start;
            for (p0, t0, p1, t1) in timed() {
                pen += self.field.penetration(p0, t0, p1, t1);
                arrival = t1;
            }
            let (hold_pen, hold_risk) = self.hold_score(arrival);
            pen += hold_pen;
            risk += hold_risk;
            // The risk is the dear part and only adds: stop once the bound is passed.
            for (p0, t0, p1, t1) in timed() {
                let floor = self.total_cost(&flown, pen.max(0.0), risk.max(0.0));
                if floor >= bound {
                    return floor;
                }
                risk += self.field.soft_risk(p0, t0, p1, t1);
            }
            (pen, risk)
        };
        self.total_cost(&flown, penetration.max(0.0), risk.max(0.0))
    }
}

/// One segment of a path as [`LocalProblem::fill_probe_cache`] scored it.
#[derive(Debug, Clone, Copy)]
struct SegmentScore {
    /// Flight time (at airspeed when it cannot be flown against the wind).
    dt: Seconds,
    /// Whether it cannot be flown against the wind.
    unflyable: bool,
    /// Clearance shortfall.
    penetration: Metres,
    /// Collision risk beyond the hard horizon.
    risk: Real,
    /// When the UAV starts it.
    start: Seconds,
}

/// A path scored once, for probes that move one of its waypoints
/// ([`LocalProblem::cost_below`]).
#[derive(Debug, Clone)]
pub struct ProbeCache {
    segments: Vec<SegmentScore>,
    /// Turn excess at every vertex, P and Q included.
    turns: Vec<Real>,
    flown: Flown,
    /// Over the segments, the hold at Q included.
    penetration: Metres,
    /// The hold's own share of it.
    hold_penetration: Metres,
    /// A segment shorter than [`LENGTH_EPS`]: turns carry over it, and probes score the
    /// whole path.
    degenerate: bool,
}

impl Default for ProbeCache {
    fn default() -> Self {
        ProbeCache {
            segments: Vec::new(),
            turns: Vec::new(),
            flown: Flown {
                t_end: 0.0,
                turn_excess: 0.0,
                unflyable: 0,
            },
            penetration: 0.0,
            hold_penetration: 0.0,
            degenerate: true,
        }
    }
}

/// Radians by which the turn from unit direction `u` to `v` exceeds `max_turn` (whose
/// cosine is `cos_limit`): within the limit a cosine test suffices, which saves an atan2
/// per waypoint in the GA's inner loop.
#[inline]
fn excess_turn(u: Vec2, v: Vec2, cos_limit: Real, max_turn: Real) -> Real {
    if u.dot(&v) >= cos_limit {
        0.0
    } else {
        (turn_angle(u, v) - max_turn).max(0.0)
    }
}

/// The heading change between two unit directions, radians in [0, π].
#[inline]
#[must_use]
pub fn turn_angle(u: Vec2, v: Vec2) -> Real {
    crate::math::cross(u, v).atan2(u.dot(&v)).abs()
}

#[cfg(test)]
mod tests {
    use crate::planning::rule::SafetyRule;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::geometry::Polygon;
    use crate::planning::field::FieldInput;
    use crate::prediction::{Motion, Observation, Prediction, Track, TrackingParams};

    /// A probe scored from the cache costs what scoring the whole path costs, to rounding,
    /// below the bound (and never less above it), with static and with moving obstacles,
    /// wind and a turn limit, whichever waypoint moves.
    #[test]
    fn probe_from_the_cache_twins_the_full_evaluation() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let square = Polygon::new(&[
            Vec2::new(-1.0, -1.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(-1.0, 1.0),
        ])
        .expect("a square");
        let fixed = Prediction::fixed(Vec2::zeros(), "no track");
        let track = Track::new(
            (0..4)
                .map(|k| {
                    let t = Real::from(k) - 3.0;
                    Observation::at(t, Vec2::new(12.0 + 0.5 * t, 1.0 - 0.3 * t))
                })
                .collect(),
        )
        .expect("a track");
        let moving = Prediction::from_track(&track, Motion::Linear, &TrackingParams::default());
        let placed = square.translated(Vec2::new(6.0, 0.5));
        for with_mover in [false, true] {
            let mut inputs = vec![FieldInput {
                polygon: &placed,
                prediction: &fixed,
                relative: false,
                window: None,
                clearance: 0.0,
            }];
            if with_mover {
                inputs.push(FieldInput {
                    polygon: &square,
                    prediction: &moving,
                    relative: true,
                    window: None,
                    clearance: 0.0,
                });
            }
            let field =
                ObstacleField::new(&inputs, SafetyRule::hard_throughout(0.5, 2.0), 0.0, 200.0);
            let problem = LocalProblem {
                p: Vec2::new(0.0, 0.0),
                q: Vec2::new(20.0, 0.0),
                t_p: 0.0,
                dir_in: Some(Vec2::new(1.0, 0.0)),
                dir_out: Some(Vec2::new(0.0, 1.0)),
                flight: Flight {
                    speed: 2.0,
                    wind: Vec2::new(0.3, -0.4),
                },
                max_turn: 1.2,
                field: &field,
                bounds: Aabb::of_segment(Vec2::new(-5.0, -8.0), Vec2::new(25.0, 8.0)),
                turn_weight: 10.0,
                risk_budget: 1.0,
                hold_at_q: 3.0,
            };
            let mut cache = ProbeCache::default();
            for _ in 0..300 {
                let n = rng.random_range(1..8);
                let mut path: Vec<Vec2> = (0..n)
                    .map(|i| {
                        Vec2::new(
                            20.0 * (Real::from(i as u8) + rng.random::<Real>()) / n as Real,
                            rng.random_range(-4.0..4.0),
                        )
                    })
                    .collect();
                problem.fill_probe_cache(&path, &mut cache);
                let j = rng.random_range(0..n);
                path[j] += Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                let exact = problem.evaluate(&path).cost;
                let probe = problem.cost_below(&path, Real::INFINITY, Some((j, &cache)));
                assert!(
                    (probe - exact).abs() <= 1e-9 * exact.abs().max(1.0),
                    "mover {with_mover}, waypoint {j} of {n}: {probe} vs {exact}"
                );
                let bound = exact * 0.5;
                assert!(
                    problem.cost_below(&path, bound, Some((j, &cache))) >= bound * (1.0 - 1e-12)
                );
            }
        }
    }
}
