//! Weighted least-squares polynomial fits of a track against time (DESIGN §3.3): the batch
//! view of a track that the noise estimate and the model comparison are made from.

use nalgebra::DMatrix;

use super::track::Observation;
use crate::math::{Real, Seconds, Vec2};

/// Both coordinates of a track fitted with one polynomial in time each.
#[derive(Debug, Clone, PartialEq)]
pub struct PolyFit {
    /// Polynomial degree (1: constant velocity, 2: constant acceleration, …).
    pub degree: usize,
    /// Σ wᵢ |zᵢ − ẑ(tᵢ)|² over both axes: χ² with [`PolyFit::dof`] degrees of freedom when
    /// the weights are the inverse noise variances and the polynomial is the truth.
    pub rss: Real,
    /// Residual degrees of freedom, 2 (n − degree − 1).
    pub dof: usize,
    t_ref: Seconds,
    scale: Seconds,
    /// Coefficients of τ^k, τ = (t − t_ref) / scale, one column per axis.
    coefficients: DMatrix<Real>,
    /// (Xᵀ W X)⁻¹: the coefficients' covariance (per axis) for the given weights.
    unscaled: DMatrix<Real>,
}

impl PolyFit {
    /// Fits `degree` to the observations with weights `w` (one per observation), about
    /// `t_ref`. `None` when there are fewer observations than coefficients or the normal
    /// equations are singular; as many as coefficients fit exactly (0 degrees of freedom).
    #[must_use]
    pub fn new(obs: &[Observation], w: &[Real], degree: usize, t_ref: Seconds) -> Option<Self> {
        let n = obs.len();
        let m = degree + 1;
        if n < m || w.len() != n {
            return None;
        }
        let scale = obs
            .iter()
            .map(|o| (o.t - t_ref).abs())
            .fold(0.0, Real::max)
            .max(1e-9);
        // Scaled time keeps the normal equations well conditioned for any clock and span.
        let x = DMatrix::from_fn(n, m, |i, k| ((obs[i].t - t_ref) / scale).powi(k as i32));
        let wx = DMatrix::from_fn(n, m, |i, k| x[(i, k)] * w[i]);
        let normal = x.transpose() * &wx;
        let unscaled = normal.clone().cholesky()?.inverse();
        let z = DMatrix::from_fn(n, 2, |i, a| obs[i].position[a]);
        let coefficients = &unscaled * wx.transpose() * &z;
        let residual = &z - &x * &coefficients;
        let rss = (0..n)
            .map(|i| w[i] * (residual[(i, 0)].powi(2) + residual[(i, 1)].powi(2)))
            .sum();
        Some(PolyFit {
            degree,
            rss,
            dof: 2 * (n - m),
            t_ref,
            scale,
            coefficients,
            unscaled,
        })
    }

    /// The `order`-th time derivative at `t_ref` (0: position, 1: velocity, 2: acceleration)
    /// and the variance of each of its components for unit weights, or `None` above the degree.
    #[must_use]
    pub fn derivative(&self, order: usize) -> Option<(Vec2, Real)> {
        if order > self.degree {
            return None;
        }
        let factor = self.derivative_factor(order);
        let c = self.coefficients.row(order);
        Some((
            Vec2::new(c[0], c[1]) * factor,
            self.unscaled[(order, order)] * factor * factor,
        ))
    }

    /// The derivatives of orders 1..=degree at `t_ref` (one row per order, one column per
    /// axis) and their joint covariance per axis for the given weights.
    #[must_use]
    pub fn rates(&self) -> (DMatrix<Real>, DMatrix<Real>) {
        let d = self.degree;
        let factor = |order: usize| self.derivative_factor(order);
        let estimate = DMatrix::from_fn(d, 2, |r, a| self.coefficients[(r + 1, a)] * factor(r + 1));
        let covariance = DMatrix::from_fn(d, d, |r, c| {
            self.unscaled[(r + 1, c + 1)] * factor(r + 1) * factor(c + 1)
        });
        (estimate, covariance)
    }

