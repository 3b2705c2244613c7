//! What the service's test crates share beyond `veer-judge`: the built `veer` binary.
#![allow(dead_code, unused_imports, reason = "each test crate uses a part")]

pub use veer_judge::*;

/// The `veer` binary under test, with no `VEER_*` variable of the caller's environment.
pub fn veer_command() -> std::process::Command {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_veer"));
    for (name, _) in std::env::vars_os() {
        if name.to_string_lossy().starts_with("VEER_") {
            cmd.env_remove(name);
        }
    }
    cmd
}
