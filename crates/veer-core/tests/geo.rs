//! The geographic front end against the local API (DESIGN §9): the same problem in degrees
//! and in the metres it projects to gives the same plan; times, accuracies, wind and the
//! frame's limits behave as documented.

use veer_judge as support;

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde_json::json;
use support::load_scenario;
use veer_core::engine::{self, Control};
use veer_core::error::Error;
use veer_core::geo::frame::{Frame, LatLon};
use veer_core::geo::model::{
    FootprintMsg, GeoFixMsg, GeoObstacleMsg, GeoPlanRequest, GeoPlanResponse, GeoPositionMsg,
    GeoPredictRequest, GeoUavMsg, GeoWindMsg,
};
use veer_core::model::{NoiseSourceMsg, ObstacleMsg, PlanRequest, PointMsg, StatusMsg};
use veer_core::validate::Limits;

/// PX4's default simulator home: the origin of these tests.
const HOME: (f64, f64) = (47.397_742, 8.545_594);

fn frame() -> Frame {
    Frame::new(LatLon::new(HOME.0, HOME.1).expect("a position")).expect("a frame")
}

/// (latitude, longitude) `east` metres east of [`HOME`], then `north` metres north.
fn offset(east: f64, north: f64) -> (f64, f64) {
    let g = Geodesic::wgs84();
    let (lat, lon): (f64, f64) = g.direct(HOME.0, HOME.1, 90.0, east);
    g.direct(lat, lon, 0.0, north)
}

fn position(f: &Frame, p: PointMsg) -> GeoPositionMsg {
    let ll = f.to_geo(veer_core::math::Vec2::new(p.x, p.y));
    GeoPositionMsg {
        latitude_deg: ll.lat,
        longitude_deg: ll.lon,
        altitude_m: None,
    }
}

/// The local request as a geographic one about [`HOME`]: static polygons in degrees,
/// tracked obstacles with their fixes in degrees and their polygon as a footprint.
fn geo_of(req: &PlanRequest) -> GeoPlanRequest {
    let f = frame();
    GeoPlanRequest {
        origin: Some(position(&f, PointMsg { x: 0.0, y: 0.0 })),
        epoch: None,
        global_path: req.global_path.iter().map(|p| position(&f, *p)).collect(),
        obstacles: req.obstacles.iter().map(|o| geo_obstacle(&f, o)).collect(),
        obstacles_geojson: None,
        qgc_plan: None,
        outputs: Vec::new(),
        previous_plan: None,
        // At the origin the frame's axes are true east and north.
        wind: req.wind.map(|w| GeoWindMsg {
            north_m_s: w.y,
            east_m_s: w.x,
        }),
        uav: GeoUavMsg {
            speed: req.uav.speed,
            safety_distance: req.uav.safety_distance,
            start_time: req.uav.start_time,
            max_turn_deg: req.uav.max_turn_deg,
            altitude_m: None,
            vertical_safety_m: None,
            min_waypoint_spacing_m: None,
            lateral_error_m: None,
            vertical_error_m: None,
            time_error_s: None,
        },
        tracking: req.tracking,
        planner: req.planner,
        operational_intents: Vec::new(),
        priority: None,
    }
}

fn geo_obstacle(f: &Frame, o: &ObstacleMsg) -> GeoObstacleMsg {
    let tracked = !o.track.is_empty();
    GeoObstacleMsg {
        id: o.id.clone(),
        polygon: if tracked {
            Vec::new()
        } else {
            o.polygon.iter().map(|p| position(f, *p)).collect()
        },
        footprint: tracked.then(|| FootprintMsg {
            radius_m: None,
            polygon: o.polygon.clone(),
        }),
        track: o
            .track
            .iter()
            .map(|s| {
                let p = position(f, PointMsg { x: s.x, y: s.y });
                GeoFixMsg {
                    time: None,
                    t: Some(s.t),
                    latitude_deg: p.latitude_deg,
                    longitude_deg: p.longitude_deg,
                    accuracy_h_m: None,
                    altitude_m: None,
                    accuracy_v_m: None,
                    nacp: None,
                    accuracy_h: None,
                    heading_deg: None,
                    horizontal_velocity_m_s: None,
                    tslc_s: None,
                    accuracy_velocity_m_s: None,
                    nacv: None,
                    accuracy_speed: None,
                }
            })
            .collect(),
        motion: o.motion,
        altitude_m: None,
        ..GeoObstacleMsg::default()
    }
}

/// The geographic request's own projection, as a local request: what the front end
/// must hand the core.
fn projected(geo: &GeoPlanRequest, like: &PlanRequest) -> PlanRequest {
    let f = frame();
    let local = |p: &GeoPositionMsg| {
        let v = f.to_local(LatLon::new(p.latitude_deg, p.longitude_deg).expect("a position"));
        PointMsg { x: v.x, y: v.y }
    };
    let mut req = like.clone();
    req.global_path = geo.global_path.iter().map(local).collect();
    for (o, g) in req.obstacles.iter_mut().zip(&geo.obstacles) {
        if o.track.is_empty() {
            o.polygon = g.polygon.iter().map(local).collect();
        }
        for (s, fix) in o.track.iter_mut().zip(&g.track) {
            let v = local(&GeoPositionMsg {
                latitude_deg: fix.latitude_deg,
                longitude_deg: fix.longitude_deg,
                altitude_m: None,
            });
            s.x = v.x;
            s.y = v.y;
        }
    }
    req
}

fn plan_geo(req: &GeoPlanRequest) -> Result<GeoPlanResponse, Error> {
    veer_core::geo::plan(req, &Limits::default(), Control::none())
}

#[test]
fn a_scenario_in_degrees_plans_as_its_projection_in_metres() {
    for name in support::SCENARIOS {
        let (req, _) = load_scenario(name);
        let geo = geo_of(&req);
        let mut via_geo = plan_geo(&geo).expect("a valid request");
        let mut direct = engine::plan(&projected(&geo, &req), &Limits::default(), Control::none())
            .expect("a valid request");
        via_geo.local.elapsed_ms = 0.0;
        direct.elapsed_ms = 0.0;
        assert_eq!(via_geo.local, direct, "{name}");
        assert_ne!(direct.status, StatusMsg::Infeasible, "{name}");
        // The projection of the scenario's metres comes back to within a micrometre, so the
        // geographic plan is the local one's too, up to the GA: a search seeded by the same
        // generator is not continuous in its input, and nanometres can pick another
        // near-equal detour (0.16 % longer on the accelerating scenario).
        let local = engine::plan(&req, &Limits::default(), Control::none()).expect("valid");
        assert_eq!(local.status, direct.status, "{name}");
        assert!(
            (local.length - direct.length).abs() < 0.005 * local.length,
            "{name}: {} vs {}",
            local.length,
            direct.length
        );
        // Every answered point is the local point in degrees, on the geodesic from the
        // origin at the local point's azimuth and distance.
        let g = Geodesic::wgs84();
        assert_eq!(via_geo.path.len(), direct.path.len());
        for (p, q) in via_geo.path.iter().zip(&direct.path) {
            let (s, azi, _, _): (f64, f64, f64, f64) =
                g.inverse(HOME.0, HOME.1, p.latitude_deg, p.longitude_deg);
            let r = q.x.hypot(q.y);
            assert!((s - r).abs() < 1e-6, "{name}: {s} vs {r}");
            if r > 1e-3 {
                let expected = q.x.atan2(q.y).to_degrees();
                let d = (azi - expected + 540.0).rem_euclid(360.0) - 180.0;
                assert!(d.abs() < 1e-6, "{name}: azimuth {azi} vs {expected}");
            }
            assert_eq!((p.t, p.source), (q.t, q.source));
            assert_eq!(p.time, None, "no epoch, no `time`");
        }
        assert_eq!(via_geo.origin.latitude_deg, HOME.0);
    }
}

