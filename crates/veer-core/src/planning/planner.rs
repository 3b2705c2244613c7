//! The planning pipeline (DESIGN §1): predict, decide, and for each conflict window plan a
//! detour and splice it in, then check the whole result again — a detour delays the rest
//! of the flight, which can create new conflicts with moving obstacles.

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::answer::{Continuity, PlanOutput, TimedWaypoint, WindowReport};
use super::continuity;
use super::decision::{ConflictWindow, Decision, decide};
use super::escape::escape;
use super::field::{FieldInput, ObstacleField};
use super::input::{Control, Interrupt, PlanInput};
use super::path_risk::{PathRisk, path_risk};
use super::previous::{Previous, ahead};
use super::report::{Refusal, Report, Spliced};
use super::rule::SafetyRule;
use super::spacing::space_out;
use super::splice::{
    LabeledPoint, caller_path, legs_of, positions_of, simplify, splice, waypoints_between,
};
use super::visibility::Visibility;
use super::window::{TimedPath, WindowOutcome, WindowPlanner};
use crate::geometry::polyline_length;
use crate::math::{Metres, Seconds, Vec2};
use crate::prediction::{ObstaclePredictions, Prediction, predict_obstacles};

/// Conflict-window rounds before giving up (each round plans one window).
const MAX_ROUNDS: usize = 24;

/// Plans a validated request with `seed`; `control` is polled once per GA generation.
pub fn plan(input: &PlanInput, seed: u64, control: &Control<'_>) -> Result<PlanOutput, Interrupt> {
    let started = Instant::now();
    let global = &input.global_path;
    let ObstaclePredictions {
        predictions,
        warnings,
    } = predict_obstacles(&input.obstacles, &input.tracking);
    let report = Report {
        input,
        predictions: &predictions,
        global_length: polyline_length(global),
        seed,
        warnings,
    };
    let global_times = match global_times(input) {
        Ok(t) => t,
        Err(why) => return Ok(report.infeasible(None, why, None)),
    };
    let global_time = global_times.last().copied().unwrap_or(input.start_time) - input.start_time;
    let horizon = (4.0 * global_time).max(global_time + 60.0);
    let field = obstacle_field(input, &predictions, input.start_time + horizon);
    let global_decision = global_decision(input, &global_times, &field);
    let search_end = input.planner.search_end(started, control.deadline);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Committed to the previous path's next seconds: plan from where they end, and fly
    // them first; from the vehicle itself when that finds nothing.
    let previous = Previous::read(input);
    let commitment = match &previous {
        Some(Ok(previous)) => continuity::commit(input, previous, &field),
        _ => None,
    };
    let committed = match commitment {
        Some(commit) => {
            let rest_previous = Previous::read(&commit.rest);
            let (outcome, continuity) = search(
                &commit.rest,
                rest_previous.as_ref(),
                &field,
                None,
                search_end,
                control,
                &mut rng,
            )?;
            outcome.ok().map(|spliced| {
                let continuity = continuity.map(|c| c.committed(input.planner.commit_horizon));
                (Ok(commit.join(&field, spliced)), continuity)
            })
        }
        None => None,
    };
    let (outcome, continuity) = match committed {
        Some(answer) => answer,
        None => search(
            input,
            previous.as_ref(),
            &field,
            Some((global_times, &global_decision)),
            search_end,
            control,
            &mut rng,
        )?,
    };
    let out = match outcome {
        Ok(spliced) => report.planned(&global_decision, space_out(spliced, input, &field), &field),
        Err(why) => PlanOutput {
            escape: escape(input, &field),
            ..report.infeasible(Some(&global_decision), why, Some(&field))
        },
    };
    Ok(PlanOutput { continuity, ..out })
}

