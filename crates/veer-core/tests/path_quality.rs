//! Path quality: for static obstacles without wind the detour is within 3 % of
//! the exact shortest safe path between the same entry and exit points.
use veer_judge as support;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::*;
use veer_core::engine;
use veer_core::model::{PlanRequest, PlannerMsg, PointMsg, StatusMsg, UavMsg};
use veer_core::validate::Limits;

/// Length of the response's path between the window's entry and exit, and the baseline.
fn detour_ratio(req: &PlanRequest) -> Option<(f64, f64)> {
    let resp = engine::plan(req, &Limits::default(), engine::Control::none()).expect("plan");
    if resp.status != StatusMsg::Replanned {
        return None;
    }
    assert!(worst_excess(req, &resp) >= -1e-7, "unsafe detour");
    let polygons = polygons_of(&req.obstacles);
    let path: Vec<P> = resp.path.iter().map(|p| (p.x, p.y)).collect();
    let mut worst: Option<(f64, f64)> = None;
    for w in &resp.windows {
        let (e, x) = ((w.entry.x, w.entry.y), (w.exit.x, w.exit.y));
        let i = path.iter().position(|p| norm(sub(*p, e)) < 1e-9)?;
        let j = path.iter().position(|p| norm(sub(*p, x)) < 1e-9)?;
        let ours: f64 = path[i..=j].windows(2).map(|s| norm(sub(s[1], s[0]))).sum();
        let best = shortest_safe_path(e, x, &polygons, req.uav.safety_distance)?;
        let r = ours / best;
        if worst.is_none_or(|(wr, _)| r > wr) {
            worst = Some((r, best));
        }
    }
    worst
}

fn calm(mut req: PlanRequest) -> PlanRequest {
    req.wind = None;
    req
}

#[test]
fn article_static_scenarios_without_wind_are_near_optimal() {
    for name in ["paper-5.1-small-static.json", "paper-5.1-large-static.json"] {
        let (req, _) = load_scenario(name);
        let (ratio, best) = detour_ratio(&calm(req)).expect("replanned");
        eprintln!("{name}: detour / shortest = {ratio:.5} (shortest {best:.4})");
        assert!(ratio <= 1.03, "{name}: ratio {ratio}");
    }
}

#[test]
fn random_static_obstacles_are_near_optimal() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut ratios = Vec::new();
    for case in 0..40 {
        let n_obs = rng.random_range(1..=3);
        let mut obstacles = Vec::new();
        for k in 0..n_obs {
            let c = (
                4.0 + 12.0 * rng.random::<f64>(),
                -1.5 + 3.0 * rng.random::<f64>(),
            );
            let poly = if rng.random_bool(0.5) {
                convex_polygon(
                    c,
                    0.6 + rng.random::<f64>(),
                    0.6 + rng.random::<f64>(),
                    rng.random_range(3..=7),
                    rng.random::<f64>() * 6.0,
                )
            } else {
                star_polygon(
                    c,
                    1.2 + rng.random::<f64>(),
                    0.5,
                    rng.random_range(3..=5),
                    rng.random::<f64>() * 6.0,
                )
            };
            obstacles.push(static_obstacle(&format!("o{k}"), &poly));
        }
        let req = PlanRequest {
            global_path: vec![PointMsg { x: 0.0, y: 0.0 }, PointMsg { x: 20.0, y: 0.0 }],
            obstacles,
            wind: None,
            uav: UavMsg {
                speed: 1.0,
                safety_distance: 0.1,
                start_time: None,
                max_turn_deg: None,
                min_waypoint_spacing_m: None,
            },
            previous_plan: None,
            tracking: None,
            planner: Some(PlannerMsg {
                seed: Some(case),
                ..Default::default()
            }),
        };
        if let Some((ratio, _)) = detour_ratio(&req) {
            assert!(
                ratio <= 1.03,
                "case {case}: detour {ratio} × the shortest safe path: {}",
                serde_json::to_string(&req).unwrap()
            );
            ratios.push(ratio);
        }
    }
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "{} replanned cases, median ratio {:.5}, max {:.5}",
        ratios.len(),
        ratios[ratios.len() / 2],
        ratios[ratios.len() - 1]
    );
    assert!(ratios.len() >= 20, "too few cases needed a detour");
    // Every case is within 3 % (asserted above); the median says how close typical
    // detours get (measured 1.005 with seed 2026).
    let median = ratios[ratios.len() / 2];
    assert!(median <= 1.01, "median ratio {median}");
}

