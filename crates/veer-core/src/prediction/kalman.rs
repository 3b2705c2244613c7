//! The standard Kalman filter with the constant-velocity model (DESIGN §3.1, article eq. 6–20).
//!
//! State `[x, y, vx, vy]`, measurement the position `(x, y)`. The article's `C = [1 0 1 0]`
//! contradicts its own A and 2×2 R; DESIGN §3.1 fixes H = [I₂ 0].

use nalgebra::{Matrix2, Matrix2x4, Matrix4, Vector2, Vector4};

use crate::math::{Real, Seconds};

/// One measurement's innovation: what the filter did not expect, and how surprising it was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation {
    /// z − H x̂⁻ (eq. 9).
    pub residual: Vector2<Real>,
    /// Its covariance S = H P⁻ Hᵀ + R.
    pub covariance: Matrix2<Real>,
    /// Normalised innovation squared, residualᵀ S⁻¹ residual (χ² with 2 dof when consistent).
    pub nis: Real,
}

/// A constant-velocity Kalman filter with white-acceleration process noise.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantVelocityKf {
    /// State estimate `[x, y, vx, vy]`.
    pub x: Vector4<Real>,
    /// Its covariance.
    pub p: Matrix4<Real>,
    /// Acceleration noise variance q (W ~ N(0, q·I₂) per step, eq. 13).
    pub q: Real,
    /// Position measurement noise variance r (V ~ N(0, r·I₂)).
    pub r: Real,
}