/// A static square of 40 m 500 m east of the origin on an east-bound path, and a drone
/// hovering 1.4 km north of it, tracked with RFC 3339 times.
fn crossing() -> serde_json::Value {
    let at = |east: f64, north: f64| {
        let (lat, lon) = offset(east, north);
        json!({"latitude_deg": lat, "longitude_deg": lon})
    };
    json!({
        "epoch": "2026-05-04T12:00:00Z",
        "global_path": [at(0.0, 0.0), at(1000.0, 0.0)],
        "obstacles": [
            {"id": "mast", "polygon": [at(480.0, -20.0), at(520.0, -20.0), at(520.0, 20.0), at(480.0, 20.0)]},
            {"id": "drone", "footprint": {"radius_m": 5.0}, "track": [
                {"time": "2026-05-04T11:59:57Z", "latitude_deg": 47.41, "longitude_deg": 8.55, "accuracy_h_m": 0.4896},
                {"time": "2026-05-04T13:59:58+02:00", "latitude_deg": 47.41, "longitude_deg": 8.55, "accuracy_h_m": 0.4896},
                {"t": -1.0, "latitude_deg": 47.41, "longitude_deg": 8.55, "accuracy_h_m": 0.4896}
            ]}
        ],
        "uav": {"speed": 10.0, "safety_distance": 5.0},
        "planner": {"seed": 3}
    })
}

#[test]
fn times_accuracies_and_polygons_arrive_in_metres_and_seconds() {
    let req: GeoPlanRequest = serde_json::from_value(crossing()).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(
        resp.local.status,
        StatusMsg::Replanned,
        "{:?}",
        resp.local.reason
    );
    assert_eq!(resp.epoch.as_deref(), Some("2026-05-04T12:00:00.000Z"));
    // 100 s of flight at 10 m/s, and a bit more for the detour.
    let last = resp.path.last().expect("a path");
    assert!(last.t > 100.0 && last.t < 110.0, "{}", last.t);
    let time = last.time.as_deref().expect("a time");
    assert!(time.starts_with("2026-05-04T12:01:4"), "{time}");
    // The track's times: −3, −2 (13:59:58 at +02:00 is 11:59:58Z) and −1 s; σ = 0.4896 /
    // 2.448.
    let drone = &resp.local.obstacles[1];
    let noise = drone.measurement_noise.expect("a tracked obstacle");
    assert_eq!(noise.source, NoiseSourceMsg::PerObservation);
    assert!((noise.sigma - 0.2).abs() < 1e-4, "{}", noise.sigma);
    // The mast is 40 m wide: the path passes it at ≥ 20 m + the safety distance north or
    // south of the axis, and the global path's 1000 m are exact in the frame.
    assert!((resp.local.global_length - 1000.0).abs() < 1e-6);
    let widest = resp
        .local
        .path
        .iter()
        .map(|p| p.y.abs())
        .fold(0.0, f64::max);
    assert!(widest >= 25.0, "{widest}");
}

#[test]
fn the_latest_fix_sets_the_epoch_when_none_is_given() {
    let mut v = crossing();
    v.as_object_mut().expect("an object").remove("epoch");
    v["obstacles"][1]["track"][2] =
        json!({"time": "2026-05-04T12:00:00Z", "latitude_deg": 47.41, "longitude_deg": 8.5502});
    let req: GeoPlanRequest = serde_json::from_value(v).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(resp.epoch.as_deref(), Some("2026-05-04T12:00:00.000Z"));
    assert!(
        resp.warnings.iter().any(|w| w.contains("latest fix")),
        "{:?}",
        resp.warnings
    );
}

#[test]
fn an_intent_in_degrees_and_clock_times_arrives_in_metres_and_seconds() {
    // A drone declares it flies from 500 m east, 300 m south to 500 m east, 300 m north
    // between 12:00:20 and 12:01:20: it crosses the mission where the UAV gets at t = 50.
    let at = |east: f64, north: f64, time: &str| {
        let (lat, lon) = offset(east, north);
        json!({"latitude_deg": lat, "longitude_deg": lon, "time": time})
    };
    let mut v = crossing();
    v["obstacles"] = json!([{"id": "declared", "footprint": {"radius_m": 5.0},
        "intent": [at(500.0, -300.0, "2026-05-04T12:00:20Z"), at(500.0, 300.0, "2026-05-04T14:01:20+02:00")],
        "intent_sigma_m": 1.5}]);
    let req: GeoPlanRequest = serde_json::from_value(v.clone()).expect("a request");
    let local = veer_core::geo::local_plan_request(&req, &Limits::default()).expect("valid");
    let intent = &local.obstacles[0].intent;
    assert_eq!((intent[0].t, intent[1].t), (20.0, 80.0));
    for (q, (x, y)) in intent.iter().zip([(500.0, -300.0), (500.0, 300.0)]) {
        assert!((q.x - x).abs() < 0.05 && (q.y - y).abs() < 0.05, "{q:?}");
    }
    assert_eq!(local.obstacles[0].intent_sigma_m, Some(1.5));
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(
        resp.local.status,
        StatusMsg::Replanned,
        "{:?}",
        resp.local.reason
    );
    assert_eq!(
        resp.local.obstacles[0].motion,
        veer_core::model::MotionClassMsg::Intent
    );
    // Without an epoch nothing places a clock time: refused, naming the intent.
    v.as_object_mut().expect("an object").remove("epoch");
    let fields: Vec<String> = violations(v).into_iter().map(|(f, _)| f).collect();
    assert_eq!(fields, ["obstacles[0].intent"]);
}

