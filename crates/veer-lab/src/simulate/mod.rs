//! `veer simulate`: a closed-loop run against the obstacles' true motion (DESIGN §10). The
//! truth moves, sensors sample it into tracks, the same core plans every replan period from
//! the vehicle's current position, and the vehicle flies the answer (or, when it is
//! `infeasible`, its escape) until the next one. The run is judged by the true clearance.

pub mod figures;
pub mod scenario;
pub mod truth;

use std::collections::BTreeMap;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use scenario::SimScenario;
use truth::{Fix, Truth, Xy, distance};
use veer_core::engine::{self, Control};
use veer_core::model::{
    ContinuityCauseMsg, ContinuityKindMsg, ObservationMsg, ObstacleMsg, PathPointMsg, PlanRequest,
    PlanResponse, PlannerMsg, PointMsg, PreviousPlanMsg, StatusMsg, UavMsg,
};
use veer_core::validate::Limits;

/// How densely the flown path is checked against the truth, seconds.
const CHECK_STEP: f64 = 0.05;
/// A waypoint this close to the vehicle is reached, metres.
const REACHED_M: f64 = 1e-6;

/// What one replan asked and answered.
#[derive(Debug, Clone, Serialize)]
pub struct Replan {
    /// When, seconds.
    pub t: f64,
    /// Where the vehicle was.
    pub position: Xy,
    /// The answer's status.
    pub status: StatusMsg,
    /// Why, when infeasible.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// What the vehicle flew until the next replan: `plan`, `escape` or `previous`.
    pub flew: &'static str,
    /// The escape's shortfall below the margins, when it flew one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub escape_shortfall_m: Option<f64>,
    /// Planning time, ms (wall clock: the only number of a run that is not deterministic).
    pub elapsed_ms: f64,
    /// Per obstacle the answer detours around: +1 passing it on the left, −1 on the right.
    pub sides: BTreeMap<String, i8>,
    /// The smallest true clearance until the next replan, metres.
    pub min_true_clearance_m: f64,
    /// With a previous plan: `kept`, `switched` or `new`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity: Option<veer_core::model::ContinuityKindMsg>,
    /// Why, as a class.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity_cause: Option<veer_core::model::ContinuityCauseMsg>,
    /// Why, in words.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuity_reason: Option<String>,
}

/// The run's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Whether the vehicle reached the mission's last waypoint.
    pub arrived: bool,
    /// When it got there (or the run stopped), seconds.
    pub end_time_s: f64,
    /// Whether it ever touched an obstacle's true outline.
    pub collided: bool,
    /// The smallest true clearance of the run, metres.
    pub min_true_clearance_m: f64,
    /// Time spent closer to an obstacle than the safety distance, seconds.
    pub time_inside_safety_s: f64,
    /// How many times the vehicle asked for a plan.
    pub replans: usize,
    /// Answers by status.
    pub statuses: BTreeMap<String, usize>,
    /// Replans after which the vehicle flew an escape.
    pub escapes_flown: usize,
    /// The smallest true clearance while flying escapes, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub escape_min_true_clearance_m: Option<f64>,
    /// Obstacles that some answer detoured around.
    pub encounters: usize,
    /// Changes of the side of passing between consecutive answers, over all encounters.
    pub side_switches: usize,
    /// Of those, the ones the vehicle had no plan to keep for: the previous path no longer
    /// kept the margins (the answer says so), or the vehicle was flying an escape.
    pub forced_switches: usize,
    /// Length flown, metres.
    pub flown_length_m: f64,
    /// The mission's length, metres.
    pub global_length_m: f64,
    /// Planning time, ms: median, 99th percentile, largest.
    pub plan_ms_p50: f64,
    /// 99th percentile.
    pub plan_ms_p99: f64,
    /// The slowest plan, milliseconds.
    pub plan_ms_max: f64,
}

