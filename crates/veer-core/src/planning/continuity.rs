//! Continuity with the previous plan (DESIGN §5.6): a vehicle that re-asks every second must
//! not weave between near-equal detours. The previous path, from where the vehicle is now,
//! is kept unless the new search's best is faster by more than `planner.switch_margin` or
//! the previous path is no longer safe; it is also kept when the new search found nothing.

use super::answer::{Continuity, ContinuityCause, TimedWaypoint};
use super::decision::decide;
use super::field::ObstacleField;
use super::input::PlanInput;
use super::path_risk::keeps_rule;
use super::previous::{MissionWalk, Previous, SAME_POINT_M};
use super::report::{Refusal, Spliced};
use super::risk::FAR_Z;
use super::splice::{LabeledPoint, legs_of};
use crate::geometry::Aabb;
use crate::geometry::polyline::{nearest_arc_length, point_at_arc_length};
use crate::math::{Metres, Real, Seconds, Vec2};

fn because(cause: ContinuityCause, reason: impl Into<String>) -> Option<Continuity> {
    Some(Continuity {
        kind: cause.kind(),
        cause,
        reason: reason.into(),
    })
}

/// The answer to give: the new search's outcome or the previous path, and why.
pub(super) fn choose(
    input: &PlanInput,
    previous: Option<&Result<Previous, String>>,
    field: &ObstacleField,
    new: Result<Spliced, Refusal>,
) -> (Result<Spliced, Refusal>, Option<Continuity>) {
    let previous = match previous {
        None => return (new, None),
        Some(Err(why)) => return (new, because(ContinuityCause::NotComparable, why.clone())),
        Some(Ok(previous)) => previous,
    };
    let Previous {
        kept,
        skipped,
        positions,
        times,
    } = previous;
    let Some(times) = times else {
        return (
            new,
            because(
                ContinuityCause::Unflyable,
                "the previous path cannot be flown in this wind",
            ),
        );
    };
    if !keeps_rule(field, positions, times) {
        return (
            new,
            because(
                ContinuityCause::Unsafe,
                "the previous path no longer keeps the margins or the risk budget of the new \
                 prediction",
            ),
        );
    }
    let margin = input.planner.switch_margin;
    let (cause, reason) = match &new {
        Ok(spliced) => {
            let new_positions: Vec<Vec2> = spliced.path.iter().map(|w| w.position).collect();
            let new_times: Vec<Seconds> = spliced.path.iter().map(|w| w.t).collect();
            let (kept, found) = (
                (&positions[..], &times[..]),
                (&new_positions[..], &new_times[..]),
            );
            let (a, b) = until_rejoined(&input.global_path, kept, found, input.start_time);
            let refined = a > b * (1.0 + REFINE_MARGIN) && same_sides(field, kept, found);
            if refined {
                let longer = 100.0 * (a - b) / b;
                return (
                    new,
                    because(
                        ContinuityCause::Refined,
                        format!(
                            "the new path passes every obstacle on the same side and is faster: \
                             the previous one takes {longer:.1} % longer"
                        ),
                    ),
                );
            }
            if a > b * (1.0 + margin) {
                // The same ratio as the rule, so that the figure and the margin compare.
                let longer = if b > 0.0 { 100.0 * (a - b) / b } else { 0.0 };
                return (
                    new,
                    because(
                        ContinuityCause::Faster,
                        format!(
                            "the new path is faster: the previous one takes {longer:.1} % \
                             longer (more than the switch margin of {:.1} %)",
                            100.0 * margin
                        ),
                    ),
                );
            }
            (
                ContinuityCause::StillSafe,
                format!(
                    "still safe, and the previous path takes not more than {:.1} % longer than the new one",
                    100.0 * margin
                ),
            )
        }
        Err(_) => (
            ContinuityCause::NothingBetter,
            "still safe, and the new search found no safe path".to_string(),
        ),
    };
    let decision = decide(positions, times, field, &legs_of(kept));
    let path = kept
        .iter()
        .zip(times)
        .map(|(p, &t)| TimedWaypoint {
            position: p.position,
            t,
            source: p.source,
        })
        .collect();
    (
        Ok(Spliced {
            path,
            decision,
            windows: Vec::new(),
            skipped: skipped.clone(),
        }),
        because(cause, reason),
    )
}

