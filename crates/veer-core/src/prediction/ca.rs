//! The constant-acceleration motion model for maneuvering obstacles (DESIGN §3.2): state
//! `[x, y, vx, vy, ax, ay]` with white jerk on each axis. It is the exact model of a target
//! whose acceleration is fixed in the world frame (a drift across the heading, a brake and
//! reverse along a line) where the turn-rate model's heading wanders; the planner picks
//! between the two by how well each explains the track.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::math::{Real, Seconds};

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
