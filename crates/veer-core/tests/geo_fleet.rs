//! Geographic fleets (DESIGN §5.7, §9): a fleet in degrees plans as its projection in metres,
//! each UAV sees the shared obstacles through its own altitude band, and two UAVs that
//! altitude keeps apart are not planned against each other.

use geographiclib_rs::{DirectGeodesic, Geodesic};
use serde_json::{Value, json};
use veer_core::engine::Control;
use veer_core::error::Error;
use veer_core::geo::model::{GeoFleetPlanRequest, GeoFleetPlanResponse, GeoPlanRequest};
use veer_core::model::{FleetPlanRequest, StatusMsg};
use veer_core::validate::Limits;

/// PX4's default simulator home: the origin of these tests.
const HOME: (f64, f64) = (47.397_742, 8.545_594);

/// `{latitude_deg, longitude_deg}` of the point `east` metres east of [`HOME`], then `north`
/// metres north, at `altitude` when given.
fn at(east: f64, north: f64, altitude: Option<f64>) -> Value {
    let g = Geodesic::wgs84();
    let (lat, lon): (f64, f64) = g.direct(HOME.0, HOME.1, 90.0, east);
    let (lat, lon): (f64, f64) = g.direct(lat, lon, 0.0, north);
    let mut p = json!({"latitude_deg": lat, "longitude_deg": lon});
    if let Some(a) = altitude {
        p["altitude_m"] = a.into();
    }
    p
}

/// A flies east along y = 0, B north along x = 200; alone both reach (200, 0) at t = 20. A
/// mast stands on A's line at x = 100. A flies at `a_m`, B at `b_m`.
fn crossing(a_m: f64, b_m: f64) -> Value {
    let mast: Vec<Value> = [(90.0, -10.0), (110.0, -10.0), (110.0, 10.0), (90.0, 10.0)]
        .iter()
        .map(|&(e, n)| at(e, n, None))
        .collect();
    json!({
        "origin": at(0.0, 0.0, None),
        "uavs": [
            {"id": "A", "global_path": [at(0.0, 0.0, None), at(400.0, 0.0, None)],
             "uav": {"speed": 10, "safety_distance": 5, "altitude_m": a_m}, "priority": 1},
            {"id": "B", "global_path": [at(200.0, -200.0, None), at(200.0, 200.0, None)],
             "uav": {"speed": 10, "safety_distance": 5, "altitude_m": b_m}}
        ],
        "obstacles": [{"id": "mast", "polygon": mast, "altitude_m": {"min": 0, "max": 80}}],
        "planner": {"seed": 5}
    })
}

fn plan(v: &Value) -> Result<GeoFleetPlanResponse, Error> {
    let req: GeoFleetPlanRequest = serde_json::from_value(v.clone()).expect("a fleet request");
    veer_core::geo::fleet::plan(&req, &Limits::default(), Control::none())
}

#[test]
fn a_fleet_in_degrees_plans_as_its_projection_in_metres() {
    let v = crossing(60.0, 60.0);
    let resp = plan(&v).expect("valid");
    // Each UAV's own geographic request, projected, as one local fleet.
    let uavs: Vec<Value> = v["uavs"]
        .as_array()
        .expect("uavs")
        .iter()
        .map(|u| {
            let mut own = json!({"origin": v["origin"], "global_path": u["global_path"],
                                 "obstacles": v["obstacles"], "uav": u["uav"]});
            own["planner"] = v["planner"].clone();
            let geo: GeoPlanRequest = serde_json::from_value(own).expect("a geo request");
            let local =
                veer_core::geo::local_plan_request(&geo, &Limits::default()).expect("projects");
            json!({"id": u["id"], "priority": u["priority"], "uav": local.uav,
                   "global_path": local.global_path, "obstacles": local.obstacles})
        })
        .collect();
    // Both see the mast at 60 m: one shared obstacle list.
    assert_eq!(uavs[0]["obstacles"], uavs[1]["obstacles"]);
    let local: FleetPlanRequest = serde_json::from_value(json!({
        "uavs": uavs.iter().map(|u| {
            let mut u = u.clone();
            u.as_object_mut().expect("a UAV").remove("obstacles");
            if u["priority"].is_null() {
                u.as_object_mut().expect("a UAV").remove("priority");
            }
            u
        }).collect::<Vec<_>>(),
        "obstacles": uavs[0]["obstacles"],
        "planner": {"seed": 5}
    }))
    .expect("a local fleet");
    let metres =
        veer_core::fleet::plan(&local, &Limits::default(), Control::none()).expect("valid");
    for (g, l) in resp.uavs.iter().zip(&metres.uavs) {
        assert_eq!(g.id, l.id);
        assert_eq!(g.order, l.order);
        assert_eq!(g.plan.local.path, l.plan.path, "{}", g.id);
    }
    assert_eq!(resp.separations, metres.separations);
    assert!(resp.deconflicted, "{:?}", resp.separations);
    // A goes round the mast; B, planned after A, goes round A where they would meet.
    assert_eq!(resp.uavs[0].plan.local.status, StatusMsg::Replanned);
    let b = &resp.uavs[1].plan;
    let uav_a = b
        .obstacles
        .iter()
        .find(|o| o.id == "uav:A")
        .expect("A in B's obstacles");
    assert!(uav_a.threat, "{uav_a:?}");
    assert_eq!(b.path.len(), b.local.path.len());
    // One frame for the fleet: the origin given.
    assert!((resp.origin.latitude_deg - HOME.0).abs() < 1e-9);
    let s = &resp.separations[0];
    assert!(s.clear_by_altitude.is_none());
    assert!(
        s.min_distance_m.expect("they fly together") >= s.required_m - 1e-6,
        "{s:?}"
    );
}

