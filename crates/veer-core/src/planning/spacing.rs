//! Waypoints an autopilot keeps (DESIGN §5.3): no two consecutive waypoints of a replanned
//! answer closer than the UAV's spacing. An autopilot counts a waypoint reached within its
//! acceptance radius, metres wide, so waypoints centimetres apart are skipped or make it
//! circle; merging them changes the path, so every merge is decided again in full.

use super::answer::TimedWaypoint;
use super::decision::decide;
use super::field::ObstacleField;
use super::input::PlanInput;
use super::previous::SAME_POINT_M;
use super::report::Spliced;
use super::splice::{LabeledPoint, Source, legs_of};
use crate::math::{Metres, Vec2, cross};

/// Default `uav.min_waypoint_spacing_m`: an autopilot's acceptance radius is metres (PX4's
/// default 2 m, ArduPilot's `WPNAV_RADIUS` 2 m), and half of it keeps a waypoint that is
/// meant to be flown.
pub const DEFAULT_MIN_WAYPOINT_SPACING_M: Metres = 1.0;
/// Largest `uav.min_waypoint_spacing_m`.
pub const MAX_WAYPOINT_SPACING_M: Metres = 1000.0;

/// `spliced` with every pair of consecutive waypoints closer than the input's spacing
/// merged where the merged path is still safe: the later one dropped, else the earlier,
/// else both replaced by their midpoint. The start, the goal and the caller's waypoints
/// stay, and so do the windows' entry and exit points, except one a step from a waypoint
/// that stays: the detour then leaves (or rejoins) from that waypoint. A pair no merge keeps safe stays as it is (the answer then says so in a warning).
pub(super) fn space_out(spliced: Spliced, input: &PlanInput, field: &ObstacleField) -> Spliced {
    let spacing = input.min_waypoint_spacing;
    // A clear answer is the caller's own path, vertex for vertex; an answer that is not
    // safe as it stands is not made safe here.
    if spacing <= 0.0 || spliced.windows.is_empty() || !spliced.decision.windows.is_empty() {
        return spliced;
    }
    let caller = |p: Vec2| {
        input
            .global_path
            .iter()
            .any(|m| (m - p).norm() <= SAME_POINT_M)
    };
    // Where a window's detour leaves and rejoins the path: the answer reports them.
    let mut windows = spliced.windows.clone();
    let ends = |windows: &[super::answer::WindowReport], p: Vec2| {
        windows
            .iter()
            .any(|w| (w.entry - p).norm() <= SAME_POINT_M || (w.exit - p).norm() <= SAME_POINT_M)
    };
    let mut path = spliced.path.clone();
    let mut decision = spliced.decision.clone();
    let mut i = 0;
    while i + 1 < path.len() {
        if (path[i + 1].position - path[i].position).norm() >= spacing {
            i += 1;
            continue;
        }
        let last = path.len() - 1;
        let kept = |j: usize| j == 0 || j == last || caller(path[j].position);
        let end = |j: usize| ends(&windows, path[j].position);
        let fixed = |j: usize| kept(j) || end(j);
        // Each try with the window end it moves onto the waypoint kept beside it.
        let mut candidates: Vec<(Vec<TimedWaypoint>, Option<MovedEnd>)> = Vec::new();
        if !fixed(i + 1) {
            candidates.push((without(&path, i + 1, None), None));
        }
        if !fixed(i) {
            candidates.push((without(&path, i, None), None));
        }
        // A detour that leaves (or rejoins) the path a step from a waypoint that stays
        // leaves from the waypoint itself, which is on the path too.
        if end(i + 1) && !kept(i + 1) && kept(i) {
            let moved = (path[i + 1].position, path[i].position);
            candidates.push((without(&path, i + 1, None), Some(moved)));
        }
        if end(i) && !kept(i) && kept(i + 1) {
            let moved = (path[i].position, path[i + 1].position);
            candidates.push((without(&path, i, None), Some(moved)));
        }
        if !fixed(i) && !fixed(i + 1) {
            // Where the legs into and out of the pair meet: round a corner, the pair sits
            // on the inside of that point, so it keeps at least the pair's clearance.
            if let Some(corner) = corner(&path, i, spacing) {
                candidates.push((without(&path, i + 1, Some((i, corner))), None));
            }
            let mid = 0.5 * (path[i].position + path[i + 1].position);
            candidates.push((without(&path, i + 1, Some((i, mid))), None));
        }
        let merged = candidates.into_iter().find_map(|(positions, moved)| {
            let points: Vec<Vec2> = positions.iter().map(|p| p.position).collect();
            let times = input.flight.arrival_times(&points, path[0].t).ok()?;
            let labeled: Vec<LabeledPoint> = positions
                .iter()
                .map(|p| LabeledPoint {
                    position: p.position,
                    source: p.source,
                    waypoint: caller(p.position),
                })
                .collect();
            let d = decide(&points, &times, field, &legs_of(&labeled));
            d.windows.is_empty().then(|| {
                let timed = positions
                    .iter()
                    .zip(&times)
                    .map(|(p, &t)| TimedWaypoint { t, ..*p })
                    .collect();
                (timed, d, moved)
            })
        });
        match merged {
            // The pair is one waypoint now: look at it again with the next.
            Some((p, d, moved)) => {
                path = p;
                decision = d;
                if let Some((from, to)) = moved {
                    for w in &mut windows {
                        for e in [&mut w.entry, &mut w.exit] {
                            if (*e - from).norm() <= SAME_POINT_M {
                                *e = to;
                            }
                        }
                    }
                }
                i = i.saturating_sub(1);
            }
            None => i += 1,
        }
    }
    Spliced {
        path,
        decision,
        windows,
        ..spliced
    }
}

