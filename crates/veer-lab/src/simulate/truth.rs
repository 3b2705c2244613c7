//! The obstacles' true motion and their sensors (DESIGN §10). Nothing here is shared with
//! the planner: the run is judged by these positions and this distance, not by veer's own
//! geometry or prediction.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::scenario::{Sensor, SimObstacle};

/// A point, metres.
pub type Xy = (f64, f64);

/// Integration step of the true motion, seconds.
const STEP: f64 = 0.01;

/// One obstacle's true motion, sampled every 10 ms from `t_first` on.
#[derive(Debug, Clone)]
pub struct Truth {
    t_first: f64,
    /// (reference point, heading change since t = 0 in radians) per step.
    samples: Vec<(Xy, f64)>,
    footprint: Vec<Xy>,
}

impl Truth {
    /// Integrates `o`'s motion from `t_first` (< 0: before t = 0 it flew straight on at its
    /// initial velocity) to `t_last`.
    #[must_use]
    pub fn new(o: &SimObstacle, t_first: f64, t_last: f64) -> Self {
        let h0 = o.heading_deg.to_radians();
        let back = -t_first.min(0.0);
        let mut p = (
            o.start.x - o.speed * h0.cos() * back,
            o.start.y - o.speed * h0.sin() * back,
        );
        let (mut heading, mut speed) = (h0, o.speed);
        let n = ((t_last - t_first) / STEP).ceil().max(1.0) as usize;
        let mut samples = Vec::with_capacity(n + 1);
        // Piece boundaries, from t = 0.
        let mut ends = Vec::new();
        let mut t_end = 0.0;
        for piece in &o.motion {
            t_end += piece.duration_s.unwrap_or(f64::INFINITY);
            ends.push((t_end, piece));
        }
        for k in 0..=n {
            let t = t_first + STEP * k as f64;
            samples.push((p, heading - h0));
            let (a, w) = if t < 0.0 {
                (0.0, 0.0)
            } else {
                ends.iter()
                    .find(|(end, _)| t < *end)
                    .map_or((0.0, 0.0), |(_, m)| {
                        (m.acceleration, m.turn_rate_deg_s.to_radians())
                    })
            };
            // Midpoint rule over the step.
            let h_mid = heading + w * STEP / 2.0;
            let v_mid = (speed + a * STEP / 2.0).max(0.0);
            p = (
                p.0 + v_mid * h_mid.cos() * STEP,
                p.1 + v_mid * h_mid.sin() * STEP,
            );
            heading += w * STEP;
            speed = (speed + a * STEP).max(0.0);
        }
        Truth {
            t_first,
            samples,
            footprint: o.footprint.iter().map(|q| (q.x, q.y)).collect(),
        }
    }

    /// The outline about the reference point at the initial heading.
    #[must_use]
    pub fn footprint(&self) -> &[Xy] {
        &self.footprint
    }

    /// The reference point and heading change at `t` (held past the ends).
    #[must_use]
    pub fn state(&self, t: f64) -> (Xy, f64) {
        let x = ((t - self.t_first) / STEP).max(0.0);
        let k = (x.floor() as usize).min(self.samples.len() - 1);
        let (a, ha) = self.samples[k];
        let Some(&(b, hb)) = self.samples.get(k + 1) else {
            return (a, ha);
        };
        let f = x - k as f64;
        (
            (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f),
            ha + (hb - ha) * f,
        )
    }

    /// The velocity at `t`: that of the 10 ms step it falls in (held past the ends: 0).
    #[must_use]
    pub fn velocity(&self, t: f64) -> Xy {
        let x = ((t - self.t_first) / STEP).max(0.0);
        let k = x.floor() as usize;
        match (self.samples.get(k), self.samples.get(k + 1)) {
            (Some(&(a, _)), Some(&(b, _))) => ((b.0 - a.0) / STEP, (b.1 - a.1) / STEP),
            _ => (0.0, 0.0),
        }
    }

    /// The true outline at `t`.
    #[must_use]
    pub fn polygon(&self, t: f64) -> Vec<Xy> {
        let (c, turn) = self.state(t);
        let (s, k) = turn.sin_cos();
        self.footprint
            .iter()
            .map(|&(x, y)| (c.0 + k * x - s * y, c.1 + s * x + k * y))
            .collect()
    }
}

/// Distance from `p` to the polygon, 0 inside it.
#[must_use]
pub fn distance(p: Xy, polygon: &[Xy]) -> f64 {
    let n = polygon.len();
    let mut inside = false;
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1) {
            inside = !inside;
        }
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let f = if len2 > 0.0 {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((p.0 - a.0 - f * dx).hypot(p.1 - a.1 - f * dy));
    }
    if inside { 0.0 } else { best }
}

