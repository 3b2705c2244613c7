//! The previous plan as this request reads it (DESIGN §5.6): from where the vehicle is now,
//! along the mission's waypoints in order, timed in this wind. Read once per request: the
//! commitment to its next seconds and the choice between it and a new search both start
//! from the same reading.

use super::input::PlanInput;
use super::splice::{LabeledPoint, Source};
use crate::math::{Real, Seconds, Vec2, cross};

/// A waypoint this close to one of the mission's is that waypoint, metres.
pub(super) const SAME_POINT_M: Real = 1e-6;

/// A walk along the mission's waypoints, in order, by the points of a path: a point at a
/// later waypoint visits it, and the ones before it are left out (the plan that did so
/// said so).
pub(super) struct MissionWalk<'a> {
    mission: &'a [Vec2],
    /// The next waypoint to visit.
    pub(super) next: usize,
    /// Those left out so far.
    pub(super) skipped: Vec<Vec2>,
}

impl<'a> MissionWalk<'a> {
    /// A walk that starts at the mission's first waypoint.
    pub(super) fn new(mission: &'a [Vec2]) -> Self {
        MissionWalk {
            mission,
            next: 1,
            skipped: Vec::new(),
        }
    }

    /// Steps to `p`: whether it is one of the mission's waypoints.
    pub(super) fn visit(&mut self, p: Vec2) -> bool {
        let found =
            (self.next..self.mission.len()).find(|&j| (self.mission[j] - p).norm() <= SAME_POINT_M);
        if let Some(j) = found {
            self.skipped.extend_from_slice(&self.mission[self.next..j]);
            self.next = j + 1;
        }
        found.is_some()
    }
}

/// The previous path from where the vehicle is now.
pub(super) struct Previous {
    /// From the vehicle's start to the goal, each point labelled.
    pub kept: Vec<LabeledPoint>,
    /// The mission's waypoints it leaves out.
    pub skipped: Vec<Vec2>,
    /// Its positions (those of `kept`).
    pub positions: Vec<Vec2>,
    /// Its arrival times in this request's wind; `None` when it cannot be flown in it.
    pub times: Option<Vec<Seconds>>,
}

impl Previous {
    /// The request's previous plan as read from here: `None` without one, `Err` saying why
    /// it is no path for this mission from here.
    pub fn read(input: &PlanInput) -> Option<Result<Previous, String>> {
        let previous = input.previous.as_ref()?;
        Some(remainder(input, previous).map(|(kept, skipped)| {
            let positions: Vec<Vec2> = kept.iter().map(|p| p.position).collect();
            let times = input
                .flight
                .arrival_times(&positions, input.start_time)
                .ok();
            Previous {
                kept,
                skipped,
                positions,
                times,
            }
        }))
    }
}

/// The previous path ahead of the vehicle: from the segment it is on at `start_time` to
/// the end (what the warm start draws its seeds from).
pub(super) fn ahead(previous: &[(Vec2, Seconds, Source)], start_time: Seconds) -> Vec<Vec2> {
    let from = previous
        .iter()
        .rposition(|(_, t, _)| *t <= start_time)
        .unwrap_or(0);
    previous[from..].iter().map(|(p, _, _)| *p).collect()
}

/// The warm start's seed for a window from `p` to `q` (DESIGN §5.6): the previous path's
/// stretch between where it crosses the perpendiculars to P → Q through P and through Q,
/// if it leaves the line P → Q there at all. Taken by progress along P → Q rather than by
/// the points nearest P and Q, so that a window narrower than the previous detour gets the
/// part of it that passes beside the window, not a spike out to the detour's far corner.
pub(super) fn warm_seed(ahead: &[Vec2], p: Vec2, q: Vec2) -> Option<Vec<Vec2>> {
    let d = q - p;
    let l2 = d.norm_squared();
    if ahead.len() < 2 || l2 <= 0.0 {
        return None;
    }
    let progress = |x: Vec2| (x - p).dot(&d) / l2;
    let crossing = |a: Vec2, b: Vec2, level: Real| {
        let (ua, ub) = (progress(a), progress(b));
        a + (b - a) * ((level - ua) / (ub - ua))
    };
    let mut seed = Vec::new();
    let mut started = progress(ahead[0]) >= 0.0;
    if started {
        if progress(ahead[0]) >= 1.0 {
            return None;
        }
        seed.push(ahead[0]);
    }
    let mut ended = false;
    for w in ahead.windows(2) {
        let (ua, ub) = (progress(w[0]), progress(w[1]));
        if !started {
            if ua < 0.0 && ub >= 0.0 {
                started = true;
                seed.push(crossing(w[0], w[1], 0.0));
            } else {
                continue;
            }
        }
        if ub >= 1.0 {
            seed.push(crossing(w[0], w[1], 1.0));
            ended = true;
            break;
        }
        seed.push(w[1]);
    }
    let scale = l2.sqrt();
    let off_line = |x: &Vec2| cross(d, x - p).abs() / scale > WARM_OFF_LINE_M;
    seed.retain(|x| (x - p).norm() > WARM_OFF_LINE_M && (x - q).norm() > WARM_OFF_LINE_M);
    (ended && seed.iter().any(off_line)).then_some(seed)
}

