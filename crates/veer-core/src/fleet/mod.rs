//! One call that deconflicts a fleet (DESIGN §5.7): every UAV is planned alone against the
//! shared obstacles, in parallel; then, in priority order, only those whose paths come too
//! close to a UAV planned before them are planned again, against the final paths of the UAVs
//! they meet as obstacles with an intent; one that no detour keeps apart and that may
//! leave later or fly slower is tried so, the least added arrival time first.

mod approach;
mod traffic;

use std::collections::BTreeSet;
use std::time::Instant;

use rand::RngExt;
use rayon::prelude::*;

use self::approach::with_hold;
pub use self::approach::{closest_approach, closest_between, closest_to_held, timed_path};
pub use self::traffic::Traffic;
use crate::engine::{self, Control};
use crate::error::Error;
use crate::model::{
    FleetPlanRequest, FleetPlanResponse, FleetUavMsg, FleetUavResultMsg, IntentPointMsg,
    ObstacleMsg, PlanRequest, PlanResponse, PlannerMsg, PointMsg, SeparationMsg, StatusMsg,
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
/// How much closer than the separation it needs a UAV's path may come to one planned before
/// it before it is planned again, metres: more than the k·σ a known intent is given
/// (centimetres), so that a path the planner would change is never kept.
const CONFLICT_SLACK_M: f64 = 0.5;
/// A UAV planned again is planned against the UAVs it meets and those whose paths come
/// within this much more than that of its own, metres: the detour then sees its neighbours
/// instead of finding them one round at a time.
const NEIGHBOURHOOD_M: f64 = 30.0;
/// Pairs whose paths come within this much more than their separation while both fly are
/// reported, metres; the others are clear by at least that much.
pub const REPORT_M: f64 = 100.0;
/// How many later departures, and how many lower speeds, a member with [`Leeway`] is tried
/// at, evenly spaced up to its bound: enough to find a gap in the traffic a few seconds
/// wide, few enough that a member no retiming mends costs at most this many plans twice.
const RETIMINGS: usize = 8;
/// Largest `max_delay_s`, seconds: an hour's ground hold.
pub const MAX_DELAY_S: f64 = 3600.0;
/// Smallest `min_speed`, m/s: the slowest airspeed any UAV is planned at.
pub use crate::validate::MIN_SPEED;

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
    /// What it may give up in time when no detour keeps it apart.
    pub leeway: Leeway,
}

/// How a member may be retimed when no detour keeps its separation (DESIGN §5.7): a later
/// departure, as UTM's ground holds, and a lower speed. None of either: it is not retimed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Leeway {
    /// How much later than its start time it may leave, seconds.
    pub max_delay_s: Option<f64>,
    /// The slowest it may fly, m/s.
    pub min_speed: Option<f64>,
}

/// What a member's answer was given instead of its own start time or speed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Retiming {
    /// Its later departure, seconds.
    pub delay_s: Option<f64>,
    /// Its lower speed, m/s.
    pub speed: Option<f64>,
}

impl Retiming {
    /// `request` retimed: its start time later by the delay, its speed the lower one.
    fn apply(self, request: &PlanRequest) -> PlanRequest {
        let mut out = request.clone();
        if let Some(d) = self.delay_s {
            out.uav.start_time = Some(request.uav.start_time.unwrap_or(0.0) + d);
        }
        if let Some(v) = self.speed {
            out.uav.speed = v;
        }
        out
    }
}

/// What planning a fleet's members gave.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Per member, in member order: its place in the planning order and its plan.
    pub plans: Vec<(u32, PlanResponse)>,
    /// Per member, in member order: the departure or speed its plan was given.
    pub retimings: Vec<Retiming>,
    /// The closest approach of every pair that comes within [`REPORT_M`] of its
    /// separation, the least spare separation first.
    pub separations: Vec<SeparationMsg>,
    /// Whether every pair keeps its required separation and no member is `infeasible`.
    pub deconflicted: bool,
    /// Per member, in member order: the members planned before it whose paths came near
    /// its own, in planning order.
    pub neighbours: Vec<Vec<Neighbour>>,
}

