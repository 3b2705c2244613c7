//! Geographic fleets (DESIGN §5.7, §9): every UAV converted as a geographic request in one
//! frame and one epoch, so that each sees the shared obstacles through its own altitude
//! band, then planned by the fleet core; two UAVs whose bands keep them apart are not planned
//! against each other.

use std::time::Instant;

use super::context::Context;
use super::model::{
    AltitudeBandMsg, GeoFleetPlanRequest, GeoFleetPlanResponse, GeoFleetUavMsg,
    GeoFleetUavResultMsg, GeoObstacleResultMsg, GeoPlanRequest, GeoPositionMsg,
};
use super::request_in::plan_to_local;
use crate::engine::Control;
use crate::error::Error;
use crate::fleet::{self, FleetChecker, Leeway, Member, UAV_OBSTACLE_PREFIX};
use crate::math::Metres;
use crate::model::PlannerMsg;
use crate::validate::{self, Limits, ValidationError};

/// The fields of a geographic plan request that each fleet UAV carries itself: their
/// violations are named under `uavs[i].`.
const OWN_FIELDS: [&str; 5] = ["global_path", "qgc_plan", "uav", "previous_plan", "outputs"];

/// The UAVs converted, in request order: what the fleet core plans, what converts each
/// answer back, and each UAV's altitude band with the vertical clearance it needs.
#[derive(Default)]
struct Converted {
    members: Vec<Member>,
    contexts: Vec<Context>,
    bands: Vec<(Option<AltitudeBandMsg>, Metres)>,
}

