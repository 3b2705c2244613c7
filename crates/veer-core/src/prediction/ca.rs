//! The constant-acceleration motion model for maneuvering obstacles (DESIGN §3.2): state
//! `[x, y, vx, vy, ax, ay]` with white jerk on each axis. It is the exact model of a target
//! whose acceleration is fixed in the world frame (a drift across the heading, a brake and
//! reverse along a line) where the turn-rate model's heading wanders; the planner picks
//! between the two by how well each explains the track.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use super::ca;
use super::ukf::Ukf;
use crate::math::{Real, Seconds, wrap_angle};

/// Constant-acceleration state dimension.
pub const DIM: usize = 6;
/// Constant-acceleration state vector.
pub type State = SVector<Real, DIM>;
/// Constant-acceleration covariance.
pub type Covariance = SMatrix<Real, DIM, DIM>;

/// Exact integration over `dt` seconds.
#[must_use]
pub fn transition(s: &State, dt: Seconds) -> State {
    let h = 0.5 * dt * dt;
    State::from([
        s[0] + s[2] * dt + s[4] * h,
        s[1] + s[3] * dt + s[5] * h,
        s[2] + s[4] * dt,
        s[3] + s[5] * dt,
        s[4],
        s[5],
    ])
}

/// Process noise over `dt` for jerk densities `q_along` along the unit vector `along`
/// and `q_across` across it (m²/s⁵): the discretised white-noise-jerk chain (p, v, a) in
/// that frame. Isotropic when both densities are equal.
#[must_use]
pub fn process_noise(
    dt: Seconds,
    q_along: Real,
    q_across: Real,
    along: Vector2<Real>,
) -> Covariance {
    let t = dt.abs();
    let chain = [
        [t.powi(5) / 20.0, t.powi(4) / 8.0, t.powi(3) / 6.0],
        [t.powi(4) / 8.0, t.powi(3) / 3.0, t * t / 2.0],
        [t.powi(3) / 6.0, t * t / 2.0, t],
    ];
    let across = Vector2::new(-along.y, along.x);
    let frame: Matrix2<Real> =
        along * along.transpose() * q_along + across * across.transpose() * q_across;
    let mut out = Covariance::zeros();
    for (i, row) in chain.iter().enumerate() {
        for (j, c) in row.iter().enumerate() {
            out.fixed_view_mut::<2, 2>(2 * i, 2 * j)
                .copy_from(&(frame * *c));
        }
    }
    out
}

/// The position block of a covariance.
#[must_use]
pub fn position_covariance(p: &Covariance) -> Matrix2<Real> {
    p.fixed_view::<2, 2>(0, 0).into_owned()
}

/// The velocity block of a covariance.
#[must_use]
pub fn velocity_covariance(p: &Covariance) -> Matrix2<Real> {
    p.fixed_view::<2, 2>(2, 2).into_owned()
}

/// The constant-acceleration process noise with the turn-rate model's densities: jerk
/// `q_jerk` along the velocity, and across it what yaw acceleration `q_yaw` does at this
/// speed (q_yaw v²), so that the two models are compared on their structure, not on how
/// much noise each was given.
pub(super) fn ca_noise(
    x: &SVector<Real, { ca::DIM }>,
    dt: Seconds,
    q_jerk: Real,
    q_yaw: Real,
) -> ca::Covariance {
    let v = Vector2::new(x[2], x[3]);
    let speed = v.norm();
    let along = if speed > 0.0 {
        v / speed
    } else {
        Vector2::new(1.0, 0.0)
    };
    ca::process_noise(dt, q_jerk, q_yaw * speed * speed, along)
}

/// How far the polygon of a constant-acceleration target has turned `dt` after the last
/// fix, and the σ of that turn: the change of the velocity's direction. Only when the track
/// shows a turn (the acceleration across the velocity exceeds 2σ) and the speed stays
/// clear of zero (above 2σ) the whole way: through a stop the heading says nothing about
/// which way the body points.
pub(super) fn ca_rotation(
    ukf: &Ukf<{ ca::DIM }, 2>,
    dt: Seconds,
    x: &SVector<Real, { ca::DIM }>,
    p: &SMatrix<Real, { ca::DIM }, { ca::DIM }>,
) -> Option<(Real, Real)> {
    let v0 = Vector2::new(ukf.x[2], ukf.x[3]);
    let a = Vector2::new(ukf.x[4], ukf.x[5]);
    let speed0 = v0.norm();
    if speed0 <= 0.0 {
        return None;
    }
    let across = Vector2::new(-v0.y, v0.x) / speed0;
    let a_cov = ukf.p.fixed_view::<2, 2>(4, 4).into_owned();
    let a_across = a.dot(&across);
    let a_across_var = (across.transpose() * a_cov * across)[(0, 0)];
    if a_across.abs() <= 2.0 * a_across_var.max(0.0).sqrt() {
        return None;
    }
    // The slowest point on the way: v0 + a s is closest to zero at s = −v0·a / |a|².
    let v1 = Vector2::new(x[2], x[3]);
    let v_var = ca::velocity_covariance(p)
        .trace()
        .max(ca::velocity_covariance(&ukf.p).trace());
    let s_min = if a.norm_squared() > 0.0 {
        (-v0.dot(&a) / a.norm_squared()).clamp(0.0, dt.max(0.0))
    } else {
        0.0
    };
    let slowest = (v0 + a * s_min).norm().min(v1.norm());
    if slowest <= 2.0 * v_var.sqrt() {
        return None;
    }
    let jacobian = Vector2::new(-v1.y, v1.x) / v1.norm_squared();
    let var = (jacobian.transpose() * ca::velocity_covariance(p) * jacobian)[(0, 0)];
    let rotation = wrap_angle(v1.y.atan2(v1.x) - v0.y.atan2(v0.x));
    Some((rotation, var.max(0.0).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brake_and_reverse_along_a_line() {
        // The article's accelerating obstacle: v = −0.8, a = 0.2 on y; after 5 s,
        // y = −4 + 2.5 = −1.5 and v = 0.2, x untouched.
        let s = State::from([12.5, 0.0, 0.0, -0.8, 0.0, 0.2]);
        let n = transition(&s, 5.0);
        assert!((n[1] + 1.5).abs() < 1e-12 && (n[3] - 0.2).abs() < 1e-12);
        assert_eq!(n[0], 12.5);
    }

    #[test]
    fn process_noise_is_the_jerk_chain_on_each_axis() {
        let q = process_noise(2.0, 0.5, 0.5, Vector2::new(0.6, 0.8));
        // Position variance q t⁵/20 = 0.5·32/20, and no coupling between the axes.
        assert!((q[(0, 0)] - 0.8).abs() < 1e-12 && (q[(1, 1)] - 0.8).abs() < 1e-12);
        assert!(q[(0, 1)].abs() < 1e-15);
        assert!((q[(4, 4)] - 1.0).abs() < 1e-12);
        assert!((q[(0, 4)] - 0.5 * 8.0 / 6.0).abs() < 1e-12);
        // Along (0.6, 0.8) only: the position block is q t⁵/20 · u uᵀ.
        let q = process_noise(2.0, 0.5, 0.0, Vector2::new(0.6, 0.8));
        assert!((q[(0, 1)] - 0.8 * 0.48).abs() < 1e-12);
    }
}