fn violations(v: serde_json::Value) -> Vec<(String, String)> {
    let req: GeoPlanRequest = serde_json::from_value(v).expect("well-formed");
    match plan_geo(&req) {
        Err(Error::Invalid(e)) => e
            .violations
            .into_iter()
            .map(|f| (f.field, f.message))
            .collect(),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn bad_geography_names_its_field() {
    let far = {
        let mut v = crossing();
        let (lat, lon): (f64, f64) = Geodesic::wgs84().direct(HOME.0, HOME.1, 45.0, 150_000.0);
        v["global_path"][1] = json!({"latitude_deg": lat, "longitude_deg": lon});
        violations(v)
    };
    assert_eq!(far.len(), 1, "{far:?}");
    assert_eq!(far[0].0, "global_path[1]");
    assert!(far[0].1.contains("150.0 km"), "{}", far[0].1);

    let mut v = crossing();
    v["epoch"] = json!("noon");
    v["global_path"][0]["latitude_deg"] = json!(95.0);
    v["obstacles"][1]["track"][1] = json!({"latitude_deg": 47.41, "longitude_deg": 8.55});
    v["obstacles"][0]["footprint"] = json!({"radius_m": 3.0});
    let fields: Vec<String> = violations(v).into_iter().map(|f| f.0).collect();
    for expected in [
        "epoch",
        "global_path[0].latitude_deg",
        "obstacles[1].track[1]",
        "obstacles[0].footprint",
    ] {
        assert!(
            fields.iter().any(|f| f == expected),
            "{expected} in {fields:?}"
        );
    }
}

#[test]
fn past_fifty_kilometres_the_answer_warns() {
    let mut v = crossing();
    let (lat, lon): (f64, f64) = Geodesic::wgs84().direct(HOME.0, HOME.1, 90.0, 60_000.0);
    v["global_path"][1] = json!({"latitude_deg": lat, "longitude_deg": lon});
    v["obstacles"] = json!([]);
    let req: GeoPlanRequest = serde_json::from_value(v).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Clear);
    assert!(
        resp.warnings
            .iter()
            .any(|w| w.starts_with("global_path[1] is 60.0 km")),
        "{:?}",
        resp.warnings
    );
    // The 60 km leg is a geodesic from the origin: exact in the frame.
    assert!((resp.local.global_length - 60_000.0).abs() < 1e-6);
}

#[test]
fn wind_is_given_by_where_it_blows() {
    let mut v = crossing();
    v["obstacles"] = json!([]);
    v["wind"] = json!({"north_m_s": 0.0, "east_m_s": 5.0});
    let req: GeoPlanRequest = serde_json::from_value(v).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    // A 5 m/s tail wind on an east-bound path at 10 m/s airspeed: 1000 m in 1000 / 15 s.
    let t = resp.path.last().expect("a path").t;
    assert!((t - 1000.0 / 15.0).abs() < 1e-6, "{t}");
}

#[test]
fn predictions_come_back_in_degrees() {
    let g = Geodesic::wgs84();
    // A target flying due north at 10 m/s, seen every second.
    let track: Vec<serde_json::Value> = (0..6)
        .map(|k| {
            let (lat, lon): (f64, f64) = g.direct(HOME.0, HOME.1, 0.0, 10.0 * f64::from(k));
            json!({"t": f64::from(k) - 5.0, "latitude_deg": lat, "longitude_deg": lon, "accuracy_h_m": 0.5})
        })
        .collect();
    let req: GeoPredictRequest = serde_json::from_value(json!({
        "obstacles": [{"id": "t", "footprint": {"radius_m": 2.0}, "track": track, "motion": "linear"}],
        "times": [0.0, 10.0]
    }))
    .expect("a request");
    let resp = veer_core::geo::predict(&req, &Limits::default(), Control::none()).expect("valid");
    // The origin defaults to the latest fix; 10 s later the target is 100 m north of it.
    let p = &resp.obstacles[0].predicted;
    let (s0, _, _, _): (f64, f64, f64, f64) = g.inverse(
        resp.origin.latitude_deg,
        resp.origin.longitude_deg,
        p[0].latitude_deg,
        p[0].longitude_deg,
    );
    let (s1, azi, _, _): (f64, f64, f64, f64) = g.inverse(
        resp.origin.latitude_deg,
        resp.origin.longitude_deg,
        p[1].latitude_deg,
        p[1].longitude_deg,
    );
    assert!(s0 < 0.5, "{s0}");
    assert!((s1 - 100.0).abs() < 1.0, "{s1}");
    assert!(azi.abs() < 1.0, "{azi}");
    assert!(p[1].sigma_m > p[0].sigma_m);
}

/// A helicopter seen by ADS-B hovering on the path's line at `level_m`, climbing at `climb_m_s`;
/// the UAV flies at 60 m, its altitude from its waypoints.
fn traffic(level_m: f64, climb_m_s: f64) -> serde_json::Value {
    let mut v = crossing();
    for w in v["global_path"].as_array_mut().expect("a path") {
        w["altitude_m"] = 60.0.into();
    }
    // Hovering 500 m east of the start on the path's line.
    let (lat, lon) = offset(500.0, 0.0);
    let track: Vec<serde_json::Value> = (0..10)
        .map(|k| {
            let t = f64::from(k) - 9.0;
            json!({"t": t, "latitude_deg": lat, "longitude_deg": lon, "accuracy_h_m": 1.0,
                   "altitude_m": level_m + climb_m_s * t, "accuracy_v_m": 10.0})
        })
        .collect();
    v["obstacles"] = json!([{"id": "helicopter", "footprint": {"radius_m": 30.0}, "track": track}]);
    v
}

#[test]
fn traffic_far_above_is_left_out_and_traffic_at_the_uavs_altitude_is_avoided() {
    let above: GeoPlanRequest = serde_json::from_value(traffic(900.0, 0.0)).expect("a request");
    let resp = plan_geo(&above).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Clear);
    assert!(
        resp.local.obstacles.is_empty(),
        "left out of the local plan"
    );
    let o = &resp.obstacles[0];
    assert!(!o.threat);
    // 900 ± 10 m against 60 m: 830 m clear, more than the 5 m vertical safety.
    assert!(o.reason.contains("830 m clear"), "{}", o.reason);
    let band = resp.altitude_m.expect("the UAV's band");
    assert_eq!((band.min, band.max), (60.0, 60.0));

    let level: GeoPlanRequest = serde_json::from_value(traffic(60.0, 0.0)).expect("a request");
    let resp = plan_geo(&level).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Replanned);
    assert!(resp.obstacles[0].threat, "{:?}", resp.obstacles[0]);
    assert_eq!(resp.local.obstacles[0].id, "helicopter");

    // Descending at 10 m/s from 900 m: over the ~200 s the plan may take it could reach the
    // UAV's altitude, so it is planned against.
    let descending: GeoPlanRequest =
        serde_json::from_value(traffic(900.0, -10.0)).expect("a request");
    let resp = plan_geo(&descending).expect("valid");
    assert!(resp.obstacles[0].threat, "{:?}", resp.obstacles[0]);
    let band = resp.obstacles[0].altitude_m.expect("a band");
    assert!(band.min < 60.0, "{band:?}");

    // Without a UAV altitude the band is not used, and the answer says so.
    let mut v = traffic(900.0, 0.0);
    for w in v["global_path"].as_array_mut().expect("a path") {
        w.as_object_mut().expect("an object").remove("altitude_m");
    }
    let resp = plan_geo(&serde_json::from_value(v).expect("a request")).expect("valid");
    assert!(resp.obstacles[0].threat);
    assert!(
        resp.warnings.iter().any(|w| w.contains("UAV has none")),
        "{:?}",
        resp.warnings
    );
}

#[test]
fn the_cores_complaints_name_the_geographic_fields() {
    // Obstacle 0 is left out by its altitude, so obstacle 1 is the local problem's first:
    // its bow-tie polygon and obstacle 2's bad footprint must still be named as sent.
    let mut v = traffic(900.0, 0.0);
    let at = |e: f64, n: f64| {
        let (lat, lon) = offset(e, n);
        json!({"latitude_deg": lat, "longitude_deg": lon})
    };
    let obstacles = v["obstacles"].as_array_mut().expect("obstacles");
    obstacles.push(json!({"id": "bow-tie", "polygon": [at(300.0, -10.0), at(320.0, 10.0), at(320.0, -10.0), at(300.0, 10.0)]}));
    obstacles.push(json!({"id": "dot", "footprint": {"polygon": [{"x": 0.0, "y": 0.0}, {"x": 1.0, "y": 0.0}]},
        "track": [{"t": -1.0, "latitude_deg": 47.41, "longitude_deg": 8.55}, {"t": 0.0, "latitude_deg": 47.41, "longitude_deg": 8.55}]}));
    let fields: Vec<String> = violations(v).into_iter().map(|f| f.0).collect();
    assert!(
        fields.iter().any(|f| f.starts_with("obstacles[1].polygon")),
        "{fields:?}"
    );
    assert!(
        fields.iter().any(|f| f == "obstacles[2].footprint"),
        "{fields:?}"
    );
    assert!(
        fields
            .iter()
            .all(|f| !f.ends_with(".x") && !f.ends_with(".y")),
        "{fields:?}"
    );

    // A fix whose time does not parse, with no epoch to fall back on, is named too.
    let mut v = crossing();
    v.as_object_mut().expect("an object").remove("epoch");
    for f in v["obstacles"][1]["track"].as_array_mut().expect("a track") {
        f.as_object_mut().expect("a fix").remove("t");
        f["time"] = "soon".into();
    }
    let fields: Vec<String> = violations(v).into_iter().map(|f| f.0).collect();
    assert!(
        fields.iter().any(|f| f == "obstacles[1].track[0].time"),
        "{fields:?}"
    );
}