/// The collision risk of flying `input`'s global path as it is, from its start, and then
/// waiting at its end for `hold` seconds (DESIGN §3.8); `None` when the path cannot be
/// flown in the wind.
#[must_use]
pub fn assess(input: &PlanInput, hold: Seconds) -> Option<PathRisk> {
    let ObstaclePredictions { predictions, .. } =
        predict_obstacles(&input.obstacles, &input.tracking);
    let times = global_times(input).ok()?;
    let global_time = times.last().copied().unwrap_or(input.start_time) - input.start_time;
    let horizon = (4.0 * global_time).max(global_time + 60.0);
    let field = obstacle_field(input, &predictions, input.start_time + horizon);
    let timed: Vec<(Vec2, Seconds)> = input.global_path.iter().copied().zip(times).collect();
    Some(path_risk(&field, &timed, hold, input.start_time))
}

/// The obstacles of `input`, with their `predictions` (same order), prepared from the
/// request's start until `t_end` for its rule.
#[must_use]
pub(super) fn obstacle_field(
    input: &PlanInput,
    predictions: &[Prediction],
    t_end: Seconds,
) -> ObstacleField {
    obstacle_field_for(input, predictions, input.rule(), t_end)
}

/// [`obstacle_field`] for another `rule`.
#[must_use]
pub(super) fn obstacle_field_for(
    input: &PlanInput,
    predictions: &[Prediction],
    rule: SafetyRule,
    t_end: Seconds,
) -> ObstacleField {
    let inputs: Vec<FieldInput<'_>> = input
        .obstacles
        .iter()
        .zip(predictions)
        .map(|(o, p)| FieldInput {
            polygon: &o.polygon,
            prediction: p,
            relative: o.is_relative(),
            window: o.window,
            clearance: o.clearance,
        })
        .collect();
    ObstacleField::new(&inputs, rule, input.start_time, t_end)
}

/// Plans `input` from its start (with its global path's times and decision when the
/// caller has them), then weighs the answer against the previous plan.
fn search(
    input: &PlanInput,
    previous: Option<&Result<Previous, String>>,
    field: &ObstacleField,
    global: Option<(Vec<Seconds>, &Decision)>,
    search_end: Instant,
    control: &Control<'_>,
    rng: &mut ChaCha8Rng,
) -> Result<(Result<Spliced, Refusal>, Option<Continuity>), Interrupt> {
    let computed;
    let (times, decision) = match global {
        Some(g) => g,
        None => {
            let times = match global_times(input) {
                Ok(t) => t,
                Err(why) => return Ok((Err(why), None)),
            };
            computed = global_decision(input, &times, field);
            (times, &computed)
        }
    };
    let windows = WindowPlanner {
        input,
        field,
        visibility: Visibility::new(field),
        search_end,
        control,
        previous: input
            .previous
            .as_deref()
            .map(|p| ahead(p, input.start_time)),
    };
    let outcome = replan(&windows, decision, times, rng)?;
    Ok(continuity::choose(input, previous, field, outcome))
}

/// The UAV's arrival times along the request's global path.
fn global_times(input: &PlanInput) -> Result<Vec<Seconds>, Refusal> {
    input
        .flight
        .arrival_times(&input.global_path, input.start_time)
        .map_err(|e| Refusal::before_planning(format!("global path {e}")))
}

/// The decision over the request's global path flown at `times`.
fn global_decision(input: &PlanInput, times: &[Seconds], field: &ObstacleField) -> Decision {
    decide(
        &input.global_path,
        times,
        field,
        &legs_of(&caller_path(&input.global_path)),
    )
}