/// A member planned before another whose path came near the other's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Neighbour {
    /// Its place in member order.
    pub member: usize,
    /// Whether the other was planned against its path (it came too close to the other's
    /// plan alone, or to a detour from it, or near one that did).
    pub planned_against: bool,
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
            leeway: Leeway {
                max_delay_s: u.max_delay_s,
                min_speed: u.min_speed,
            },
        })
        .collect();
    let outcome = plan_members(&members, &|_, _| None, limits, control)?;
    let uavs = members
        .into_iter()
        .zip(outcome.plans)
        .zip(outcome.retimings)
        .map(|((m, (order, plan)), r)| FleetUavResultMsg {
            id: m.id,
            order,
            plan,
            delay_s: r.delay_s,
            speed: r.speed,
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

/// Plans checked members (DESIGN §5.7): every one alone against its own obstacles, in
/// parallel; then, in priority order, each whose path comes too close to a member planned
/// before it again, against those members' final paths (and, where that leaves it too close
/// or `infeasible` and it has [`Leeway`], retimed); then measures every pair that comes
/// near. `apart(a, b)` says why members `a` and `b` cannot meet whatever their paths (the
/// geographic front end's altitude bands): such a pair is neither planned against each other
/// nor required to keep apart.
///
/// The second step is sequential: a member's plan depends on the final paths of the members
/// before it that it meets.
///
/// # Errors
/// The interruption that stopped the plans (deadline, cancellation), or a plan's own error.
pub fn plan_members(
    members: &[Member],
    apart: &(dyn Fn(usize, usize) -> Option<String> + Sync),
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
    let mut rank = vec![0u32; members.len()];
    for (r, &i) in order.iter().enumerate() {
        rank[i] = u32::try_from(r).unwrap_or(u32::MAX);
    }
    let fleet = Fleet {
        members,
        apart,
        limits: &inner,
        control,
        widest: members.iter().map(needs).fold(0.0, f64::max),
        rank: &rank,
    };
    let mut alone: Vec<Option<PlanResponse>> = members
        .par_iter()
        .map(|m| engine::plan(&m.request, &inner, control).map(Some))
        .collect::<Result<_, _>>()?;
    let mut finals: Vec<Option<Vec<IntentPointMsg>>> = vec![None; members.len()];
    let mut final_traffic = Traffic::default();
    let mut settled: Vec<Option<Settled>> = vec![None; members.len()];
    for &i in &order {
        if let Some(interrupt) = control.interrupt() {
            return Err(interrupt.into());
        }
        let view = View {
            traffic: &final_traffic,
            paths: &finals,
        };
        let Some(plan) = alone[i].take() else {
            continue;
        };
        let s = fleet.settle(i, plan, &view)?;
        let path = timed_path(&s.plan, s.request.as_ref().unwrap_or(&members[i].request));
        final_traffic.insert(i, &path);
        finals[i] = Some(path);
        settled[i] = Some(s);
    }
    let paths: Vec<Vec<IntentPointMsg>> = finals.into_iter().flatten().collect();
    let separations = fleet.separations(&paths);
    let settled: Vec<Settled> = settled.into_iter().flatten().collect();
    let deconflicted = separations.iter().all(|s| spare(s) >= -1e-6)
        && settled
            .iter()
            .all(|s| s.plan.status != StatusMsg::Infeasible);
    let retimings = settled.iter().map(|s| s.retiming).collect();
    let (plans, neighbours) = settled
        .into_iter()
        .zip(rank)
        .map(|(s, r)| ((r, s.plan), s.neighbours))
        .unzip();
    Ok(Outcome {
        plans,
        retimings,
        separations,
        deconflicted,
        neighbours,
    })
}

/// A pair's spare separation; infinite for pairs that cannot meet.
fn spare(s: &SeparationMsg) -> f64 {
    match (s.min_distance_m, &s.clear_by_altitude) {
        (Some(d), None) => d - s.required_m,
        _ => f64::INFINITY,
    }
}

/// One member's final plan and the members planned before it whose paths came near its own.
#[derive(Debug, Clone)]
struct Settled {
    plan: PlanResponse,
    neighbours: Vec<Neighbour>,
    /// What its plan was given instead of its own start time or speed.
    retiming: Retiming,
    /// The request retimed, when it was.
    request: Option<PlanRequest>,
}

/// The final paths of the members settled so far, indexed.
struct View<'a> {
    traffic: &'a Traffic,
    paths: &'a [Option<Vec<IntentPointMsg>>],
}

impl View<'_> {
    /// Member `j`'s final path (empty before it is settled).
    fn path(&self, j: usize) -> &[IntentPointMsg] {
        self.paths[j].as_deref().unwrap_or(&[])
    }
}

/// The fleet being planned and what every member's plan shares.
struct Fleet<'a> {
    members: &'a [Member],
    apart: &'a (dyn Fn(usize, usize) -> Option<String> + Sync),
    limits: &'a Limits,
    control: Control<'a>,
    /// The largest separation a member brings to a pair.
    widest: f64,
    /// Each member's place in the planning order.
    rank: &'a [u32],
}

