//! Writes the seed corpora under `fuzz/seeds/` from the article scenarios:
//! `cargo run --manifest-path fuzz/Cargo.toml --bin seed_corpus` (from the repo root).

use std::path::Path;

use prost::Message;
use veer::grpc::convert;
use veer_core::model::{PlanRequest, PredictRequest};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds = Path::new("fuzz/seeds");
    for dir in ["plan_json", "grpc_decode", "ukf"] {
        std::fs::create_dir_all(seeds.join(dir))?;
    }
    let mut names: Vec<_> = std::fs::read_dir("scenarios")?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    names.sort();
    for path in names {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path)?)?;
        let req: PlanRequest = serde_json::from_value(file["request"].clone())?;
        std::fs::write(
            seeds.join("plan_json").join(format!("{stem}.json")),
            serde_json::to_vec(&req)?,
        )?;
        let mut plan = vec![0u8];
        plan.extend(convert::plan_request_out(req.clone()).encode_to_vec());
        std::fs::write(
            seeds.join("grpc_decode").join(format!("{stem}-plan.pb")),
            plan,
        )?;
        let predict = PredictRequest {
            obstacles: req.obstacles.clone(),
            tracking: req.tracking.clone(),
            times: vec![0.5, 1.0, 2.0],
        };
        let mut bytes = vec![1u8];
        bytes.extend(convert::predict_request_out(predict).encode_to_vec());
        std::fs::write(
            seeds.join("grpc_decode").join(format!("{stem}-predict.pb")),
            bytes,
        )?;
        // A UKF seed per tracked obstacle: its last observation as the state, a unit
        // covariance, default σ-point parameters, small noises and its observations.
        for (i, o) in req
            .obstacles
            .iter()
            .enumerate()
            .filter(|(_, o)| o.track.len() >= 2)
        {
            let last = &o.track[o.track.len() - 1];
            let mut v: Vec<f64> = vec![last.x, last.y, 0.0, 1.0, 0.0, 0.0];
            for r in 0..6 {
                for c in 0..6 {
                    v.push(if r == c { 1.0 } else { 0.0 });
                }
            }
            v.extend([1.0, 2.0, 0.0, 0.01, 0.0, 0.0, 0.01, 0.1, 0.01]);
            for w in o.track.windows(2).take(4) {
                v.extend([w[1].t - w[0].t, w[1].x, w[1].y]);
            }
            let bytes: Vec<u8> = v.iter().flat_map(|f| f.to_le_bytes()).collect();
            std::fs::write(seeds.join("ukf").join(format!("{stem}-{i}.bin")), bytes)?;
        }
    }
    Ok(())
}