#[test]
fn ads_b_and_remote_id_accuracy_codes_become_the_fixes_sigma() {
    let g = Geodesic::wgs84();
    let track = |accuracy: serde_json::Value| -> Vec<serde_json::Value> {
        (0..6)
            .map(|k| {
                let (lat, lon): (f64, f64) = g.direct(HOME.0, HOME.1, 0.0, 10.0 * f64::from(k));
                let mut fix =
                    json!({"t": f64::from(k) - 5.0, "latitude_deg": lat, "longitude_deg": lon});
                for (key, value) in accuracy.as_object().expect("an object") {
                    fix[key] = value.clone();
                }
                fix
            })
            .collect()
    };
    let req: GeoPredictRequest = serde_json::from_value(json!({
        "obstacles": [
            {"id": "adsb", "footprint": {"radius_m": 20.0}, "track": track(json!({"nacp": 10}))},
            {"id": "rid", "footprint": {"radius_m": 1.0}, "track": track(json!({"accuracy_h": "HA3m"}))}
        ],
        "times": [0.0]
    }))
    .expect("a request");
    let resp = veer_core::geo::predict(&req, &Limits::default(), Control::none()).expect("valid");
    // NACp 10 bounds the error by 10 m, HA3m by 3 m (95 %): σ = r95 / 2.448.
    let sigma = |i: usize| {
        resp.local.obstacles[i]
            .measurement_noise
            .expect("a tracked obstacle")
            .sigma
    };
    assert!((sigma(0) - 10.0 / 2.4477).abs() < 1e-3, "{}", sigma(0));
    assert!((sigma(1) - 3.0 / 2.4477).abs() < 1e-3, "{}", sigma(1));

    let both: GeoPredictRequest = serde_json::from_value(json!({
        "obstacles": [{"footprint": {"radius_m": 1.0},
                       "track": track(json!({"nacp": 0, "accuracy_h": "HA3m"}))},
                      {"footprint": {"radius_m": 1.0}, "track": track(json!({"nacp": 0}))}],
        "times": [0.0]
    }))
    .expect("a request");
    let Err(Error::Invalid(e)) =
        veer_core::geo::predict(&both, &Limits::default(), Control::none())
    else {
        panic!("expected a validation error");
    };
    let fields: Vec<&str> = e.violations.iter().map(|f| f.field.as_str()).collect();
    assert!(fields.contains(&"obstacles[0].track[0]"), "{fields:?}");
    assert!(fields.contains(&"obstacles[1].track[0].nacp"), "{fields:?}");
}

