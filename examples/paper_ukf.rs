//! veer's UKF on the article's eq. 32 series, for comparison with FilterPy
//! (`bench/compare_filters.py`).
//!
//! Reads `k,y` CSV rows on stdin (a header line first). For each row it predicts with eq. 32's
//! f at index k (i.e. with cos(1.2·(k+1))), then updates with y, starting from x̂ = 0.5,
//! P = 1000, Q = 10, R = 0.01. Prints `k,estimate` rows; the time per predict+update step
//! (I/O excluded) goes to stderr as `ns_per_step=…`.
//!
//! `cargo run --release --example paper_ukf -- --alpha 1 --beta 2 --kappa 0 < series.csv`

use std::io::{BufRead, Write};
use std::time::Instant;

use clap::Parser;
use veer_core::prediction::eq32;
use veer_core::prediction::ukf::SigmaParams;

#[derive(Debug, Parser)]
struct Args {
    /// Sigma-point spread α.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    alpha: f64,
    /// Prior-distribution parameter β.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    beta: f64,
    /// Secondary scaling κ.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    kappa: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut rows: Vec<(usize, f64)> = Vec::new();
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line?;
        if i == 0 || line.trim().is_empty() {
            continue;
        }
        let (k, y) = line
            .split_once(',')
            .ok_or_else(|| format!("line {}: expected k,y", i + 1))?;
        rows.push((k.trim().parse()?, y.trim().parse()?));
    }
    let params = SigmaParams {
        alpha: args.alpha,
        beta: args.beta,
        kappa: args.kappa,
    };
    let mut ukf = eq32::filter(params);
    let mut estimates = Vec::with_capacity(rows.len());
    let started = Instant::now();
    for &(k, y) in &rows {
        eq32::step(&mut ukf, k, y)?;
        estimates.push(ukf.x[0]);
    }
    let elapsed = started.elapsed();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(out, "k,estimate")?;
    for (&(k, _), x) in rows.iter().zip(&estimates) {
        writeln!(out, "{k},{x:e}")?;
    }
    out.flush()?;
    eprintln!(
        "ns_per_step={:.1}",
        elapsed.as_secs_f64() * 1e9 / rows.len().max(1) as f64
    );
    Ok(())
}
