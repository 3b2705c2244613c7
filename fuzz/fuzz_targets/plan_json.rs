//! `cargo fuzz run plan_json`: see `fuzz/targets.rs` and RELIABILITY.md.
#![no_main]

#[path = "../targets.rs"]
mod targets;

libfuzzer_sys::fuzz_target!(|data: &[u8]| targets::plan_json(data));