impl Fleet<'_> {
    /// The members before `i` whose final paths come near `plan`'s path (with the wait at its
    /// goal), and by how much each is further than `i` must keep (negative: too close); the
    /// members that cannot meet `i` are among the first, not the second.
    fn look(
        &self,
        i: usize,
        request: &PlanRequest,
        plan: &PlanResponse,
        view: &View<'_>,
    ) -> (BTreeSet<usize>, Vec<(usize, f64)>) {
        let m = &self.members[i];
        let own = with_hold(timed_path(plan, request), plan.safety.hold_after_arrival_s);
        let reach = needs(m) + self.limit(i, self.widest) + NEIGHBOURHOOD_M;
        let hits: BTreeSet<usize> = view
            .traffic
            .near(&own, reach)
            .into_iter()
            .filter(|&j| self.rank[j] < self.rank[i])
            .collect();
        let near = hits
            .iter()
            .copied()
            .filter(|&j| (self.apart)(j, i).is_none())
            .filter_map(|j| {
                let (d, _) = closest_to_held(&own, view.path(j))?;
                Some((j, d - self.limit(i, needs(&self.members[j]))))
            })
            .collect();
        (hits, near)
    }

    /// Member `i`'s final plan, from its plan alone ([`Fleet::detour`]); when that leaves it
    /// `infeasible` or closer than a pair's separation to a member before it while both fly,
    /// and it has [`Leeway`], the first of its retimings, the least added arrival time first,
    /// whose detour does neither (none: the plan as it was).
    fn settle(&self, i: usize, plan: PlanResponse, view: &View<'_>) -> Result<Settled, Error> {
        let m = &self.members[i];
        let first = self.detour(i, &m.request, plan, view)?;
        if m.leeway == Leeway::default() || !self.unresolved(i, &m.request, &first.plan, view) {
            return Ok(first);
        }
        for retiming in retimings(m, first.plan.global_length) {
            let request = retiming.apply(&m.request);
            // A retiming the planner refuses (a speed the wind outruns, a start time out of
            // range) is not a way out.
            let settled = match engine::plan(&request, self.limits, self.control)
                .and_then(|plan| self.detour(i, &request, plan, view))
            {
                Err(Error::Invalid(_)) => continue,
                other => other?,
            };
            if !self.unresolved(i, &request, &settled.plan, view) {
                return Ok(Settled {
                    retiming,
                    request: Some(request),
                    ..settled
                });
            }
        }
        Ok(first)
    }

    /// Whether member `i`'s `plan` is `infeasible` or comes closer than a pair's separation to
    /// a member settled before it while both fly: what [`Fleet::separations`] would find.
    fn unresolved(
        &self,
        i: usize,
        request: &PlanRequest,
        plan: &PlanResponse,
        view: &View<'_>,
    ) -> bool {
        if plan.status == StatusMsg::Infeasible {
            return true;
        }
        let m = &self.members[i];
        let own = timed_path(plan, request);
        view.traffic
            .near(&own, needs(m) + self.widest)
            .into_iter()
            .filter(|&j| self.rank[j] < self.rank[i] && (self.apart)(j, i).is_none())
            .any(|j| {
                closest_approach(&own, view.path(j))
                    .is_some_and(|(d, _)| d < needs(m) + needs(&self.members[j]) - 1e-6)
            })
    }

    /// Member `i`'s plan for `request`, from its plan alone: while its path (with the wait at
    /// its goal) comes closer than it must to the final path of a member planned before it,
    /// it is planned again against those members and the ones near them. Each round adds at
    /// least one member, so it ends; a member it was planned against and still meets (no
    /// detour kept it, or the meeting lies beyond the horizon) adds none.
    fn detour(
        &self,
        i: usize,
        request: &PlanRequest,
        mut plan: PlanResponse,
        view: &View<'_>,
    ) -> Result<Settled, Error> {
        let m = &self.members[i];
        let mut against: Vec<usize> = Vec::new();
        loop {
            let (hits, near) = self.look(i, request, &plan, view);
            let meets = near
                .iter()
                .any(|&(j, excess)| excess < 0.0 && !against.contains(&j));
            if !meets {
                let mut neighbours: Vec<Neighbour> = hits
                    .into_iter()
                    .chain(against.iter().copied())
                    .collect::<BTreeSet<usize>>()
                    .into_iter()
                    .map(|j| Neighbour {
                        member: j,
                        planned_against: against.contains(&j),
                    })
                    .collect();
                neighbours.sort_by_key(|n| self.rank[n.member]);
                return Ok(Settled {
                    plan,
                    neighbours,
                    retiming: Retiming::default(),
                    request: None,
                });
            }
            against.extend(
                near.iter()
                    .filter(|&&(j, excess)| excess < NEIGHBOURHOOD_M && !against.contains(&j))
                    .map(|&(j, _)| j)
                    .collect::<Vec<_>>(),
            );
            against.sort_by_key(|&j| self.rank[j]);
            let mut req = request.clone();
            req.obstacles.extend(
                against
                    .iter()
                    .map(|&j| as_obstacle(&self.members[j], m, view.path(j))),
            );
            plan = engine::plan(&req, self.limits, self.control)?;
        }
    }

    /// How close member `i`'s path may come to the path of a member that brings `other` to
    /// the pair before `i`'s plan has to change: `i` keeps its safety distance from the other's
    /// polygon (§5.7), whose corners lie 1/cos(π/16) out, and a slack for the margin k·σ an
    /// intent is given.
    fn limit(&self, i: usize, other: f64) -> f64 {
        let m = &self.members[i];
        let inscribed = (other + m.footprint_m).max(MIN_UAV_RADIUS_M);
        m.request.uav.safety_distance
            + inscribed / (std::f64::consts::PI / UAV_POLYGON_SIDES as f64).cos()
            + CONFLICT_SLACK_M
    }

    /// Every pair whose final paths come within [`REPORT_M`] of the separation it needs
    /// while both fly, the least spare first; pairs that cannot meet last.
    fn separations(&self, paths: &[Vec<IntentPointMsg>]) -> Vec<SeparationMsg> {
        let traffic = Traffic::of(paths.iter().enumerate().map(|(i, p)| (i, p.as_slice())));
        let mut separations: Vec<SeparationMsg> = paths
            .par_iter()
            .enumerate()
            .flat_map_iter(|(a, path_a)| {
                let ma = &self.members[a];
                traffic
                    .near(path_a, needs(ma) + self.widest + REPORT_M)
                    .into_iter()
                    .filter(move |&b| b > a)
                    .filter_map(move |b| {
                        let mb = &self.members[b];
                        let required_m = needs(ma) + needs(mb);
                        let (d, t) = closest_approach(path_a, &paths[b])?;
                        (d < required_m + REPORT_M).then(|| SeparationMsg {
                            a: ma.id.clone(),
                            b: mb.id.clone(),
                            min_distance_m: Some(d),
                            t: Some(t),
                            required_m,
                            clear_by_altitude: (self.apart)(a, b),
                        })
                    })
            })
            .collect();
        separations.sort_by(|p, q| spare(p).total_cmp(&spare(q)));
        separations
    }
}