/// A window's entry or exit moved from the first point to the second.
type MovedEnd = (Vec2, Vec2);

/// `path` without waypoint `drop`, and with waypoint `moved.0` moved to `moved.1`. A
/// moved waypoint is the detour's own.
fn without(
    path: &[TimedWaypoint],
    drop: usize,
    moved: Option<(usize, Vec2)>,
) -> Vec<TimedWaypoint> {
    path.iter()
        .enumerate()
        .filter(|&(j, _)| j != drop)
        .map(|(j, p)| match moved {
            Some((k, at)) if k == j => TimedWaypoint {
                position: at,
                source: Source::Local,
                ..*p
            },
            _ => *p,
        })
        .collect()
}

/// Where the line of the leg into waypoint `i` meets the line of the leg out of `i + 1`,
/// if it lies within `reach` of the pair (nearly parallel legs meet far away, or not at
/// all).
fn corner(path: &[TimedWaypoint], i: usize, reach: Metres) -> Option<Vec2> {
    let (before, a) = (path.get(i.checked_sub(1)?)?.position, path[i].position);
    let (b, after) = (path.get(i + 1)?.position, path.get(i + 2)?.position);
    let (u, v) = (a - before, after - b);
    let denominator = cross(u, v);
    if denominator.abs() <= 1e-12 * u.norm() * v.norm() {
        return None;
    }
    // a + u·s = b + v·r.
    let s = cross(b - a, v) / denominator;
    let at = a + u * s;
    ((at - a).norm() <= reach && (at - b).norm() <= reach).then_some(at)
}

