//! One call that deconflicts a fleet (DESIGN §5.7): the UAVs are planned one after another
//! in priority order, each against the shared obstacles and, as obstacles with an intent,
//! the final paths of the UAVs planned before it.

use std::collections::BTreeSet;
use std::time::Instant;

use rand::RngExt;

use crate::engine::{self, Control};
use crate::error::Error;
use crate::geometry::polyline::position_at_time;
use crate::math::Vec2;
use crate::model::{
    FleetPlanRequest, FleetPlanResponse, FleetUavMsg, FleetUavResultMsg, IntentPointMsg,
    ObstacleMsg, PathPointMsg, PlanRequest, PlanResponse, PlannerMsg, PointMsg, SeparationMsg,
    StatusMsg,
};
use crate::validate::{self, Limits, ValidationError, Violations};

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

/// One UAV as the fleet planner sees it: its id, its place in the order, and its own plan
/// request with the obstacles it avoids (the UAVs planned before it are added to them).
#[derive(Debug, Clone)]
pub struct Member {
    /// The caller's id, unique in the fleet.
    pub id: String,
    /// Higher plans first; ties in member order.
    pub priority: i64,
    /// The radius of its body, metres.
    pub footprint_m: f64,
    /// Its plan request, already checked.
    pub request: PlanRequest,
}