/// How much faster a path on the same side of every obstacle must be to replace the
/// previous one: a refinement does not make the vehicle weave, so it needs no switch margin,
/// only enough to leave alone the GA's jitter from one answer to the next.
pub const REFINE_MARGIN: Real = 0.005;

/// How densely a path is sampled to find where it passes each obstacle, seconds.
const SIDE_STEP: Seconds = 0.25;

/// Whether the kept path (positions, times) and the new one pass every obstacle that either
/// comes near on the same side.
fn same_sides(
    field: &ObstacleField,
    kept: (&[Vec2], &[Seconds]),
    new: (&[Vec2], &[Seconds]),
) -> bool {
    let a = passing_sides(field, kept.0, kept.1);
    let b = passing_sides(field, new.0, new.1);
    a.iter().zip(&b).all(|(a, b)| match (a, b) {
        (Some((left_a, near_a)), Some((left_b, near_b))) => {
            left_a == left_b || !(*near_a || *near_b)
        }
        _ => true,
    })
}

/// Per obstacle of the field, where the path comes closest to it (by its bounding box): on
/// which side (`true`: the obstacle on the path's left) and whether it comes within the
/// obstacle's margin plus one safety distance (beyond the hard horizon, plus 6σ of the
/// error the risk is judged with); `None` for a path with nothing to sample.
fn passing_sides(
    field: &ObstacleField,
    positions: &[Vec2],
    times: &[Seconds],
) -> Vec<Option<(bool, bool)>> {
    let safety = field.safety_distance;
    field
        .obstacles
        .iter()
        .map(|o| {
            // (gap beyond the margin, time, position, direction) at the closest sample.
            let mut closest: Option<(Metres, Seconds, Vec2, Vec2)> = None;
            for (p, t) in positions.windows(2).zip(times.windows(2)) {
                let (dir, dt) = (p[1] - p[0], t[1] - t[0]);
                if dt.is_nan() || dt <= 0.0 {
                    continue;
                }
                let n = (dt / SIDE_STEP).ceil().clamp(1.0, 1e4) as usize;
                for k in 0..=n {
                    let f = k as Real / n as Real;
                    let (here, at) = (p[0] + dir * f, t[0] + dt * f);
                    if at > field.t_end {
                        break;
                    }
                    let (bounds, margin) = o.aabb_at(at);
                    let gap = Aabb::of_segment(here, here).distance_to(&bounds) - margin;
                    if closest.is_none_or(|c| gap < c.0) {
                        closest = Some((gap, at, here, dir));
                    }
                }
            }
            closest.map(|(gap, at, here, dir)| {
                let to = o.at(at).0.centroid() - here;
                // Beyond the hard horizon the margin is the safety distance alone, and a pass
                // is near wherever it runs a risk: within 6σ of the error it is judged with.
                let reach = if at > field.hard_until {
                    FAR_Z * o.sigma_at(at)
                } else {
                    0.0
                };
                (dir.x * to.y - dir.y * to.x > 0.0, gap <= safety + reach)
            })
        })
        .collect()
}

/// How far off the mission a point may be and still be on it, metres.
const ON_MISSION_M: Real = 1e-3;

