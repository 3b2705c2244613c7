//! The closed loop itself: the truth moves, sensors sample it, the core plans from where
//! the vehicle is, the vehicle flies the answer (or its escape) until the next replan.

use std::collections::BTreeMap;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use veer_core::engine::{self, Control};
use veer_core::geo::{
    DEFAULT_LATERAL_ERROR_M, DEFAULT_TIME_ERROR_S, PathVolume, area, path_volumes,
};
use veer_core::math::Vec2;
use veer_core::model::{
    ContinuityCauseMsg, ContinuityKindMsg, ObservationMsg, ObstacleMsg, PathPointMsg, PlanRequest,
    PlanResponse, PlannerMsg, PointMsg, PreviousPlanMsg, StatusMsg, UavMsg, VelocityMsg,
};
use veer_core::validate::Limits;

use super::report::{Replan, Run, Summary};
use super::scenario::SimScenario;
use super::truth::{self, Fix, Truth, Xy, distance};

/// How densely the flown path is checked against the truth, seconds.
pub(super) const CHECK_STEP: f64 = 0.05;
/// A waypoint this close to the vehicle is reached, metres.
pub(super) const REACHED_M: f64 = 1e-6;

/// Runs `s` in closed loop.
pub fn run(s: &SimScenario) -> Result<Run, String> {
    run_with(s, |_| {})
}

/// Runs `s` in closed loop with a client that edits each request before it is sent: the
/// benches' oracles replace the tracks with their own predictions (DESIGN §10). The run
/// records the requests as sent.
pub fn run_with(s: &SimScenario, client: impl Fn(&mut PlanRequest)) -> Result<Run, String> {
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
    let mut volumes = VolumeTally::default();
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
        client(&mut req);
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
        let own = (flew == "plan").then(|| volumes.plan(&path));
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
            let here = at_time(&path, tau);
            if let Some(own) = &own {
                volumes.flown(own, tau, here);
            }
            flown.push((tau, here));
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
            closest_waypoints_m: (resp.status == StatusMsg::Replanned)
                .then(|| {
                    // From the first waypoint on: the start is where the vehicle is.
                    resp.path
                        .windows(2)
                        .skip(1)
                        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
                        .fold(f64::INFINITY, f64::min)
                })
                .filter(|d| d.is_finite()),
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
            volumes,
        },
        s.uav
            .min_waypoint_spacing_m
            .unwrap_or(veer_core::planning::DEFAULT_MIN_WAYPOINT_SPACING_M),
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

pub(super) fn dist(a: Xy, b: Xy) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

pub(super) fn log_position(req: &PlanRequest) -> Xy {
    req.global_path.first().map_or((0.0, 0.0), |p| (p.x, p.y))
}

/// The plan request at `t` from `position`: the rest of the mission, a track of what each
/// sensor has delivered by then (its window's worth), static obstacles as polygons.
pub(super) fn request(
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
                        velocity: f
                            .velocity
                            .zip(sensor.velocity_sigma_m_s)
                            .map(|((x, y), sigma)| VelocityMsg { x, y, sigma }),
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
            min_waypoint_spacing_m: s.uav.min_waypoint_spacing_m,
        },
        tracking: s.tracking,
        planner: Some(planner),
        previous_plan: None,
    }
}

/// Where the timed path is at `t` (held at its ends).
pub(super) fn at_time(path: &[PathPointMsg], t: f64) -> Xy {
    veer_core::model::position_at(path, t).unwrap_or((0.0, 0.0))
}

/// The side on which the answer passes each obstacle it detours around: the sign of the
/// obstacle's predicted position relative to the path's direction where they come closest.
pub(super) fn sides(resp: &PlanResponse) -> BTreeMap<String, i8> {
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
pub(super) struct Outcome {
    arrived: bool,
    end_time: f64,
    collided: bool,
    min_clearance: f64,
    inside: f64,
    escape_clearance: Option<f64>,
    global_length: f64,
    volumes: VolumeTally,
}

/// How the F3548 volumes of the answers hold what the vehicle flies (DESIGN §9.7): each
/// answer's volumes (with the default lateral and time errors) against the points flown on
/// it, the first answer's against every point flown on a plan, and the first answer's
/// area × time against one box in space and time around its path.
#[derive(Debug, Default)]
pub(super) struct VolumeTally {
    first: Option<Vec<PathVolume>>,
    first_vs_extent: Option<f64>,
    /// Points flown on a plan, and of those, inside its own volumes and the first's.
    points: usize,
    in_own: usize,
    in_first: usize,
}

impl VolumeTally {
    /// The volumes of a plan about to be flown (the first one kept).
    fn plan(&mut self, path: &[PathPointMsg]) -> Vec<PathVolume> {
        let timed: Vec<(Vec2, f64)> = path.iter().map(|p| (Vec2::new(p.x, p.y), p.t)).collect();
        let own = path_volumes(&timed, DEFAULT_LATERAL_ERROR_M, DEFAULT_TIME_ERROR_S);
        if self.first.is_none() && !own.is_empty() {
            let cost: f64 = own
                .iter()
                .map(|v| area(&v.outline) * (v.window.end - v.window.start))
                .sum();
            // The smallest box in space and time that holds them all.
            let (lo, hi) = own.iter().flat_map(|v| &v.outline).fold(
                (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
                |(lo, hi), p| (lo.inf(p), hi.sup(p)),
            );
            let (t0, t1) = own
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v.window.start), b.max(v.window.end))
                });
            let side = hi - lo;
            self.first_vs_extent = Some(cost / (side.x * side.y * (t1 - t0)));
            self.first = Some(own.clone());
        }
        own
    }

    /// A point flown on the plan whose volumes are `own`.
    fn flown(&mut self, own: &[PathVolume], t: f64, at: Xy) {
        let held = |vs: &[PathVolume]| {
            vs.iter().any(|v| {
                v.window.start <= t
                    && t <= v.window.end
                    && inside(&v.outline, Vec2::new(at.0, at.1))
            })
        };
        self.points += 1;
        self.in_own += usize::from(held(own));
        self.in_first += usize::from(self.first.as_deref().is_some_and(held));
    }
}

/// Even-odd point in polygon (the simulator's own).
fn inside(ring: &[Vec2], p: Vec2) -> bool {
    let mut odd = false;
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            odd = !odd;
        }
    }
    odd
}

pub(super) fn summarise(log: &[Replan], flown: &[(f64, Xy)], o: Outcome, spacing: f64) -> Summary {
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
        waypoints_too_close: log
            .iter()
            .filter(|r| r.closest_waypoints_m.is_some_and(|d| d < spacing))
            .count(),
        encounters: last.len(),
        side_switches: switches,
        forced_switches: forced,
        flown_length_m: flown.windows(2).map(|w| dist(w[0].1, w[1].1)).sum(),
        global_length_m: o.global_length,
        plan_ms_p50: pct(0.5),
        plan_ms_p99: pct(0.99),
        plan_ms_max: ms.last().copied().unwrap_or(0.0),
        volumes_hold_flown: fraction(o.volumes.in_own, o.volumes.points),
        first_volumes_hold_flown: fraction(o.volumes.in_first, o.volumes.points),
        first_volumes_vs_extent: o.volumes.first_vs_extent,
    }
}

fn fraction(part: usize, whole: usize) -> Option<f64> {
    (whole > 0).then(|| part as f64 / whole as f64)
}