#[test]
fn geojson_areas_are_avoided_and_bad_features_named() {
    // [longitude, latitude], as RFC 7946 has it.
    let at = |e: f64, n: f64| {
        let (lat, lon) = offset(e, n);
        json!([lon, lat])
    };
    let mut v = crossing();
    v["obstacles"] = json!([]);
    // Two no-fly boxes on the line (clockwise, closed rings) and a 15 m mast 800 m out.
    v["obstacles_geojson"] = json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "id": "zones", "properties": {}, "geometry": {"type": "MultiPolygon", "coordinates": [
            [[at(200.0, -10.0), at(200.0, 10.0), at(230.0, 10.0), at(230.0, -10.0), at(200.0, -10.0)]],
            [[at(400.0, -10.0), at(400.0, 10.0), at(430.0, 10.0), at(430.0, -10.0), at(400.0, -10.0)]]
        ]}},
        {"type": "Feature", "properties": {"id": "mast", "radius_m": 15.0},
         "geometry": {"type": "Point", "coordinates": at(800.0, 0.0)}}
    ]});
    let req: GeoPlanRequest = serde_json::from_value(v.clone()).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Replanned);
    let ids: Vec<&str> = resp.local.obstacles.iter().map(|o| o.id.as_str()).collect();
    assert_eq!(ids, ["zones/0", "zones/1", "mast"]);
    assert!(resp.local.obstacles.iter().all(|o| o.threat));
    // The mast's 16-gon contains its 15 m circle: the path keeps 15 m + 5 m from its centre.
    let nearest = resp
        .local
        .path
        .windows(2)
        .map(|w| {
            let (a, b) = ((w[0].x, w[0].y), (w[1].x, w[1].y));
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let s = (((800.0 - a.0) * dx + (0.0 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (a.0 + s * dx - 800.0).hypot(a.1 + s * dy)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(nearest >= 20.0 - 1e-6, "{nearest}");

    v["obstacles_geojson"]["features"][0]["geometry"] =
        json!({"type": "LineString", "coordinates": [at(0.0, 0.0), at(1.0, 1.0)]});
    v["obstacles_geojson"]["features"][1]["properties"] = json!({});
    let fields: Vec<String> = violations(v).into_iter().map(|f| f.0).collect();
    assert!(
        fields
            .iter()
            .any(|f| f == "obstacles_geojson.features[0].geometry.type"),
        "{fields:?}"
    );
    assert!(
        fields
            .iter()
            .any(|f| f == "obstacles_geojson.features[1].properties.radius_m"),
        "{fields:?}"
    );
}

/// A `.plan` as QGroundControl writes one (format of its plan-file documentation): a
/// takeoff and two waypoints 30 m above home, a speed change between them, a return to
/// launch; an exclusion box on the first leg, an exclusion circle on the second, and an
/// inclusion polygon around it all (or, with `narrow`, a corridor too tight to pass).
fn qgc_plan(narrow: bool) -> serde_json::Value {
    let at = offset;
    let item = |id: u32, command: u32, frame: u32, p: Option<(f64, f64)>, alt: f64| {
        let (lat, lon) = p.map_or((json!(0), json!(0)), |(a, b)| (json!(a), json!(b)));
        json!({"autoContinue": true, "command": command, "doJumpId": id, "frame": frame,
               "params": [0, 0, 0, null, lat, lon, alt], "type": "SimpleItem",
               "AMSLAltAboveTerrain": null, "Altitude": alt, "AltitudeMode": 1})
    };
    let ll = |p: (f64, f64)| json!([p.0, p.1]);
    let half = if narrow { 12.0 } else { 150.0 };
    json!({
        "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
        "mission": {
            "cruiseSpeed": 15, "firmwareType": 12, "hoverSpeed": 5, "vehicleType": 2,
            "globalPlanAltitudeMode": 1, "version": 2,
            "plannedHomePosition": [HOME.0, HOME.1, 488.0],
            "items": [
                item(1, 22, 3, Some(at(0.0, 0.0)), 30.0),
                item(2, 16, 3, Some(at(500.0, 0.0)), 30.0),
                {"autoContinue": true, "command": 178, "doJumpId": 3, "frame": 2,
                 "params": [1, 8, -1, 0, 0, 0, 0], "type": "SimpleItem"},
                item(4, 16, 3, Some(at(1000.0, 0.0)), 30.0),
                item(5, 20, 2, None, 0.0)
            ]
        },
        "geoFence": {"version": 2, "circles": [
            {"circle": {"center": ll(at(750.0, 0.0)), "radius": 20.0}, "inclusion": false, "version": 1}
        ], "polygons": [
            {"inclusion": true, "version": 1, "polygon": [ll(at(-50.0, -half)), ll(at(1050.0, -half)), ll(at(1050.0, half)), ll(at(-50.0, half))]},
            {"inclusion": false, "version": 1, "polygon": [ll(at(230.0, -15.0)), ll(at(270.0, -15.0)), ll(at(270.0, 15.0)), ll(at(230.0, 15.0))]}
        ]},
        "rallyPoints": {"points": [[HOME.0, HOME.1, 50.0]], "version": 2}
    })
}

fn plan_request(plan: serde_json::Value) -> serde_json::Value {
    json!({"qgc_plan": plan, "obstacles": [], "uav": {"speed": 10.0, "safety_distance": 5.0},
           "planner": {"seed": 5}})
}

#[test]
fn a_qgc_plan_flies_its_items_around_its_fences_and_inside_its_inclusion_area() {
    let req: GeoPlanRequest =
        serde_json::from_value(plan_request(qgc_plan(false))).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(
        resp.local.status,
        StatusMsg::Replanned,
        "{:?}",
        resp.local.reason
    );
    // The frame is about the planned home; the path is the three positioned items (the
    // speed change and the return to launch have none), 30 m above home's 488 m.
    assert_eq!(resp.origin.latitude_deg, HOME.0);
    let waypoints: Vec<&veer_core::model::PathPointMsg> = resp
        .local
        .path
        .iter()
        .filter(|p| p.source == veer_core::model::SourceMsg::Global)
        .collect();
    assert_eq!(waypoints.len(), 3, "{waypoints:?}");
    assert!((waypoints[2].x - 1000.0).abs() < 1e-6 && waypoints[2].y.abs() < 1e-6);
    let band = resp.altitude_m.expect("altitudes from the items");
    assert_eq!((band.min, band.max), (518.0, 518.0));
    // Both exclusion areas are planned against and avoided by the safety distance.
    for id in ["geofence-polygon-1", "geofence-circle-0"] {
        let o = resp.local.obstacles.iter().find(|o| o.id == id).expect(id);
        assert!(o.threat, "{id}");
        assert!(
            o.min_clearance.is_some_and(|c| c >= 5.0 - 1e-6),
            "{id}: {:?}",
            o.min_clearance
        );
    }
    // And the whole path stays inside the inclusion area, a safety distance from its edge.
    for p in &resp.local.path {
        assert!(p.x >= -45.0 && p.x <= 1045.0 && p.y.abs() <= 145.0, "{p:?}");
    }

    // The fence is all there is: no `obstacles` field, the same answer.
    let mut bare = plan_request(qgc_plan(false));
    bare.as_object_mut().expect("an object").remove("obstacles");
    let bare: GeoPlanRequest = serde_json::from_value(bare).expect("a request");
    assert_eq!(plan_geo(&bare).expect("valid").local.path, resp.local.path);

    // A corridor 24 m wide cannot pass a 30 m box with 5 m to spare: infeasible, and the
    // answer names the fence.
    let req: GeoPlanRequest =
        serde_json::from_value(plan_request(qgc_plan(true))).expect("a request");
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Infeasible);
    assert!(
        resp.local
            .conflicting_obstacles
            .iter()
            .any(|id| id.starts_with("geofence-")),
        "{:?}",
        resp.local.conflicting_obstacles
    );
    assert!(
        resp.warnings
            .iter()
            .any(|w| w.contains("inclusion fence (qgc_plan.geoFence.polygons[0])")),
        "{:?}",
        resp.warnings
    );
}

#[test]
fn a_qgc_plan_it_cannot_honour_is_refused_naming_the_item() {
    let mut plan = qgc_plan(false);
    plan["mission"]["items"][2] =
        json!({"type": "ComplexItem", "complexItemType": "survey", "version": 5});
    let fields: Vec<String> = violations(plan_request(plan))
        .into_iter()
        .map(|f| f.0)
        .collect();
    assert_eq!(fields, ["qgc_plan.mission.items[2]"]);

    let mut both = plan_request(qgc_plan(false));
    both["global_path"] = crossing()["global_path"].clone();
    let fields: Vec<String> = violations(both).into_iter().map(|f| f.0).collect();
    assert!(fields.iter().any(|f| f == "global_path"), "{fields:?}");

    let mut not_a_plan = qgc_plan(false);
    not_a_plan["fileType"] = "Mission".into();
    let fields: Vec<String> = violations(plan_request(not_a_plan))
        .into_iter()
        .map(|f| f.0)
        .collect();
    assert_eq!(fields, ["qgc_plan.fileType"]);
}

fn with_outputs(mut req: serde_json::Value) -> GeoPlanRequest {
    req["outputs"] = json!(["qgc_plan", "geojson"]);
    serde_json::from_value(req).expect("a request")
}

/// The positioned items of a `.plan`, as (latitude, longitude, command, doJumpId).
fn positioned(plan: &serde_json::Value) -> Vec<(f64, f64, u64, u64)> {
    plan["mission"]["items"]
        .as_array()
        .expect("items")
        .iter()
        .filter(|i| i["frame"] != 2 && i["params"][4].as_f64().is_some_and(|x| x != 0.0))
        .map(|i| {
            (
                i["params"][4].as_f64().expect("lat"),
                i["params"][5].as_f64().expect("lon"),
                i["command"].as_u64().expect("command"),
                i["doJumpId"].as_u64().expect("id"),
            )
        })
        .collect()
}

#[test]
fn a_replanned_qgc_plan_is_the_mission_with_its_detours_spliced_in() {
    let mut plan = qgc_plan(false);
    // Repeat the second leg once: a DO_JUMP to the 500 m waypoint (doJumpId 2).
    plan["mission"]["items"]
        .as_array_mut()
        .expect("items")
        .insert(
            4,
            json!({"autoContinue": true, "command": 177, "doJumpId": 6, "frame": 2,
                   "params": [2, 1, 0, 0, 0, 0, 0], "type": "SimpleItem"}),
        );
    let resp = plan_geo(&with_outputs(plan_request(plan.clone()))).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Replanned);
    let out = resp.qgc_plan.expect("a .plan");
    // Everything but the items is copied verbatim.
    for key in [
        "fileType",
        "groundStation",
        "version",
        "geoFence",
        "rallyPoints",
    ] {
        assert_eq!(out[key], plan[key], "{key}");
    }
    for key in [
        "cruiseSpeed",
        "plannedHomePosition",
        "firmwareType",
        "globalPlanAltitudeMode",
    ] {
        assert_eq!(out["mission"][key], plan["mission"][key], "{key}");
    }
    // The positioned items are the answer's path, point for point.
    let items = positioned(&out);
    assert_eq!(items.len(), resp.path.len());
    for (item, p) in items.iter().zip(&resp.path) {
        // Kept items are the request's own numbers, the path their round trip (≤ 1e-13°).
        assert!(
            (item.0 - p.latitude_deg).abs() < 1e-9 && (item.1 - p.longitude_deg).abs() < 1e-9,
            "{item:?} {p:?}"
        );
    }
    // The original items come back in order, unchanged but for their doJumpId; the new
    // ones are NAV_WAYPOINTs in the frame and at the altitude of the leg (30 m above home).
    let all = out["mission"]["items"].as_array().expect("items");
    let original = plan["mission"]["items"].as_array().expect("items");
    let mut next = 0;
    for (k, item) in all.iter().enumerate() {
        assert_eq!(
            item["doJumpId"],
            json!(k + 1),
            "items are numbered in order"
        );
        let mut bare = item.clone();
        bare["doJumpId"] = json!(null);
        let mut was = original.get(next).cloned().unwrap_or_default();
        was["doJumpId"] = json!(null);
        if item["command"] == 177 {
            // The DO_JUMP follows its target, the 500 m waypoint.
            let target = all
                .iter()
                .position(|i| i["command"] == 16 && i["params"][5] == original[1]["params"][5])
                .expect("the target");
            assert_eq!(item["params"][0], json!(target + 1));
            next += 1;
        } else if bare == was {
            next += 1;
        } else {
            assert_eq!(item["command"], 16, "{item}");
            assert_eq!(item["frame"], 3, "{item}");
            assert_eq!(item["params"][6], json!(30.0), "{item}");
            assert_eq!(item["Altitude"], json!(30.0), "{item}");
            assert_eq!(item["AltitudeMode"], json!(1), "{item}");
        }
    }
    assert_eq!(next, original.len(), "every original item is kept");
    assert!(all.len() > original.len(), "the detours add waypoints");
    // The speed change stays right after the waypoint it followed.
    let speed = all
        .iter()
        .position(|i| i["command"] == 178)
        .expect("DO_CHANGE_SPEED");
    assert_eq!(all[speed - 1]["params"][5], original[1]["params"][5]);

    // Read back, the replanned mission is the answer's path and its fences stay.
    let again: GeoPlanRequest = serde_json::from_value(json!({"qgc_plan": out, "obstacles": [],
            "uav": {"speed": 10.0, "safety_distance": 5.0}}))
    .expect("a request");
    let local = veer_core::geo::local_plan_request(&again, &Limits::default()).expect("valid");
    assert_eq!(local.global_path.len(), resp.path.len());
    for (a, b) in local.global_path.iter().zip(&resp.local.path) {
        assert!(
            (a.x - b.x).abs() < 1e-6 && (a.y - b.y).abs() < 1e-6,
            "{a:?} {b:?}"
        );
    }
}

#[test]
fn a_qgc_plan_without_a_detour_comes_back_value_equal() {
    let mut plan = qgc_plan(false);
    plan["geoFence"]["circles"] = json!([]);
    plan["geoFence"]["polygons"]
        .as_array_mut()
        .expect("polygons")
        .truncate(1);
    let resp = plan_geo(&with_outputs(plan_request(plan.clone()))).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Clear);
    assert_eq!(resp.qgc_plan, Some(plan));
}

#[test]
fn a_detour_that_would_skip_more_than_a_waypoint_is_refused_naming_the_item() {
    // The 500 m waypoint inside an exclusion circle: the core skips it (and warns).
    let blocked = |command: u64, keep_speed_change: bool| {
        let mut plan = qgc_plan(false);
        plan["mission"]["items"][1]["command"] = json!(command);
        if !keep_speed_change {
            plan["mission"]["items"]
                .as_array_mut()
                .expect("items")
                .remove(2);
        }
        let (lat, lon) = offset(500.0, 0.0);
        plan["geoFence"]["circles"] = json!([{"circle": {"center": [lat, lon], "radius": 8.0},
            "inclusion": false, "version": 1}]);
        with_outputs(plan_request(plan))
    };
    let refused = |req: &GeoPlanRequest| match plan_geo(req) {
        Err(Error::Invalid(e)) => e.violations[0].field.clone(),
        other => panic!("expected a refusal, got {other:?}"),
    };
    // A loiter is more than a place to pass.
    assert_eq!(refused(&blocked(19, false)), "qgc_plan.mission.items[1]");
    // The speed change after a skipped waypoint would never run.
    assert_eq!(refused(&blocked(16, true)), "qgc_plan.mission.items[2]");
    // A plain waypoint alone is dropped, as the core's warning says.
    let resp = plan_geo(&blocked(16, false)).expect("a plan");
    assert!(
        resp.local.warnings.iter().any(|w| w.contains("skip")),
        "{:?}",
        resp.local.warnings
    );
    let items = positioned(resp.qgc_plan.as_ref().expect("a .plan"));
    let (lat, lon) = offset(500.0, 0.0);
    assert!(items.iter().all(|i| (i.0, i.1) != (lat, lon)));
}

#[test]
fn a_global_path_comes_back_as_a_new_qgc_plan() {
    let resp = plan_geo(&with_outputs(crossing())).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Replanned);
    let out = resp.qgc_plan.expect("a .plan");
    assert_eq!(out["fileType"], "Plan");
    let items = positioned(&out);
    assert_eq!(items.len(), resp.path.len());
    for (k, (item, p)) in items.iter().zip(&resp.path).enumerate() {
        assert_eq!(
            (item.0, item.1, item.2, item.3),
            (p.latitude_deg, p.longitude_deg, 16, k as u64 + 1)
        );
    }
    assert_eq!(
        out["mission"]["plannedHomePosition"][0],
        json!(resp.path[0].latitude_deg)
    );
}

