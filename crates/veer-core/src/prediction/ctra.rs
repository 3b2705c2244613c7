//! The constant-turn-rate-and-acceleration motion model for maneuvering obstacles
//! (DESIGN §3.2): state `[x, y, θ, v, ω, a]` — position, heading, signed speed along the
//! heading, turn rate, longitudinal acceleration. A signed speed lets a target that brakes
//! and reverses (the article's accelerating obstacle, Figure 12) keep one heading instead of
//! flipping it by π when it stops.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::math::{Real, Seconds, wrap_angle};

/// CTRA state dimension.
pub const DIM: usize = 6;
/// CTRA state vector.
pub type State = SVector<Real, DIM>;
/// CTRA covariance.
pub type Covariance = SMatrix<Real, DIM, DIM>;

/// Index of the heading in the state (the one angle).
pub const HEADING: usize = 2;
/// Index of the turn rate in the state.
pub const TURN_RATE: usize = 4;
/// Which state components are angles, for the UKF's wrapped means.
pub const ANGLES: [bool; DIM] = [false, false, true, false, false, false];

/// Below this turn rate the straight-line limit is used (the exact formula divides by ω²).
const OMEGA_EPS: Real = 1e-6;

/// Exact integration of the CTRA model over `dt` seconds.
#[must_use]
pub fn transition(s: &State, dt: Seconds) -> State {
    let (x, y, th, v, w, a) = (s[0], s[1], s[2], s[3], s[4], s[5]);
    let th1 = th + w * dt;
    let (nx, ny) = if w.abs() < OMEGA_EPS {
        let d = v * dt + 0.5 * a * dt * dt;
        // Second-order correction in ω keeps the limit continuous.
        let mid = th + 0.5 * w * dt;
        (x + d * mid.cos(), y + d * mid.sin())
    } else {
        let w2 = w * w;
        let v1 = v + a * dt;
        (
            x + (v1 * w * th1.sin() + a * th1.cos() - v * w * th.sin() - a * th.cos()) / w2,
            y + (-v1 * w * th1.cos() + a * th1.sin() + v * w * th.cos() - a * th.sin()) / w2,
        )
    };
    State::from([nx, ny, wrap_angle(th1), v + a * dt, w, a])
}

/// The measurement: the position.
#[must_use]
pub fn measure(s: &State) -> Vector2<Real> {
    Vector2::new(s[0], s[1])
}

/// Process noise over `dt` for jerk density `q_jerk` (m²/s⁵) along the heading and
/// yaw-acceleration density `q_yaw` (rad²/s³): the discretised white-noise-jerk chain
/// (p, v, a) and white-noise-yaw-acceleration chain (θ, ω).
#[must_use]
pub fn process_noise(s: &State, dt: Seconds, q_jerk: Real, q_yaw: Real) -> Covariance {
    let t = dt.abs();
    let (t2, t3, t4, t5) = (t * t, t * t * t, t.powi(4), t.powi(5));
    let (c, sn) = (s[HEADING].cos(), s[HEADING].sin());
    let h = [c, sn];
    let mut q = Covariance::zeros();
    // Position along the heading (p), speed (v), acceleration (a).
    let chain = [
        [t5 / 20.0, t4 / 8.0, t3 / 6.0],
        [t4 / 8.0, t3 / 3.0, t2 / 2.0],
        [t3 / 6.0, t2 / 2.0, t],
    ];
    for i in 0..2 {
        for j in 0..2 {
            q[(i, j)] = q_jerk * chain[0][0] * h[i] * h[j];
        }
        q[(i, 3)] = q_jerk * chain[0][1] * h[i];
        q[(3, i)] = q[(i, 3)];
        q[(i, 5)] = q_jerk * chain[0][2] * h[i];
        q[(5, i)] = q[(i, 5)];
    }
    // Cross-track position noise from the turn-rate chain, so q is never singular sideways.
    let across = [-sn, c];
    for i in 0..2 {
        for j in 0..2 {
            q[(i, j)] += q_yaw * t5 / 20.0 * across[i] * across[j];
        }
    }
    q[(3, 3)] = q_jerk * chain[1][1];
    q[(3, 5)] = q_jerk * chain[1][2];
    q[(5, 3)] = q[(3, 5)];
    q[(5, 5)] = q_jerk * chain[2][2];
    q[(2, 2)] = q_yaw * t3 / 3.0;
    q[(2, 4)] = q_yaw * t2 / 2.0;
    q[(4, 2)] = q[(2, 4)];
    q[(4, 4)] = q_yaw * t;
    q
}

/// The position block of a CTRA covariance.
#[must_use]
pub fn position_covariance(p: &Covariance) -> Matrix2<Real> {
    p.fixed_view::<2, 2>(0, 0).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_with_acceleration() {
        let s = State::from([0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.2, 0.0, 0.2]);
        let n = transition(&s, 2.0);
        // y = v t + a t² / 2 = 0.4 + 0.4
        assert!((n[1] - 0.8).abs() < 1e-12 && n[0].abs() < 1e-12);
        assert!((n[3] - 0.6).abs() < 1e-12);
    }

    #[test]
    fn constant_turn_closes_a_circle() {
        // v = 1, ω = 2π/10: a full circle of radius 10/(2π) in 10 s returns to the start.
        let w = std::f64::consts::TAU / 10.0;
        let s = State::from([3.0, 4.0, 0.3, 1.0, w, 0.0]);
        let n = transition(&s, 10.0);
        assert!((n[0] - 3.0).abs() < 1e-9 && (n[1] - 4.0).abs() < 1e-9);
        let half = transition(&s, 5.0);
        let diameter = 2.0 / w;
        assert!(((Vector2::new(half[0] - 3.0, half[1] - 4.0)).norm() - diameter).abs() < 1e-9);
    }

    #[test]
    fn tiny_turn_rate_matches_exact_formula() {
        let a = State::from([0.0, 0.0, 0.4, 1.5, 2e-6, 0.3]);
        let b = State::from([0.0, 0.0, 0.4, 1.5, 0.5e-6, 0.3]);
        let na = transition(&a, 3.0);
        let nb = transition(&b, 3.0);
        assert!((na[0] - nb[0]).abs() < 1e-4 && (na[1] - nb[1]).abs() < 1e-4);
    }
}
