//! Fleet planning (DESIGN §5.7): each UAV planned against the obstacles and the UAVs before
//! it. Separations are checked by the tests' own sampling of the final paths, not by the
//! planner's geometry.

use veer_judge as support;

use serde_json::json;
use support::fleet::{
    airspace_fleet, depot_fleet, pairs_too_close, random_fleet, sampled_separation,
    sequential_fleet, with_leeway,
};
use support::{P, segment_polygon};
use veer_core::engine::{self, Control};
use veer_core::error::Error;
use veer_core::model::{
    FleetPlanRequest, FleetPlanResponse, MotionClassMsg, PlanRequest, PlanResponse, StatusMsg,
};
use veer_core::validate::Limits;

fn fleet(v: &serde_json::Value) -> Result<FleetPlanResponse, Error> {
    let req: FleetPlanRequest = serde_json::from_value(v.clone()).expect("a fleet request");
    veer_core::fleet::plan(&req, &Limits::default(), Control::none())
}

fn single(v: &serde_json::Value) -> PlanResponse {
    let req: PlanRequest = serde_json::from_value(v.clone()).expect("a request");
    engine::plan(&req, &Limits::default(), Control::none()).expect("valid")
}

#[test]
fn two_uavs_meeting_at_a_crossing_are_separated_by_the_later_one() {
    // A flies east, B north; alone, both reach (100, 0) at t = 10.
    let req = json!({
        "uavs": [
            {"id": "B", "global_path": [{"x": 100, "y": -100}, {"x": 100, "y": 100}],
             "uav": {"speed": 10, "safety_distance": 5}},
            {"id": "A", "global_path": [{"x": 0, "y": 0}, {"x": 200, "y": 0}],
             "uav": {"speed": 10, "safety_distance": 5}, "priority": 1}
        ],
        "planner": {"seed": 7}
    });
    let resp = fleet(&req).expect("valid");
    let (b, a) = (&resp.uavs[0], &resp.uavs[1]);
    assert_eq!(
        (a.id.as_str(), a.order, b.id.as_str(), b.order),
        ("A", 0, "B", 1)
    );
    assert_eq!(a.plan.status, StatusMsg::Clear);
    assert_eq!(b.plan.status, StatusMsg::Replanned, "{:?}", b.plan.reason);
    let seen = &b.plan.obstacles[0];
    assert_eq!(
        (seen.id.as_str(), seen.motion),
        ("uav:A", MotionClassMsg::Intent)
    );
    assert!(seen.threat);
    let d = sampled_separation(&a.plan.path, &b.plan.path);
    assert!(d >= 10.0 - 1e-3, "{d} m");
    assert_eq!(resp.separations.len(), 1);
    let s = &resp.separations[0];
    assert_eq!(s.required_m, 10.0);
    assert!(
        (s.min_distance_m.expect("they fly together") - d).abs() < 0.05,
        "{s:?} against {d}"
    );
    assert!(resp.deconflicted);
    // A, planned first with nothing in its way, is what A alone gets.
    let alone = single(&json!({
        "global_path": [{"x": 0, "y": 0}, {"x": 200, "y": 0}], "obstacles": [],
        "uav": {"speed": 10, "safety_distance": 5}, "planner": {"seed": 7}
    }));
    assert_eq!(alone.path, a.plan.path);
    // Footprints add to the separation each pair needs.
    let mut wide = req.clone();
    wide["uavs"][0]["footprint_radius_m"] = json!(2.0);
    wide["uavs"][1]["footprint_radius_m"] = json!(1.5);
    let resp = fleet(&wide).expect("valid");
    assert_eq!(resp.separations[0].required_m, 13.5);
    let d = sampled_separation(&resp.uavs[0].plan.path, &resp.uavs[1].plan.path);
    assert!(d >= 13.5 - 1e-3, "{d} m");
}