/// One fix as the client receives it.
#[derive(Debug, Clone, Copy)]
pub struct Fix {
    /// When it was taken.
    pub t: f64,
    /// When it arrives.
    pub arrives: f64,
    /// Measured position.
    pub at: Xy,
    /// Measured velocity, when the sensor reports one.
    pub velocity: Option<Xy>,
}

/// Every fix `sensor` takes of `truth` from `t_first` to `t_last`, noise and losses drawn
/// from `rng`.
pub fn fixes(
    truth: &Truth,
    sensor: &Sensor,
    t_first: f64,
    t_last: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Fix>, String> {
    let noise = Normal::new(0.0, sensor.sigma_m).map_err(|e| format!("sensor σ: {e}"))?;
    let velocity_noise = sensor
        .velocity_sigma_m_s
        .map(|s| Normal::new(0.0, s).map_err(|e| format!("sensor velocity σ: {e}")))
        .transpose()?;
    let period = 1.0 / sensor.rate_hz;
    let n = ((t_last - t_first) / period).floor().max(0.0) as usize;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = t_first + period * k as f64;
        let (e, dropped) = (
            (noise.sample(rng), noise.sample(rng)),
            rng.random::<f64>() < sensor.dropout,
        );
        if dropped {
            continue;
        }
        let (p, _) = truth.state(t);
        // Drawn only for a sensor that reports velocity, so that the others' fixes stay
        // what they were.
        let velocity = match velocity_noise {
            Some(n) => {
                let v = truth.velocity(t);
                Some((v.0 + n.sample(rng), v.1 + n.sample(rng)))
            }
            None => None,
        };
        out.push(Fix {
            t,
            arrives: t + sensor.latency_s,
            at: (p.0 + e.0, p.1 + e.1),
            velocity,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::scenario::MotionPiece;
    use veer_core::model::PointMsg;

    fn target(speed: f64, motion: Vec<MotionPiece>) -> SimObstacle {
        SimObstacle {
            id: "t".into(),
            footprint: vec![
                PointMsg { x: 1.0, y: 0.0 },
                PointMsg { x: 0.0, y: 1.0 },
                PointMsg { x: -1.0, y: 0.0 },
            ],
            start: PointMsg { x: 0.0, y: 0.0 },
            heading_deg: 0.0,
            speed,
            motion,
            sensor: None,
        }
    }

    fn piece(duration_s: Option<f64>, acceleration: f64, turn_rate_deg_s: f64) -> MotionPiece {
        MotionPiece {
            duration_s,
            acceleration,
            turn_rate_deg_s,
        }
    }

    #[test]
    fn a_quarter_turn_ends_a_radius_over_and_up_with_its_outline_turned() {
        // 10 m/s turning 9°/s: 90° in 10 s on a circle of radius v/ω = 200/π m.
        let truth = Truth::new(
            &target(
                10.0,
                vec![piece(Some(10.0), 0.0, 9.0), piece(None, 0.0, 0.0)],
            ),
            -1.0,
            20.0,
        );
        let r = 200.0 / std::f64::consts::PI;
        let ((x, y), turn) = truth.state(10.0);
        assert!((x - r).abs() < 1e-3 && (y - r).abs() < 1e-3, "{x} {y}");
        assert!((turn - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        // Then straight on, north; before t = 0 straight on east at 10 m/s.
        let ((x2, y2), _) = truth.state(15.0);
        assert!((x2 - r).abs() < 1e-3 && (y2 - r - 50.0).abs() < 1e-3);
        assert!((truth.state(-1.0).0.0 + 10.0).abs() < 1e-9);
        let p = truth.polygon(10.0);
        assert!(
            (p[0].0 - r).abs() < 1e-3 && (p[0].1 - r - 1.0).abs() < 1e-3,
            "{p:?}"
        );
    }

    #[test]
    fn an_acceleration_adds_half_a_t_squared() {
        let truth = Truth::new(
            &target(
                2.0,
                vec![piece(Some(15.0), 0.4, 0.0), piece(None, 0.0, 0.0)],
            ),
            0.0,
            20.0,
        );
        // 2·15 + 0.4·15²/2 = 75 m, then 8 m/s.
        assert!((truth.state(15.0).0.0 - 75.0).abs() < 1e-6);
        assert!((truth.state(20.0).0.0 - 115.0).abs() < 1e-6);
    }

    #[test]
    fn distance_is_zero_inside_and_euclidean_outside() {
        let square = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)];
        assert_eq!(distance((1.0, 1.0), &square), 0.0);
        assert!((distance((5.0, 6.0), &square) - 5.0).abs() < 1e-12);
        assert!((distance((1.0, -3.0), &square) - 3.0).abs() < 1e-12);
    }
}
