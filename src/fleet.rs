//! One call that deconflicts a fleet (DESIGN §5.7): the UAVs are planned one after another
//! in priority order, each against the shared obstacles and, as obstacles with an intent,
//! the final paths of the UAVs planned before it.

use std::collections::BTreeSet;
use std::time::Instant;

use rand::RngExt;

use crate::engine::{self, Control};
use crate::error::Error;
use crate::model::{
    FleetPlanRequest, FleetPlanResponse, FleetUavMsg, FleetUavResult, IntentPointMsg, ObstacleMsg,
    PathPoint, PlanRequest, PlanResponse, PlannerMsg, Point, SeparationMsg, StatusMsg,
};
use crate::validate::{self, FieldViolation, Limits, MAX_VIOLATIONS, ValidationError};

/// Sides of the polygon that stands for a UAV planned before: its inscribed circle is the
/// separation it needs, and the polygon overshoots it by 1/cos(π/16) − 1 < 2 % at its corners.
const UAV_POLYGON_SIDES: usize = 16;
/// The smallest inscribed radius of that polygon, metres (two UAVs with no safety distance
/// and no footprint still may not meet).
const MIN_UAV_RADIUS_M: f64 = 0.01;
/// Largest `footprint_radius_m`, metres.
const MAX_FOOTPRINT_M: f64 = 1.0e3;
/// Id prefix of the obstacle that stands for another UAV.
pub const UAV_OBSTACLE_PREFIX: &str = "uav:";

