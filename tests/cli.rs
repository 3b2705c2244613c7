//! `veer plan` end to end: the binary prints the same response as the library.
mod support;

use std::io::Write;
use std::process::Stdio;

use veer_core::model::{PlanResponse, StatusMsg};

/// Runs `veer plan -` with `input` on standard input.
fn plan_stdin(input: &[u8]) -> std::process::Output {
    let mut child = support::veer_command()
        .args(["plan", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn plan_file_and_stdin_match_the_library() {
    let path = format!(
        "{}/scenarios/paper-5.1-small-static.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = support::veer_command()
        .args(["plan", &path])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let from_file: PlanResponse = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(from_file.status, StatusMsg::Replanned);

    let (req, _) = support::load_scenario("paper-5.1-small-static.json");
    let lib = veer_core::engine::plan(
        &req,
        &veer_core::validate::Limits::default(),
        veer_core::engine::Control::none(),
    )
    .unwrap();
    assert_eq!(from_file.path, lib.path);
    assert_eq!(from_file.windows, lib.windows);

    let out = plan_stdin(serde_json::to_string(&req).unwrap().as_bytes());
    let from_stdin: PlanResponse = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(from_stdin.path, lib.path);
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let out = plan_stdin(b"{\"global_path\": [");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("malformed JSON"));
}

#[test]
fn a_bad_environment_variable_gets_clap_error_and_exit_2() {
    // `veer` alone runs `serve`: both read VEER_WORKERS, and both must refuse "abc" the
    // same way instead of panicking.
    for args in [&[][..], &["serve"][..]] {
        let out = support::veer_command()
            .args(args)
            .env("VEER_WORKERS", "abc")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "veer {args:?}: {stderr}");
        assert!(
            stderr.contains("invalid value 'abc'") && stderr.contains("--workers"),
            "veer {args:?}: {stderr}"
        );
    }
}

fn example(name: &str) -> String {
    format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The positioned items of a `.plan` file, as (latitude, longitude).
fn positions(plan: &serde_json::Value) -> Vec<(f64, f64)> {
    plan["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["frame"] != 2)
        .map(|i| {
            (
                i["params"][4].as_f64().unwrap(),
                i["params"][5].as_f64().unwrap(),
            )
        })
        .collect()
}

/// Runs `veer plan` with `args`; asserts it succeeded and returns its standard output.
fn plan_ok(args: &[&std::ffi::OsStr]) -> String {
    let out = support::veer_command()
        .arg("plan")
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn a_mission_round_trips_through_the_cli_as_plan_geojson_and_waypoints() {
    let dir = std::env::temp_dir().join(format!("veer-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (mission, traffic) = (example("mission.plan"), example("traffic.geojson"));
    let replanned = dir.join("replanned.plan");
    let drawing = dir.join("replanned.geojson");
    let stdout = plan_ok(&[
        "--qgc".as_ref(),
        mission.as_ref(),
        "--obstacles".as_ref(),
        traffic.as_ref(),
        "-o".as_ref(),
        replanned.as_ref(),
        "--geojson".as_ref(),
        drawing.as_ref(),
    ]);
    assert!(stdout.starts_with("replanned: "), "{stdout}");
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let original = read(mission.as_ref());
    let plan = read(&replanned);
    assert_eq!(plan["geoFence"], original["geoFence"]);
    assert_eq!(plan["rallyPoints"], original["rallyPoints"]);
    let (before, after) = (positions(&original), positions(&plan));
    assert!(after.len() > before.len());
    assert!(
        before.iter().all(|p| after.contains(p)),
        "every waypoint is kept"
    );
    let fc = read(&drawing);
    let line = fc["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["properties"]["kind"] == "path")
        .unwrap();
    assert_eq!(
        line["geometry"]["coordinates"].as_array().unwrap().len(),
        after.len()
    );

    // Flown again with the same fences and traffic, the replanned mission needs no detour,
    // and as QGC WPL 110 it reads back as the same mission.
    let waypoints = dir.join("replanned.waypoints");
    let stdout = plan_ok(&[
        "--qgc".as_ref(),
        replanned.as_ref(),
        "--obstacles".as_ref(),
        traffic.as_ref(),
        "-o".as_ref(),
        waypoints.as_ref(),
    ]);
    assert!(stdout.starts_with("clear: "), "{stdout}");
    let again = dir.join("again.waypoints");
    plan_ok(&[
        "--speed".as_ref(),
        "8".as_ref(),
        "--qgc".as_ref(),
        waypoints.as_ref(),
        "-o".as_ref(),
        again.as_ref(),
    ]);
    let text = std::fs::read_to_string(&waypoints).unwrap();
    assert!(text.starts_with("QGC WPL 110\n"));
    assert_eq!(std::fs::read_to_string(&again).unwrap(), text);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_mission_exits_2_naming_the_item() {
    let dir = std::env::temp_dir().join(format!("veer-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example("mission.plan")).unwrap()).unwrap();
    plan["mission"]["items"][2] =
        serde_json::json!({"type": "ComplexItem", "complexItemType": "survey"});
    let path = dir.join("bad.plan");
    std::fs::write(&path, plan.to_string()).unwrap();
    let out = support::veer_command()
        .args(["plan", "--qgc"])
        .arg(&path)
        .arg("-o")
        .arg(dir.join("out.plan"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("qgc_plan.mission.items[2]"), "{stderr}");
    assert!(!dir.join("out.plan").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
