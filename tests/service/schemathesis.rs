//! Contract fuzzing of the real server: schemathesis, from PyPI in a virtual
//! environment this test creates under `target/`, generates requests from `openapi.yaml`
//! for every operation (valid, invalid and edge-case bodies), sends them to `veer serve`
//! and checks every answer: no 5xx, status codes, content types, headers and bodies as the
//! spec says, invalid data refused. Bounded: a fixed seed, at most 40 examples per
//! operation and per phase, at most 90 s.
//!
//! Needs `python3` with `venv` and access to PyPI on first run (`.ci/run` installs them).
//! Run alone: `cargo test --test service schemathesis -- --nocapture`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{Binary, get_status};

/// Creates the virtual environment once; later runs reuse it.
fn schemathesis() -> PathBuf {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("schemathesis-venv");
    let bin = venv.join("bin").join("schemathesis");
    let requirements =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/contract/requirements.txt");
    let stamp = venv.join("requirements.txt");
    let wanted = std::fs::read_to_string(&requirements).unwrap();
    if bin.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return bin;
    }
    let ok = Command::new("python3")
        .args(["-m", "venv", "--clear"])
        .arg(&venv)
        .status()
        .expect("python3 is needed for the contract fuzzing test (see .ci/run)");
    assert!(ok.success(), "python3 -m venv failed");
    let ok = Command::new(venv.join("bin").join("pip"))
        .args(["install", "--quiet", "--disable-pip-version-check", "-r"])
        .arg(&requirements)
        .status()
        .unwrap();
    assert!(ok.success(), "pip install schemathesis failed");
    std::fs::write(&stamp, wanted).unwrap();
    bin
}

#[test]
fn schemathesis_finds_no_contract_violation() {
    let st = schemathesis();
    // Small planner limits keep every generated plan short in a debug build; requests
    // past them are answered 422, which the spec lists.
    let veer = Binary::spawn(&[
        ("VEER_WORKERS", "2"),
        ("VEER_MAX_GENERATIONS", "200"),
        ("VEER_MAX_POPULATION", "60"),
        ("VEER_MAX_TIME_BUDGET_MS", "2000"),
        ("RUST_LOG", "error,veer::serve=info"),
    ]);
    let report = Path::new(env!("CARGO_TARGET_TMPDIR")).join("schemathesis-report");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("openapi.yaml");
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/contract/schemathesis.toml");
    let out = Command::new(&st)
        // schemathesis keeps a cache in its working directory: keep it out of the repo.
        .current_dir(env!("CARGO_TARGET_TMPDIR"))
        .arg("--config-file")
        .arg(&config)
        .arg("run")
        .arg(&spec)
        .arg("--url")
        .arg(format!("http://{}", veer.http_addr))
        .args([
            // Every check, valid data accepted as `schemathesis.toml` says.
            "--checks",
            "all",
            "--max-examples",
            "40",
            "--seed",
            "1",
            "--max-time",
            "90",
            "--workers",
            "2",
            "--generation-database",
            "none",
            "--request-timeout",
            "35",
            "--no-color",
            "--report",
            "junit",
            "--report-dir",
        ])
        .arg(&report)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!(
        "{}",
        text.lines()
            .rev()
            .take(30)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(out.status.success(), "schemathesis found problems:\n{text}");
    // And the server is still well.
    let rt = tokio::runtime::Runtime::new().unwrap();
    let status = rt.block_on(get_status(&format!("http://{}/readyz", veer.http_addr)));
    assert_eq!(status, 200);
}
