//! Request files as people keep them: a bare PlanRequest, or a scenario file of
//! `scenarios/` that wraps one in `"request"` beside its notes (`about`, `paper_path`, …).
//! `veer plan`, `veer reproduce`, the benches and the load client read them here.

use std::io::Read;

use crate::model::PlanRequest;

/// Reads a request from a file, or from standard input for `-`.
pub fn read_request(file: &str) -> Result<PlanRequest, String> {
    let text = if file == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| format!("reading stdin: {e}"))?;
        s
    } else {
        std::fs::read_to_string(file).map_err(|e| format!("reading {file}: {e}"))?
    };
    parse_request(&text)
}

/// Parses a PlanRequest or a scenario wrapper.
pub fn parse_request(text: &str) -> Result<PlanRequest, String> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("malformed JSON: {e}"))?;
    let body = match value.get("request") {
        Some(r) if value.get("global_path").is_none() => r.clone(),
        _ => value,
    };
    serde_json::from_value(body).map_err(|e| format!("not a PlanRequest: {e}"))
}