/// Plans the first conflict window of the working path, splices its detour in, decides
/// again, and so on until no conflict is left.
fn replan(
    planner: &WindowPlanner<'_>,
    global_decision: &Decision,
    global_times: Vec<Seconds>,
    rng: &mut ChaCha8Rng,
) -> Result<Result<Spliced, Refusal>, Interrupt> {
    let input = planner.input;
    let global = &input.global_path;
    let ids = |w: &ConflictWindow| {
        w.obstacles
            .iter()
            .map(|i| input.obstacles[*i].id.clone())
            .collect::<Vec<_>>()
    };
    let fail = |reason: String, window: &ConflictWindow, windows: Vec<WindowReport>| Refusal {
        reason,
        conflicting: ids(window),
        windows,
    };
    let mut working: Vec<LabeledPoint> = simplify(caller_path(global));
    // Every planned window with its span on the current working path: a later window that
    // reaches into one replaces it with their union, so that windows never overlap.
    let mut done: Vec<DoneWindow> = Vec::new();
    // Waypoints a detour had to leave out: no safe detour visited them.
    let mut skipped: Vec<Vec2> = Vec::new();
    let mut decision = global_decision.clone();
    let mut times = global_times.clone();
    let mut rounds = 0;
    if let (Some(first), Some(start), Some(end)) =
        (decision.windows.first(), global.first(), global.last())
        && let Some(reason) = planner.hopeless(*start, input.start_time, *end)
    {
        return Ok(Err(fail(reason, first, Vec::new())));
    }
    while let Some(first) = decision.windows.first().cloned() {
        let later = &decision.windows[1..];
        let mut window = first;
        let planned = loop {
            rounds += 1;
            if rounds > MAX_ROUNDS {
                let reason = "conflicts kept reappearing after replanning".to_string();
                return Ok(Err(fail(reason, &window, reports(&done))));
            }
            let positions = positions_of(&working);
            let pending: Vec<(Metres, Metres)> =
                later.iter().map(|n| (n.s_entry, n.s_exit)).collect();
            let path = TimedPath {
                positions: &positions,
                times: &times,
                pending: &pending,
            };
            match planner.plan(path, &window, later, rng)? {
                WindowOutcome::Planned(planned) => {
                    let overlapping =
                        |d: &DoneWindow| d.s_entry < planned.s_exit && planned.s_entry < d.s_exit;
                    if !done.iter().any(overlapping) {
                        break planned;
                    }
                    // Plan the union again: its obstacles, from the earliest entry to the
                    // latest exit; the windows it covers are superseded.
                    let mut obstacles = window.obstacles.clone();
                    let (mut s_entry, mut s_exit) = (planned.s_entry, planned.s_exit);
                    for d in done.iter().filter(|d| overlapping(d)) {
                        obstacles.extend_from_slice(&d.obstacles);
                        s_entry = s_entry.min(d.s_entry);
                        s_exit = s_exit.max(d.s_exit);
                    }
                    obstacles.sort_unstable();
                    obstacles.dedup();
                    done.retain(|d| !overlapping(d));
                    window = ConflictWindow {
                        s_entry,
                        s_exit,
                        obstacles,
                        leg: window.leg,
                    };
                }
                WindowOutcome::Failed { reason, report, .. } => {
                    let mut windows = reports(&done);
                    if let Some(r) = report {
                        windows.push(WindowReport {
                            obstacle_ids: ids(&window),
                            ..r
                        });
                    }
                    return Ok(Err(fail(reason, &window, windows)));
                }
            }
        };
        // Later conflicts the detour took in on its way are its obstacles too.
        for n in later.iter().filter(|n| n.s_entry < planned.s_exit) {
            window.obstacles.extend_from_slice(&n.obstacles);
        }
        window.obstacles.sort_unstable();
        window.obstacles.dedup();
        let mut detour = vec![planned.report.entry];
        detour.extend_from_slice(&planned.interior);
        detour.push(planned.report.exit);
        let detour_length = polyline_length(&detour);
        let shift = detour_length - (planned.s_exit - planned.s_entry);
        for d in &mut done {
            if d.s_entry >= planned.s_exit {
                d.s_entry += shift;
                d.s_exit += shift;
            }
        }
        skipped.extend(waypoints_between(&working, planned.s_entry, planned.s_exit));
        working = splice(&working, planned.s_entry, planned.s_exit, &planned.interior);
        done.push(DoneWindow {
            s_entry: planned.s_entry,
            s_exit: planned.s_entry + detour_length,
            obstacles: window.obstacles.clone(),
            report: WindowReport {
                obstacle_ids: ids(&window),
                ..planned.report
            },
        });
        done.sort_by(|a, b| a.s_entry.total_cmp(&b.s_entry));
        let positions = positions_of(&working);
        times = match input.flight.arrival_times(&positions, input.start_time) {
            Ok(t) => t,
            Err(e) => {
                let reason = format!("replanned path {e}");
                return Ok(Err(fail(reason, &window, reports(&done))));
            }
        };
        decision = decide(&positions, &times, planner.field, &legs_of(&working));
    }
    let windows = reports(&done);

    if windows.is_empty() {
        // `clear` answers the caller's own path, vertex for vertex (found by the
        // `grpc_decode` fuzz target: a nearly straight middle waypoint was dropped).
        working = caller_path(global);
        times = global_times;
    } else if working.len() < 2 {
        // Never answer a degenerate plan, whatever led to it.
        return Ok(Err(Refusal {
            reason: "the replanned path collapsed to a point".into(),
            conflicting: Vec::new(),
            windows,
        }));
    }
    let path = working
        .iter()
        .zip(&times)
        .map(|(p, t)| TimedWaypoint {
            position: p.position,
            t: *t,
            source: p.source,
        })
        .collect();
    Ok(Ok(Spliced {
        path,
        decision,
        windows,
        skipped,
    }))
}