/// The separation a member brings to every pair: its safety distance and its body's radius.
fn needs(m: &Member) -> f64 {
    m.request.uav.safety_distance + m.footprint_m
}

/// Member `m`'s retimings within its [`Leeway`]: [`RETIMINGS`] delays up to `max_delay_s`
/// and as many speeds down to `min_speed`, the least added arrival time first (a delay adds
/// itself; a speed `v` adds `L/v − L/v₀` over its global path's `length` `L`).
fn retimings(m: &Member, length: f64) -> Vec<Retiming> {
    let steps = (1..=RETIMINGS).map(|k| k as f64 / RETIMINGS as f64);
    let v0 = m.request.uav.speed;
    let mut out: Vec<(f64, Retiming)> = Vec::new();
    if let Some(max) = m.leeway.max_delay_s.filter(|&d| d > 0.0) {
        out.extend(steps.clone().map(|f| {
            let d = max * f;
            (
                d,
                Retiming {
                    delay_s: Some(d),
                    speed: None,
                },
            )
        }));
    }
    if let Some(min) = m.leeway.min_speed.filter(|&v| v < v0) {
        out.extend(steps.map(|f| {
            let v = v0 - (v0 - min) * f;
            (
                length / v - length / v0,
                Retiming {
                    delay_s: None,
                    speed: Some(v),
                },
            )
        }));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter().map(|(_, r)| r).collect()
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
        checker.leeway(
            i,
            Leeway {
                max_delay_s: u.max_delay_s,
                min_speed: u.min_speed,
            },
            u.uav.speed,
            u.previous_plan.is_some(),
        );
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

    /// UAV `i`'s [`Leeway`], for a UAV of `speed` that is or is not `flying` a previous
    /// plan: a delay within [0, [`MAX_DELAY_S`]] and only on the ground, a lowest speed
    /// within [[`MIN_SPEED`], `speed`].
    pub fn leeway(&mut self, i: usize, leeway: Leeway, speed: f64, flying: bool) {
        if let Some(d) = leeway.max_delay_s {
            if !(d.is_finite() && (0.0..=MAX_DELAY_S).contains(&d)) {
                self.fail(
                    format!("uavs[{i}].max_delay_s"),
                    format!("must be within [0, {MAX_DELAY_S}], got {d}"),
                );
            } else if flying {
                self.fail(
                    format!("uavs[{i}].max_delay_s"),
                    "a UAV flying its previous plan cannot be held on the ground".into(),
                );
            }
        }
        if let Some(v) = leeway.min_speed {
            let top = if speed.is_finite() { speed } else { f64::MAX };
            if !(v.is_finite() && v >= MIN_SPEED && v <= top) {
                self.fail(
                    format!("uavs[{i}].min_speed"),
                    format!("must be within [{MIN_SPEED}, uav.speed = {speed}], got {v}"),
                );
            }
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
