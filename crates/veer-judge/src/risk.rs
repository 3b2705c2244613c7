//! A Monte-Carlo estimate of the chance that a timed path comes within the safety distance
//! of an obstacle, sampling the obstacle's future from veer's own linear prediction as
//! `/v1/predict` reports it: the filter's state at the last fix (position and velocity)
//! drawn from its covariance and flown straight on, plus the rest of the predicted
//! variance (the acceleration the track cannot rule out and the process noise, isotropic in
//! veer's model) as one isotropic offset per future that grows as that variance does. None
//! of veer's geometry or risk code is used: the futures are flown in steps of `dt` and each
//! step's relative motion is checked as a segment against the polygon.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use veer_core::model::ObstaclePredictionMsg;

use crate::{P, segment_polygon};

/// One obstacle's predicted future, ready to be sampled.
pub struct LinearFuture {
    /// Time of the last fix.
    t_fix: f64,
    /// x, y, vx, vy at the last fix.
    mean: [f64; 4],
    /// Lower Cholesky factor of the state's covariance.
    factor: [[f64; 4]; 4],
    /// The state's covariance, for the straight-on part of the predicted variance.
    covariance: [[f64; 4]; 4],
    /// (t, σ) as predicted, every so often: σ² beyond the straight-on part is the offset's.
    sigma: Vec<(f64, f64)>,
}

impl LinearFuture {
    /// The future of a linear prediction (`estimate` labelled x, y, vx, vy) with its σ at
    /// increasing times; `None` for any other model.
    pub fn new(prediction: &ObstaclePredictionMsg) -> Option<Self> {
        let e = &prediction.estimate;
        if e.labels != ["x", "y", "vx", "vy"] {
            return None;
        }
        let mean: [f64; 4] = std::array::from_fn(|i| e.state[i]);
        let covariance: [[f64; 4]; 4] =
            std::array::from_fn(|i| std::array::from_fn(|j| e.covariance[i][j]));
        Some(LinearFuture {
            t_fix: e.t?,
            mean,
            factor: cholesky(&covariance)?,
            covariance,
            sigma: prediction
                .predicted
                .iter()
                .map(|p| (p.t, p.sigma))
                .collect(),
        })
    }

    /// The variance beyond the straight-on part at `t`: σ(t)² minus the largest eigenvalue
    /// of the state's position covariance flown straight on (isotropic, so it adds to it).
    fn offset_variance(&self, t: f64) -> f64 {
        let h = t - self.t_fix;
        let c = &self.covariance;
        // Position covariance of x + v·h.
        let p = |i: usize, j: usize| {
            c[i][j] + h * (c[i][j + 2] + c[i + 2][j]) + h * h * c[i + 2][j + 2]
        };
        let (a, b, d) = (p(0, 0), p(0, 1), p(1, 1));
        let largest = 0.5 * (a + d) + (0.25 * (a - d).powi(2) + b * b).sqrt();
        let sigma = interpolate(&self.sigma, t);
        (sigma * sigma - largest).max(0.0)
    }
}

/// The chance estimated from `samples` futures, with its 95 % Wilson interval.
#[derive(Debug, Clone, Copy)]
pub struct Estimate {
    /// Futures that came within the safety distance, over all.
    pub p: f64,
    /// The interval's lower end.
    pub low: f64,
    /// The interval's upper end.
    pub high: f64,
}

