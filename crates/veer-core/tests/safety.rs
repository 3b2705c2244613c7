//! The safety invariant under fire (DESIGN §5.4): for arbitrary valid requests —
//! bent global paths, 0–5 convex or concave obstacles that are static, moving straight or
//! turning, wind, any speed, safety distance, turn limit, tracking and planner options —
//! the answer is `clear` with the global path, a `replanned` path that the independent
//! checker (`crates/veer-judge`) finds safe and that keeps the path's ends, or `infeasible`
//! with a reason — and among static obstacles only when the checker's own search finds no
//! safe route either. Never an unsafe plan, never an error.
//!
//! CI runs 2000 cases; more on demand: `VEER_SAFETY_CASES=100000 cargo test --release
//! --test safety`.
use veer_judge as support;

use proptest::prelude::*;
use support::*;
use veer_core::engine;
use veer_core::model::{
    EncodingMsg, ObservationMsg, ObstacleMsg, PlanRequest, PlannerMsg, PointMsg, PresetMsg,
    StatusMsg, TrackingMsg, UavMsg,
};
use veer_core::validate::Limits;

/// How an obstacle moves.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Static,
    Straight(P),
    /// Speed, heading, turn rate (rad/s).
    Turning(f64, f64, f64),
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        6 => Just(Kind::Static),
        3 => ((-0.6f64..0.6), (-0.6f64..0.6)).prop_map(|v| Kind::Straight((v.0, v.1))),
        2 => (0.1f64..0.8, 0.0f64..std::f64::consts::TAU, -0.5f64..0.5)
            .prop_map(|(s, h, w)| Kind::Turning(s, h, w)),
    ]
}

/// A track observed every 0.5 s for 6 s, ending at `at` when t = 0 (where the UAV starts).
fn track(kind: Kind, at: P) -> Vec<ObservationMsg> {
    (-12..=0)
        .map(|k| {
            let t = f64::from(k) * 0.5;
            let p = match kind {
                Kind::Static => at,
                Kind::Straight(v) => (at.0 + v.0 * t, at.1 + v.1 * t),
                Kind::Turning(s, h, w) => {
                    // Integrate the arc backwards from `at`.
                    if w.abs() < 1e-9 {
                        (at.0 + s * h.cos() * t, at.1 + s * h.sin() * t)
                    } else {
                        let h_t = h + w * t;
                        (
                            at.0 + s / w * (h_t.sin() - h.sin()),
                            at.1 - s / w * (h_t.cos() - h.cos()),
                        )
                    }
                }
            };
            ObservationMsg {
                t,
                x: p.0,
                y: p.1,
                sigma: None,
                velocity: None,
            }
        })
        .collect()
}

fn obstacle() -> impl Strategy<Value = (f64, f64, f64, usize, f64, bool, Kind)> {
    (
        0.0f64..1.0,  // where along the path
        -3.0f64..3.0, // lateral offset
        0.3f64..2.5,  // size
        3usize..9,    // vertices (points of a star)
        0.0f64..std::f64::consts::TAU,
        any::<bool>(), // concave
        kind(),
    )
}