/// A finished run: its summary, its replans, and what the figures draw.
#[derive(Debug, Clone)]
pub struct Run {
    /// The outcome.
    pub summary: Summary,
    /// One entry per replan.
    pub log: Vec<Replan>,
    /// The vehicle's flown positions with their times.
    pub flown: Vec<(f64, Xy)>,
    /// True clearance per obstacle over time (time, clearance).
    pub clearance: Vec<(String, Vec<(f64, f64)>)>,
    /// The obstacles' truths, for drawing.
    pub truths: Vec<(String, Truth)>,
    /// The requests the vehicle sent, in order: a real client's traffic, to replay
    /// against a deployment.
    pub requests: Vec<PlanRequest>,
}

/// Runs `s` in closed loop.
pub fn run(s: &SimScenario) -> Result<Run, String> {
    s.check()?;
    let mission: Vec<Xy> = s.global_path.iter().map(|p| (p.x, p.y)).collect();
    let global_length: f64 = mission.windows(2).map(|w| dist(w[0], w[1])).sum();
    let max_duration = s
        .max_duration_s
        .unwrap_or(4.0 * global_length / s.uav.speed + 60.0);
    let history = s
        .obstacles
        .iter()
        .filter_map(|o| o.sensor.map(|x| x.window_s + x.latency_s))
        .fold(0.0, f64::max);
    let truths: Vec<Truth> = s
        .obstacles
        .iter()
        .map(|o| Truth::new(o, -history - 1.0, max_duration + 1.0))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut fixes: Vec<Vec<Fix>> = Vec::new();
    for (o, truth) in s.obstacles.iter().zip(&truths) {
        fixes.push(match &o.sensor {
            Some(sensor) => truth::fixes(truth, sensor, -history, max_duration, &mut rng)?,
            None => Vec::new(),
        });
    }
    let limits = Limits::default();
    let mut t = 0.0;
    let mut position = mission[0];
    let mut next_waypoint = 1;
    let mut previous: Option<Vec<PathPointMsg>> = None;
    let mut log = Vec::new();
    let mut requests = Vec::new();
    let mut flown = vec![(0.0, position)];
    let mut clearance: Vec<Vec<(f64, f64)>> = vec![Vec::new(); s.obstacles.len()];
    let mut arrived = false;
    let (mut collided, mut inside, mut min_clearance) = (false, 0.0, f64::INFINITY);
    let mut escape_clearance: Option<f64> = None;
    while t < max_duration {
        let mut req = request(
            s,
            t,
            position,
            &mission[next_waypoint..],
            &truths,
            &fixes,
            log.len(),
        );
        if s.send_previous_plan {
            req.previous_plan = previous.clone().map(|path| PreviousPlanMsg { path });
        }
        let started = Instant::now();
        let resp = engine::plan(&req, &limits, Control::none())
            .map_err(|e| format!("replan at t = {t:.1} s: {e}"))?;
        let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
        let (path, flew, escape_shortfall) = match (&resp.status, &resp.escape, &previous) {
            (StatusMsg::Clear | StatusMsg::Replanned, _, _) => (resp.path.clone(), "plan", None),
            (StatusMsg::Infeasible, Some(e), _) => (e.path.clone(), "escape", Some(e.shortfall_m)),
            (StatusMsg::Infeasible, None, Some(p)) => (p.clone(), "previous", None),
            (StatusMsg::Infeasible, None, None) => {
                return Err(format!("t = {t:.1} s: infeasible with nothing to fly"));
            }
        };
        let until = t + s.replan_period_s;
        // Fly it, checking the truth densely.
        let mut step_min = f64::INFINITY;
        let end_t = path.last().map_or(t, |p| p.t);
        let stop = until.min(end_t.max(t));
        let mut tau = t;
        loop {
            let here = at_time(&path, tau);
            let mut nearest = f64::INFINITY;
            for (i, truth) in truths.iter().enumerate() {
                let d = distance(here, &truth.polygon(tau));
                clearance[i].push((tau, d));
                nearest = nearest.min(d);
            }
            step_min = step_min.min(nearest);
            collided |= nearest <= 0.0;
            if tau >= stop {
                position = here;
                break;
            }
            let next = (tau + CHECK_STEP).min(stop);
            if nearest < s.uav.safety_distance {
                inside += next - tau;
            }
            tau = next;
            flown.push((tau, at_time(&path, tau)));
        }
        min_clearance = min_clearance.min(step_min);
        if flew == "escape" {
            escape_clearance = Some(escape_clearance.map_or(step_min, |c: f64| c.min(step_min)));
        }
        // Waypoints passed, on a plan or on an escape that follows the mission, or where
        // the vehicle ended the stretch (however close to the replan time); one a plan left
        // out (with a warning) is given up once a later one is passed.
        if let Some(j) = (next_waypoint..mission.len()).rev().find(|&j| {
            dist(position, mission[j]) <= REACHED_M
                || path
                    .iter()
                    .any(|p| dist((p.x, p.y), mission[j]) <= REACHED_M && p.t <= stop + 1e-9)
        }) {
            next_waypoint = j + 1;
        }
        log.push(Replan {
            t,
            position: log_position(&req),
            status: resp.status,
            reason: resp.reason.clone(),
            flew,
            escape_shortfall_m: escape_shortfall,
            elapsed_ms,
            sides: sides(&resp),
            min_true_clearance_m: step_min,
            continuity: resp.continuity.as_ref().map(|c| c.kind),
            continuity_cause: resp.continuity.as_ref().map(|c| c.cause),
            continuity_reason: resp.continuity.as_ref().map(|c| c.reason.clone()),
        });
        requests.push(req);
        // What the vehicle flies on is what it sends next time; after an escape it is on
        // none of veer's plans.
        previous = (flew == "plan").then_some(path);
        if next_waypoint >= mission.len() {
            arrived = true;
            t = stop;
            break;
        }
        if stop <= t {
            // Nothing left to fly: stop rather than spin.
            break;
        }
        t = stop;
    }
    let summary = summarise(
        &log,
        &flown,
        Outcome {
            arrived,
            end_time: t,
            collided,
            min_clearance,
            inside,
            escape_clearance,
            global_length,
        },
    );
    Ok(Run {
        summary,
        log,
        flown,
        clearance: s
            .obstacles
            .iter()
            .map(|o| o.id.clone())
            .zip(clearance)
            .collect(),
        truths: s
            .obstacles
            .iter()
            .map(|o| o.id.clone())
            .zip(truths)
            .collect(),
        requests,
    })
}

