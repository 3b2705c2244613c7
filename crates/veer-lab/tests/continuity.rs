//! Continuity with the previous plan (DESIGN §5.6): kept while it is safe and not beaten by
//! the switch margin, switched (saying why) otherwise, and in closed loop no weaving.

use serde_json::json;
use veer_core::engine::{self, Control};
use veer_core::error::Error;
use veer_core::model::{
    ContinuityCauseMsg, ContinuityKindMsg, PlanRequest, PlanResponse, StatusMsg, position_at,
};
use veer_core::validate::Limits;

fn plan(v: &serde_json::Value) -> Result<PlanResponse, Error> {
    let req: PlanRequest = serde_json::from_value(v.clone()).expect("a request");
    engine::plan(&req, &Limits::default(), Control::none())
}

fn boxed(x0: f64, x1: f64, y0: f64, y1: f64) -> serde_json::Value {
    json!({"polygon": [{"x": x0, "y": y0}, {"x": x1, "y": y0}, {"x": x1, "y": y1}, {"x": x0, "y": y1}]})
}

fn request() -> serde_json::Value {
    json!({
        "global_path": [{"x": 0, "y": 0}, {"x": 400, "y": 0}],
        "obstacles": [boxed(180.0, 220.0, -80.0, 80.0)],
        "uav": {"speed": 10, "safety_distance": 5}, "planner": {"seed": 3}
    })
}

#[test]
fn a_previous_plan_that_is_still_good_is_kept_as_it_was() {
    let first = plan(&request()).expect("valid");
    assert_eq!(first.status, StatusMsg::Replanned);
    assert!(
        first.continuity.is_none(),
        "no previous plan, nothing to say"
    );
    // A second later, from where the plan put the vehicle, another seed.
    let at = veer_core::model::position_at(&first.path, 1.0).expect("a position");
    let mut again = request();
    again["global_path"][0] = json!({"x": at.0, "y": at.1});
    again["uav"]["start_time"] = json!(1.0);
    again["planner"]["seed"] = json!(4);
    again["previous_plan"] = json!({"path": first.path});
    let second = plan(&again).expect("valid");
    let c = second.continuity.as_ref().expect("continuity");
    assert_eq!(c.kind, ContinuityKindMsg::Kept, "{c:?}");
    assert_eq!(c.cause, ContinuityCauseMsg::StillSafe, "{c:?}");
    assert_eq!(second.status, StatusMsg::Replanned);
    // The same points from the vehicle on, at the same times.
    let later: Vec<_> = first.path.iter().filter(|p| p.t > 1.0).collect();
    assert_eq!(second.path.len(), later.len() + 1);
    for (a, b) in second.path[1..].iter().zip(later) {
        assert_eq!((a.x, a.y, a.source), (b.x, b.y, b.source));
        assert!((a.t - b.t).abs() < 1e-6, "{a:?} {b:?}");
    }
}

#[test]
fn a_previous_plan_is_replaced_when_unsafe_or_clearly_beaten_and_the_answer_says_why() {
    let first = plan(&request()).expect("valid");
    // A new obstacle on the previous detour.
    let detour = first
        .path
        .iter()
        .find(|p| p.source == veer_core::model::SourceMsg::Local)
        .expect("a detour");
    let mut unsafe_now = request();
    unsafe_now["obstacles"]
        .as_array_mut()
        .expect("obstacles")
        .push(boxed(
            detour.x - 3.0,
            detour.x + 3.0,
            detour.y - 3.0,
            detour.y + 3.0,
        ));
    unsafe_now["previous_plan"] = json!({"path": first.path});
    let resp = plan(&unsafe_now).expect("valid");
    let c = resp.continuity.expect("continuity");
    assert_eq!(
        (c.kind, c.cause),
        (ContinuityKindMsg::Switched, ContinuityCauseMsg::Unsafe)
    );
    assert!(c.reason.contains("no longer keeps the margins"), "{c:?}");
    // The obstacle gone: the straight path is faster and passes no obstacle on another side,
    // a refinement, which needs no switch margin. The vehicle is committed to the previous
    // path's next second: the answer flies it, then goes straight to the goal.
    let mut gone = request();
    gone["obstacles"] = json!([]);
    gone["previous_plan"] = json!({"path": first.path});
    let excess = first.flight_time / 40.0 - 1.0;
    let resp = plan(&gone).expect("valid");
    let c = resp.continuity.expect("continuity");
    assert_eq!(
        (c.kind, c.cause, resp.status),
        (
            ContinuityKindMsg::Switched,
            ContinuityCauseMsg::Refined,
            StatusMsg::Replanned
        ),
        "{c:?} ({excess})"
    );
    assert!(c.reason.contains("same side"), "{c:?}");
    assert!(c.reason.contains("first 1.0 s kept as committed"), "{c:?}");
    for t in [0.25, 0.5, 1.0] {
        assert_eq!(
            position_at(&resp.path, t),
            position_at(&first.path, t),
            "{t}"
        );
    }
    assert_eq!(
        resp.path.len(),
        3,
        "vehicle, commit point, goal: {:?}",
        resp.path
    );
    // Without a commitment, the straight path at once.
    gone["planner"]["commit_horizon_s"] = json!(0.0);
    let resp = plan(&gone).expect("valid");
    assert_eq!(resp.status, StatusMsg::Clear);
    assert_eq!(resp.path.len(), 2);
    // However wide the switch margin.
    gone["planner"]["commit_horizon_s"] = json!(1.0);
    gone["planner"]["switch_margin"] = json!(1.0);
    let resp = plan(&gone).expect("valid");
    assert_eq!(
        resp.continuity.expect("continuity").cause,
        ContinuityCauseMsg::Refined
    );
    // A previous path for another mission cannot be compared.
    let mut elsewhere = request();
    elsewhere["global_path"][1] = json!({"x": 400, "y": 50});
    elsewhere["previous_plan"] = json!({"path": first.path});
    let c = plan(&elsewhere)
        .expect("valid")
        .continuity
        .expect("continuity");
    assert_eq!(
        (c.kind, c.cause),
        (ContinuityKindMsg::New, ContinuityCauseMsg::NotComparable)
    );
    assert!(c.reason.contains("end where the mission does"), "{c:?}");
}