#[test]
fn the_geojson_answer_follows_rfc_7946() {
    let resp = plan_geo(&with_outputs(crossing())).expect("valid");
    let fc = serde_json::to_value(resp.geojson.as_ref().expect("GeoJSON")).expect("JSON");
    assert_eq!(fc["type"], "FeatureCollection");
    let features = fc["features"].as_array().expect("features");
    let kind = |k: &'static str| {
        features
            .iter()
            .filter(move |f| f["properties"]["kind"] == k)
    };
    let seven = |x: &serde_json::Value| {
        let x = x.as_f64().expect("a number");
        ((x * 1e7).round() / 1e7 - x).abs() < 1e-12
    };
    let path: Vec<_> = kind("path").collect();
    assert_eq!(path.len(), 1);
    let line = path[0]["geometry"]["coordinates"]
        .as_array()
        .expect("a line");
    assert_eq!(line.len(), resp.path.len());
    for (c, p) in line.iter().zip(&resp.path) {
        // [lon, lat], to 7 decimals.
        assert!((c[0].as_f64().expect("lon") - p.longitude_deg).abs() <= 0.5e-7);
        assert!((c[1].as_f64().expect("lat") - p.latitude_deg).abs() <= 0.5e-7);
        assert!(seven(&c[0]) && seven(&c[1]), "{c}");
    }
    let waypoints: Vec<_> = kind("waypoint").collect();
    assert_eq!(waypoints.len(), resp.path.len());
    assert!(
        waypoints
            .iter()
            .all(|w| w["properties"]["time"].is_string())
    );
    assert!(
        waypoints
            .iter()
            .any(|w| w["properties"]["source"] == "local")
    );
    // Both obstacles as given and the mover at the closest approach, with its margin.
    assert_eq!(kind("obstacle").count(), 2);
    let predicted: Vec<_> = kind("obstacle_predicted").collect();
    assert_eq!(predicted.len(), 1);
    assert!(
        predicted[0]["properties"]["margin_m"]
            .as_f64()
            .expect("margin")
            >= 5.0
    );
    assert_eq!(kind("window").count(), resp.local.windows.len());
    assert_eq!(kind("initial_detour").count(), resp.local.windows.len());
    for f in features {
        // Flat scalar properties.
        for (k, v) in f["properties"].as_object().expect("properties") {
            assert!(!v.is_array() && !v.is_object(), "{k}: {v}");
        }
        if f["geometry"]["type"] == "Polygon" {
            let ring = f["geometry"]["coordinates"][0].as_array().expect("a ring");
            assert_eq!(ring.first(), ring.last(), "closed");
            let area: f64 = ring
                .windows(2)
                .map(|w| {
                    let (a, b) = (&w[0], &w[1]);
                    a[0].as_f64().unwrap_or(0.0) * b[1].as_f64().unwrap_or(0.0)
                        - b[0].as_f64().unwrap_or(0.0) * a[1].as_f64().unwrap_or(0.0)
                })
                .sum();
            assert!(area > 0.0, "counter-clockwise");
        }
    }
}

