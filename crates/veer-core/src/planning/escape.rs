//! The escape move of an `infeasible` answer (DESIGN §5.5): when no detour keeps every
//! margin, the vehicle still needs something to fly until it asks again. Of the short
//! paths it can fly from its start (straight on at 72 headings, two legs at 16 × 15, and
//! the mission itself), the escape is the one that runs the least risk, near-term first:
//! the chance of being within the safety distance of an obstacle, integrated over time
//! with a weight that halves every [`EXPOSURE_HALF_LIFE`] seconds; among equally good
//! ones, the one that ends nearest to where the mission would have taken it. Each candidate
//! is judged as if it flew on for another horizon (straight on, or along the mission): an
//! escape that stays clear only until it is cornered is no escape.

use super::answer::{Escape, TimedWaypoint};
use super::field::ObstacleField;
use super::input::PlanInput;
use super::splice::Source;
use crate::geometry::polyline::position_at_time;
use crate::math::{Metres, Real, Seconds, Vec2};

/// How far ahead an escape is judged, seconds: long enough to turn away from what is
/// ahead, short against a replanning period of about a second.
pub const ESCAPE_HORIZON: Seconds = 10.0;
/// Headings tried for a straight escape (every 5°).
const STRAIGHT_HEADINGS: usize = 72;
/// Headings tried for each leg of a two-leg escape (every 22.5°).
const LEG_HEADINGS: usize = 16;
/// Pieces each candidate is measured in (0.5 s each over the horizon).
const PIECES: usize = 20;
/// Pieces each candidate's exposure is measured in (0.5 s each over twice the horizon).
const EXPOSURE_PIECES: usize = 40;
/// The exposure's weight halves every this many seconds: a chance of being close now
/// outweighs the same chance later, when the vehicle will have asked again.
const EXPOSURE_HALF_LIFE: Seconds = ESCAPE_HORIZON / 2.0;
/// Exposures this close to the least are equally good (seconds); then progress decides.
/// Chosen in closed loop (BENCHMARKS §7): a tighter tie flees wide predictions that the
/// next answers would have narrowed, and flies further with no fewer close passes.
const TIE: Seconds = 0.2;

/// The escape for `input` among `field`'s obstacles, `None` when nothing can be flown
/// (the wind is faster than the UAV in every direction).
#[must_use]
pub fn escape(input: &PlanInput, field: &ObstacleField) -> Option<Escape> {
    let start = *input.global_path.first()?;
    let t0 = input.start_time;
    let t1 = t0 + ESCAPE_HORIZON;
    let flight = &input.flight;
    // Where the mission would be after the horizon: the goal among equals.
    let along_mission = mission_prefix(input, 2.0 * ESCAPE_HORIZON);
    let goal = cut(&along_mission, t1).last().map_or(start, |w| w.0);
    let heading = |k: usize, n: usize| {
        let a = std::f64::consts::TAU * k as Real / n as Real;
        Vec2::new(a.cos(), a.sin())
    };
    // The point reached flying `dt` seconds from `p` along unit `u`, if it can be flown.
    let fly = |p: Vec2, u: Vec2, dt: Seconds| flight.ground_speed(u).map(|g| p + u * (g * dt));
    // Each candidate as judged: the move, then another horizon straight on.
    let mut candidates: Vec<Vec<(Vec2, Seconds)>> = Vec::new();
    if along_mission.len() >= 2 {
        candidates.push(along_mission);
    }
    for k in 0..STRAIGHT_HEADINGS {
        if let Some(end) = fly(start, heading(k, STRAIGHT_HEADINGS), 2.0 * ESCAPE_HORIZON) {
            candidates.push(vec![(start, t0), (end, t1 + ESCAPE_HORIZON)]);
        }
    }
    let half = ESCAPE_HORIZON / 2.0;
    for k in 0..LEG_HEADINGS {
        let Some(mid) = fly(start, heading(k, LEG_HEADINGS), half) else {
            continue;
        };
        for j in (0..LEG_HEADINGS).filter(|&j| j != k) {
            let u = heading(j, LEG_HEADINGS);
            if let (Some(end), Some(on)) = (fly(mid, u, half), fly(mid, u, half + ESCAPE_HORIZON)) {
                candidates.push(vec![
                    (start, t0),
                    (mid, t0 + half),
                    (end, t1),
                    (on, t1 + ESCAPE_HORIZON),
                ]);
            }
        }
    }
    let scored = candidates.into_iter().map(|c| {
        let score = exposure(field, &c);
        let flown = cut(&c, t1);
        let miss = (flown.last().map_or(start, |w| w.0) - goal).norm();
        (flown, score, miss)
    });
    let scored: Vec<_> = scored.collect();
    let least = scored.iter().map(|c| c.1).fold(Real::INFINITY, Real::min);
    let (best, _, _) = scored
        .into_iter()
        .filter(|c| c.1 <= least + TIE)
        .min_by(|a, b| a.2.total_cmp(&b.2).then(a.1.total_cmp(&b.1)))?;
    let shortfall = shortfall(field, &best);
    let min_clearance = best
        .windows(2)
        .flat_map(|w| {
            field
                .obstacles
                .iter()
                .map(move |o| o.clearance(w[0].0, w[0].1, w[1].0, w[1].1))
        })
        .fold(Real::INFINITY, Real::min);
    // The chance of being close now, and of coming close later: entries into the grown
    // polygons while it flies.
    let risk = field
        .obstacles
        .iter()
        .map(|o| o.inside_chance(start, t0, field.t_end))
        .sum::<Real>()
        + best
            .windows(2)
            .flat_map(|w| {
                field
                    .obstacles
                    .iter()
                    .map(move |o| o.risk_with_peak(w[0].0, w[0].1, w[1].0, w[1].1, t0).0)
            })
            .sum::<Real>();
    Some(Escape {
        path: best
            .iter()
            .map(|&(position, t)| TimedWaypoint {
                position,
                t,
                source: Source::Local,
            })
            .collect(),
        horizon: ESCAPE_HORIZON,
        shortfall,
        min_clearance,
        risk,
    })
}