fn one_leg(
    obstacles: Vec<veer_core::model::ObstacleMsg>,
    path: Vec<PointMsg>,
    margin: f64,
) -> PlanRequest {
    PlanRequest {
        global_path: path,
        obstacles,
        wind: None,
        uav: UavMsg {
            speed: 1.0,
            safety_distance: margin,
            start_time: None,
            // The optimum below knows no turn limit.
            max_turn_deg: Some(180.0),
            min_waypoint_spacing_m: None,
        },
        previous_plan: None,
        tracking: None,
        planner: Some(PlannerMsg {
            seed: Some(7),
            ..Default::default()
        }),
    }
}

#[test]
fn a_detour_leaves_the_path_at_the_waypoint_before_the_obstacle() {
    // A 2 m square centred on a 20 m leg, 0.5 m margin. The shortest safe path runs from
    // (0, 0) tangent to the margin's arc around the corner (9, 1), along y = 1.5 and back
    // down symmetrically: d = |(9, 1)|, tangent √(d² − r²), and the arc turns through the
    // tangent's heading atan2(1, 9) + asin(r/d).
    let square = [(9.0, -1.0), (11.0, -1.0), (11.0, 1.0), (9.0, 1.0)];
    let req = one_leg(
        vec![static_obstacle("square", &square)],
        vec![PointMsg { x: 0.0, y: 0.0 }, PointMsg { x: 20.0, y: 0.0 }],
        0.5,
    );
    let (r, d) = (0.5_f64, 82.0_f64.sqrt());
    let heading = 1.0_f64.atan2(9.0) + (r / d).asin();
    let shortest = 2.0 * ((d * d - r * r).sqrt() + r * heading) + 2.0;
    assert!((shortest - 20.2491).abs() < 1e-4, "{shortest}");
    let resp = engine::plan(&req, &Limits::default(), engine::Control::none()).expect("plan");
    assert_eq!(resp.status, StatusMsg::Replanned);
    assert!(worst_excess(&req, &resp) >= -1e-7, "unsafe detour");
    // The 15° polygon standing in for each arc adds well under 0.1 %.
    assert!(
        resp.length >= shortest - 1e-6 && resp.length <= shortest * 1.001,
        "length {} against {shortest}",
        resp.length
    );
    let w = &resp.windows[0];
    assert_eq!(
        (w.entry.x, w.entry.y, w.exit.x, w.exit.y),
        (0.0, 0.0, 20.0, 0.0)
    );
}

#[test]
fn bent_paths_visit_every_waypoint_within_half_a_percent_of_the_per_leg_optimum() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let mut checked = 0;
    for case in 0..30 {
        let n = rng.random_range(3..=5);
        let path: Vec<PointMsg> = (0..n)
            .map(|i| PointMsg {
                x: 20.0 * f64::from(i) / f64::from(n - 1),
                y: if i == 0 || i == n - 1 {
                    0.0
                } else {
                    -3.0 + 6.0 * rng.random::<f64>()
                },
            })
            .collect();
        let obstacles = (0..rng.random_range(1..=4))
            .map(|k| {
                let c = (
                    4.0 + 12.0 * rng.random::<f64>(),
                    -2.0 + 4.0 * rng.random::<f64>(),
                );
                let poly =
                    convex_polygon(c, 0.6 + rng.random::<f64>(), 0.6, 5, rng.random::<f64>());
                static_obstacle(&format!("o{k}"), &poly)
            })
            .collect::<Vec<_>>();
        let polygons = polygons_of(&obstacles);
        let req = one_leg(obstacles, path.clone(), 0.1);
        let Some(best) = path
            .windows(2)
            .map(|l| shortest_safe_path((l[0].x, l[0].y), (l[1].x, l[1].y), &polygons, 0.1))
            .sum::<Option<f64>>()
        else {
            continue; // a waypoint inside a margin: the per-leg optimum does not exist
        };
        let resp = engine::plan(&req, &Limits::default(), engine::Control::none()).expect("plan");
        assert_ne!(resp.status, StatusMsg::Infeasible, "case {case}");
        assert!(worst_excess(&req, &resp) >= -1e-7, "case {case}: unsafe");
        for w in &path {
            assert!(
                resp.path.iter().any(|p| p.x == w.x && p.y == w.y),
                "case {case}: waypoint ({}, {}) not visited",
                w.x,
                w.y
            );
        }
        assert!(
            resp.length <= best * 1.005,
            "case {case}: {} against the per-leg optimum {best}",
            resp.length
        );
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} cases had a per-leg optimum");
}