/// The consecutive waypoints of `path` still closer than `spacing`: the first of each pair
/// with their distance. The start is left out: it is where the vehicle is, not a waypoint
/// it flies to, and in a closed loop it is often a step short of the next one.
pub(super) fn too_close(path: &[TimedWaypoint], spacing: Metres) -> Vec<(usize, Metres)> {
    path.windows(2)
        .enumerate()
        .skip(1)
        .filter_map(|(i, w)| {
            let d = (w[1].position - w[0].position).norm();
            (d < spacing).then_some((i, d))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::Control;
    use crate::planning::answer::WindowReport;
    use crate::planning::ga::StopReason;
    use crate::planning::planner::plan;
    use crate::planning::testing;

    fn at(x: f64, y: f64) -> TimedWaypoint {
        TimedWaypoint {
            position: Vec2::new(x, y),
            t: 0.0,
            source: Source::Local,
        }
    }

    #[test]
    fn the_corner_is_where_the_legs_into_and_out_of_the_pair_meet() {
        // y = x/2 into (4, 2); out of (4.5, 2) toward (8, 0): they meet at (64/15, 32/15).
        let path = [at(0.0, 0.0), at(4.0, 2.0), at(4.5, 2.0), at(8.0, 0.0)];
        let c = corner(&path, 1, 1.0).expect("the legs meet near the pair");
        assert!(
            (c - Vec2::new(64.0 / 15.0, 32.0 / 15.0)).norm() < 1e-12,
            "{c}"
        );
        // 0.3 m from the pair: not within 0.2 m of it.
        assert_eq!(corner(&path, 1, 0.2), None);
        // Parallel legs never meet; the path's ends have no leg on one side.
        let straight = [at(0.0, 0.0), at(1.0, 0.0), at(1.5, 1.0), at(2.5, 1.0)];
        assert_eq!(corner(&straight, 1, 10.0), None);
        assert_eq!(corner(&path, 0, 10.0), None);
        assert_eq!(corner(&path, 2, 10.0), None);
    }

    #[test]
    fn detours_round_the_box_with_waypoints_a_metre_apart_and_every_margin_kept() {
        let mut merged_any = false;
        for seed in 1..=6 {
            let mut input = testing::boxed(0.0, seed);
            let field = testing::field(&input, 120.0);
            input.min_waypoint_spacing = 0.0;
            let dense = plan(&input, seed, &Control::none()).expect("an answer");
            input.min_waypoint_spacing = 1.0;
            let spaced = plan(&input, seed, &Control::none()).expect("an answer");
            merged_any |= !too_close(&dense.path, 1.0).is_empty();
            assert_eq!(too_close(&spaced.path, 1.0), Vec::new(), "seed {seed}");
            for w in spaced.path.windows(2) {
                assert!(field.is_clear(w[0].position, w[0].t, w[1].position, w[1].t));
            }
            // Merging never lengthens a detour by more than its corners' cut.
            assert!(spaced.length <= dense.length + 0.05, "seed {seed}");
            assert!(spaced.warnings.is_empty(), "{:?}", spaced.warnings);
        }
        assert!(
            merged_any,
            "no detour had waypoints to merge: the test tests nothing"
        );
    }

    #[test]
    fn a_detour_that_leaves_a_step_from_a_waypoint_leaves_from_the_waypoint() {
        // The box of `boxed` (x 9-11, y ±1, 0.5 m margin) and a caller's waypoint at
        // (7.6, 0), 0.3 m before where the detour leaves the path: over the box's corners at
        // y = 1.6 (0.6 m above it, 0.68 m and more from its corners on the slanted legs).
        let mut input = testing::boxed(0.0, 1);
        input.global_path.insert(1, Vec2::new(7.6, 0.0));
        let field = testing::field(&input, 120.0);
        let (entry, exit) = (Vec2::new(7.9, 0.0), Vec2::new(12.5, 0.0));
        let points = [
            Vec2::new(0.0, 0.0),
            Vec2::new(7.6, 0.0),
            entry,
            Vec2::new(8.5, 1.6),
            Vec2::new(11.5, 1.6),
            exit,
            Vec2::new(20.0, 0.0),
        ];
        let labeled: Vec<LabeledPoint> = points
            .iter()
            .map(|&p| LabeledPoint {
                position: p,
                source: if p.y == 0.0 {
                    Source::Global
                } else {
                    Source::Local
                },
                waypoint: input.global_path.contains(&p),
            })
            .collect();
        let times = input.flight.arrival_times(&points, 0.0).expect("flyable");
        let decision = decide(&points, &times, &field, &legs_of(&labeled));
        assert!(decision.windows.is_empty(), "the hand-made detour is safe");
        let spliced = Spliced {
            path: labeled
                .iter()
                .zip(&times)
                .map(|(p, &t)| TimedWaypoint {
                    position: p.position,
                    t,
                    source: p.source,
                })
                .collect(),
            decision,
            windows: vec![WindowReport {
                obstacle_ids: vec!["box".into()],
                entry,
                exit,
                initial_detour: Vec::new(),
                generations: 0,
                converged_at: 0,
                stop_reason: StopReason::Generations,
                evaluations: 0,
                convergence: Vec::new(),
            }],
            skipped: Vec::new(),
        };
        let out = space_out(spliced, &input, &field);
        let kept: Vec<Vec2> = out.path.iter().map(|w| w.position).collect();
        assert_eq!(kept, [&points[..2], &points[3..]].concat());
        assert_eq!(
            (out.windows[0].entry, out.windows[0].exit),
            (points[1], exit)
        );
        assert!(out.decision.windows.is_empty());
        assert_eq!(too_close(&out.path, 1.0), Vec::new());
    }
}
