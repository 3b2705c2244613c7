//! Closed loops against the obstacles' true motion (DESIGN §10): the bundled simulation
//! scenarios and a fixed set of random encounters never touch the truth, a run is
//! deterministic, and `veer simulate` writes what it says.
mod support;

use veer_lab::simulate::scenario::SimScenario;

fn scenario(name: &str) -> SimScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).expect("a scenario")).expect("a simulation")
}

#[test]
fn the_bundled_closed_loops_arrive_without_touching_the_truth() {
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("scenarios/")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("sim-"))
        .collect();
    names.sort();
    assert!(names.len() >= 12, "{names:?}");
    for name in names {
        let run = veer_lab::simulate::run(&scenario(&name)).expect("a run");
        let s = &run.summary;
        assert!(!s.collided, "{name}: {s:?}");
        assert!(s.arrived, "{name}: {s:?}");
        assert!(s.min_true_clearance_m > 0.0, "{name}");
        assert_eq!(s.replans, run.log.len());
        // The flown path is at least the mission (it starts and ends where it does).
        assert!(
            s.flown_length_m >= s.global_length_m - 1e-6,
            "{name}: {s:?}"
        );
        if s.escapes_flown > 0 {
            assert!(
                s.escape_min_true_clearance_m.is_some_and(|c| c > 0.0),
                "{name}"
            );
        }
    }
}

#[test]
fn a_run_is_the_same_run_for_the_same_seed() {
    let s = scenario("sim-crossing-from-the-left.json");
    let (a, b) = (
        veer_lab::simulate::run(&s).expect("a run"),
        veer_lab::simulate::run(&s).expect("a run"),
    );
    assert_eq!(a.flown, b.flown);
    let statuses =
        |r: &veer_lab::simulate::Run| r.log.iter().map(|l| (l.status, l.flew)).collect::<Vec<_>>();
    assert_eq!(statuses(&a), statuses(&b));
    let mut other = s.clone();
    other.seed = 2;
    let c = veer_lab::simulate::run(&other).expect("a run");
    assert_ne!(a.flown, c.flown, "another seed draws other sensor noise");
}

#[test]
fn random_encounters_never_touch_the_truth() {
    let mut inside = 0.0;
    for seed in 0..24 {
        let (_, _, scenario) = veer_lab::encounters::encounter(seed);
        let run = veer_lab::simulate::run(&scenario).expect("a run");
        let s = &run.summary;
        assert!(!s.collided, "seed {seed}: {s:?}");
        assert!(s.arrived, "seed {seed}: {s:?}");
        inside += s.time_inside_safety_s;
    }
    eprintln!("24 random encounters: {inside:.1} s inside the safety distance in all");
}

#[test]
fn veer_simulate_writes_its_summary_log_and_figures() {
    let out = std::env::temp_dir().join(format!("veer-simulate-{}", std::process::id()));
    let path = format!("{}/scenarios/sim-head-on.json", env!("CARGO_MANIFEST_DIR"));
    let done = support::veer_command()
        .args(["simulate", &path, "--out"])
        .arg(&out)
        .output()
        .expect("veer runs");
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    assert!(String::from_utf8_lossy(&done.stdout).starts_with("arrived: "));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("JSON");
    let log = std::fs::read_to_string(out.join("log.jsonl")).expect("log");
    let replay: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("replay.json")).expect("replay"))
            .expect("JSON");
    assert_eq!(replay["kind"], "veer-simulation-replay");
    assert_eq!(
        replay["replans"].as_array().map(Vec::len),
        log.lines().count().into()
    );
    assert_eq!(replay["summary"], summary);
    assert_eq!(
        log.lines().count() as u64,
        summary["replans"].as_u64().expect("replans")
    );
    // Each answer's F3548 volumes hold every point flown on it.
    assert_eq!(summary["volumes_hold_flown"], 1.0);
    let first = summary["first_volumes_vs_extent"]
        .as_f64()
        .expect("a ratio");
    assert!(first > 0.0 && first < 1.0, "{first}");
    for line in log.lines() {
        let r: serde_json::Value = serde_json::from_str(line).expect("one JSON object per line");
        assert!(r["status"].is_string() && r["flew"].is_string());
    }
    for fig in ["flown.svg", "clearance.svg"] {
        let svg = std::fs::read_to_string(out.join(fig)).expect(fig);
        assert!(
            svg.starts_with("<svg") && svg.contains("#FF0000") || fig == "clearance.svg",
            "{fig}"
        );
    }
    // A bad scenario exits 2 naming what is wrong.
    let bad = out.join("bad.json");
    std::fs::write(&bad, r#"{"global_path": [{"x": 0, "y": 0}], "uav": {"speed": 10, "safety_distance": 5}, "obstacles": []}"#).expect("write");
    let done = support::veer_command()
        .args(["simulate"])
        .arg(&bad)
        .output()
        .expect("veer runs");
    assert_eq!(done.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&done.stderr).contains("global_path"));
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_client_may_send_its_own_prediction_in_place_of_the_track() {
    // The client knows the aircraft's true future and sends it as an intent with a σ of
    // 0.5 m per point: the vehicle then passes just behind it, instead of the 1.1x loop
    // that ten 10 m fixes buy (BENCHMARKS §7, the frontier).
    use veer_core::model::IntentPointMsg;
    use veer_lab::simulate::truth::Truth;
    let s = scenario("sim-adsb-crossing.json");
    let truth = Truth::new(&s.obstacles[0], -20.0, 1000.0);
    let run = veer_lab::simulate::run_with(&s, |req| {
        let now = req.uav.start_time.unwrap_or(0.0);
        for o in &mut req.obstacles {
            o.intent = (0..600)
                .map(|i| {
                    let t = now + f64::from(i) * 0.5;
                    let ((x, y), _) = truth.state(t);
                    IntentPointMsg {
                        x,
                        y,
                        t,
                        sigma_m: Some(0.5),
                    }
                })
                .collect();
            o.track.clear();
        }
    })
    .expect("a run");
    let s = &run.summary;
    assert!(s.arrived && !s.collided, "{s:?}");
    assert!(s.min_true_clearance_m >= 10.0 - 0.05, "{s:?}");
    let ratio = s.flown_length_m / s.global_length_m;
    assert!(ratio < 1.05, "flew {ratio} of the mission");
    // The requests are recorded as sent.
    let sent = &run.requests[0].obstacles[0];
    assert!(sent.track.is_empty() && sent.intent.len() == 600);
}

#[test]
fn the_velocity_ads_b_reports_lets_the_crossing_pass_close_behind() {
    // The same crossing seen with and without the velocity ADS-B reports (NACv 2): with it
    // the vehicle passes behind the aircraft at a few percent of the mission, without it
    // it loops once (BENCHMARKS §7).
    let flown = |name: &str| {
        let run = veer_lab::simulate::run(&scenario(name)).expect("a run");
        let s = run.summary;
        assert!(
            s.arrived && !s.collided && s.time_inside_safety_s == 0.0,
            "{name}: {s:?}"
        );
        (s.flown_length_m / s.global_length_m, s.escapes_flown)
    };
    let (with, escapes) = flown("sim-adsb-crossing-with-velocity.json");
    let (without, _) = flown("sim-adsb-crossing.json");
    assert!(
        with <= 1.05 && escapes == 0,
        "{with} of the mission, {escapes} escapes"
    );
    assert!(without > 1.08, "{without}");
}