/// Validates, converts and plans a geographic fleet. Without `planner.seed` one is drawn
/// and every UAV is planned with it.
///
/// # Errors
/// [`Error::Invalid`] naming every bad field (`uavs[1].global_path[0].latitude_deg`,
/// `obstacles[2]…`), or the interruption that stopped the plans.
pub fn plan(
    req: &GeoFleetPlanRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoFleetPlanResponse, Error> {
    let started = Instant::now();
    let seed = fleet::seed_of(req.planner);
    let Converted {
        members,
        contexts,
        bands,
    } = convert(req, limits, seed)?;
    let apart = |a: usize, b: usize| vertically_apart(bands[a], bands[b]);
    let outcome = fleet::plan_members(&members, &apart, limits, control)?;
    let origin: GeoPositionMsg = contexts[0].origin();
    let epoch = contexts[0].time(0.0);
    let mut uavs = Vec::with_capacity(members.len());
    let answers = contexts
        .into_iter()
        .zip(outcome.plans)
        .zip(outcome.neighbours)
        .zip(outcome.retimings);
    for (i, (((context, (order, local)), neighbours), retiming)) in answers.enumerate() {
        // The UAVs planned before this one whose paths came near, as its obstacle list
        // reports them.
        let earlier: Vec<GeoObstacleResultMsg> = neighbours
            .iter()
            .map(|n| {
                let j = n.member;
                let id = format!("{UAV_OBSTACLE_PREFIX}{}", members[j].id);
                let (threat, reason) = match apart(i, j) {
                    Some(why) => (false, why),
                    None => match local.obstacles.iter().find(|o| o.id == id) {
                        Some(o) if n.planned_against && o.threat => (
                            true,
                            "its path comes within the separation: planned against".into(),
                        ),
                        _ => (false, "its path stays clear of this one's".into()),
                    },
                };
                GeoObstacleResultMsg {
                    id,
                    threat,
                    reason,
                    altitude_m: bands[j].0,
                    priority: None,
                }
            })
            .collect();
        let mut plan = context.plan_response(local).map_err(|e| match e {
            Error::Invalid(mut v) => {
                for f in &mut v.violations {
                    f.field = format!("uavs[{i}].{}", f.field);
                }
                Error::Invalid(v)
            }
            other => other,
        })?;
        plan.obstacles.extend(earlier);
        uavs.push(GeoFleetUavResultMsg {
            id: members[i].id.clone(),
            order,
            plan,
            delay_s: retiming.delay_s,
            speed: retiming.speed,
        });
    }
    Ok(GeoFleetPlanResponse {
        origin,
        epoch,
        uavs,
        separations: outcome.separations,
        deconflicted: outcome.deconflicted,
        seed,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// Why two UAVs, each an altitude band and the vertical clearance it needs, cannot meet:
/// their bands are further apart than both clearances together (each keeps its own, as
/// horizontally).
fn vertically_apart(
    (a, need_a): (Option<AltitudeBandMsg>, Metres),
    (b, need_b): (Option<AltitudeBandMsg>, Metres),
) -> Option<String> {
    let (ba, bb) = (a?, b?);
    let need = need_a + need_b;
    let gap = ba.gap(bb);
    (gap > need).then(|| {
        format!(
            "altitudes {:.0}-{:.0} m and {:.0}-{:.0} m stay {gap:.0} m apart (vertical safety \
             {need} m together)",
            ba.min, ba.max, bb.min, bb.max
        )
    })
}

/// UAV `u`'s geographic request: its own fields and the shared ones, in the fleet's frame.
fn own_request(
    req: &GeoFleetPlanRequest,
    u: &GeoFleetUavMsg,
    origin: Option<GeoPositionMsg>,
    planner: PlannerMsg,
) -> GeoPlanRequest {
    GeoPlanRequest {
        origin,
        epoch: req.epoch.clone(),
        global_path: u.global_path.clone(),
        qgc_plan: u.qgc_plan.clone(),
        obstacles: req.obstacles.clone(),
        obstacles_geojson: req.obstacles_geojson.clone(),
        wind: req.wind,
        uav: u.uav,
        tracking: req.tracking,
        planner: Some(planner),
        outputs: u.outputs.clone(),
        previous_plan: u.previous_plan.clone(),
        operational_intents: req.operational_intents.clone(),
        priority: u.priority,
    }
}

/// The fleet's own checks, then every UAV converted and checked as a plan would be; the
/// first UAV's frame (or the request's `origin`) is every UAV's.
fn convert(
    req: &GeoFleetPlanRequest,
    limits: &Limits,
    seed: u64,
) -> Result<Converted, ValidationError> {
    let mut checker = FleetChecker::new(req.obstacles.iter().filter_map(|o| o.id.as_deref()));
    if !checker.size(req.uavs.len(), limits) {
        // Said so: nothing is converted.
        checker.finish()?;
        return Ok(Converted::default());
    }
    let planner = PlannerMsg {
        seed: Some(seed),
        ..req.planner.unwrap_or_default()
    };
    let mut origin = req.origin;
    let mut converted = Converted::default();
    for (i, u) in req.uavs.iter().enumerate() {
        checker.uav(i, &u.id, u.footprint_radius_m);
        let leeway = Leeway {
            max_delay_s: u.max_delay_s,
            min_speed: u.min_speed,
        };
        checker.leeway(i, leeway, u.uav.speed, u.previous_plan.is_some());
        match plan_to_local(&own_request(req, u, origin, planner), limits) {
            Err(e) => checker.member(i, e, &OWN_FIELDS),
            Ok((request, context)) => {
                origin.get_or_insert_with(|| context.origin());
                if let Err(e) = validate::plan_input(&request, limits) {
                    checker.member(i, context.field_names(e), &OWN_FIELDS);
                }
                converted.bands.push((
                    context.uav_band(),
                    u.uav.vertical_safety_m.unwrap_or(u.uav.safety_distance),
                ));
                converted.contexts.push(context);
                converted.members.push(Member {
                    id: u.id.clone(),
                    priority: u.priority.unwrap_or(0),
                    footprint_m: u.footprint_radius_m.unwrap_or(0.0),
                    request,
                    leeway,
                });
            }
        }
    }
    checker.finish()?;
    Ok(converted)
}