/// H = [I₂ 0]: the measurement is the position.
fn h() -> Matrix2x4<Real> {
    Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

/// The article's sampling time T = 1 s (§3.2): the longest step the discrete noise model is
/// applied to in one go.
pub const MAX_NOISE_STEP: Seconds = 1.0;

/// The transition A(T) and the process noise B Q Bᵀ for a step of length `dt` (eq. 15–16).
///
/// A step longer than [`MAX_NOISE_STEP`] is split into n equal sub-steps h = dt/n and the
/// noise of the chain, Σₖ Aᵏ B q Bᵀ Aᵏᵀ, is summed in closed form; otherwise one long
/// step would model one acceleration held for the whole gap and σ would grow as dt² instead
/// of dt^1.5. For dt ≤ 1 s this is exactly DESIGN §3.1's B Q Bᵀ.
#[must_use]
pub fn transition(dt: Seconds, q: Real) -> (Matrix4<Real>, Matrix4<Real>) {
    let mut a = Matrix4::identity();
    a[(0, 2)] = dt;
    a[(1, 3)] = dt;
    let span = dt.abs();
    let n = (span / MAX_NOISE_STEP).ceil().max(1.0);
    let h = span / n;
    // Σ_{k<n} (k+½)² = n³/3 − n/12, Σ (k+½) = n²/2, with Aᵏ B = [(k+½)h²; h].
    let pos = q * h.powi(4) * (n * n * n / 3.0 - n / 12.0);
    let cross = q * h.powi(3) * n * n / 2.0 * dt.signum();
    let vel = q * h * h * n;
    let mut bqbt = Matrix4::zeros();
    for i in 0..2 {
        bqbt[(i, i)] = pos;
        bqbt[(i, i + 2)] = cross;
        bqbt[(i + 2, i)] = cross;
        bqbt[(i + 2, i + 2)] = vel;
    }
    (a, bqbt)
}

impl ConstantVelocityKf {
    /// A filter at the given state and covariance.
    #[must_use]
    pub fn new(x: Vector4<Real>, p: Matrix4<Real>, q: Real, r: Real) -> Self {
        ConstantVelocityKf { x, p, q, r }
    }

    /// The service's initialisation (DESIGN §3.1): at the first observation, velocity 0,
    /// P₀ = diag(r, r, p_v, p_v).
    #[must_use]
    pub fn at_first_observation(z: Vector2<Real>, q: Real, r: Real, p_v: Real) -> Self {
        let x = Vector4::new(z.x, z.y, 0.0, 0.0);
        let p = Matrix4::from_diagonal(&Vector4::new(r, r, p_v, p_v));
        ConstantVelocityKf { x, p, q, r }
    }

    /// Two-point differencing (DESIGN §3.3): at the second observation, position z₁ and
    /// velocity (z₁ − z₀)/Δt with their exact covariance for position variances r₀, r₁ —
    /// what the two fixes say, with no prior pulling the velocity toward 0.
    #[must_use]
    pub fn from_two_observations(
        z0: Vector2<Real>,
        r0: Real,
        z1: Vector2<Real>,
        r1: Real,
        dt: Seconds,
        q: Real,
    ) -> Self {
        let v = (z1 - z0) / dt;
        let x = Vector4::new(z1.x, z1.y, v.x, v.y);
        let mut p = Matrix4::zeros();
        for i in 0..2 {
            p[(i, i)] = r1;
            p[(i, i + 2)] = r1 / dt;
            p[(i + 2, i)] = r1 / dt;
            p[(i + 2, i + 2)] = (r0 + r1) / (dt * dt);
        }
        ConstantVelocityKf { x, p, q, r: r1 }
    }

    /// The state and covariance `dt` seconds ahead, without changing the filter
    /// (closed form of eq. 6 and 10; a negative `dt` extrapolates back with |dt|'s noise).
    #[must_use]
    pub fn predicted(&self, dt: Seconds) -> (Vector4<Real>, Matrix4<Real>) {
        let (a, noise) = transition(dt, self.q);
        let p = a * self.p * a.transpose() + noise;
        (a * self.x, p * 0.5 + p.transpose() * 0.5)
    }

    /// Time update over `dt` seconds (eq. 6, 10).
    pub fn predict(&mut self, dt: Seconds) {
        let (x, p) = self.predicted(dt);
        self.x = x;
        self.p = p;
    }

    /// Measurement update with position `z` (eq. 7–12), Joseph form so P stays symmetric
    /// positive semi-definite. Returns `None` (and leaves the filter unchanged) when the
    /// innovation covariance is singular.
    #[must_use = "the innovation carries the consistency statistic"]
    pub fn update(&mut self, z: Vector2<Real>) -> Option<Innovation> {
        self.update_with(z, self.r)
    }

    /// [`ConstantVelocityKf::update`] with this observation's own variance `r`.
    #[must_use = "the innovation carries the consistency statistic"]
    pub fn update_with(&mut self, z: Vector2<Real>, r: Real) -> Option<Innovation> {
        self.update_by(h(), z, r)
    }

    /// The measurement update (Joseph form) of `z = h x + v`, v ~ N(0, r·I₂).
    fn update_by(&mut self, h: Matrix2x4<Real>, z: Vector2<Real>, r: Real) -> Option<Innovation> {
        let r = Matrix2::identity() * r;
        let residual = z - h * self.x;
        let s = h * self.p * h.transpose() + r;
        let s_inv = s.try_inverse()?;
        let k = self.p * h.transpose() * s_inv;
        let i_kh = Matrix4::identity() - k * h;
        let p = i_kh * self.p * i_kh.transpose() + k * r * k.transpose();
        self.x += k * residual;
        self.p = p * 0.5 + p.transpose() * 0.5;
        let nis = (residual.transpose() * s_inv * residual)[(0, 0)];
        Some(Innovation {
            residual,
            covariance: s,
            nis,
        })
    }

    /// Measurement update with a reported velocity `v` of per-axis variance `rv` (H = [0 I₂]),
    /// as ADS-B sends with each position; `None` (the filter unchanged) when the innovation
    /// covariance is singular.
    #[must_use = "the innovation carries the consistency statistic"]
    pub fn update_velocity(&mut self, v: Vector2<Real>, rv: Real) -> Option<Innovation> {
        let h = Matrix2x4::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        self.update_by(h, v, rv)
    }

    /// The Kalman gain the next update would use after predicting `dt` (for analysis/tests).
    #[must_use]
    pub fn gain_after(&self, dt: Seconds) -> Option<nalgebra::Matrix4x2<Real>> {
        let (_, p) = self.predicted(dt);
        let h = h();
        let s = h * p * h.transpose() + Matrix2::identity() * self.r;
        Some(p * h.transpose() * s.try_inverse()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_velocity_update_moves_the_velocity_and_through_the_cross_covariance_the_position() {
        // Per axis P = [[4, 1], [1, 2]] (position, velocity), a reported velocity of 3 m/s
        // with variance 2: the innovation covariance is 2 + 2 = 4, the gain (1/4, 2/4).
        let mut p = Matrix4::zeros();
        for i in 0..2 {
            p[(i, i)] = 4.0;
            p[(i, i + 2)] = 1.0;
            p[(i + 2, i)] = 1.0;
            p[(i + 2, i + 2)] = 2.0;
        }
        let mut kf = ConstantVelocityKf::new(Vector4::zeros(), p, 0.0, 1.0);
        assert!(kf.update_velocity(Vector2::new(3.0, 0.0), 2.0).is_some());
        let close = |a: Real, b: Real| (a - b).abs() < 1e-12;
        assert!(close(kf.x[0], 0.75) && close(kf.x[2], 1.5), "{:?}", kf.x);
        assert!(close(kf.x[1], 0.0) && close(kf.x[3], 0.0));
        // P − K S Kᵀ: position 4 − 1/4, cross 1 − 2/4, velocity 2 − 1.
        assert!(close(kf.p[(0, 0)], 3.75), "{}", kf.p);
        assert!(
            close(kf.p[(0, 2)], 0.5) && close(kf.p[(2, 2)], 1.0),
            "{}",
            kf.p
        );
    }
}
