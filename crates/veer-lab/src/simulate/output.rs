//! A run written out: `summary.json`, `log.jsonl`, `replay.json` for the viewer, figures.

use super::figures;
use super::report::Run;
use super::scenario::SimScenario;
use super::truth::Xy;

/// How densely `replay.json` samples the truth, seconds.
pub(super) const REPLAY_STEP: f64 = 0.25;

/// Writes `summary.json`, `log.jsonl` (one replan per line), `replay.json` (for the web
/// viewer), `flown.svg` and `clearance.svg` of `run` into `dir`.
pub fn write(dir: &std::path::Path, name: &str, s: &SimScenario, run: &Run) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let io = |e: std::io::Error| format!("{}: {e}", dir.display());
    let summary = serde_json::to_string_pretty(&run.summary).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("summary.json"), summary + "\n").map_err(io)?;
    let mut lines = String::new();
    for r in &run.log {
        lines.push_str(&serde_json::to_string(r).map_err(|e| e.to_string())?);
        lines.push('\n');
    }
    std::fs::write(dir.join("log.jsonl"), lines).map_err(io)?;
    let mission: Vec<Xy> = s.global_path.iter().map(|p| (p.x, p.y)).collect();
    let replay =
        serde_json::to_string(&replay(name, s, run, &mission)).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("replay.json"), replay + "\n").map_err(io)?;
    figures::write(
        (&dir.join("flown.svg"), &dir.join("clearance.svg")),
        name,
        run,
        &mission,
        s.uav.safety_distance,
    )
}

/// A run as the web viewer replays it: the mission, the vehicle's flown trail, each
/// obstacle's true trail (reference point and heading change every [`REPLAY_STEP`]) with its
/// outline, every replan and the summary.
pub(super) fn replay(name: &str, s: &SimScenario, run: &Run, mission: &[Xy]) -> serde_json::Value {
    let end = run.summary.end_time_s;
    let steps = (end / REPLAY_STEP).ceil() as usize;
    let obstacles: Vec<serde_json::Value> = run
        .truths
        .iter()
        .map(|(id, truth)| {
            let trail: Vec<[f64; 4]> = (0..=steps)
                .map(|k| {
                    let t = (k as f64 * REPLAY_STEP).min(end);
                    let ((x, y), turn) = truth.state(t);
                    [t, x, y, turn]
                })
                .collect();
            serde_json::json!({"id": id, "footprint": truth.footprint(), "trail": trail})
        })
        .collect();
    serde_json::json!({
        "kind": "veer-simulation-replay",
        "name": name,
        "safety_distance": s.uav.safety_distance,
        "global_path": mission,
        "flown": run.flown.iter().map(|(t, (x, y))| [*t, *x, *y]).collect::<Vec<_>>(),
        "obstacles": obstacles,
        "replans": run.log,
        "summary": run.summary,
    })
}