#[test]
fn passing_on_the_other_side_must_beat_the_switch_margin() {
    // A box reaching far above the mission and a little below it. The previous path passes
    // above, safely but 22 % slower than passing below (48.8 s against about 40.1 s).
    let mut req = request();
    req["obstacles"] = json!([boxed(180.0, 220.0, -10.0, 120.0)]);
    let leg = 170.0_f64.hypot(130.0) / 10.0;
    req["previous_plan"] = json!({"path": [
        {"x": 0.0, "y": 0.0, "t": 0.0, "source": "global"},
        {"x": 170.0, "y": 130.0, "t": leg, "source": "local"},
        {"x": 230.0, "y": 130.0, "t": leg + 6.0, "source": "local"},
        {"x": 400.0, "y": 0.0, "t": 2.0 * leg + 6.0, "source": "global"},
    ]});
    req["planner"]["commit_horizon_s"] = json!(0.0);
    let above = |r: &PlanResponse| r.path.iter().any(|p| p.y > 100.0);
    // Past the default margin of 10 %: the answer passes below, and says why.
    let resp = plan(&req).expect("valid");
    let c = resp.continuity.as_ref().expect("continuity");
    assert_eq!(c.cause, ContinuityCauseMsg::Faster, "{c:?}");
    assert!(!above(&resp), "{:?}", resp.path);
    let longer: f64 = c
        .reason
        .split("takes ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .expect("a figure in the reason");
    assert!(
        (longer - 100.0 * (48.8 / resp.flight_time - 1.0)).abs() < 0.5,
        "{longer} % for {} s",
        resp.flight_time
    );
    // Not past a margin of 30 %: the vehicle stays above (on a tighter path above, perhaps).
    req["planner"]["switch_margin"] = json!(0.3);
    let resp = plan(&req).expect("valid");
    let c = resp.continuity.as_ref().expect("continuity");
    assert!(
        matches!(
            c.cause,
            ContinuityCauseMsg::StillSafe | ContinuityCauseMsg::Refined
        ),
        "{c:?}"
    );
    assert!(above(&resp), "{:?}", resp.path);
}

#[test]
fn the_committed_second_gives_way_when_it_is_no_longer_safe() {
    let first = plan(&request()).expect("valid");
    // A small obstacle 2.5 m beside where the previous path is a second from now: the
    // vehicle (10 m away) is clear of it, the committed second is not.
    let at = position_at(&first.path, 1.0).expect("a position");
    let ahead = position_at(&first.path, 1.1).expect("a position");
    let (dx, dy) = (ahead.0 - at.0, ahead.1 - at.1);
    let n = dx.hypot(dy);
    let (cx, cy) = (at.0 - 3.0 * dy / n, at.1 + 3.0 * dx / n);
    let mut req = request();
    req["obstacles"]
        .as_array_mut()
        .expect("obstacles")
        .push(boxed(cx - 0.5, cx + 0.5, cy - 0.5, cy + 0.5));
    req["previous_plan"] = json!({"path": first.path});
    let resp = plan(&req).expect("valid");
    assert_eq!(resp.status, StatusMsg::Replanned, "{:?}", resp.reason);
    let c = resp.continuity.expect("continuity");
    assert_eq!(c.cause, ContinuityCauseMsg::Unsafe, "{c:?}");
    assert!(!c.reason.contains("committed"), "{c:?}");
    assert!(
        resp.min_clearance.expect("a path") >= 5.0 - 1e-6,
        "{:?}",
        resp.min_clearance
    );
    assert_ne!(
        position_at(&resp.path, 1.0),
        Some(at),
        "it moved off the committed second"
    );
}

#[test]
fn a_new_path_keeps_the_previous_side_when_that_side_is_nearly_as_good() {
    // A target head-on along the mission, symmetric: passing above or below costs the
    // same, and a fresh search picks either by its seed. The previous path passed above, wide; the
    // answer is a better path, and above, whatever the seed.
    let t = |x: f64, y: f64, t: f64| json!({"x": x, "y": y, "t": t, "source": "local"});
    let wide = [
        json!({"x": 0.0, "y": 0.0, "t": 0.0, "source": "global"}),
        t(150.0, 90.0, 17.492_855_684_535_9),
        t(250.0, 90.0, 27.492_855_684_535_9),
        json!({"x": 400.0, "y": 0.0, "t": 44.985_711_369_071_8, "source": "global"}),
    ];
    let above = |r: &PlanResponse| {
        let ys: Vec<f64> = r.path.iter().map(|p| p.y).collect();
        let (lo, hi) = ys
            .iter()
            .fold((0.0_f64, 0.0_f64), |(a, b), &y| (a.min(y), b.max(y)));
        assert!(lo > -1.0 || hi < 1.0, "one side: {ys:?}");
        hi > 1.0
    };
    // A target flying head-on along the mission: no visibility graph decides the side.
    let track: Vec<_> = (0..6)
        .map(|k| json!({"t": -5.0 + f64::from(k), "x": 320.0 - 4.0 * f64::from(k), "y": 0.0}))
        .collect();
    let mut cold_sides = Vec::new();
    for seed in 0..8 {
        let mut req = request();
        req["obstacles"] = json!([{
            "polygon": [{"x": -10, "y": -10}, {"x": 10, "y": -10}, {"x": 10, "y": 10}, {"x": -10, "y": 10}],
            "track": track
        }]);
        req["planner"]["seed"] = json!(seed);
        req["planner"]["commit_horizon_s"] = json!(0.0);
        let cold = plan(&req).expect("valid");
        cold_sides.push(above(&cold));
        req["previous_plan"] = json!({"path": wide});
        let warm = plan(&req).expect("valid");
        let c = warm.continuity.as_ref().expect("continuity");
        // A better path on the same side: a refinement, not a switch of side.
        assert_eq!(c.cause, ContinuityCauseMsg::Refined, "seed {seed}: {c:?}");
        assert!(above(&warm), "seed {seed}: {:?}", warm.path);
        assert!(
            warm.flight_time <= cold.flight_time * 1.02,
            "seed {seed}: {} s against {} s",
            warm.flight_time,
            cold.flight_time
        );
    }
    assert!(
        cold_sides.contains(&false),
        "the fresh searches all passed above ({cold_sides:?}): the case shows nothing"
    );
}

#[test]
fn in_closed_loop_the_previous_plan_stops_the_weaving_at_little_cost() {
    let dir = veer_judge::SCENARIO_DIR.to_string();
    let (mut with_switches, mut with_forced, mut without_switches, mut encounters) = (0, 0, 0, 0);
    let (mut with_flown, mut without_flown) = (0.0, 0.0);
    for entry in std::fs::read_dir(dir).expect("scenarios/") {
        let name = entry
            .expect("an entry")
            .file_name()
            .into_string()
            .expect("a name");
        if !name.starts_with("sim-") {
            continue;
        }
        let path = format!("{}/{name}", veer_judge::SCENARIO_DIR);
        let mut s: veer_lab::simulate::scenario::SimScenario =
            serde_json::from_str(&std::fs::read_to_string(path).expect("a file"))
                .expect("a scenario");
        s.send_previous_plan = true;
        let with = veer_lab::simulate::run(&s).expect("a run").summary;
        s.send_previous_plan = false;
        let without = veer_lab::simulate::run(&s).expect("a run").summary;
        assert!(!with.collided && with.arrived, "{name}: {with:?}");
        // The committed second costs a little on a crossing; over the set, under 1 %. The
        // article's two slow movers cost most (2.1 % and 3.8 % on 2026-12-24): at 1 m/s the
        // hard horizon is 3 m of flight, and their plans are replaced as the risk beyond it
        // moves with each new fix.
        assert!(
            with.flown_length_m <= without.flown_length_m * 1.05,
            "{name}: {} m against {} m",
            with.flown_length_m,
            without.flown_length_m
        );
        with_flown += with.flown_length_m;
        without_flown += without.flown_length_m;
        with_switches += with.side_switches - with.forced_switches;
        with_forced += with.forced_switches;
        without_switches += without.side_switches;
        encounters += with.encounters;
    }
    eprintln!(
        "side switches over {encounters} encounters: {with_switches} unforced and {with_forced} \
         forced with the previous plan, {without_switches} without"
    );
    // A switch the new prediction forces (the previous path no longer keeps the rule) is
    // the rule at work; one it does not force is weaving. The one left (2026-12-24) is the
    // article's slow uniform mover, after it backed away from a path the risk beyond the
    // hard horizon had closed; the closed-loop bench measures the rate over 100 encounters.
    assert!(with_switches <= 1, "{with_switches} unforced side switches");
    assert!(
        with_flown <= without_flown * 1.01,
        "{with_flown} m against {without_flown} m"
    );
}
