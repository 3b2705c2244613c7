//! Validation names the offending field (DESIGN §6.3) and never panics.
use veer_judge as support;

use proptest::prelude::*;
use support::load_scenario;
use veer_core::engine;
use veer_core::error::Error;
use veer_core::model::{ObservationMsg, PlanRequest};
use veer_core::validate::Limits;

fn fields(req: &PlanRequest) -> Vec<String> {
    match engine::plan(req, &Limits::default(), engine::Control::none()) {
        Err(Error::Invalid(e)) => e.violations.into_iter().map(|v| v.field).collect(),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn violations_name_their_fields() {
    let (base, _) = load_scenario("paper-5.2-accelerating.json");

    let mut r = base.clone();
    r.global_path[0].x = f64::NAN;
    assert_eq!(fields(&r), ["global_path[0].x"]);

    let mut r = base.clone();
    r.global_path[2] = r.global_path[1];
    assert_eq!(fields(&r), ["global_path[2]"]);

    let mut r = base.clone();
    r.obstacles[0].track[5].t = -1.0;
    assert_eq!(fields(&r), ["obstacles[0].track[5].t"]);

    let mut r = base.clone();
    r.obstacles[0].polygon = vec![
        veer_core::model::PointMsg { x: 0.0, y: 0.0 },
        veer_core::model::PointMsg { x: 3.0, y: 1.0 },
        veer_core::model::PointMsg { x: 3.0, y: 0.0 },
        veer_core::model::PointMsg { x: 0.0, y: 2.0 },
    ];
    assert_eq!(fields(&r), ["obstacles[0].polygon"]);

    let mut r = base.clone();
    r.obstacles[0].polygon.truncate(2);
    assert_eq!(fields(&r), ["obstacles[0].polygon"]);

    let mut r = base.clone();
    r.uav.speed = 0.0;
    r.uav.safety_distance = -1.0;
    r.planner.get_or_insert_with(Default::default).population = Some(1);
    assert_eq!(
        fields(&r),
        ["uav.speed", "uav.safety_distance", "planner.population"]
    );

    let mut r = base.clone();
    let p = r.planner.get_or_insert_with(Default::default);
    p.hard_horizon_s = Some(-1.0);
    p.max_risk = Some(0.0);
    p.hold_after_arrival_s = Some(f64::NAN);
    assert_eq!(
        fields(&r),
        [
            "planner.hard_horizon_s",
            "planner.max_risk",
            "planner.hold_after_arrival_s"
        ]
    );

    let mut r = base.clone();
    r.global_path[1].y = 1e308;
    assert_eq!(fields(&r), ["global_path[1].y"]);

    let mut r = base;
    r.obstacles[0].track.push(ObservationMsg {
        t: f64::INFINITY,
        x: 0.0,
        y: 0.0,
        sigma: None,
        velocity: None,
    });
    assert_eq!(fields(&r), ["obstacles[0].track[6].t"]);
}

/// Found by contract fuzzing: 5e-324 m/s passed as "> 0" and answered predictions at
/// infinite times (written as `null`) or "cannot be flown against the wind" with no wind.
#[test]
fn speeds_whose_times_leave_the_range_name_the_speed() {
    let (base, _) = load_scenario("paper-5.2-uniform-moving.json");
    let message =
        |req: &PlanRequest| match engine::plan(req, &Limits::default(), engine::Control::none()) {
            Err(Error::Invalid(e)) => {
                assert_eq!(e.violations.len(), 1, "{e}");
                assert_eq!(e.violations[0].field, "uav.speed");
                e.violations[0].message.clone()
            }
            other => panic!("expected a validation error, got {other:?}"),
        };
    let mut r = base.clone();
    r.uav.speed = 5e-324;
    assert!(message(&r).contains("[0.01, 10000]"), "{}", message(&r));
    // The slowest speed is answered; a path 1e7 m long at it would take 1e9 s and more.
    r.uav.speed = 0.01;
    let resp = engine::plan(&r, &Limits::default(), engine::Control::none()).unwrap();
    assert!(resp.path.iter().all(|p| p.t.is_finite()));
    r.global_path = vec![
        veer_core::model::PointMsg { x: -6.0e6, y: 0.0 },
        veer_core::model::PointMsg { x: 6.0e6, y: 0.0 },
    ];
    r.obstacles.clear();
    let m = message(&r);
    assert!(m.contains("1.200e9 s") && m.contains("1e9 s"), "{m}");
}

#[test]
fn huge_arrays_are_refused_by_count() {
    let (mut r, _) = load_scenario("paper-5.1-small-static.json");
    r.global_path = (0..20_000)
        .map(|i| veer_core::model::PointMsg {
            x: i as f64,
            y: 0.0,
        })
        .collect();
    assert_eq!(fields(&r), ["global_path"]);
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e308),
        Just(0.0),
        Just(-0.0),
        -30.0f64..30.0,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Arbitrary numbers in every slot: an answer or a validation error, never a panic.
    #[test]
    fn any_numbers_give_an_answer_or_a_field_error(
        xs in prop::collection::vec(wild(), 16),
        n_path in 0usize..4,
    ) {
        let (mut r, _) = load_scenario("paper-5.2-uniform-moving.json");
        r.global_path.truncate(n_path.max(1) + 1);
        r.global_path[0].x = xs[0];
        r.global_path[1].y = xs[1];
        r.obstacles[0].polygon[1].x = xs[2];
        r.obstacles[0].track[3].t = xs[3];
        r.obstacles[0].track[2].y = xs[4];
        r.uav.speed = xs[5];
        r.uav.safety_distance = xs[6].abs();
        r.wind = Some(veer_core::model::PointMsg { x: xs[7], y: xs[8] });
        let p = r.planner.get_or_insert_with(Default::default);
        p.generations = Some(20);
        p.crossover_rate = Some(xs[9]);
        match engine::plan(&r, &Limits::default(), engine::Control::none()) {
            Ok(resp) => prop_assert!(resp.path.iter().all(|p| p.x.is_finite() && p.y.is_finite() && p.t.is_finite())),
            Err(Error::Invalid(e)) => prop_assert!(!e.violations.is_empty() && e.violations.iter().all(|v| !v.field.is_empty())),
            Err(other) => prop_assert!(false, "unexpected error {other:?}"),
        }
    }
}

/// Found by schemathesis: once 50 violations had been reported the list stopped growing, so
/// "did this polygon's vertices fail?" read as no and a polygon of huge coordinates reached
/// triangulation (a 500). Whatever comes before it, a bad polygon is only reported.
#[test]
fn a_bad_polygon_after_many_violations_is_still_only_a_violation() {
    let (mut r, _) = load_scenario("paper-5.1-small-static.json");
    for o in &mut r.obstacles {
        for p in &mut o.polygon {
            p.x = 1.7e308;
            p.y = -1.7e308;
        }
    }
    let extra = r.obstacles[0].clone();
    r.obstacles.extend(std::iter::repeat_n(extra, 30));
    let last = r.obstacles.len() - 1;
    r.obstacles[last].polygon = vec![
        veer_core::model::PointMsg {
            x: -1.2e308,
            y: 4e16,
        },
        veer_core::model::PointMsg {
            x: -9e307,
            y: -1.6e16,
        },
        veer_core::model::PointMsg {
            x: -6e16,
            y: -1.4e308,
        },
    ];
    let f = fields(&r);
    assert_eq!(f.len(), veer_core::validate::MAX_VIOLATIONS);
}

/// Found by the fuzz twins: with an operator's lower limits, a request that set no planner
/// options was refused, because the defaults themselves broke the limits. Defaults and
/// presets are now capped to the limits; explicit values past them are still errors.
#[test]
fn lower_limits_cap_the_defaults_and_refuse_explicit_excess() {
    let (mut r, _) = load_scenario("paper-5.1-small-static.json");
    let limits = Limits {
        max_generations: 12,
        max_population: 10,
        max_time_budget_ms: 40,
        ..Limits::default()
    };
    for preset in [
        veer_core::model::PresetMsg::Default,
        veer_core::model::PresetMsg::Paper,
    ] {
        r.planner = Some(veer_core::model::PlannerMsg {
            preset: Some(preset),
            seed: Some(3),
            ..Default::default()
        });
        let resp = engine::plan(&r, &limits, engine::Control::none()).unwrap();
        assert!(!resp.windows.is_empty());
        for w in &resp.windows {
            assert!(
                w.generations <= 12,
                "{preset:?}: {} generations",
                w.generations
            );
        }
    }
    r.planner.as_mut().unwrap().generations = Some(13);
    r.planner.as_mut().unwrap().time_budget_ms = Some(41);
    match engine::plan(&r, &limits, engine::Control::none()) {
        Err(Error::Invalid(e)) => {
            let f: Vec<_> = e.violations.iter().map(|v| v.field.as_str()).collect();
            assert_eq!(f, ["planner.generations", "planner.time_budget_ms"]);
        }
        other => panic!("expected a validation error, got {other:?}"),
    }
}
