//! One full plan per article scenario, with the `paper` and the `default` preset (targets
//! on the small static scenario: `paper` under 20 ms, `default` under 5 ms, one
//! core). Run with `cargo bench --bench plan`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use veer::engine::{self, Control};
use veer::model::{PlanRequest, PresetMsg};
use veer::validate::Limits;

const SCENARIOS: [&str; 4] = [
    "paper-5.1-small-static",
    "paper-5.1-large-static",
    "paper-5.2-uniform-moving",
    "paper-5.2-accelerating",
];

fn load(name: &str, preset: PresetMsg) -> PlanRequest {
    let path = format!("{}/scenarios/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let mut req = veer::scenario::parse_request(&text).expect("scenario request");
    let planner = req.planner.get_or_insert_with(Default::default);
    planner.preset = Some(preset);
    req
}

fn plans(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan");
    group.sample_size(20);
    for name in SCENARIOS {
        for (label, preset) in [("paper", PresetMsg::Paper), ("default", PresetMsg::Default)] {
            let req = load(name, preset);
            group.bench_function(format!("{name}/{label}"), |b| {
                b.iter(|| {
                    black_box(engine::plan(
                        black_box(&req),
                        &Limits::default(),
                        Control::none(),
                    ))
                    .expect("plan")
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, plans);
criterion_main!(benches);
