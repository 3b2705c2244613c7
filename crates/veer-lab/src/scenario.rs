//! Request files as people keep them: a bare PlanRequest, or a scenario file of
//! `scenarios/` that wraps one in `"request"` beside its notes (`about`, `paper_path`, …).
//! `veer plan`, `veer reproduce`, the benches and the load client read them here.

use std::io::Read;

use veer_core::geo::model::GeoPlanRequest;
use veer_core::model::PlanRequest;

/// A plan request in either frame.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyPlanRequest {
    /// Local metres (`/v1/plan`).
    Local(Box<PlanRequest>),
    /// WGS84 degrees (`/v1/geo/plan`).
    Geo(Box<GeoPlanRequest>),
}

/// Reads a plan request in either frame (a geographic one has `latitude_deg` in its
/// waypoints) from a file, or from standard input for `-`.
pub fn read_any_request(file: &str) -> Result<AnyPlanRequest, String> {
    parse_any_request(&read_text(file)?)
}

/// Parses a plan request in either frame, bare or wrapped in a scenario file.
pub fn parse_any_request(text: &str) -> Result<AnyPlanRequest, String> {
    let body = request_body(text)?;
    let geographic = body
        .get("global_path")
        .and_then(|p| p.get(0))
        .is_some_and(|w| w.get("latitude_deg").is_some())
        || body.get("qgc_plan").is_some()
        || body.get("obstacles_geojson").is_some();
    if geographic {
        serde_json::from_value(body)
            .map(|r| AnyPlanRequest::Geo(Box::new(r)))
            .map_err(|e| format!("not a geographic plan request: {e}"))
    } else {
        serde_json::from_value(body)
            .map(|r| AnyPlanRequest::Local(Box::new(r)))
            .map_err(|e| format!("not a PlanRequest: {e}"))
    }
}

/// Reads a request from a file, or from standard input for `-`.
pub fn read_request(file: &str) -> Result<PlanRequest, String> {
    parse_request(&read_text(file)?)
}

fn read_text(file: &str) -> Result<String, String> {
    let text = if file == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| format!("reading stdin: {e}"))?;
        s
    } else {
        std::fs::read_to_string(file).map_err(|e| format!("reading {file}: {e}"))?
    };
    Ok(text)
}

/// Parses a PlanRequest or a scenario wrapper.
pub fn parse_request(text: &str) -> Result<PlanRequest, String> {
    let body = request_body(text)?;
    serde_json::from_value(body).map_err(|e| format!("not a PlanRequest: {e}"))
}

/// The request of a scenario wrapper, or the whole document.
fn request_body(text: &str) -> Result<serde_json::Value, String> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("malformed JSON: {e}"))?;
    Ok(match value.get("request") {
        Some(r) if value.get("global_path").is_none() => r.clone(),
        _ => value,
    })
}