/// Where the timed path is at `t`, held at its ends (the origin for an empty path, which
/// no caller passes).
fn at(path: &[(Vec2, Seconds)], t: Seconds) -> Vec2 {
    position_at_time(path, t, |w| w.1, |w| w.0).unwrap_or_else(Vec2::zeros)
}

/// The risk of the timed path near-term first: the chance of being within the safety
/// distance of any obstacle (the sum of their bounds), integrated over time with the
/// weight 2^(−t / [`EXPOSURE_HALF_LIFE`]). Each of [`EXPOSURE_PIECES`] pieces counts at its
/// largest chance of three samples, and at least ½ where its mean passes within the
/// safety distance of a polygon, so that a thin obstacle cannot hide between samples.
fn exposure(field: &ObstacleField, path: &[(Vec2, Seconds)]) -> Seconds {
    let (Some(&(_, t0)), Some(&(_, t1))) = (path.first(), path.last()) else {
        return 0.0;
    };
    if path.len() < 2 {
        return 0.0;
    }
    let dt = (t1 - t0) / EXPOSURE_PIECES as Real;
    // Every piece's ends and middle: 2n + 1 samples, shared by neighbours.
    let sample_t = |j: usize| t0 + 0.5 * dt * j as Real;
    let mut total = 0.0;
    for o in &field.obstacles {
        let mut chance: Option<Vec<Real>> = None;
        for k in 0..EXPOSURE_PIECES {
            let (ta, tb) = (sample_t(2 * k), sample_t(2 * k + 2));
            let (a, b) = (at(path, ta), at(path, tb));
            if !o.within_risk_reach(a, b) {
                continue;
            }
            let chance = chance.get_or_insert_with(|| {
                (0..=2 * EXPOSURE_PIECES)
                    .map(|j| {
                        let t = sample_t(j);
                        o.inside_chance(at(path, t), t, field.t_end)
                    })
                    .collect()
            });
            let sampled = chance[2 * k..=2 * k + 2]
                .iter()
                .copied()
                .fold(0.0, Real::max);
            let piece = if sampled < 0.5 && o.comes_within(a, ta, b, tb, field.safety_distance) {
                0.5
            } else {
                sampled
            };
            total += dt * piece * (-(0.5 * (ta + tb) - t0) / EXPOSURE_HALF_LIFE).exp2();
        }
    }
    total
}

/// The worst shortfall below any obstacle's required margin along the timed path (each of
/// [`PIECES`] equal stretches of time counted at its worst).
fn shortfall(field: &ObstacleField, path: &[(Vec2, Seconds)]) -> Metres {
    let (Some(&(_, t0)), Some(&(_, t1))) = (path.first(), path.last()) else {
        return 0.0;
    };
    let at = |t: Seconds| at(path, t);
    let dt = (t1 - t0) / PIECES as Real;
    let mut worst = 0.0;
    for k in 0..PIECES {
        let (ta, tb) = (t0 + dt * k as Real, t0 + dt * (k + 1) as Real);
        let (a, b) = (at(ta), at(tb));
        // A piece through a turn is checked as two segments.
        let corner = path.iter().find(|w| w.1 > ta && w.1 < tb).copied();
        let segments = match corner {
            Some((c, tc)) => vec![(a, ta, c, tc), (c, tc, b, tb)],
            None => vec![(a, ta, b, tb)],
        };
        let piece = segments
            .iter()
            .flat_map(|&(a, ta, b, tb)| {
                (0..field.obstacles.len()).map(move |i| field.check(i, a, ta, b, tb).penetration)
            })
            .fold(0.0, Real::max);
        worst = Real::max(worst, piece);
    }
    worst
}

/// The global path's first `duration` seconds, timed (less when it ends sooner).
fn mission_prefix(input: &PlanInput, duration: Seconds) -> Vec<(Vec2, Seconds)> {
    let path = &input.global_path;
    let Ok(times) = input.flight.arrival_times(path, input.start_time) else {
        return Vec::new();
    };
    let timed: Vec<(Vec2, Seconds)> = path.iter().copied().zip(times).collect();
    cut(&timed, input.start_time + duration)
}

/// The timed path up to time `t_end`, its last leg cut where the UAV is then.
fn cut(path: &[(Vec2, Seconds)], t_end: Seconds) -> Vec<(Vec2, Seconds)> {
    let mut out = Vec::new();
    for (i, &(p, t)) in path.iter().enumerate() {
        if t <= t_end || i == 0 {
            out.push((p, t));
            continue;
        }
        let (a, ta) = path[i - 1];
        if ta < t_end {
            out.push((a + (p - a) * ((t_end - ta) / (t - ta)), t_end));
        }
        break;
    }
    out
}