/// How often the vehicle on `path` (positions with times, then waiting at its last point
/// until `until`) comes within `safety` of `polygon` (relative to the reference point)
/// over `samples` futures, flown in steps of `dt`.
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo(
    future: &LinearFuture,
    polygon: &[P],
    path: &[(P, f64)],
    until: f64,
    safety: f64,
    samples: usize,
    dt: f64,
    rng: &mut impl Rng,
) -> Estimate {
    let t0 = path[0].1;
    let steps = ((until - t0) / dt).ceil() as usize;
    let times: Vec<f64> = (0..=steps)
        .map(|i| (t0 + i as f64 * dt).min(until))
        .collect();
    let uav: Vec<P> = times.iter().map(|t| position_on(path, *t)).collect();
    let grow: Vec<f64> = times
        .iter()
        .map(|t| future.offset_variance(*t).sqrt())
        .collect();
    let radius = polygon.iter().map(|v| v.0.hypot(v.1)).fold(0.0, f64::max);
    let mut hits = 0usize;
    for _ in 0..samples {
        let z: [f64; 4] = std::array::from_fn(|_| StandardNormal.sample(rng));
        let mut s = future.mean;
        for (i, si) in s.iter_mut().enumerate() {
            *si += (0..=i).map(|j| future.factor[i][j] * z[j]).sum::<f64>();
        }
        let a: (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
        let relative = |i: usize| {
            let h = times[i] - future.t_fix;
            (
                uav[i].0 - (s[0] + s[2] * h + a.0 * grow[i]),
                uav[i].1 - (s[1] + s[3] * h + a.1 * grow[i]),
            )
        };
        let mut before = relative(0);
        for i in 1..times.len() {
            let now = relative(i);
            let near = before.0.hypot(before.1).min(now.0.hypot(now.1));
            let span = (now.0 - before.0).hypot(now.1 - before.1);
            if near - span <= radius + safety && segment_polygon(before, now, polygon) < safety {
                hits += 1;
                break;
            }
            before = now;
        }
    }
    wilson(hits, samples)
}

/// The 95 % Wilson interval of `hits` out of `n`.
#[must_use]
pub fn wilson(hits: usize, n: usize) -> Estimate {
    let (k, n) = (hits as f64, n as f64);
    let z: f64 = 1.96;
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / (1.0 + z * z / n);
    Estimate {
        p,
        low: (centre - half).max(0.0),
        high: (centre + half).min(1.0),
    }
}

/// The vehicle's position at `t` on a timed path, held at its ends.
fn position_on(path: &[(P, f64)], t: f64) -> P {
    let last = path.len() - 1;
    if t <= path[0].1 {
        return path[0].0;
    }
    for i in 0..last {
        let ((a, ta), (b, tb)) = (path[i], path[i + 1]);
        if t <= tb {
            let u = if tb > ta { (t - ta) / (tb - ta) } else { 1.0 };
            return (a.0 + (b.0 - a.0) * u, a.1 + (b.1 - a.1) * u);
        }
    }
    path[last].0
}

/// Linear interpolation in a table of (t, value), held at its ends.
fn interpolate(table: &[(f64, f64)], t: f64) -> f64 {
    match table.iter().position(|(ti, _)| *ti >= t) {
        None => table.last().map_or(0.0, |p| p.1),
        Some(0) => table[0].1,
        Some(i) => {
            let ((t0, v0), (t1, v1)) = (table[i - 1], table[i]);
            v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        }
    }
}

/// The lower Cholesky factor of a symmetric positive semi-definite 4×4 matrix.
fn cholesky(m: &[[f64; 4]; 4]) -> Option<[[f64; 4]; 4]> {
    let mut l = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = m[i][i] - s;
                if d < -1e-9 * m[i][i].abs().max(1e-12) {
                    return None;
                }
                l[i][j] = d.max(0.0).sqrt();
            } else {
                l[i][j] = if l[j][j] > 0.0 {
                    (m[i][j] - s) / l[j][j]
                } else {
                    0.0
                };
            }
        }
    }
    Some(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wilson_interval_holds_its_estimate() {
        let e = wilson(10, 1000);
        assert!(e.low < 0.01 && 0.01 < e.high);
        assert!((e.low - 0.00543).abs() < 1e-4 && (e.high - 0.01831).abs() < 1e-4);
    }

    #[test]
    fn the_factor_rebuilds_the_matrix() {
        let m = [
            [4.0, 1.0, 0.5, 0.0],
            [1.0, 3.0, 0.0, 0.2],
            [0.5, 0.0, 2.0, 0.1],
            [0.0, 0.2, 0.1, 1.0],
        ];
        let l = cholesky(&m).expect("positive definite");
        for i in 0..4 {
            for j in 0..4 {
                let v: f64 = (0..4).map(|k| l[i][k] * l[j][k]).sum();
                assert!((v - m[i][j]).abs() < 1e-12);
            }
        }
    }
}