/// How densely `replay.json` samples the truth, seconds.
const REPLAY_STEP: f64 = 0.25;

/// Writes `summary.json`, `log.jsonl` (one replan per line), `replay.json` (for the web
/// viewer), `flown.svg` and `clearance.svg` of `run` into `dir`.
pub fn write(dir: &std::path::Path, name: &str, s: &SimScenario, run: &Run) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let summary = serde_json::to_string_pretty(&run.summary).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("summary.json"), summary + "\n").map_err(io)?;
    let mut lines = String::new();
    for r in &run.log {
        lines.push_str(&serde_json::to_string(r).map_err(|e| e.to_string())?);
        lines.push('\n');
    }
    std::fs::write(dir.join("log.jsonl"), lines).map_err(io)?;
    let mission: Vec<Xy> = s.global_path.iter().map(|p| (p.x, p.y)).collect();
    let replay =
        serde_json::to_string(&replay(name, s, run, &mission)).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("replay.json"), replay + "\n").map_err(io)?;
    figures::write(
        (&dir.join("flown.svg"), &dir.join("clearance.svg")),
        name,
        run,
        &mission,
        s.uav.safety_distance,
    )
}

/// A run as the web viewer replays it: the mission, the vehicle's flown trail, each
/// obstacle's true trail (reference point and heading change every [`REPLAY_STEP`]) with its
/// outline, every replan and the summary.
fn replay(name: &str, s: &SimScenario, run: &Run, mission: &[Xy]) -> serde_json::Value {
    let end = run.summary.end_time_s;
    let steps = (end / REPLAY_STEP).ceil() as usize;
    let obstacles: Vec<serde_json::Value> = run
        .truths
        .iter()
        .map(|(id, truth)| {
            let trail: Vec<[f64; 4]> = (0..=steps)
                .map(|k| {
                    let t = (k as f64 * REPLAY_STEP).min(end);
                    let ((x, y), turn) = truth.state(t);
                    [t, x, y, turn]
                })
                .collect();
            serde_json::json!({"id": id, "footprint": truth.footprint(), "trail": trail})
        })
        .collect();
    serde_json::json!({
        "kind": "veer-simulation-replay",
        "name": name,
        "safety_distance": s.uav.safety_distance,
        "global_path": mission,
        "flown": run.flown.iter().map(|(t, (x, y))| [*t, *x, *y]).collect::<Vec<_>>(),
        "obstacles": obstacles,
        "replans": run.log,
        "summary": run.summary,
    })
}