/// What planning a fleet's members gave.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Per member, in member order: its place in the planning order and its plan.
    pub plans: Vec<(u32, PlanResponse)>,
    /// Every pair's closest approach, the least spare separation first.
    pub separations: Vec<SeparationMsg>,
    /// Whether every pair keeps its required separation and no member is `infeasible`.
    pub deconflicted: bool,
}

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
    let seed = seed_of(req.planner);
    let planner = PlannerMsg {
        seed: Some(seed),
        ..req.planner.unwrap_or_default()
    };
    let members: Vec<Member> = req
        .uavs
        .iter()
        .map(|u| Member {
            id: u.id.clone(),
            priority: u.priority.unwrap_or(0),
            footprint_m: u.footprint_radius_m.unwrap_or(0.0),
            request: request_for(req, u, req.obstacles.clone(), planner),
        })
        .collect();
    let outcome = plan_members(&members, &|_, _| None, limits, control)?;
    let uavs = members
        .into_iter()
        .zip(outcome.plans)
        .map(|(m, (order, plan))| FleetUavResultMsg {
            id: m.id,
            order,
            plan,
        })
        .collect();
    Ok(FleetPlanResponse {
        uavs,
        separations: outcome.separations,
        deconflicted: outcome.deconflicted,
        seed,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// The request's seed, or a fresh one: every member is planned with the same.
#[must_use]
pub fn seed_of(planner: Option<PlannerMsg>) -> u64 {
    planner
        .and_then(|p| p.seed)
        .unwrap_or_else(|| rand::rng().random())
}

/// Plans checked members in priority order, each against its own obstacles and the final
/// paths of the members planned before it, and measures every pair. `apart(a, b)` says why
/// members `a` and `b` cannot meet whatever their paths (the geographic front end's altitude
/// bands): such a pair is neither planned against each other nor required to keep apart.
///
/// # Errors
/// The interruption that stopped the plans (deadline, cancellation), or a plan's own error.
pub fn plan_members(
    members: &[Member],
    apart: &dyn Fn(usize, usize) -> Option<String>,
    limits: &Limits,
    control: Control<'_>,
) -> Result<Outcome, Error> {
    // The members planned before add one obstacle each to a member's own.
    let inner = Limits {
        max_obstacles: limits.max_obstacles + limits.max_fleet,
        ..*limits
    };
    let mut order: Vec<usize> = (0..members.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(members[i].priority));
    let mut plans: Vec<Option<(u32, PlanResponse)>> = vec![None; members.len()];
    let mut flown: Vec<(usize, Vec<IntentPointMsg>)> = Vec::with_capacity(members.len());
    for (rank, &i) in order.iter().enumerate() {
        if let Some(interrupt) = control.interrupt() {
            return Err(interrupt.into());
        }
        let m = &members[i];
        let mut req = m.request.clone();
        req.obstacles.extend(
            flown
                .iter()
                .filter(|(j, _)| apart(*j, i).is_none())
                .map(|(j, path)| as_obstacle(&members[*j], m, path)),
        );
        let resp = engine::plan(&req, &inner, control)?;
        flown.push((i, timed_path(&resp, &m.request)));
        plans[i] = Some((u32::try_from(rank).unwrap_or(u32::MAX), resp));
    }
    let mut separations = Vec::new();
    for (x, (a, path_a)) in flown.iter().enumerate() {
        for (b, path_b) in &flown[x + 1..] {
            let (ma, mb) = (&members[*a], &members[*b]);
            let closest = closest_approach(path_a, path_b);
            separations.push(SeparationMsg {
                a: ma.id.clone(),
                b: mb.id.clone(),
                min_distance_m: closest.map(|c| c.0),
                t: closest.map(|c| c.1),
                required_m: needs(ma) + needs(mb),
                clear_by_altitude: apart(*a, *b),
            });
        }
    }
    // The least margin first; pairs that cannot meet last.
    let spare = |s: &SeparationMsg| match (s.min_distance_m, &s.clear_by_altitude) {
        (Some(d), None) => d - s.required_m,
        _ => f64::INFINITY,
    };
    separations.sort_by(|p, q| spare(p).total_cmp(&spare(q)));
    let plans: Vec<(u32, PlanResponse)> = plans.into_iter().flatten().collect();
    let deconflicted = separations.iter().all(|s| spare(s) >= -1e-6)
        && plans.iter().all(|(_, p)| p.status != StatusMsg::Infeasible);
    Ok(Outcome {
        plans,
        separations,
        deconflicted,
    })
}

/// The separation a member brings to every pair: its safety distance and its body's radius.
fn needs(m: &Member) -> f64 {
    m.request.uav.safety_distance + m.footprint_m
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

/// The fleet's own checks, then every UAV's request as a plan would check it.
fn check(req: &FleetPlanRequest, limits: &Limits) -> Result<(), ValidationError> {
    let mut checker = FleetChecker::new(req.obstacles.iter().filter_map(|o| o.id.as_deref()));
    if !checker.size(req.uavs.len(), limits) {
        return checker.finish();
    }
    for (i, u) in req.uavs.iter().enumerate() {
        checker.uav(i, &u.id, u.footprint_radius_m);
        let alone = request_for(
            req,
            u,
            req.obstacles.clone(),
            req.planner.unwrap_or_default(),
        );
        if let Err(e) = validate::plan_input(&alone, limits) {
            checker.member(i, e, &["global_path", "uav", "previous_plan"]);
        }
    }
    checker.finish()
}

/// Collects a fleet request's violations in request order, each named once by its place in
/// the fleet request (a shared obstacle's fault is found once per UAV and reported once).
#[derive(Debug, Default)]
pub struct FleetChecker {
    violations: Violations,
    /// The ids seen so far.
    seen: BTreeSet<String>,
    /// The shared obstacles' ids.
    obstacle_ids: BTreeSet<String>,
}

impl FleetChecker {
    /// A checker for a fleet whose shared obstacles have `obstacle_ids`.
    pub fn new<'a>(obstacle_ids: impl Iterator<Item = &'a str>) -> Self {
        FleetChecker {
            obstacle_ids: obstacle_ids.map(str::to_owned).collect(),
            ..FleetChecker::default()
        }
    }

    /// Adds a violation unless it is there already.
    pub fn fail(&mut self, field: String, message: String) {
        self.violations.fail_once(field, message);
    }

    /// The fleet's size: false when it is out of bounds (and said so), when nothing else is
    /// worth checking.
    pub fn size(&mut self, n: usize, limits: &Limits) -> bool {
        let ok = (1..=limits.max_fleet).contains(&n);
        if !ok {
            self.fail(
                "uavs".into(),
                format!(
                    "must have between 1 and {} elements, got {n}",
                    limits.max_fleet
                ),
            );
        }
        ok
    }

    /// UAV `i`'s fleet fields: its id is unique and not taken as a UAV's obstacle name by a
    /// shared obstacle, its footprint in bounds.
    pub fn uav(&mut self, i: usize, id: &str, footprint: Option<f64>) {
        if id.is_empty() || id.len() > 120 {
            self.fail(format!("uavs[{i}].id"), "must be 1 to 120 bytes".into());
        } else if !self.seen.insert(id.to_owned()) {
            self.fail(format!("uavs[{i}].id"), format!("duplicate id {id:?}"));
        } else if self
            .obstacle_ids
            .contains(&format!("{UAV_OBSTACLE_PREFIX}{id}"))
        {
            self.fail(
                format!("uavs[{i}].id"),
                format!(
                    "an obstacle is called {UAV_OBSTACLE_PREFIX}{id}, the name this UAV takes as an obstacle"
                ),
            );
        }
        if let Some(f) = footprint
            && !(f.is_finite() && (0.0..=MAX_FOOTPRINT_M).contains(&f))
        {
            self.fail(
                format!("uavs[{i}].footprint_radius_m"),
                format!("must be within [0, {MAX_FOOTPRINT_M}], got {f}"),
            );
        }
    }

    /// UAV `i`'s request's violations: those of its own fields (`own`, the prefixes of the
    /// fields a fleet UAV carries) under `uavs[i].`, the shared ones as they are.
    pub fn member(&mut self, i: usize, e: ValidationError, own: &[&str]) {
        for v in e.violations {
            let field = if own.iter().any(|p| v.field.starts_with(p)) {
                format!("uavs[{i}].{}", v.field)
            } else {
                v.field
            };
            self.fail(field, v.message);
        }
    }

    /// Ok when nothing was found.
    ///
    /// # Errors
    /// Every violation found.
    pub fn finish(self) -> Result<(), ValidationError> {
        self.violations.finish(())
    }
}

/// Where UAV `u` will be, as veer answered it: its path, or the escape of an `infeasible`
/// answer (what the README tells it to fly), or else its global path at its airspeed (what it
/// flies without a new plan). Times strictly increase; at least two points.
fn timed_path(resp: &PlanResponse, u: &PlanRequest) -> Vec<IntentPointMsg> {
    let from = |path: &[PathPointMsg]| -> Vec<IntentPointMsg> {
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
        let mut prev: Option<PointMsg> = None;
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
fn as_obstacle(earlier: &Member, later: &Member, path: &[IntentPointMsg]) -> ObstacleMsg {
    let inscribed = (earlier.request.uav.safety_distance + earlier.footprint_m + later.footprint_m)
        .max(MIN_UAV_RADIUS_M);
    let n = UAV_POLYGON_SIDES as f64;
    let circumscribed = inscribed / (std::f64::consts::PI / n).cos();
    let polygon = (0..UAV_POLYGON_SIDES)
        .map(|k| {
            let a = std::f64::consts::TAU * (k as f64 + 0.5) / n;
            PointMsg {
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

/// Where `p` (not empty) is at `t`: interpolated in time, held at its ends.
fn at(p: &[IntentPointMsg], t: f64) -> (f64, f64) {
    position_at_time(p, t, |q| q.t, |q| Vec2::new(q.x, q.y)).map_or((0.0, 0.0), |q| (q.x, q.y))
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