#[test]
fn over_random_fleets_no_two_final_paths_come_closer_than_they_need() {
    let (mut pairs, mut infeasible, mut fleets_clean) = (0, 0, 0);
    for seed in 0..16u64 {
        let n = 2 + (seed as usize * 7) % 19;
        let req = random_fleet(seed, n);
        let resp = fleet(&req).expect("valid");
        assert_eq!(resp.uavs.len(), n);
        let box_polygon: Vec<P> = req["obstacles"][0]["polygon"]
            .as_array()
            .expect("a polygon")
            .iter()
            .map(|p| (p["x"].as_f64().expect("x"), p["y"].as_f64().expect("y")))
            .collect();
        let safety = |i: usize| {
            req["uavs"][i]["uav"]["safety_distance"]
                .as_f64()
                .expect("s")
        };
        let mut clean = true;
        for (i, a) in resp.uavs.iter().enumerate() {
            if a.plan.status == StatusMsg::Infeasible {
                infeasible += 1;
                clean = false;
                continue;
            }
            // Against the shared static box, exactly.
            for w in a.plan.path.windows(2) {
                let d = segment_polygon((w[0].x, w[0].y), (w[1].x, w[1].y), &box_polygon);
                assert!(
                    d >= safety(i) - 1e-6,
                    "seed {seed} {}: {d} m from the box",
                    a.id
                );
            }
            // Against the shared obstacles as a single plan is held to (the mover by its
            // predicted margin, sampled densely by the tests' own geometry).
            let own: PlanRequest = serde_json::from_value(json!({
                "global_path": req["uavs"][i]["global_path"], "obstacles": req["obstacles"],
                "uav": req["uavs"][i]["uav"]
            }))
            .expect("a request");
            let excess = support::worst_excess(&own, &a.plan);
            assert!(excess >= -1e-3, "seed {seed} {}: {excess} m inside", a.id);
            for (j, b) in resp.uavs.iter().enumerate().skip(i + 1) {
                if b.plan.status == StatusMsg::Infeasible {
                    continue;
                }
                pairs += 1;
                let d = sampled_separation(&a.plan.path, &b.plan.path);
                let need = safety(i) + safety(j);
                assert!(
                    d >= need - 1e-3,
                    "seed {seed}: {} and {} {d} m apart, need {need}",
                    a.id,
                    b.id
                );
            }
        }
        assert_eq!(resp.deconflicted, clean, "seed {seed}");
        fleets_clean += usize::from(clean);
        // The same request, the same answer.
        let again = fleet(&req).expect("valid");
        for (x, y) in resp.uavs.iter().zip(&again.uavs) {
            assert_eq!(x.plan.path, y.plan.path, "seed {seed}");
        }
        assert_eq!(resp.separations, again.separations);
    }
    eprintln!(
        "{pairs} pairs checked, {infeasible} UAVs infeasible, {fleets_clean} of 16 fleets fully deconflicted"
    );
    assert!(pairs > 500, "{pairs}");
    // The wait at each goal is judged (DESIGN §3.9): a goal the mover crosses within the
    // hold after the arrival has no safe plan. 10 of 16 here on 2026-12-25; 11 when a
    // detour past the other UAVs alone was also polished over its room (DESIGN §5.1), 70
    // against 69 of the first 96 such fleets.
    assert!(fleets_clean >= 10, "{fleets_clean} of 16");
}

#[test]
fn uavs_that_never_meet_get_the_paths_they_would_get_alone() {
    let mut req = random_fleet(3, 4);
    // Move each UAV into its own square kilometre.
    for (k, u) in req["uavs"]
        .as_array_mut()
        .expect("uavs")
        .iter_mut()
        .enumerate()
    {
        for p in u["global_path"].as_array_mut().expect("a path") {
            p["x"] = json!(p["x"].as_f64().expect("x") + 5000.0 * k as f64);
        }
    }
    let resp = fleet(&req).expect("valid");
    for (k, u) in resp.uavs.iter().enumerate() {
        let own = &req["uavs"][k];
        let alone = single(&json!({
            "global_path": own["global_path"], "obstacles": req["obstacles"],
            "uav": own["uav"], "planner": req["planner"]
        }));
        assert_eq!(alone.status, u.plan.status, "{}", u.id);
        assert_eq!(alone.path, u.plan.path, "{}", u.id);
    }
}