fn dist(a: Xy, b: Xy) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

fn log_position(req: &PlanRequest) -> Xy {
    req.global_path.first().map_or((0.0, 0.0), |p| (p.x, p.y))
}

/// The plan request at `t` from `position`: the rest of the mission, a track of what each
/// sensor has delivered by then (its window's worth), static obstacles as polygons.
fn request(
    s: &SimScenario,
    t: f64,
    position: Xy,
    remaining: &[Xy],
    truths: &[Truth],
    fixes: &[Vec<Fix>],
    k: usize,
) -> PlanRequest {
    let mut global_path = vec![PointMsg {
        x: position.0,
        y: position.1,
    }];
    for (i, w) in remaining.iter().enumerate() {
        if i == 0 && dist(*w, position) <= REACHED_M {
            continue;
        }
        global_path.push(PointMsg { x: w.0, y: w.1 });
    }
    if global_path.len() < 2 {
        global_path.push(global_path[0]);
    }
    let mut obstacles = Vec::new();
    for ((o, truth), fx) in s.obstacles.iter().zip(truths).zip(fixes) {
        match &o.sensor {
            None => obstacles.push(ObstacleMsg {
                id: Some(o.id.clone()),
                polygon: truth
                    .polygon(t)
                    .into_iter()
                    .map(|(x, y)| PointMsg { x, y })
                    .collect(),
                track: Vec::new(),
                motion: None,
                ..ObstacleMsg::default()
            }),
            Some(sensor) => {
                let track: Vec<ObservationMsg> = fx
                    .iter()
                    .filter(|f| f.arrives <= t && f.t >= t - sensor.window_s)
                    .map(|f| ObservationMsg {
                        t: f.t,
                        x: f.at.0,
                        y: f.at.1,
                        sigma: Some(sensor.sigma_m),
                    })
                    .collect();
                if track.is_empty() {
                    continue;
                }
                obstacles.push(ObstacleMsg {
                    id: Some(o.id.clone()),
                    polygon: o.footprint.clone(),
                    track,
                    motion: None,
                    ..ObstacleMsg::default()
                });
            }
        }
    }
    let mut planner: PlannerMsg = s.planner.unwrap_or_default();
    planner.seed = Some(s.seed.wrapping_mul(1_000_003).wrapping_add(k as u64));
    PlanRequest {
        global_path,
        obstacles,
        wind: s.wind,
        uav: UavMsg {
            speed: s.uav.speed,
            safety_distance: s.uav.safety_distance,
            start_time: Some(t),
            max_turn_deg: None,
        },
        tracking: s.tracking,
        planner: Some(planner),
        previous_plan: None,
    }
}