/// The flight times, from `t0`, of the kept and the new path up to where both are back on
/// the mission for good (DESIGN §5.6). From there on they fly the same legs in the same
/// wind, so the times differ as the whole paths' do; measured this way the switch margin is
/// a fraction of the stretch the choice is about, not of a mission that may go on for
/// kilometres (against the whole path, a detour kept after its obstacle had gone cost a
/// crossing 3 % of its flight).
fn until_rejoined(
    mission: &[Vec2],
    kept: (&[Vec2], &[Seconds]),
    new: (&[Vec2], &[Seconds]),
    t0: Seconds,
) -> (Seconds, Seconds) {
    let (new_positions, new_times) = new;
    let on_mission = |p: Vec2| {
        let (q, _) = point_at_arc_length(mission, nearest_arc_length(mission, p));
        (q - p).norm() <= ON_MISSION_M
    };
    // The arc length along the mission of each path's first point after its last one off
    // the mission.
    let rejoin = |points: &[Vec2]| {
        let back = points.iter().rev().take_while(|p| on_mission(**p)).count();
        points.len().saturating_sub(back)
    };
    let (jk, jn) = (rejoin(kept.0), rejoin(new_positions));
    let arc = |points: &[Vec2], j: usize| {
        points
            .get(j)
            .map_or(Real::INFINITY, |p| nearest_arc_length(mission, *p))
    };
    let s = arc(kept.0, jk).max(arc(new_positions, jn));
    // When the path passes the mission's arc length `s`, on its legs from `j` on.
    let time_at = |points: &[Vec2], times: &[Seconds], j: usize| -> Option<Seconds> {
        let arcs: Vec<Real> = points[j..]
            .iter()
            .map(|p| nearest_arc_length(mission, *p))
            .collect();
        if arcs.first().is_some_and(|&a| s <= a) {
            return times.get(j).copied();
        }
        arcs.windows(2).enumerate().find_map(|(i, w)| {
            (w[0] <= s && s <= w[1]).then(|| {
                let f = if w[1] > w[0] {
                    (s - w[0]) / (w[1] - w[0])
                } else {
                    1.0
                };
                times[j + i] + f * (times[j + i + 1] - times[j + i])
            })
        })
    };
    let whole = |times: &[Seconds]| times.last().copied().unwrap_or(t0) - t0;
    match (
        time_at(kept.0, kept.1, jk),
        time_at(new_positions, new_times, jn),
    ) {
        (Some(a), Some(b)) if s.is_finite() => (a - t0, b - t0),
        _ => (whole(kept.1), whole(new_times)),
    }
}

/// The part of the previous path the vehicle is committed to (DESIGN §5.6): its first
/// `planner.commit_horizon_s` from the vehicle, and the request from where that ends.
pub(super) struct Commit {
    /// From the vehicle to the commit point C, timed, C included.
    pub prefix: Vec<TimedWaypoint>,
    /// Whether each prefix point is one of the mission's waypoints.
    pub prefix_waypoints: Vec<bool>,
    /// Mission waypoints the previous plan left out before C.
    pub skipped: Vec<Vec2>,
    /// The same request from C at its arrival time, with the mission left after C and the
    /// previous path after C.
    pub rest: PlanInput,
}

impl Commit {
    /// The answer from the vehicle: the prefix, then the answer from C.
    pub fn join(&self, field: &ObstacleField, from_c: Spliced) -> Spliced {
        let Spliced {
            path,
            windows,
            mut skipped,
            ..
        } = from_c;
        let mut labeled: Vec<LabeledPoint> = self
            .prefix
            .iter()
            .zip(&self.prefix_waypoints)
            .map(|(p, &waypoint)| LabeledPoint {
                position: p.position,
                source: p.source,
                waypoint,
            })
            .collect();
        let mut joined = self.prefix.clone();
        let mission = &self.rest.global_path;
        for w in path.into_iter().skip(1) {
            labeled.push(LabeledPoint {
                position: w.position,
                source: w.source,
                waypoint: mission[1..]
                    .iter()
                    .any(|m| (m - w.position).norm() <= SAME_POINT_M),
            });
            joined.push(w);
        }
        // C is only where the commitment ends: where the answer goes straight on through
        // it, it is no waypoint (a clear answer stays the caller's path, vertex for vertex).
        let c = self.prefix.len() - 1;
        if let (Some(a), Some(b)) = (joined.get(c - 1), joined.get(c + 1))
            && goes_straight_through(a.position, joined[c].position, b.position)
            && b.source == joined[c].source
        {
            joined.remove(c);
            labeled.remove(c);
        }
        let positions: Vec<Vec2> = joined.iter().map(|w| w.position).collect();
        let times: Vec<Seconds> = joined.iter().map(|w| w.t).collect();
        let decision = decide(&positions, &times, field, &legs_of(&labeled));
        let mut all_skipped = self.skipped.clone();
        all_skipped.append(&mut skipped);
        Spliced {
            path: joined,
            decision,
            windows,
            skipped: all_skipped,
        }
    }
}

