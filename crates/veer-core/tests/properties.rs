//! Property tests over random convex and concave obstacles, paths, wind and motion: every
//! `replanned` path is safe by the independent checker, keeps its ends and the global path
//! outside its windows; `clear` returns the global path; the same seed gives the same answer.
use veer_judge as support;

use proptest::prelude::*;
use support::*;
use veer_core::engine;
use veer_core::model::{PlanRequest, PlannerMsg, PointMsg, StatusMsg, UavMsg};
use veer_core::validate::Limits;

fn request() -> impl Strategy<Value = PlanRequest> {
    let obstacle = (
        (3.0f64..17.0, -2.0f64..2.0),
        0.5f64..1.8,
        3usize..7,
        0.0f64..std::f64::consts::TAU,
        any::<bool>(),
        prop_oneof![Just(None), ((-0.3f64..0.3), (-0.3f64..0.3)).prop_map(Some)],
    );
    (
        prop::collection::vec(obstacle, 0..3),
        -3.0f64..3.0,
        prop_oneof![Just(None), ((-0.3f64..0.3), (-0.3f64..0.3)).prop_map(Some)],
        0.02f64..0.3,
        any::<u64>(),
    )
        .prop_map(|(obs, bend, wind, safety, seed)| {
            let obstacles = obs
                .into_iter()
                .enumerate()
                .map(|(i, (c, r, n, phase, concave, velocity))| {
                    let id = format!("o{i}");
                    let at_origin = |shape: Vec<P>| shape;
                    let shape = if concave {
                        star_polygon((0.0, 0.0), r * 1.3, r * 0.5, n.max(3), phase)
                    } else {
                        convex_polygon((0.0, 0.0), r, r * 0.8, n, phase)
                    };
                    match velocity {
                        None => static_obstacle(
                            &id,
                            &shape
                                .iter()
                                .map(|p| (p.0 + c.0, p.1 + c.1))
                                .collect::<Vec<_>>(),
                        ),
                        Some(v) => moving_obstacle(
                            &id,
                            &at_origin(shape),
                            (c.0 - v.0 * 8.0, c.1 - v.1 * 8.0),
                            v,
                        ),
                    }
                })
                .collect();
            PlanRequest {
                global_path: vec![
                    PointMsg { x: 0.0, y: 0.0 },
                    PointMsg { x: 10.0, y: bend },
                    PointMsg { x: 20.0, y: 0.0 },
                ],
                obstacles,
                wind: wind.map(|w: (f64, f64)| PointMsg { x: w.0, y: w.1 }),
                uav: UavMsg {
                    speed: 1.0,
                    safety_distance: safety,
                    start_time: None,
                    max_turn_deg: None,
                    min_waypoint_spacing_m: None,
                },
                previous_plan: None,
                tracking: None,
                planner: Some(PlannerMsg {
                    seed: Some(seed),
                    generations: Some(80),
                    ..Default::default()
                }),
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(2026),
        ..ProptestConfig::default()
    })]

    #[test]
    fn plans_are_safe_and_keep_the_global_path(req in request()) {
        let resp = engine::plan(&req, &Limits::default(), engine::Control::none()).expect("valid request");
        let g = &req.global_path;
        match resp.status {
            StatusMsg::Clear => {
                let path: Vec<(f64, f64)> = resp.path.iter().map(|p| (p.x, p.y)).collect();
                let global: Vec<(f64, f64)> = g.iter().map(|p| (p.x, p.y)).collect();
                prop_assert_eq!(path, global);
                prop_assert!(worst_excess(&req, &resp) >= -1e-7);
            }
            StatusMsg::Replanned => {
                let excess = worst_excess(&req, &resp);
                prop_assert!(excess >= -1e-7, "unsafe by {}", excess);
                let first = &resp.path[0];
                let last = &resp.path[resp.path.len() - 1];
                prop_assert_eq!((first.x, first.y), (g[0].x, g[0].y));
                prop_assert_eq!((last.x, last.y), (g[2].x, g[2].y));
                // The middle waypoint is visited, unless the answer warns that no safe
                // detour could visit it (DESIGN §5.3).
                let skipped = resp.warnings.iter().any(|w| w.contains("skipped"));
                if !skipped {
                    prop_assert!(
                        resp.path.iter().any(|p| p.x == 10.0 && p.y == g[1].y),
                        "waypoint (10, {}) left out of {:?}", g[1].y, resp.path
                    );
                }
                prop_assert!(resp.path.windows(2).all(|w| w[1].t >= w[0].t));
            }
            StatusMsg::Infeasible => {
                prop_assert!(resp.reason.is_some());
                prop_assert!(resp.path.is_empty());
            }
        }
    }

    #[test]
    fn same_seed_same_answer(req in request()) {
        let a = engine::plan(&req, &Limits::default(), engine::Control::none()).unwrap();
        let b = engine::plan(&req, &Limits::default(), engine::Control::none()).unwrap();
        prop_assert_eq!(a.path, b.path);
        prop_assert_eq!(a.windows, b.windows);
        prop_assert_eq!(a.obstacles, b.obstacles);
    }
}

/// Found by the `grpc_decode` fuzz target: a global path that passes an obstacle, makes an
/// excursion and passes it again was planned as one window from the first pass to the
/// second, cutting the excursion off — down to a "replanned" path of a single point when
/// the path came back to its start. The passes are now separate windows, and a window
/// whose ends coincide is refused with a reason.
#[test]
fn a_path_that_loops_back_to_its_start_is_never_collapsed() {
    let mut req: PlanRequest = serde_json::from_str(
        r#"{"global_path":[{"x":0.0,"y":0.0},{"x":4.0,"y":-1.8},{"x":0.0,"y":-1.4},{"x":16.1,"y":-1.0},{"x":0.0,"y":0.0}],
            "obstacles":[{"id":"box","polygon":[{"x":7,"y":-2.2},{"x":9,"y":-2.2},{"x":9,"y":0},{"x":7,"y":0}]}],
            "uav":{"speed":1.0,"safety_distance":0.05},
            "planner":{"seed":7,"generations":30,"stall_generations":0,"time_budget_ms":600000}}"#,
    )
    .unwrap();
    for seed in 0..6 {
        req.planner.as_mut().unwrap().seed = Some(seed);
        let resp = engine::plan(&req, &Limits::default(), engine::Control::none()).unwrap();
        match resp.status {
            StatusMsg::Replanned => {
                assert!(worst_excess(&req, &resp) >= -1e-7);
                // Each pass by the box is its own detour: the excursion to (16.1, -1) stays.
                assert!(
                    resp.path.iter().any(|p| p.x == 16.1 && p.y == -1.0),
                    "{:?}",
                    resp.path
                );
            }
            StatusMsg::Infeasible => panic!("{:?}", resp.reason),
            StatusMsg::Clear => panic!("the box is on the path"),
        }
    }
}