/// Where the timed path is at `t` (held at its ends).
fn at_time(path: &[PathPointMsg], t: f64) -> Xy {
    veer_core::model::position_at(path, t).unwrap_or((0.0, 0.0))
}

/// The side on which the answer passes each obstacle it detours around: the sign of the
/// obstacle's predicted position relative to the path's direction where they come closest.
fn sides(resp: &PlanResponse) -> BTreeMap<String, i8> {
    let mut out = BTreeMap::new();
    if resp.status != StatusMsg::Replanned {
        return out;
    }
    for o in resp.obstacles.iter().filter(|o| o.threat) {
        let closest = o
            .predicted
            .iter()
            .map(|p| {
                let here = at_time(&resp.path, p.t);
                (p, here, dist(here, (p.x, p.y)))
            })
            .min_by(|a, b| a.2.total_cmp(&b.2));
        let Some((p, here, _)) = closest else {
            continue;
        };
        let ahead = at_time(&resp.path, p.t + 0.5);
        let back = at_time(&resp.path, p.t - 0.5);
        let dir = (ahead.0 - back.0, ahead.1 - back.1);
        let rel = (p.x - here.0, p.y - here.1);
        let cross = dir.0 * rel.1 - dir.1 * rel.0;
        // The obstacle on the left of the path: the path passes it on its right.
        out.insert(o.id.clone(), if cross > 0.0 { -1 } else { 1 });
    }
    out
}

/// What the loop measured, besides its log.
struct Outcome {
    arrived: bool,
    end_time: f64,
    collided: bool,
    min_clearance: f64,
    inside: f64,
    escape_clearance: Option<f64>,
    global_length: f64,
}

fn summarise(log: &[Replan], flown: &[(f64, Xy)], o: Outcome) -> Summary {
    let mut statuses = BTreeMap::new();
    for r in log {
        let name = serde_json::to_value(r.status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        *statuses.entry(name).or_insert(0) += 1;
    }
    let mut last: BTreeMap<&str, i8> = BTreeMap::new();
    let (mut switches, mut forced) = (0, 0);
    for (i, r) in log.iter().enumerate() {
        let on_a_plan = i > 0 && log[i - 1].flew == "plan";
        // A kept answer is the path the vehicle was already flying: whatever side the
        // moved prediction now puts its closest approach on, the vehicle did not turn.
        if on_a_plan && r.continuity == Some(ContinuityKindMsg::Kept) {
            continue;
        }
        let had_to = !on_a_plan
            || matches!(
                r.continuity_cause,
                Some(ContinuityCauseMsg::Unsafe | ContinuityCauseMsg::Unflyable)
            );
        for (id, side) in &r.sides {
            if let Some(before) = last.insert(id, *side)
                && before != *side
            {
                switches += 1;
                forced += usize::from(had_to);
            }
        }
    }
    let mut ms: Vec<f64> = log.iter().map(|r| r.elapsed_ms).collect();
    ms.sort_by(f64::total_cmp);
    let pct = |q: f64| {
        if ms.is_empty() {
            0.0
        } else {
            veer_core::math::percentile(&ms, q)
        }
    };
    Summary {
        arrived: o.arrived,
        end_time_s: o.end_time,
        collided: o.collided,
        min_true_clearance_m: o.min_clearance,
        time_inside_safety_s: o.inside,
        replans: log.len(),
        statuses,
        escapes_flown: log.iter().filter(|r| r.flew == "escape").count(),
        escape_min_true_clearance_m: o.escape_clearance,
        encounters: last.len(),
        side_switches: switches,
        forced_switches: forced,
        flown_length_m: flown.windows(2).map(|w| dist(w[0].1, w[1].1)).sum(),
        global_length_m: o.global_length,
        plan_ms_p50: pct(0.5),
        plan_ms_p99: pct(0.99),
        plan_ms_max: ms.last().copied().unwrap_or(0.0),
    }
}
