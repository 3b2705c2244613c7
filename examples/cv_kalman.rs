//! veer's constant-velocity Kalman filter on a track, for comparison with FilterPy
//! (`bench/compare_filters.py`).
//!
//! Reads `t,x,y` CSV rows on stdin (a header line first) and filters them as the service
//! does (DESIGN §3.1): initialised at the first observation with velocity 0 and
//! P₀ = diag(r, r, p_v, p_v), then predict by the time step and update with each
//! position. Prints `t,x,y,vx,vy` after each update; the time per predict+update step goes
//! to stderr as `ns_per_step=…`.
//!
//! `cargo run --release --example cv_kalman -- --q 1e-4 --r 1e-4 --pv 4 < track.csv`

use std::io::{BufRead, Write};
use std::time::Instant;

use clap::Parser;
use nalgebra::Vector2;
use veer_core::prediction::kalman::ConstantVelocityKf;

#[derive(Debug, Parser)]
struct Args {
    /// Process noise spectral density q.
    #[arg(long, default_value_t = 1e-4)]
    q: f64,
    /// Measurement noise variance r.
    #[arg(long, default_value_t = 1e-4)]
    r: f64,
    /// Initial velocity variance p_v.
    #[arg(long, default_value_t = 4.0)]
    pv: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line?;
        if i == 0 || line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse())
            .collect::<Result<_, _>>()?;
        let [t, x, y] = v[..] else {
            return Err(format!("line {}: expected t,x,y", i + 1).into());
        };
        rows.push((t, x, y));
    }
    let Some(&(t0, x0, y0)) = rows.first() else {
        return Err("no observations".into());
    };
    let mut kf =
        ConstantVelocityKf::at_first_observation(Vector2::new(x0, y0), args.q, args.r, args.pv);
    let mut states = Vec::with_capacity(rows.len());
    states.push((t0, kf.x));
    let started = Instant::now();
    for w in rows.windows(2) {
        let (t, x, y) = w[1];
        kf.predict(t - w[0].0);
        kf.update(Vector2::new(x, y)).ok_or("singular innovation")?;
        states.push((t, kf.x));
    }
    let elapsed = started.elapsed();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(out, "t,x,y,vx,vy")?;
    for (t, s) in &states {
        writeln!(out, "{t},{:e},{:e},{:e},{:e}", s[0], s[1], s[2], s[3])?;
    }
    out.flush()?;
    eprintln!(
        "ns_per_step={:.1}",
        elapsed.as_secs_f64() * 1e9 / (rows.len().max(2) - 1) as f64
    );
    Ok(())
}