/// A planned window and the span its detour takes on the working path.
struct DoneWindow {
    s_entry: Metres,
    s_exit: Metres,
    obstacles: Vec<usize>,
    report: WindowReport,
}

/// The reports of the planned windows, in path order.
fn reports(done: &[DoneWindow]) -> Vec<WindowReport> {
    done.iter().map(|d| d.report.clone()).collect()
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;

    use super::*;
    use crate::planning::answer::Status;
    use crate::planning::splice::Source;
    use crate::planning::testing;

    #[test]
    fn a_path_clear_of_the_box_is_answered_as_it_was_asked() {
        // The box spans y 4-6: 4 m from the path, past the 0.5 m safety distance.
        let input = testing::boxed(5.0, 1);
        let out = plan(&input, 1, &Control::none()).expect("an answer");
        assert_eq!(out.status, Status::Clear);
        let path: Vec<(Vec2, Seconds)> = out.path.iter().map(|w| (w.position, w.t)).collect();
        assert_eq!(
            path,
            vec![(Vec2::new(0.0, 0.0), 0.0), (Vec2::new(20.0, 0.0), 20.0)]
        );
        assert!(out.windows.is_empty());
        assert_eq!(out.length, 20.0);
    }

    #[test]
    fn a_box_on_the_path_is_passed_by_a_spliced_detour_that_keeps_the_margin() {
        let input = testing::boxed(0.0, 1);
        let out = plan(&input, 1, &Control::none()).expect("an answer");
        assert_eq!(out.status, Status::Replanned);
        assert_eq!(out.windows.len(), 1);
        let (first, last) = (out.path[0], out.path[out.path.len() - 1]);
        assert_eq!(
            (first.position, last.position),
            (Vec2::new(0.0, 0.0), Vec2::new(20.0, 0.0))
        );
        assert!(out.path.iter().any(|w| w.source == Source::Local));
        // Every segment keeps the margin of the field the plan was made against.
        let field = testing::field(&input, 120.0);
        for w in out.path.windows(2) {
            assert!(field.is_clear(w[0].position, w[0].t, w[1].position, w[1].t));
        }
        // Round a 2 m box at 0.5 m: longer than the 20 m line, far shorter than going back.
        assert!(out.length > 20.0 && out.length < 22.0, "{}", out.length);
        assert!(out.min_clearance.is_some_and(|c| c >= 0.5 - 1e-6));
    }

    #[test]
    fn the_same_seed_plans_the_same_path_and_a_cancelled_caller_gets_none() {
        let input = testing::boxed(0.0, 9);
        let a = plan(&input, 9, &Control::none()).expect("an answer");
        let b = plan(&input, 9, &Control::none()).expect("an answer");
        assert_eq!(a.path, b.path);
        let gone = AtomicBool::new(true);
        let control = Control {
            deadline: None,
            cancelled: Some(&gone),
        };
        assert_eq!(plan(&input, 9, &control).err(), Some(Interrupt::Cancelled));
    }
}