#[test]
fn a_bad_fleet_is_refused_naming_the_field() {
    let fields = |req: serde_json::Value| -> Vec<String> {
        match fleet(&req) {
            Err(Error::Invalid(e)) => e.violations.into_iter().map(|v| v.field).collect(),
            other => panic!("not refused: {other:?}"),
        }
    };
    let uav = |id: &str| {
        json!({"id": id, "global_path": [{"x": 0, "y": 0}, {"x": 100, "y": 0}],
            "uav": {"speed": 10, "safety_distance": 5}})
    };
    assert_eq!(fields(json!({"uavs": []})), ["uavs"]);
    let many: Vec<serde_json::Value> = (0..100_000).map(|i| uav(&format!("u{i}"))).collect();
    assert_eq!(fields(json!({"uavs": many})), ["uavs"]);
    assert_eq!(
        fields(json!({"uavs": [uav("a"), uav("a")]})),
        ["uavs[1].id"]
    );
    let mut bad = uav("b");
    bad["global_path"][1]["x"] = json!(f64::MAX);
    bad["footprint_radius_m"] = json!(-1);
    assert_eq!(
        fields(json!({"uavs": [uav("a"), bad]})),
        ["uavs[1].footprint_radius_m", "uavs[1].global_path[1].x"]
    );
    let mut slow = uav("b");
    slow["uav"]["speed"] = json!(5e-324);
    assert_eq!(
        fields(json!({"uavs": [uav("a"), slow]})),
        ["uavs[1].uav.speed"]
    );
    // A shared obstacle's error is named once, not once per UAV.
    assert_eq!(
        fields(json!({"uavs": [uav("a"), uav("b")],
            "obstacles": [{"polygon": [{"x": 0, "y": 0}]}]})),
        ["obstacles[0].polygon"]
    );
}

#[test]
fn the_reported_separation_is_the_exact_closest_approach() {
    // Two straight flights whose closest approach falls between their waypoints' times.
    let req = json!({
        "uavs": [
            {"id": "a", "global_path": [{"x": 0, "y": 0}, {"x": 100, "y": 0}],
             "uav": {"speed": 10, "safety_distance": 1}},
            {"id": "b", "global_path": [{"x": 50, "y": -60}, {"x": 50, "y": 140}],
             "uav": {"speed": 10, "safety_distance": 1}}
        ],
        "planner": {"seed": 1}
    });
    let resp = fleet(&req).expect("valid");
    // Relative position (50 − 10t, −60 + 10t): closest at t = 5.5, √(5² + 5²) apart.
    let s = &resp.separations[0];
    assert!((s.t.expect("a time") - 5.5).abs() < 1e-9, "{s:?}");
    assert!(
        (s.min_distance_m.expect("a distance") - 50f64.sqrt()).abs() < 1e-9,
        "{s:?}"
    );
}