/// Whether `b` lies on the segment from `a` to `c`, up to rounding.
fn goes_straight_through(a: Vec2, b: Vec2, c: Vec2) -> bool {
    let (ab, bc) = (b - a, c - b);
    let scale = ab.norm() * bc.norm();
    scale > 0.0 && ab.dot(&bc) > 0.0 && (ab.x * bc.y - ab.y * bc.x).abs() <= 1e-9 * scale
}

/// What the vehicle is committed to: the previous path's first `planner.commit_horizon_s`
/// from the vehicle, if it still keeps the margins of the new prediction and goes on past
/// it (else the whole plan is open, as safety requires).
pub(super) fn commit(
    input: &PlanInput,
    previous: &Previous,
    field: &ObstacleField,
) -> Option<Commit> {
    let horizon = input.planner.commit_horizon;
    if horizon <= 0.0 {
        return None;
    }
    let Previous {
        kept,
        positions,
        times,
        ..
    } = previous;
    let times = times.as_ref()?;
    let t_c = input.start_time + horizon;
    // The segment C lies on, strictly before the last point: a previous path that ends
    // within the horizon is kept or replaced whole.
    let i = times.windows(2).position(|t| t[1] > t_c)?;
    let f = (t_c - times[i]) / (times[i + 1] - times[i]);
    let c = positions[i] + (positions[i + 1] - positions[i]) * f;
    let mut prefix: Vec<TimedWaypoint> = (0..=i)
        .map(|k| TimedWaypoint {
            position: positions[k],
            t: times[k],
            source: kept[k].source,
        })
        .collect();
    prefix.push(TimedWaypoint {
        position: c,
        t: t_c,
        source: kept[i + 1].source,
    });
    let safe = prefix
        .windows(2)
        .all(|w| field.is_clear(w[0].position, w[0].t, w[1].position, w[1].t));
    if !safe {
        return None;
    }
    // The mission's waypoints the prefix visits, and those the previous plan left out
    // before them.
    let mission = &input.global_path;
    let mut walk = MissionWalk::new(mission);
    let mut prefix_waypoints = vec![true];
    for p in &prefix[1..] {
        prefix_waypoints.push(walk.visit(p.position));
    }
    let mut global_path = vec![c];
    global_path.extend_from_slice(&mission[walk.next.min(mission.len())..]);
    if global_path.len() < 2 {
        return None;
    }
    let rest_previous = (i + 1..kept.len())
        .map(|k| (positions[k], times[k], kept[k].source))
        .collect();
    Some(Commit {
        prefix,
        prefix_waypoints,
        skipped: walk.skipped,
        rest: PlanInput {
            global_path,
            start_time: t_c,
            previous: Some(rest_previous),
            ..input.clone()
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: Real, y: Real) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn a_point_the_commitment_ends_on_a_straight_leg_is_no_waypoint() {
        assert!(goes_straight_through(v(0.0, 0.0), v(3.0, 0.0), v(9.0, 0.0)));
        assert!(!goes_straight_through(
            v(0.0, 0.0),
            v(3.0, 0.0),
            v(9.0, 0.1)
        ));
        assert!(!goes_straight_through(
            v(0.0, 0.0),
            v(3.0, 0.0),
            v(1.0, 0.0)
        ));
        assert!(!goes_straight_through(
            v(0.0, 0.0),
            v(0.0, 0.0),
            v(1.0, 0.0)
        ));
    }
}
