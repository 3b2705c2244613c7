//! `veer plan` end to end: the binary prints the same response as the library.
mod support;

use std::io::Write;
use std::process::Stdio;

use veer::model::{PlanResponse, StatusMsg};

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
    let lib = veer::engine::plan(
        &req,
        &veer::validate::Limits::default(),
        veer::engine::Control::none(),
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