    /// d^order/dt^order of τ^order, τ = (t − t_ref)/scale: what turns the coefficient of
    /// τ^order into the derivative in seconds.
    fn derivative_factor(&self, order: usize) -> Real {
        (1..=order).map(|k| k as Real).product::<Real>() / self.scale.powi(order as i32)
    }

    /// The fitted position at time `t` (the tests read the fit back with it).
    #[cfg(test)]
    #[must_use]
    pub fn position(&self, t: Seconds) -> Vec2 {
        let tau = (t - self.t_ref) / self.scale;
        let powers = nalgebra::DVector::from_fn(self.degree + 1, |k, _| tau.powi(k as i32));
        let p = self.coefficients.transpose() * powers;
        Vec2::new(p[0], p[1])
    }

    /// Residual variance per axis, rss / dof (the noise estimate for unit weights; the
    /// tests check the fit's degrees of freedom with it).
    #[cfg(test)]
    #[must_use]
    pub fn residual_variance(&self) -> Option<Real> {
        (self.dof > 0).then(|| self.rss / self.dof as Real)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(points: &[(Real, Real, Real)]) -> Vec<Observation> {
        points
            .iter()
            .map(|&(t, x, y)| Observation::at(t, Vec2::new(x, y)))
            .collect()
    }

    #[test]
    fn a_parabola_is_fitted_exactly_and_its_derivatives_read_back() {
        // x = 1 + 2t + 0.5·0.3 t², y = −t: velocity at t = 4 is (2 + 1.2, −1), acceleration (0.3, 0).
        let obs = track(
            &(0..6)
                .map(|i| {
                    let t = i as Real;
                    (t, 1.0 + 2.0 * t + 0.15 * t * t, -t)
                })
                .collect::<Vec<_>>(),
        );
        let fit = PolyFit::new(&obs, &[1.0; 6], 2, 4.0).expect("fit");
        assert!(fit.rss < 1e-20 && fit.dof == 6);
        let (v, _) = fit.derivative(1).expect("velocity");
        assert!((v - Vec2::new(3.2, -1.0)).norm() < 1e-10);
        let (a, _) = fit.derivative(2).expect("acceleration");
        assert!((a - Vec2::new(0.3, 0.0)).norm() < 1e-10);
        assert!((fit.position(4.0) - Vec2::new(11.4, -4.0)).norm() < 1e-10);
        assert!(fit.derivative(3).is_none());
    }

    #[test]
    fn the_slope_variance_of_a_straight_line_is_the_textbook_one() {
        // Unit weights at t = 0, 1, 2, 3: var(slope) = 1 / Σ(t − t̄)² = 1 / 5.
        let obs = track(&[
            (0.0, 0.0, 0.0),
            (1.0, 1.0, 0.0),
            (2.0, 2.0, 0.0),
            (3.0, 3.0, 0.0),
        ]);
        let fit = PolyFit::new(&obs, &[1.0; 4], 1, 3.0).expect("fit");
        let (_, var) = fit.derivative(1).expect("slope");
        assert!((var - 0.2).abs() < 1e-12);
        // Residual 0.1 on one axis of one point: rss = 0.01·(3/4)·… is not 0, dof 4.
        let mut noisy = obs.clone();
        noisy[1].position.y = 0.1;
        let fit = PolyFit::new(&noisy, &[1.0; 4], 1, 3.0).expect("fit");
        assert!(fit.rss > 0.0 && fit.dof == 4);
    }

    #[test]
    fn too_few_observations_give_no_fit() {
        let obs = track(&[(0.0, 0.0, 0.0), (1.0, 1.0, 0.0)]);
        assert!(PolyFit::new(&obs, &[1.0; 2], 2, 1.0).is_none());
        let exact = PolyFit::new(&obs, &[1.0; 2], 1, 1.0).expect("a line through two points");
        assert_eq!(exact.dof, 0);
        assert!(exact.residual_variance().is_none());
    }
}