/// How far from the line P → Q a previous path must pass to be a warm seed, metres.
const WARM_OFF_LINE_M: Real = 1e-3;

/// The previous path from where the vehicle is now: its start, then the previous path's
/// points after the start time, with the mission's waypoints it leaves out; it must visit
/// the others in order and end where the mission does.
fn remainder(
    input: &PlanInput,
    previous: &[(Vec2, Seconds, Source)],
) -> Result<(Vec<LabeledPoint>, Vec<Vec2>), String> {
    let mission = &input.global_path;
    let (Some(&start), Some(&goal)) = (mission.first(), mission.last()) else {
        return Err("no mission".into());
    };
    let mut out = vec![LabeledPoint {
        position: start,
        source: Source::Global,
        waypoint: true,
    }];
    let mut walk = MissionWalk::new(mission);
    for &(p, t, source) in previous {
        if t <= input.start_time || (p - start).norm() <= SAME_POINT_M {
            continue;
        }
        out.push(LabeledPoint {
            position: p,
            source,
            waypoint: walk.visit(p),
        });
    }
    if out.len() < 2 {
        return Err("the previous path ends before now".into());
    }
    if out
        .last()
        .is_none_or(|p| (p.position - goal).norm() > SAME_POINT_M)
    {
        return Err("the previous path does not end where the mission does".into());
    }
    if walk.next < mission.len() {
        return Err(format!(
            "the previous path does not visit waypoint {} of the mission",
            walk.next
        ));
    }
    Ok((out, walk.skipped))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: Real, y: Real) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn the_warm_seed_is_the_previous_detour_beside_p_to_q() {
        let previous = [
            (v(0.0, 0.0), 0.0, Source::Global),
            (v(10.0, 0.0), 1.0, Source::Global),
            (v(20.0, 8.0), 2.3, Source::Local),
            (v(30.0, 8.0), 3.3, Source::Local),
            (v(40.0, 0.0), 4.6, Source::Global),
            (v(60.0, 0.0), 6.6, Source::Global),
        ];
        // From the segment the vehicle is on at t = 1.5 s.
        let ahead = ahead(&previous, 1.5);
        assert_eq!(ahead[0], v(10.0, 0.0));
        assert_eq!(ahead.len(), 5);
        // P and Q on the mission, beside the previous path: from where it passes P (1.6 m
        // above it) through its turns to where it passes Q (on Q itself: left out).
        let seed = warm_seed(&ahead, v(12.0, 0.0), v(45.0, 0.0)).expect("a seed");
        assert_eq!(seed.len(), 4, "{seed:?}");
        assert!((seed[0] - v(12.0, 1.6)).norm() < 1e-12, "{seed:?}");
        assert_eq!(seed[1..], [v(20.0, 8.0), v(30.0, 8.0), v(40.0, 0.0)]);
        // A window narrower than the detour gets the part of it beside the window.
        let seed = warm_seed(&ahead, v(22.0, 0.0), v(28.0, 0.0)).expect("a seed");
        assert!((seed[0] - v(22.0, 8.0)).norm() < 1e-12, "{seed:?}");
        assert!((seed[1] - v(28.0, 8.0)).norm() < 1e-12, "{seed:?}");
        assert_eq!(
            warm_seed(&ahead, v(42.0, 0.0), v(55.0, 0.0)),
            None,
            "on the line P → Q all along: no seed beyond the straight line"
        );
        assert_eq!(warm_seed(&ahead, v(45.0, 0.0), v(12.0, 0.0)), None);
        assert_eq!(warm_seed(&ahead[..1], v(12.0, 0.0), v(45.0, 0.0)), None);
    }
}
