//! Continuity with the previous plan (DESIGN §5.6): a vehicle that re-asks every second must
//! not weave between near-equal detours. The previous path, from where the vehicle is now,
//! is kept unless the new search's best is faster by more than `planner.switch_margin` or
//! the previous path is no longer safe; it is also kept when the new search found nothing.

use super::decision::decide;
use super::field::ObstacleField;
use super::input::PlanInput;
use super::planner::legs_of;
use super::report::{Infeasible, Spliced, TimedWaypoint};
use super::splice::{LabeledPoint, Source};
use crate::math::{Real, Seconds, Vec2};

/// A waypoint this close to one of the mission's is that waypoint, metres.
const SAME_POINT_M: Real = 1e-6;

/// What became of the previous plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The answer is the previous path from where the vehicle is.
    Kept,
    /// The previous path was replaced.
    Switched,
    /// The previous path could not be compared with a new one.
    New,
}

/// Whether the answer keeps the previous plan, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuity {
    /// Kept, switched or new.
    pub kind: Kind,
    /// Why.
    pub reason: String,
}

fn because(kind: Kind, reason: impl Into<String>) -> Option<Continuity> {
    Some(Continuity {
        kind,
        reason: reason.into(),
    })
}

/// The answer to give: the new search's outcome or the previous path, and why.
pub(super) fn choose(
    input: &PlanInput,
    field: &ObstacleField,
    new: Result<Spliced, Infeasible>,
) -> (Result<Spliced, Infeasible>, Option<Continuity>) {
    let Some(previous) = &input.previous else {
        return (new, None);
    };
    let (kept, skipped) = match remainder(input, previous) {
        Ok(points) => points,
        Err(why) => return (new, because(Kind::New, why)),
    };
    let positions: Vec<Vec2> = kept.iter().map(|p| p.position).collect();
    let Ok(times) = input.flight.arrival_times(&positions, input.start_time) else {
        return (
            new,
            because(
                Kind::Switched,
                "the previous path cannot be flown in this wind",
            ),
        );
    };
    let safe = positions
        .windows(2)
        .zip(times.windows(2))
        .all(|(p, t)| field.is_clear(p[0], t[0], p[1], t[1]));
    if !safe {
        return (
            new,
            because(
                Kind::Switched,
                "the previous path no longer keeps the margins of the new prediction",
            ),
        );
    }
    let kept_time: Seconds = times.last().copied().unwrap_or(input.start_time);
    let margin = input.planner.switch_margin;
    let reason = match &new {
        Ok(spliced) => {
            let new_time = spliced.path.last().map_or(input.start_time, |w| w.t);
            let (a, b) = (kept_time - input.start_time, new_time - input.start_time);
            if a > b * (1.0 + margin) {
                let better = if a > 0.0 { 100.0 * (a - b) / a } else { 0.0 };
                return (
                    new,
                    because(
                        Kind::Switched,
                        format!(
                            "the new path is {better:.1} % faster (more than the switch margin of {:.1} %)",
                            100.0 * margin
                        ),
                    ),
                );
            }
            format!(
                "still safe, and the new path is not more than {:.1} % faster",
                100.0 * margin
            )
        }
        Err(_) => "still safe, and the new search found no safe path".to_string(),
    };
    let decision = decide(
        &positions,
        &times,
        field,
        input.safety_distance,
        &legs_of(&kept),
    );
    let path = kept
        .iter()
        .zip(&times)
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
            skipped,
        }),
        because(Kind::Kept, reason),
    )
}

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
    let mut next = 1;
    let mut skipped = Vec::new();
    for &(p, t, source) in previous {
        if t <= input.start_time || (p - start).norm() <= SAME_POINT_M {
            continue;
        }
        // A waypoint later on the mission: the ones before it were left out (the plan
        // that did so said so).
        let found = (next..mission.len()).find(|&j| (mission[j] - p).norm() <= SAME_POINT_M);
        let waypoint = found.is_some();
        if let Some(j) = found {
            skipped.extend_from_slice(&mission[next..j]);
            next = j + 1;
        }
        out.push(LabeledPoint {
            position: p,
            source,
            waypoint,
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
    if next < mission.len() {
        return Err(format!(
            "the previous path does not visit waypoint {next} of the mission"
        ));
    }
    Ok((out, skipped))
}
