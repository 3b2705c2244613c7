//! The article's four planning scenarios (DESIGN §8), with both presets.
use veer_judge as support;

use support::{SCENARIOS, load_scenario, worst_excess};
use veer_core::engine;
use veer_core::model::{MotionClassMsg, PresetMsg, StatusMsg};
use veer_core::validate::Limits;

fn run(name: &str, preset: PresetMsg) {
    let (mut req, meta) = load_scenario(name);
    let planner = req.planner.get_or_insert_with(Default::default);
    planner.preset = Some(preset);
    let resp = engine::plan(&req, &Limits::default(), engine::Control::none()).expect("plan");
    assert_eq!(
        resp.status,
        StatusMsg::Replanned,
        "{name}: {:?}",
        resp.reason
    );
    let excess = worst_excess(&req, &resp);
    assert!(excess >= -1e-7, "{name} {preset:?}: unsafe by {excess}");
    let first = &resp.path[0];
    let last = &resp.path[resp.path.len() - 1];
    let g = &req.global_path;
    assert_eq!((first.x, first.y), (g[0].x, g[0].y));
    assert_eq!((last.x, last.y), (g[g.len() - 1].x, g[g.len() - 1].y));
    for w in &resp.windows {
        assert!(
            w.converged_at < w.generations,
            "{name}: converged_at {} of {}",
            w.converged_at,
            w.generations
        );
        let limit = if preset == PresetMsg::Paper {
            1000
        } else {
            400
        };
        assert!(w.generations <= limit);
        assert_eq!(w.convergence.len() as u32, w.generations);
        // The best cost never gets worse (elitism).
        assert!(w.convergence.windows(2).all(|c| c[1].best <= c[0].best));
    }
    eprintln!(
        "{name} {preset:?}: length {:.3} (global {:.3}), min clearance {:.4}, windows {}, converged_at {:?} (paper {}), generations {:?}, {:.1} ms",
        resp.length,
        resp.global_length,
        resp.min_clearance.unwrap_or(f64::NAN),
        resp.windows.len(),
        resp.windows
            .iter()
            .map(|w| w.converged_at)
            .collect::<Vec<_>>(),
        meta["paper_converged_generation"],
        resp.windows
            .iter()
            .map(|w| w.generations)
            .collect::<Vec<_>>(),
        resp.elapsed_ms
    );
}

#[test]
fn article_scenarios_default_preset() {
    for s in SCENARIOS {
        run(s, PresetMsg::Default);
    }
}

#[test]
fn article_scenarios_paper_preset() {
    for s in SCENARIOS {
        run(s, PresetMsg::Paper);
    }
}

#[test]
fn moving_scenarios_are_classified_from_their_tracks() {
    for (name, class) in [
        ("paper-5.2-uniform-moving.json", MotionClassMsg::Linear),
        ("paper-5.2-accelerating.json", MotionClassMsg::Maneuvering),
    ] {
        let (req, _) = load_scenario(name);
        let resp = engine::plan(&req, &Limits::default(), engine::Control::none()).unwrap();
        let o = &resp.obstacles[0];
        assert_eq!(o.motion, class, "{name}: {}", o.reason);
    }
}

#[test]
fn same_seed_same_response() {
    for s in SCENARIOS {
        let (req, _) = load_scenario(s);
        let a = engine::plan(&req, &Limits::default(), engine::Control::none()).unwrap();
        let b = engine::plan(&req, &Limits::default(), engine::Control::none()).unwrap();
        assert_eq!(a.path, b.path);
        assert_eq!(a.windows, b.windows);
    }
}