#[test]
fn uavs_that_altitude_keeps_apart_are_not_planned_against_each_other() {
    // 60 m and 150 m: 90 m apart, more than 5 + 5 m of vertical safety.
    let resp = plan(&crossing(60.0, 150.0)).expect("valid");
    assert!(resp.deconflicted);
    let s = &resp.separations[0];
    let why = s.clear_by_altitude.as_deref().expect("apart by altitude");
    assert!(why.contains("90 m apart"), "{why}");
    // They still cross at (200, 0) at the same time: horizontally they meet.
    assert!(s.min_distance_m.expect("they fly together") < s.required_m);
    // B flies straight: neither A nor the mast (0-80 m, 70 m below it) is in its way.
    let b = &resp.uavs[1].plan;
    assert_eq!(b.local.status, StatusMsg::Clear);
    let names: Vec<(&str, bool)> = b
        .obstacles
        .iter()
        .map(|o| (o.id.as_str(), o.threat))
        .collect();
    assert_eq!(names, [("mast", false), ("uav:A", false)]);
    assert!(b.local.obstacles.iter().all(|o| o.id != "uav:A"));
    // A, at 60 m, goes round the mast.
    assert_eq!(resp.uavs[0].plan.local.status, StatusMsg::Replanned);
    assert!(resp.uavs[0].plan.obstacles[0].threat);

    // 60 m and 65 m: 5 m apart, less than 10 m together: planned against each other.
    let resp = plan(&crossing(60.0, 65.0)).expect("valid");
    let s = &resp.separations[0];
    assert!(s.clear_by_altitude.is_none(), "{s:?}");
    assert!(s.min_distance_m.expect("they fly together") >= s.required_m - 1e-6);
    assert!(resp.deconflicted);
}

#[test]
fn bad_uavs_are_named_by_their_place_in_the_fleet() {
    let mut v = crossing(60.0, 60.0);
    v["uavs"][1]["global_path"][0]["latitude_deg"] = 91.0.into();
    v["uavs"][0]["uav"]["speed"] = (-1.0).into();
    v["obstacles"][0]["polygon"] = json!([at(0.0, 0.0, None)]);
    let mut dup = v["uavs"][0].clone();
    dup["uav"]["speed"] = 10.into();
    v["uavs"].as_array_mut().expect("uavs").push(dup);
    let Err(Error::Invalid(e)) = plan(&v) else {
        panic!("refused")
    };
    let fields: Vec<&str> = e.violations.iter().map(|f| f.field.as_str()).collect();
    // In request order; the shared obstacle's fault, found for each UAV, named once.
    assert_eq!(
        fields,
        [
            "obstacles[0].polygon",
            "uavs[0].uav.speed",
            "uavs[1].global_path[0].latitude_deg",
            "uavs[2].id",
        ],
        "{e:?}"
    );
    let v = json!({"uavs": []});
    let Err(Error::Invalid(e)) = plan(&v) else {
        panic!("refused")
    };
    assert_eq!(e.violations[0].field, "uavs");
}