fn request() -> impl Strategy<Value = PlanRequest> {
    let legs = prop::collection::vec((3.0f64..12.0, -1.0f64..1.0), 1..5);
    let planner = (
        any::<u64>(),
        prop_oneof![
            Just(None),
            Just(Some(PresetMsg::Default)),
            Just(Some(PresetMsg::Paper))
        ],
        prop_oneof![Just(None), (6u32..30).prop_map(Some)],
        prop_oneof![Just(None), (3u32..40).prop_map(Some)],
        prop_oneof![
            Just(None),
            Just(Some(EncodingMsg::Binary)),
            Just(Some(EncodingMsg::Real))
        ],
        prop_oneof![Just(None), (1u32..6).prop_map(Some)],
    );
    let uav = (
        0.3f64..4.0,
        0.0f64..0.6,
        prop_oneof![Just(None), (20.0f64..180.0).prop_map(Some)],
    );
    let tracking = prop_oneof![
        3 => Just(None),
        1 => (1e-4f64..0.5, 1e-4f64..0.2, 0.0f64..3.0).prop_map(|(q, r, k)| Some(TrackingMsg {
            process_noise: Some(q),
            measurement_noise: Some(r),
            initial_velocity_variance: None,
            confidence: Some(k),
        })),
    ];
    (
        legs,
        prop::collection::vec(obstacle(), 0..6),
        prop_oneof![
            Just(None),
            ((-0.25f64..0.25), (-0.25f64..0.25)).prop_map(Some)
        ],
        uav,
        tracking,
        planner,
    )
        .prop_map(
            |(legs, obstacles, wind, (speed, safety, turn), tracking, planner)| {
                let mut path = vec![(0.0, 0.0)];
                for (len, heading) in legs {
                    let last = path[path.len() - 1];
                    path.push((last.0 + len * heading.cos(), last.1 + len * heading.sin()));
                }
                let obstacles = obstacles
                    .into_iter()
                    .enumerate()
                    .map(|(i, (along, off, size, n, phase, concave, kind))| {
                        let seg = ((along * (path.len() - 1) as f64) as usize).min(path.len() - 2);
                        let (a, b) = (path[seg], path[seg + 1]);
                        let f = along * (path.len() - 1) as f64 - seg as f64;
                        let d = sub(b, a);
                        let l = norm(d);
                        let c = (a.0 + d.0 * f - d.1 / l * off, a.1 + d.1 * f + d.0 / l * off);
                        let shape = if concave {
                            star_polygon((0.0, 0.0), size * 1.3, size * 0.5, n.max(3), phase)
                        } else {
                            convex_polygon((0.0, 0.0), size, size * 0.7, n, phase)
                        };
                        let id = format!("o{i}");
                        match kind {
                            Kind::Static => static_obstacle(
                                &id,
                                &shape
                                    .iter()
                                    .map(|p| (p.0 + c.0, p.1 + c.1))
                                    .collect::<Vec<_>>(),
                            ),
                            moving => ObstacleMsg {
                                id: Some(id),
                                polygon: pts(&shape),
                                track: track(moving, c),
                                motion: None,
                                ..ObstacleMsg::default()
                            },
                        }
                    })
                    .collect();
                let (seed, preset, population, generations, encoding, waypoints) = planner;
                PlanRequest {
                    global_path: pts(&path),
                    obstacles,
                    wind: wind.map(|w: (f64, f64)| PointMsg { x: w.0, y: w.1 }),
                    uav: UavMsg {
                        speed,
                        safety_distance: safety,
                        start_time: None,
                        max_turn_deg: turn,
                        min_waypoint_spacing_m: None,
                    },
                    tracking,
                    previous_plan: None,
                    planner: Some(PlannerMsg {
                        preset,
                        seed: Some(seed),
                        population,
                        generations,
                        encoding,
                        waypoints,
                        ..Default::default()
                    }),
                }
            },
        )
        // A start inside a static obstacle is an invalid request (422), not a planning
        // problem; everything else here is valid.
        .prop_filter("start inside a static obstacle", |r| {
            let start = (r.global_path[0].x, r.global_path[0].y);
            r.obstacles.iter().all(|o| {
                !o.track.is_empty()
                    || !inside(
                        start,
                        &o.polygon.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(),
                    )
            })
        })
}