/// Validates and plans a fleet. Without `planner.seed` one is drawn and every UAV is planned
/// with it.
///
/// # Errors
/// [`Error::Invalid`] naming every bad field (`uavs[3].global_path[0]`, `obstacles[2]…`),
/// or the interruption that stopped the plans (deadline, cancellation).
pub fn plan(
    req: &FleetPlanRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<FleetPlanResponse, Error> {
    let started = Instant::now();
    check(req, limits)?;
    let seed = req
        .planner
        .and_then(|p| p.seed)
        .unwrap_or_else(|| rand::rng().random());
    let planner = PlannerMsg {
        seed: Some(seed),
        ..req.planner.unwrap_or_default()
    };
    // The UAVs planned before add one obstacle each to the shared ones.
    let inner = Limits {
        max_obstacles: limits.max_obstacles + limits.max_fleet,
        ..*limits
    };
    let mut order: Vec<usize> = (0..req.uavs.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(req.uavs[i].priority.unwrap_or(0)));
    let mut plans: Vec<Option<(u32, PlanResponse)>> = vec![None; req.uavs.len()];
    let mut flown: Vec<(usize, Vec<IntentPointMsg>)> = Vec::with_capacity(req.uavs.len());
    for (rank, &i) in order.iter().enumerate() {
        if let Some(interrupt) = control.interrupt() {
            return Err(interrupt.into());
        }
        let u = &req.uavs[i];
        let mut obstacles = req.obstacles.clone();
        obstacles.extend(
            flown
                .iter()
                .map(|(j, path)| as_obstacle(&req.uavs[*j], u, path)),
        );
        let resp = engine::plan(&request_for(req, u, obstacles, planner), &inner, control)?;
        flown.push((i, timed_path(&resp, u)));
        plans[i] = Some((u32::try_from(rank).unwrap_or(u32::MAX), resp));
    }
    let mut separations = Vec::new();
    for (x, (a, path_a)) in flown.iter().enumerate() {
        for (b, path_b) in &flown[x + 1..] {
            let (ua, ub) = (&req.uavs[*a], &req.uavs[*b]);
            let closest = closest_approach(path_a, path_b);
            separations.push(SeparationMsg {
                a: ua.id.clone(),
                b: ub.id.clone(),
                min_distance_m: closest.map(|c| c.0),
                t: closest.map(|c| c.1),
                required_m: needs(ua) + needs(ub),
            });
        }
    }
    // The least margin first; pairs never in the air together last.
    let spare = |s: &SeparationMsg| s.min_distance_m.map_or(f64::INFINITY, |d| d - s.required_m);
    separations.sort_by(|p, q| spare(p).total_cmp(&spare(q)));
    let uavs: Vec<FleetUavResult> = req
        .uavs
        .iter()
        .zip(plans)
        .filter_map(|(u, p)| {
            p.map(|(order, plan)| FleetUavResult {
                id: u.id.clone(),
                order,
                plan,
            })
        })
        .collect();
    let deconflicted = separations.iter().all(|s| spare(s) >= -1e-6)
        && uavs.iter().all(|u| u.plan.status != StatusMsg::Infeasible);
    Ok(FleetPlanResponse {
        uavs,
        separations,
        deconflicted,
        seed,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// The separation a UAV brings to every pair: its safety distance and its body's radius.
fn needs(u: &FleetUavMsg) -> f64 {
    u.uav.safety_distance + u.footprint_radius_m.unwrap_or(0.0)
}

/// UAV `u`'s own plan request, with `obstacles`.
fn request_for(
    req: &FleetPlanRequest,
    u: &FleetUavMsg,
    obstacles: Vec<ObstacleMsg>,
    planner: PlannerMsg,
) -> PlanRequest {
    PlanRequest {
        global_path: u.global_path.clone(),
        obstacles,
        wind: req.wind,
        uav: u.uav,
        tracking: req.tracking,
        planner: Some(planner),
        previous_plan: u.previous_plan.clone(),
    }
}

/// The fleet's own checks, then every UAV's request as a plan would check it, each
/// violation named once by its place in the fleet request.
fn check(req: &FleetPlanRequest, limits: &Limits) -> Result<(), ValidationError> {
    let mut violations: Vec<FieldViolation> = Vec::new();
    let mut fail = |field: String, message: String| {
        if violations.len() < MAX_VIOLATIONS
            && !violations
                .iter()
                .any(|v| v.field == field && v.message == message)
        {
            violations.push(FieldViolation { field, message });
        }
    };
    let n = req.uavs.len();
    if n == 0 || n > limits.max_fleet {
        fail(
            "uavs".into(),
            format!(
                "must have between 1 and {} elements, got {n}",
                limits.max_fleet
            ),
        );
        return Err(ValidationError {
            violations: std::mem::take(&mut violations),
        });
    }
    let shared: BTreeSet<&str> = req
        .obstacles
        .iter()
        .filter_map(|o| o.id.as_deref())
        .collect();
    let mut seen = BTreeSet::new();
    for (i, u) in req.uavs.iter().enumerate() {
        if u.id.is_empty() || u.id.len() > 120 {
            fail(format!("uavs[{i}].id"), "must be 1 to 120 bytes".into());
        } else if !seen.insert(u.id.as_str()) {
            fail(format!("uavs[{i}].id"), format!("duplicate id {:?}", u.id));
        } else if shared.contains(format!("{UAV_OBSTACLE_PREFIX}{}", u.id).as_str()) {
            fail(
                format!("uavs[{i}].id"),
                format!(
                    "an obstacle is called {UAV_OBSTACLE_PREFIX}{}, the name this UAV takes as an obstacle",
                    u.id
                ),
            );
        }
        if let Some(f) = u.footprint_radius_m
            && !(f.is_finite() && (0.0..=MAX_FOOTPRINT_M).contains(&f))
        {
            fail(
                format!("uavs[{i}].footprint_radius_m"),
                format!("must be within [0, {MAX_FOOTPRINT_M}], got {f}"),
            );
        }
        let alone = request_for(
            req,
            u,
            req.obstacles.clone(),
            req.planner.unwrap_or_default(),
        );
        if let Err(e) = validate::plan_input(&alone, limits) {
            for v in e.violations {
                let own = ["global_path", "uav", "previous_plan"]
                    .iter()
                    .any(|p| v.field.starts_with(p));
                let field = if own {
                    format!("uavs[{i}].{}", v.field)
                } else {
                    v.field
                };
                fail(field, v.message);
            }
        }
    }
    if violations.is_empty() {
        Ok(())
    } else {
        Err(ValidationError { violations })
    }
}

/// Where UAV `u` will be, as veer answered it: its path, or the escape of an `infeasible`
/// answer (what the README tells it to fly), or else its global path at its airspeed (what it
/// flies without a new plan). Times strictly increase; at least two points.
fn timed_path(resp: &PlanResponse, u: &FleetUavMsg) -> Vec<IntentPointMsg> {
    let from = |path: &[PathPoint]| -> Vec<IntentPointMsg> {
        path.iter()
            .map(|p| IntentPointMsg {
                x: p.x,
                y: p.y,
                t: p.t,
            })
            .collect()
    };
    let mut points = if !resp.path.is_empty() {
        from(&resp.path)
    } else if let Some(e) = resp.escape.as_ref().filter(|e| !e.path.is_empty()) {
        from(&e.path)
    } else {
        let mut t = u.uav.start_time.unwrap_or(0.0);
        let mut prev: Option<Point> = None;
        u.global_path
            .iter()
            .map(|p| {
                if let Some(q) = prev {
                    t += (p.x - q.x).hypot(p.y - q.y) / u.uav.speed;
                }
                prev = Some(*p);
                IntentPointMsg { x: p.x, y: p.y, t }
            })
            .collect()
    };
    points.dedup_by(|b, a| b.t <= a.t);
    if points.len() == 1 {
        let p = points[0];
        points.push(IntentPointMsg { t: p.t + 1.0, ..p });
    }
    points
}

/// UAV `earlier`, planned before, as an obstacle for `later`: a polygon about its path whose
/// inscribed circle is `earlier`'s safety distance plus both footprints, so that `later`
/// keeping its own safety distance from it keeps the pair's required separation.
fn as_obstacle(earlier: &FleetUavMsg, later: &FleetUavMsg, path: &[IntentPointMsg]) -> ObstacleMsg {
    let inscribed = (earlier.uav.safety_distance
        + earlier.footprint_radius_m.unwrap_or(0.0)
        + later.footprint_radius_m.unwrap_or(0.0))
    .max(MIN_UAV_RADIUS_M);
    let n = UAV_POLYGON_SIDES as f64;
    let circumscribed = inscribed / (std::f64::consts::PI / n).cos();
    let polygon = (0..UAV_POLYGON_SIDES)
        .map(|k| {
            let a = std::f64::consts::TAU * (k as f64 + 0.5) / n;
            Point {
                x: circumscribed * a.cos(),
                y: circumscribed * a.sin(),
            }
        })
        .collect();
    ObstacleMsg {
        id: Some(format!("{UAV_OBSTACLE_PREFIX}{}", earlier.id)),
        polygon,
        intent: path.to_vec(),
        ..ObstacleMsg::default()
    }
}

/// Where `p` is at `t`: interpolated in time, held at its ends.
fn at(p: &[IntentPointMsg], t: f64) -> (f64, f64) {
    let (first, last) = (p[0], p[p.len() - 1]);
    if t <= first.t {
        return (first.x, first.y);
    }
    if t >= last.t {
        return (last.x, last.y);
    }
    let i = p.partition_point(|q| q.t <= t).clamp(1, p.len() - 1);
    let (a, b) = (p[i - 1], p[i]);
    let f = (t - a.t) / (b.t - a.t);
    (a.x + f * (b.x - a.x), a.y + f * (b.y - a.y))
}

/// The smallest distance between two timed paths while both are flown (from the later
/// start to the earlier arrival: before its start a UAV is on its pad, after its arrival it
/// is done) and when; `None` when the flights do not overlap. Between consecutive times of
/// either path both move in straight lines, so each stretch's minimum has a closed form.
#[must_use]
pub fn closest_approach(a: &[IntentPointMsg], b: &[IntentPointMsg]) -> Option<(f64, f64)> {
    let (first, last) = (a[0].t.max(b[0].t), a[a.len() - 1].t.min(b[b.len() - 1].t));
    if first > last {
        return None;
    }
    let mut times: Vec<f64> = a
        .iter()
        .chain(b)
        .map(|p| p.t)
        .filter(|t| (first..=last).contains(t))
        .chain([first, last])
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let gap = |t: f64| {
        let (p, q) = (at(a, t), at(b, t));
        (p.0 - q.0, p.1 - q.1)
    };
    let mut best = (f64::INFINITY, times.first().copied().unwrap_or(0.0));
    for t in &times {
        let d = gap(*t);
        let dist = d.0.hypot(d.1);
        if dist < best.0 {
            best = (dist, *t);
        }
    }
    for w in times.windows(2) {
        let (d0, d1) = (gap(w[0]), gap(w[1]));
        let v = (d1.0 - d0.0, d1.1 - d0.1);
        let vv = v.0 * v.0 + v.1 * v.1;
        if vv > 0.0 {
            let f = (-(d0.0 * v.0 + d0.1 * v.1) / vv).clamp(0.0, 1.0);
            let dist = (d0.0 + f * v.0).hypot(d0.1 + f * v.1);
            if dist < best.0 {
                best = (dist, w[0] + f * (w[1] - w[0]));
            }
        }
    }
    Some(best)
}
