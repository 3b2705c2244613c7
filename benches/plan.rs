//! One full plan per article scenario, with the `paper` and the `default` preset (targets
//! on the small static scenario: `paper` under 20 ms, `default` under 5 ms, one
//! core). Run with `cargo bench --bench plan`.
//!
//! `crowded/N` plans a 1 km leg among N obstacles (a fifth of them moving), `intents/N` across
//! the timed paths of N other aircraft: the sizes where a broad phase over the obstacles could
//! pay.

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use veer_core::engine::{self, Control};
use veer_core::model::{
    IntentPointMsg, ObservationMsg, ObstacleMsg, PlanRequest, PlannerMsg, PointMsg, PresetMsg,
    UavMsg,
};
use veer_core::validate::Limits;

const SCENARIOS: [&str; 4] = [
    "paper-5.1-small-static",
    "paper-5.1-large-static",
    "paper-5.2-uniform-moving",
    "paper-5.2-accelerating",
];

fn load(name: &str, preset: PresetMsg) -> PlanRequest {
    let path = format!("{}/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let mut req = veer_lab::scenario::parse_request(&text).expect("scenario request");
    let planner = req.planner.get_or_insert_with(Default::default);
    planner.preset = Some(preset);
    req
}

/// One offline plan of `req`, as `veer plan` runs it.
fn bench_plan(group: &mut BenchmarkGroup<'_, WallTime>, name: &str, req: &PlanRequest) {
    group.bench_function(name, |b| {
        b.iter(|| {
            black_box(engine::plan(
                black_box(req),
                &Limits::default(),
                Control::none(),
            ))
            .expect("plan")
        });
    });
}

fn plans(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan");
    group.sample_size(20);
    for name in SCENARIOS {
        for (label, preset) in [("paper", PresetMsg::Paper), ("default", PresetMsg::Default)] {
            bench_plan(&mut group, &format!("{name}/{label}"), &load(name, preset));
        }
    }
    group.finish();
}

/// A 1 km leg east among `n` boxes of 4–12 m scattered over 1000 × 600 m (none within 25 m
/// of either end); every fifth box moves at up to 3 m/s, seen by five fixes a second apart.
fn crowded(n: usize, seed: u64) -> PlanRequest {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut obstacles = Vec::with_capacity(n);
    while obstacles.len() < n {
        let (cx, cy): (f64, f64) = (
            rng.random_range(0.0..1000.0),
            rng.random_range(-300.0..300.0),
        );
        let h: f64 = rng.random_range(2.0..6.0);
        if (cx * cx + cy * cy).sqrt() < 25.0 + h
            || ((cx - 1000.0).powi(2) + cy * cy).sqrt() < 25.0 + h
        {
            continue;
        }
        let square = |x: f64, y: f64| {
            vec![
                PointMsg { x: x - h, y: y - h },
                PointMsg { x: x + h, y: y - h },
                PointMsg { x: x + h, y: y + h },
                PointMsg { x: x - h, y: y + h },
            ]
        };
        let i = obstacles.len();
        let obstacle = if i % 5 == 4 {
            let (vx, vy) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            ObstacleMsg {
                id: Some(format!("moving-{i}")),
                polygon: square(0.0, 0.0),
                track: (0..5)
                    .map(|k| {
                        let t = f64::from(k) - 4.0;
                        ObservationMsg {
                            t,
                            x: cx + vx * t,
                            y: cy + vy * t,
                            sigma: None,
                            velocity: None,
                        }
                    })
                    .collect(),
                motion: None,
                ..ObstacleMsg::default()
            }
        } else {
            ObstacleMsg {
                id: Some(format!("static-{i}")),
                polygon: square(cx, cy),
                track: Vec::new(),
                motion: None,
                ..ObstacleMsg::default()
            }
        };
        obstacles.push(obstacle);
    }
    PlanRequest {
        global_path: vec![PointMsg { x: 0.0, y: 0.0 }, PointMsg { x: 1000.0, y: 0.0 }],
        obstacles,
        wind: None,
        uav: UavMsg {
            speed: 15.0,
            safety_distance: 2.0,
            start_time: None,
            max_turn_deg: None,
            min_waypoint_spacing_m: None,
        },
        tracking: None,
        previous_plan: None,
        planner: Some(PlannerMsg {
            seed: Some(seed),
            ..PlannerMsg::default()
        }),
    }
}

/// The same 1 km leg across `n` other aircraft, each a 6 m square flying straight at
/// 8-15 m/s through the circle of 700 m about the leg's middle, from a point of its rim to the
/// far side of a point within 300 m of the middle, setting out 30 s before the UAV to 60 s
/// after: its timed path, known exactly, as a fleet manager gives it.
fn across_intents(n: usize, seed: u64) -> PlanRequest {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let middle = (500.0, 0.0);
    let obstacles = (0..n)
        .map(|i| {
            let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let from = (middle.0 + 700.0 * a.cos(), middle.1 + 700.0 * a.sin());
            let (r, b): (f64, f64) = (
                rng.random_range(0.0..300.0),
                rng.random_range(0.0..std::f64::consts::TAU),
            );
            let through = (middle.0 + r * b.cos(), middle.1 + r * b.sin());
            let to = (2.0 * through.0 - from.0, 2.0 * through.1 - from.1);
            let speed: f64 = rng.random_range(8.0..15.0);
            let t0: f64 = rng.random_range(-30.0..60.0);
            let t1 = t0 + (to.0 - from.0).hypot(to.1 - from.1) / speed;
            let h = 3.0;
            ObstacleMsg {
                id: Some(format!("aircraft-{i}")),
                polygon: vec![
                    PointMsg { x: -h, y: -h },
                    PointMsg { x: h, y: -h },
                    PointMsg { x: h, y: h },
                    PointMsg { x: -h, y: h },
                ],
                intent: vec![
                    IntentPointMsg {
                        x: from.0,
                        y: from.1,
                        t: t0,
                        sigma_m: None,
                    },
                    IntentPointMsg {
                        x: to.0,
                        y: to.1,
                        t: t1,
                        sigma_m: None,
                    },
                ],
                ..ObstacleMsg::default()
            }
        })
        .collect();
    PlanRequest {
        obstacles,
        ..crowded(0, seed)
    }
}

fn crowded_plans(c: &mut Criterion) {
    let mut group = c.benchmark_group("crowded");
    group.sample_size(10);
    for n in [16, 50, 128, 256] {
        bench_plan(&mut group, &n.to_string(), &crowded(n, 7));
    }
    group.finish();
    let mut group = c.benchmark_group("intents");
    group.sample_size(10);
    for n in [16, 32, 40, 50, 128, 256] {
        bench_plan(&mut group, &n.to_string(), &across_intents(n, 7));
    }
    group.finish();
}

/// The geographic scenarios through the geographic front end (without and with the `.plan`
/// and GeoJSON documents) and, converted once, through the local API: the differences are
/// what the conversions cost.
fn geo_plans(c: &mut Criterion) {
    for name in [
        "geo-mast-and-survey-drone",
        "geo-qgc-mission-with-adsb-traffic",
    ] {
        let path = format!("{}/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).expect("scenario file"))
                .expect("JSON");
        let mut geo: veer_core::geo::model::GeoPlanRequest =
            serde_json::from_value(doc["request"].clone()).expect("a geographic request");
        geo.outputs.clear();
        let mut with_outputs = geo.clone();
        with_outputs.outputs = vec![
            veer_core::geo::model::OutputMsg::QgcPlan,
            veer_core::geo::model::OutputMsg::Geojson,
        ];
        let local = veer_core::geo::local_plan_request(&geo, &Limits::default()).expect("valid");
        let mut group = c.benchmark_group(format!("geo/{name}"));
        group.sample_size(20);
        for (label, req) in [("plan", &geo), ("plan_with_outputs", &with_outputs)] {
            group.bench_function(label, |b| {
                b.iter(|| {
                    black_box(veer_core::geo::plan(
                        black_box(req),
                        &Limits::default(),
                        Control::none(),
                    ))
                    .expect("plan")
                });
            });
        }
        group.bench_function("convert", |b| {
            b.iter(|| {
                black_box(veer_core::geo::local_plan_request(
                    black_box(&geo),
                    &Limits::default(),
                ))
                .expect("valid")
            });
        });
        bench_plan(&mut group, "local", &local);
        group.finish();
    }
}

criterion_group!(benches, plans, crowded_plans, geo_plans);
criterion_main!(benches);