/// Arc length along `path` of the first point at or after arc length `from` that lies on
/// the path within 1e-6 m of `x`.
fn arc_length_of(path: &[P], x: P, from: f64) -> Option<f64> {
    let mut s = 0.0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = (b.0 - a.0, b.1 - a.1);
        let len = (d.0 * d.0 + d.1 * d.1).sqrt();
        let u = if len > 0.0 {
            (((x.0 - a.0) * d.0 + (x.1 - a.1) * d.1) / (len * len)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let on = (a.0 + u * d.0 - x.0).hypot(a.1 + u * d.1 - x.1);
        if on <= 1e-6 && s + u * len >= from - 1e-9 {
            return Some(s + u * len);
        }
        s += len;
    }
    None
}

/// Whether every window's entry and exit lie on the returned path, each window ending
/// before the next one begins.
fn windows_in_path_order(path: &[P], windows: &[veer_core::model::WindowMsg]) -> bool {
    let mut cursor = 0.0;
    for w in windows {
        let Some(entry) = arc_length_of(path, (w.entry.x, w.entry.y), cursor) else {
            return false;
        };
        let Some(exit) = arc_length_of(path, (w.exit.x, w.exit.y), entry) else {
            return false;
        };
        cursor = exit;
    }
    true
}

fn cases() -> u32 {
    std::env::var("VEER_SAFETY_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        rng_seed: proptest::test_runner::RngSeed::Fixed(55),
        max_global_rejects: 100_000,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_valid_request_gets_a_safe_plan_or_a_reason(req in request()) {
        let resp = match engine::plan(&req, &Limits::default(), engine::Control::none()) {
            Ok(r) => r,
            Err(e) => return Err(TestCaseError::fail(format!("a valid request was refused: {e}"))),
        };
        let g = &req.global_path;
        match resp.status {
            StatusMsg::Clear => {
                let path: Vec<P> = resp.path.iter().map(|p| (p.x, p.y)).collect();
                let global: Vec<P> = g.iter().map(|p| (p.x, p.y)).collect();
                prop_assert_eq!(path, global);
                let excess = worst_excess(&req, &resp);
                prop_assert!(excess >= -1e-7, "`clear` but the global path is unsafe by {}", excess);
            }
            StatusMsg::Replanned => {
                let excess = worst_excess(&req, &resp);
                prop_assert!(excess >= -1e-7, "unsafe by {}", excess);
                let (first, last) = (&resp.path[0], &resp.path[resp.path.len() - 1]);
                prop_assert_eq!((first.x, first.y), (g[0].x, g[0].y));
                prop_assert_eq!((last.x, last.y), (g[g.len() - 1].x, g[g.len() - 1].y));
                prop_assert!(resp.path.windows(2).all(|w| w[1].t >= w[0].t));
                // Waypoints an autopilot keeps: 1 m apart by default, or said why not.
                let spacing = req.uav.min_waypoint_spacing_m.unwrap_or(1.0);
                let close = resp.path.windows(2).skip(1).filter(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y) < spacing).count();
                let told = resp.warnings.iter().filter(|w| w.contains("closer than")).count();
                prop_assert_eq!(close, told, "{:?}", resp.warnings);
                let path: Vec<P> = resp.path.iter().map(|p| (p.x, p.y)).collect();
                prop_assert!(
                    windows_in_path_order(&path, &resp.windows),
                    "windows overlap or are out of order: {:?}",
                    resp.windows.iter().map(|w| ((w.entry.x, w.entry.y), (w.exit.x, w.exit.y))).collect::<Vec<_>>()
                );
            }
            StatusMsg::Infeasible => {
                prop_assert!(resp.reason.as_deref().is_some_and(|r| !r.is_empty()));
                prop_assert!(resp.path.is_empty());
                // Something to fly, from the start, unless the global path cannot be flown
                // at all; among static obstacles its shortfall is the checker's.
                let flyable = !resp.reason.as_deref().is_some_and(|r| r.contains("cannot be flown"));
                prop_assert_eq!(resp.escape.is_some(), flyable, "{:?}", resp.reason);
                if let Some(e) = &resp.escape {
                    prop_assert_eq!((e.path[0].x, e.path[0].y), (g[0].x, g[0].y));
                    prop_assert!(e.path.windows(2).all(|w| w[1].t > w[0].t));
                    if req.obstacles.iter().all(|o| o.track.is_empty()) {
                        let flown = veer_core::model::PlanResponse { path: e.path.clone(), ..resp.clone() };
                        let checked = (-worst_excess(&req, &flown)).max(0.0);
                        prop_assert!(
                            (checked - e.shortfall_m).abs() <= 1e-3 * (1.0 + checked),
                            "escape short by {} by veer's count, {} by the checker's",
                            e.shortfall_m,
                            checked
                        );
                    }
                }
                // Among static obstacles veer's model is the truth, so `infeasible` must
                // mean that no route keeps the safety distance: the checker's own
                // visibility-graph search (with 2 % to spare) must fail too. Only without a
                // turn limit, which that search does not know.
                if req.obstacles.iter().all(|o| o.track.is_empty()) && req.uav.max_turn_deg.is_none() {
                    let polygons = polygons_of(&req.obstacles);
                    let (s, e) = (g[0], &g[g.len() - 1]);
                    let margin = req.uav.safety_distance * 1.02 + 1e-3;
                    let route = shortest_safe_route((s.x, s.y), (e.x, e.y), &polygons, margin);
                    prop_assert!(
                        route.is_none(),
                        "`infeasible` ({:?}) among static obstacles, but {:?} keeps {}",
                        resp.reason,
                        route,
                        margin
                    );
                }
            }
        }
    }
}