/// Over shared airspaces, the fleet planner (plans alone, then only the UAVs that meet
/// planned again) keeps apart every fleet that the sequential priority planner keeps apart,
/// with no pair too close by the judge's own sampling, and the same path lengths at the
/// median.
#[test]
fn over_shared_airspaces_the_fleet_keeps_apart_what_the_sequential_planner_does() {
    let limits = Limits::default();
    let (mut ratios, mut replanned) = (Vec::new(), 0);
    for seed in 0..6u64 {
        let n = 10 + 2 * seed as usize;
        let req = airspace_fleet(seed, n);
        let resp = fleet(&req).expect("valid");
        let paths: Vec<_> = resp.uavs.iter().map(|u| u.plan.path.clone()).collect();
        let too_close = pairs_too_close(&paths, &|_| 5.0, 15.0);
        assert_eq!(too_close, 0, "seed {seed}");
        let infeasible = resp
            .uavs
            .iter()
            .filter(|u| u.plan.status == StatusMsg::Infeasible)
            .count();
        assert_eq!(resp.deconflicted, infeasible == 0, "seed {seed}");
        let sequential = sequential_fleet(&req, &limits);
        let seq_paths: Vec<_> = sequential.iter().map(|p| p.path.clone()).collect();
        let seq_clean = sequential.iter().all(|p| p.status != StatusMsg::Infeasible)
            && pairs_too_close(&seq_paths, &|_| 5.0, 15.0) == 0;
        assert!(resp.deconflicted || !seq_clean, "seed {seed}");
        for (u, s) in resp.uavs.iter().zip(&sequential) {
            replanned += usize::from(u.plan.obstacles.iter().any(|o| o.id.starts_with("uav:")));
            if u.plan.path.len() > 1 && s.path.len() > 1 {
                ratios.push(length(&u.plan.path) / length(&s.path));
            }
        }
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    eprintln!(
        "{} UAVs, {replanned} planned again, median length ratio {median}",
        ratios.len()
    );
    assert!((median - 1.0).abs() <= 0.01, "{median}");
    // Some UAVs met others, or the comparison would prove little.
    assert!(replanned >= 5, "{replanned}");
}

/// Pairs that never come within 100 m of their separation are not listed, and a fleet of
/// them is deconflicted.
#[test]
fn only_pairs_that_come_near_are_listed() {
    let uav = |id: &str, y: f64| {
        json!({"id": id, "global_path": [{"x": 0, "y": y}, {"x": 300, "y": y}],
               "uav": {"speed": 10, "safety_distance": 5}})
    };
    let resp = fleet(&json!({
        "uavs": [uav("a", 0.0), uav("b", 50.0), uav("c", 500.0)],
        "planner": {"seed": 2}
    }))
    .expect("valid");
    assert!(resp.deconflicted);
    // a and b fly 50 m apart (40 m spare): listed; c is 450 m from b.
    assert_eq!(resp.separations.len(), 1, "{:?}", resp.separations);
    let s = &resp.separations[0];
    assert_eq!((s.a.as_str(), s.b.as_str()), ("a", "b"));
    assert!((s.min_distance_m.expect("a distance") - 50.0).abs() < 1e-9);
}

/// B's pad lies 2 m beside A's line 5 m after A's start: at t = 0 they are √29 m apart,
/// inside the 10 m they need, so B has no detour. Held on the ground, B leaves when A is
/// 10 m away: A is at (10t − 5, 0) and B at (0, 2) until it leaves, so at a delay d the pair
/// is √((10d − 5)² + 4) apart, ≥ 10 from d = 1.48 s; of the delays tried (1, 2, … 8 s up
/// to 8 s), 2 s is the first.
#[test]
fn a_uav_whose_pad_is_flown_over_leaves_once_the_other_has_passed() {
    let mut req = json!({
        "uavs": [
            {"id": "A", "global_path": [{"x": -5, "y": 0}, {"x": 200, "y": 0}],
             "uav": {"speed": 10, "safety_distance": 5}, "priority": 1},
            {"id": "B", "global_path": [{"x": 0, "y": 2}, {"x": 0, "y": 200}],
             "uav": {"speed": 10, "safety_distance": 5}}
        ],
        "planner": {"seed": 3}
    });
    let resp = fleet(&req).expect("valid");
    assert_eq!(resp.uavs[1].plan.status, StatusMsg::Infeasible);
    assert_eq!((resp.uavs[1].delay_s, resp.uavs[1].speed), (None, None));
    assert!(!resp.deconflicted);
    // A lower speed does not help a UAV that is too close before it moves.
    req["uavs"][1]["min_speed"] = json!(2.0);
    let resp = fleet(&req).expect("valid");
    assert_eq!(resp.uavs[1].plan.status, StatusMsg::Infeasible);
    assert_eq!(resp.uavs[1].speed, None);
    req["uavs"][1]["max_delay_s"] = json!(8.0);
    let resp = fleet(&req).expect("valid");
    let (a, b) = (&resp.uavs[0], &resp.uavs[1]);
    assert_eq!((b.delay_s, b.speed), (Some(2.0), None));
    assert_eq!((a.delay_s, a.speed), (None, None));
    assert_ne!(b.plan.status, StatusMsg::Infeasible, "{:?}", b.plan.reason);
    assert_eq!(b.plan.path[0].t, 2.0);
    assert!(resp.deconflicted, "{:?}", resp.separations);
    let d = sampled_separation(&a.plan.path, &b.plan.path);
    assert!(d >= 10.0 - 1e-3, "{d} m");
    // The pair measure starts when B leaves: (15, 0) and (0, 2).
    let s = &resp.separations[0];
    assert!(
        (s.min_distance_m.expect("both fly") - 229f64.sqrt()).abs() < 1e-6,
        "{s:?}"
    );
    // A UAV in the air cannot be held on the ground; bounds are named.
    let mut flying = req.clone();
    flying["uavs"][1]["previous_plan"] = json!({"path": [
        {"x": 0, "y": 2, "t": 0, "source": "global"},
        {"x": 0, "y": 200, "t": 19.8, "source": "global"}
    ]});
    flying["uavs"][1]["min_speed"] = json!(11.0);
    flying["uavs"][0]["max_delay_s"] = json!(-1.0);
    match fleet(&flying) {
        Err(Error::Invalid(e)) => {
            let fields: Vec<&str> = e.violations.iter().map(|v| v.field.as_str()).collect();
            assert_eq!(
                fields,
                [
                    "uavs[0].max_delay_s",
                    "uavs[1].max_delay_s",
                    "uavs[1].min_speed"
                ]
            );
        }
        other => panic!("not refused: {other:?}"),
    }
}

/// A depot launching its fleet at once leaves UAVs with no detour (a UAV planned before
/// flies over the pad in its first seconds). Allowed to leave later or to fly slower, fewer
/// are `infeasible`; each answer says what it was given and its path keeps it: it leaves
/// that much later or flies no faster, within the bounds; no pair comes too close by the
/// judge's sampling, and a UAV that needed nothing is answered as without.
#[test]
fn a_crowded_depot_leaves_fewer_uavs_infeasible_when_they_may_wait_or_slow() {
    let infeasible = |resp: &FleetPlanResponse| {
        resp.uavs
            .iter()
            .filter(|u| u.plan.status == StatusMsg::Infeasible)
            .count()
    };
    let (mut without, mut delayed, mut slowed) = (0, 0, 0);
    let (mut delays, mut speeds) = (0, 0);
    for seed in 0..4u64 {
        let base = depot_fleet(seed, 19, false);
        let plain = fleet(&base).expect("valid");
        without += infeasible(&plain);
        for (leeway, count) in [
            (with_leeway(base.clone(), Some(30.0), None), &mut delayed),
            (with_leeway(base.clone(), None, Some(0.5)), &mut slowed),
        ] {
            let resp = fleet(&leeway).expect("valid");
            *count += infeasible(&resp);
            let paths: Vec<_> = resp.uavs.iter().map(|u| u.plan.path.clone()).collect();
            assert_eq!(pairs_too_close(&paths, &|_| 5.0, 15.0), 0, "seed {seed}");
            assert_eq!(resp.deconflicted, infeasible(&resp) == 0, "seed {seed}");
            // Up to the first UAV retimed, in planning order, every answer is as without.
            let first_retimed = resp
                .uavs
                .iter()
                .filter(|u| u.delay_s.is_some() || u.speed.is_some())
                .map(|u| u.order)
                .min()
                .unwrap_or(u32::MAX);
            let asked = leeway["uavs"].as_array().expect("uavs");
            for ((u, asked), alone) in resp.uavs.iter().zip(asked).zip(&plain.uavs) {
                let speed = asked["uav"]["speed"].as_f64().expect("a speed");
                if u.order < first_retimed {
                    assert_eq!(u.plan.path, alone.plan.path, "seed {seed} {}", u.id);
                }
                match (u.delay_s, u.speed) {
                    (None, None) => {}
                    (Some(d), None) => {
                        delays += 1;
                        assert!(d > 0.0 && d <= 30.0, "{d}");
                        assert_ne!(u.plan.status, StatusMsg::Infeasible);
                        assert!((u.plan.path[0].t - d).abs() < 1e-9, "seed {seed} {}", u.id);
                    }
                    (None, Some(v)) => {
                        speeds += 1;
                        assert!(v < speed && v >= 0.5 * speed - 1e-9, "{v} of {speed}");
                        assert_ne!(u.plan.status, StatusMsg::Infeasible);
                        for w in u.plan.path.windows(2) {
                            let d = (w[1].x - w[0].x).hypot(w[1].y - w[0].y);
                            assert!(d <= v * (w[1].t - w[0].t) + 1e-6, "seed {seed} {}", u.id);
                        }
                    }
                    both => panic!("both retimings: {both:?}"),
                }
            }
        }
    }
    eprintln!(
        "infeasible UAVs of 76: {without} without leeway, {delayed} with up to 30 s of delay \
         ({delays} delayed), {slowed} down to half speed ({speeds} slowed)"
    );
    // 8, 0 (8 delayed) and 7 (1 slowed) on 2026-12-24: the UAVs with no detour are too
    // close before they move, which waiting mends and flying slower mostly does not.
    assert!(without >= 4, "the depot is not crowded: {without}");
    assert!(4 * delayed <= without, "{without} {delayed}");
    assert!(slowed <= without, "{without} {slowed}");
    assert!(delays > 0 && speeds > 0);
}

fn length(path: &[veer_core::model::PathPointMsg]) -> f64 {
    path.windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum()
}