#[test]
fn a_lone_ads_b_report_flies_on_along_its_velocity_from_its_last_contact() {
    let g = Geodesic::wgs84();
    // A MAVSDK AdsbVehicle: heading 045°, 20 m/s, its position 2 s old at report time.
    let (lat, lon): (f64, f64) = g.direct(HOME.0, HOME.1, 30.0, 500.0);
    let report = |tslc: f64| {
        json!({"obstacles": [{"id": "n123", "footprint": {"radius_m": 10.0}, "track": [
            {"t": 0.0, "latitude_deg": lat, "longitude_deg": lon, "nacp": 9,
             "heading_deg": 45.0, "horizontal_velocity_m_s": 20.0, "tslc_s": tslc}]}],
            "origin": {"latitude_deg": HOME.0, "longitude_deg": HOME.1},
            "times": [0.0, 10.0]})
    };
    let predict = |v: serde_json::Value| {
        let req: GeoPredictRequest = serde_json::from_value(v).expect("a request");
        veer_core::geo::predict(&req, &Limits::default(), Control::none())
    };
    let resp = predict(report(2.0)).expect("valid");
    let p = &resp.obstacles[0].predicted;
    // At t = 0 it has flown 2 s past the reported position, at t = 10 12 s: 40 m and
    // 240 m along 045° (give or take the velocity's own error).
    for (point, flown) in p.iter().zip([40.0, 240.0]) {
        let (s, azi, _, _): (f64, f64, f64, f64) =
            g.inverse(lat, lon, point.latitude_deg, point.longitude_deg);
        assert!((s - flown).abs() < 0.05 * flown, "{s} vs {flown}");
        assert!((azi - 45.0).abs() < 2.0, "{azi}");
    }
    assert!(p[1].sigma_m > p[0].sigma_m);
    let class = &resp.local.obstacles[0];
    assert_eq!(class.predicted.len(), 2, "{class:?}");

    // Half a velocity, or an impossible one, is named.
    let mut half = report(0.0);
    half["obstacles"][0]["track"][0]
        .as_object_mut()
        .expect("a fix")
        .remove("heading_deg");
    let mut negative = report(-1.0);
    negative["obstacles"][0]["track"][0]["horizontal_velocity_m_s"] = json!(900.0);
    for (v, fields) in [
        (half, vec!["obstacles[0].track[0]"]),
        (
            negative,
            vec!["obstacles[0].track[0].tslc_s", "obstacles[0].track[0]"],
        ),
    ] {
        match predict(v) {
            Err(Error::Invalid(e)) => {
                let got: Vec<String> = e.violations.into_iter().map(|f| f.field).collect();
                assert_eq!(got, fields);
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
}

#[test]
fn a_track_of_ads_b_reports_with_their_nacv_uses_their_velocities() {
    let g = Geodesic::wgs84();
    // Ten reports a second apart of an aircraft flying 090° at 15 m/s, NACp 9 (30 m) and
    // no noise: with NACv 2 the velocities narrow the prediction, and the class and the
    // local fix carry them.
    let track = |velocity_accuracy: Option<(&str, serde_json::Value)>| -> serde_json::Value {
        let fixes: Vec<serde_json::Value> = (-9..=0)
            .map(|k| {
                let (lat, lon): (f64, f64) =
                    g.direct(HOME.0, HOME.1, 90.0, 500.0 + 15.0 * f64::from(k));
                let mut fix = json!({"t": f64::from(k), "latitude_deg": lat, "longitude_deg": lon,
                    "nacp": 9, "heading_deg": 90.0, "horizontal_velocity_m_s": 15.0});
                if let Some((name, value)) = &velocity_accuracy {
                    fix[*name] = value.clone();
                }
                fix
            })
            .collect();
        json!({"obstacles": [{"id": "n1", "footprint": {"radius_m": 10.0}, "track": fixes}],
            "origin": {"latitude_deg": HOME.0, "longitude_deg": HOME.1},
            "times": [3.0, 10.0]})
    };
    let predict = |v: serde_json::Value| {
        let req: GeoPredictRequest = serde_json::from_value(v).expect("a request");
        veer_core::geo::predict(&req, &Limits::default(), Control::none())
    };
    let without = predict(track(None)).expect("valid");
    let with = predict(track(Some(("nacv", json!(2))))).expect("valid");
    let same = predict(track(Some(("accuracy_velocity_m_s", json!(3.0))))).expect("valid");
    let (a, b) = (
        &without.obstacles[0].predicted,
        &with.obstacles[0].predicted,
    );
    for (a, b) in a.iter().zip(b) {
        assert!(
            b.sigma_m < 0.5 * a.sigma_m,
            "{} vs {}",
            b.sigma_m,
            a.sigma_m
        );
    }
    // NACv 2 is 3 m/s at 95 %: the same as saying so.
    assert_eq!(with.obstacles[0].predicted, same.obstacles[0].predicted);
    // An accuracy without a velocity, two accuracies, or a code that bounds nothing.
    let mut bare = track(Some(("nacv", json!(2))));
    bare["obstacles"][0]["track"][3]
        .as_object_mut()
        .expect("a fix")
        .remove("heading_deg");
    let mut both = track(Some(("nacv", json!(2))));
    both["obstacles"][0]["track"][4]["accuracy_speed"] = json!("SA3mps");
    for (v, field) in [
        (bare, "obstacles[0].track[3]"),
        (both, "obstacles[0].track[4]"),
        (
            track(Some(("nacv", json!(0)))),
            "obstacles[0].track[0].nacv",
        ),
        (
            track(Some(("accuracy_speed", json!("SAUnknown")))),
            "obstacles[0].track[0].accuracy_speed",
        ),
    ] {
        match predict(v) {
            Err(Error::Invalid(e)) => {
                let got: Vec<String> = e.violations.into_iter().map(|f| f.field).collect();
                assert!(got.contains(&field.to_string()), "{got:?}");
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
}

#[test]
fn qgc_frames_and_the_version_1_fence_are_read_as_documented() {
    let at = offset;
    let item = |command: u32, frame: u32, p: (f64, f64), alt: f64| {
        json!({"autoContinue": true, "command": command, "doJumpId": 1, "frame": frame,
               "params": [0, null, 0, null, p.0, p.1, alt], "type": "SimpleItem"})
    };
    let ll = |p: (f64, f64)| json!([p.0, p.1]);
    let plan = json!({
        "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
        "mission": {"version": 2, "plannedHomePosition": [HOME.0, HOME.1, 488.0], "items": [
            // Relative to home, absolute, above terrain; a landing "here" has no position.
            item(22, 3, at(0.0, 0.0), 30.0),
            item(16, 0, at(500.0, 0.0), 600.0),
            item(16, 10, at(1000.0, 0.0), 40.0),
            item(21, 3, (0.0, 0.0), 0.0)
        ]},
        // Version 1: one inclusion polygon under `polygon`.
        "geoFence": {"version": 1, "polygon": [ll(at(-50.0, -100.0)), ll(at(1050.0, -100.0)),
            ll(at(1050.0, 100.0)), ll(at(-50.0, 100.0))]}
    });
    let req: GeoPlanRequest = serde_json::from_value(plan_request(plan)).expect("a request");
    let local = veer_core::geo::local_plan_request(&req, &Limits::default()).expect("valid");
    assert_eq!(local.global_path.len(), 3);
    assert!((local.global_path[2].x - 1000.0).abs() < 1e-6);
    let walls = local
        .obstacles
        .iter()
        .filter(|o| {
            o.id.as_deref()
                .is_some_and(|id| id.starts_with("geofence-inclusion-0/"))
        })
        .count();
    assert_eq!(walls, 4);
    let resp = plan_geo(&req).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Clear);
    // 488 + 30 and 600; the terrain-relative item's altitude is not comparable.
    let band = resp.altitude_m.expect("a band");
    assert_eq!((band.min, band.max), (518.0, 600.0));
}

/// A mission with a survey (QGroundControl's ComplexItem layout, version 5) on its second
/// leg and a DO_JUMP back to the waypoint after it; an exclusion box at `box_east` on
/// the path.
fn survey_plan(box_east: f64) -> serde_json::Value {
    let at = offset;
    let wp = |id: u32, command: u32, p: (f64, f64)| {
        json!({"autoContinue": true, "command": command, "doJumpId": id, "frame": 3,
               "params": [0, 0, 0, null, p.0, p.1, 30], "type": "SimpleItem",
               "AMSLAltAboveTerrain": null, "Altitude": 30, "AltitudeMode": 1})
    };
    let corners = [(400.0, -50.0), (400.0, 50.0), (450.0, 50.0), (450.0, -50.0)];
    let inner: Vec<_> = corners
        .iter()
        .enumerate()
        .map(|(k, &(e, n))| wp(3 + k as u32, 16, at(e, n)))
        .collect();
    let visual: Vec<_> = corners
        .iter()
        .map(|&(e, n)| {
            let (lat, lon) = at(e, n);
            json!([lat, lon])
        })
        .collect();
    let ll = |e: f64, n: f64| {
        let (lat, lon) = at(e, n);
        json!([lat, lon])
    };
    json!({
        "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
        "mission": {"version": 2, "firmwareType": 12, "vehicleType": 2, "hoverSpeed": 5,
            "cruiseSpeed": 15, "plannedHomePosition": [HOME.0, HOME.1, 488.0], "items": [
            wp(1, 22, at(0.0, 0.0)),
            wp(2, 16, at(300.0, 0.0)),
            {"type": "ComplexItem", "complexItemType": "survey", "version": 5, "angle": 0,
             "entryLocation": 0, "flyAlternateTransects": false, "splitConcavePolygons": false,
             "polygon": [ll(395.0, -55.0), ll(455.0, -55.0), ll(455.0, 55.0), ll(395.0, 55.0)],
             "TransectStyleComplexItem": {"CameraCalc": {"DistanceToSurface": 30, "version": 2},
                "CameraShots": 8, "CameraTriggerInTurnAround": true, "HoverAndCapture": false,
                "Items": inner, "Refly90Degrees": false, "TurnAroundDistance": 0,
                "VisualTransectPoints": visual, "version": 2}},
            wp(7, 16, at(800.0, 0.0)),
            {"autoContinue": true, "command": 177, "doJumpId": 8, "frame": 2,
             "params": [7, 1, 0, 0, 0, 0, 0], "type": "SimpleItem"}
        ]},
        "geoFence": {"version": 2, "circles": [], "polygons": [
            {"inclusion": false, "version": 1, "polygon": [ll(box_east - 10.0, -10.0),
                ll(box_east + 10.0, -10.0), ll(box_east + 10.0, 10.0), ll(box_east - 10.0, 10.0)]}
        ]}
    })
}

/// Every SimpleItem's (latitude, longitude, doJumpId) in sequence order, a complex item's
/// own items included, positioned ones only.
fn flown_items(plan: &serde_json::Value) -> Vec<(f64, f64, u64)> {
    let mut out = Vec::new();
    for item in plan["mission"]["items"].as_array().expect("items") {
        let own = item["TransectStyleComplexItem"]["Items"]
            .as_array()
            .cloned()
            .unwrap_or_else(|| vec![item.clone()]);
        for i in own {
            if let (Some(lat), Some(lon)) = (i["params"][4].as_f64(), i["params"][5].as_f64())
                && i["frame"] != 2
            {
                out.push((lat, lon, i["doJumpId"].as_u64().expect("id")));
            }
        }
    }
    out
}

#[test]
fn a_survey_is_flown_as_it_is_and_renumbered_around_a_detour_before_it() {
    let plan = survey_plan(150.0);
    let resp = plan_geo(&with_outputs(plan_request(plan.clone()))).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Replanned);
    // The survey's four corners are waypoints of the path.
    let global = resp
        .local
        .path
        .iter()
        .filter(|p| p.source == veer_core::model::SourceMsg::Global)
        .count();
    assert!(global >= 7, "{global}");
    let out = resp.qgc_plan.expect("a .plan");
    let flown = flown_items(&out);
    assert_eq!(flown.len(), resp.path.len());
    for (item, p) in flown.iter().zip(&resp.path) {
        // Kept items are the request's own numbers, the path their round trip (≤ 1e-13°).
        assert!(
            (item.0 - p.latitude_deg).abs() < 1e-9 && (item.1 - p.longitude_deg).abs() < 1e-9,
            "{item:?} {p:?}"
        );
    }
    // Numbered 1, 2, … through the survey's own items; the survey otherwise unchanged.
    let items = out["mission"]["items"].as_array().expect("items");
    let mut ids = Vec::new();
    for item in items {
        match item["TransectStyleComplexItem"]["Items"].as_array() {
            Some(inner) => ids.extend(inner.iter().map(|i| i["doJumpId"].clone())),
            None => ids.push(item["doJumpId"].clone()),
        }
    }
    let expected: Vec<_> = (1..=ids.len()).map(|n| json!(n)).collect();
    assert_eq!(ids, expected);
    let survey = items
        .iter()
        .find(|i| i["type"] == "ComplexItem")
        .expect("the survey");
    let original = &plan["mission"]["items"][2];
    let strip = |v: &serde_json::Value| {
        let mut v = v.clone();
        for i in v["TransectStyleComplexItem"]["Items"]
            .as_array_mut()
            .expect("items")
        {
            i["doJumpId"] = json!(null);
        }
        v
    };
    assert_eq!(strip(survey), strip(original));
    // The DO_JUMP still targets the waypoint after the survey.
    let jump = items.last().expect("the jump");
    let target = items[items.len() - 2]["doJumpId"].clone();
    assert_eq!(jump["params"][0], target);
    assert_ne!(target, json!(7), "the detour moved it");
}

#[test]
fn a_detour_into_a_survey_is_refused_naming_it() {
    // The box sits on the survey's first transect.
    match plan_geo(&with_outputs(plan_request(survey_plan(400.0)))) {
        Err(Error::Invalid(e)) => {
            assert_eq!(e.violations[0].field, "qgc_plan.mission.items[2]");
            assert!(e.violations[0].message.contains("survey"), "{e:?}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn a_mission_version_1_plan_keeps_its_layout() {
    // QGroundControl's older layout: `coordinate` beside 4 params.
    let at = offset;
    let item = |id: u32, command: u32, p: (f64, f64)| {
        json!({"autoContinue": true, "command": command, "coordinate": [p.0, p.1, 20],
               "doJumpId": id, "frame": 3, "params": [0, 0, 0, null], "type": "SimpleItem"})
    };
    let ll = |e: f64, n: f64| {
        let (lat, lon) = at(e, n);
        json!([lat, lon])
    };
    let plan = json!({
        "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
        "mission": {"version": 1, "plannedHomePosition": [HOME.0, HOME.1, 20], "items": [
            item(1, 22, at(0.0, 0.0)),
            {"autoContinue": true, "command": 205, "coordinate": [0, 0, 2], "doJumpId": 2,
             "frame": 2, "params": [0, 0, 0, 0], "type": "SimpleItem"},
            item(3, 16, at(600.0, 0.0))
        ]},
        "geoFence": {"version": 1, "polygon": []},
        "obstacles": []
    });
    let mut req = plan_request(plan);
    req["obstacles"] = json!([{"id": "box", "polygon": [
        {"latitude_deg": ll(280.0, -20.0)[0], "longitude_deg": ll(280.0, -20.0)[1]},
        {"latitude_deg": ll(320.0, -20.0)[0], "longitude_deg": ll(320.0, -20.0)[1]},
        {"latitude_deg": ll(320.0, 20.0)[0], "longitude_deg": ll(320.0, 20.0)[1]},
        {"latitude_deg": ll(280.0, 20.0)[0], "longitude_deg": ll(280.0, 20.0)[1]}]}]);
    req["qgc_plan"]
        .as_object_mut()
        .expect("a plan")
        .remove("obstacles");
    let resp = plan_geo(&with_outputs(req)).expect("valid");
    assert_eq!(resp.local.status, StatusMsg::Replanned);
    let out = resp.qgc_plan.expect("a .plan");
    let items = out["mission"]["items"].as_array().expect("items");
    assert!(items.len() > 3);
    for (i, item) in items.iter().enumerate() {
        assert_eq!(
            item["params"].as_array().expect("params").len(),
            4,
            "{item}"
        );
        assert!(item["coordinate"].is_array(), "{item}");
        assert_eq!(item["doJumpId"], json!(i + 1));
    }
    // The mount command still follows the takeoff; new waypoints come after it, at 20 m.
    assert_eq!(items[1]["command"], 205);
    assert_eq!(items[2]["command"], 16);
    assert_eq!(items[2]["coordinate"][2], json!(20.0));
}

#[test]
fn a_previous_plan_in_degrees_is_kept_as_in_metres() {
    let first = plan_geo(&serde_json::from_value(crossing()).expect("a request")).expect("valid");
    assert_eq!(first.local.status, StatusMsg::Replanned);
    let mut again = crossing();
    again["origin"] = serde_json::to_value(first.origin).expect("JSON");
    again["previous_plan"] = json!({"path": first.path});
    again["planner"]["seed"] = json!(9);
    let second = plan_geo(&serde_json::from_value(again).expect("a request")).expect("valid");
    let c = second.local.continuity.as_ref().expect("continuity");
    assert_eq!(c.kind, veer_core::model::ContinuityKindMsg::Kept, "{c:?}");
    assert_eq!(second.path.len(), first.path.len());
    for (a, b) in second.path.iter().zip(&first.path) {
        assert!(
            (a.latitude_deg - b.latitude_deg).abs() < 1e-9
                && (a.longitude_deg - b.longitude_deg).abs() < 1e-9
        );
    }
}
