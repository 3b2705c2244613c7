//! The motion a track called static cannot rule out (DESIGN §3.4): a still target, a
//! constant-velocity mover and an accelerating one weighed by Bayes factors on the
//! window's own fits, so that a target starting from rest is not read as still because
//! its mean velocity is small.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, Matrix2, Vector2};

use super::fit::PolyFit;
use super::track::Observation;
use crate::math::{Real, Seconds};

/// The speed prior's scales (m/s, 1-σ per axis): a heavy-tailed prior as a mixture, so
/// that neither a slow mover nor a fast one is shrunk to rest by a scale made for the
/// other (one wide prior's Occam factor gives a 0.45 m/s mover 3 % odds).
pub const SPEED_SCALES: [Real; 3] = [0.5, 5.0, 25.0];
/// Prior odds of a still target against each of the six movers (two models times three
/// speed scales): P(still) = 1/3 before the track is seen.
const STILL_ODDS: Real = 3.0;

/// One mover hypothesis: its posterior probability and the posterior of its derivatives.
#[derive(Debug, Clone, PartialEq)]
struct Mover {
    probability: Real,
    /// Posterior mean of the derivatives of orders 1..=d at t̄, one column per axis.
    mean: DMatrix<Real>,
    /// Their posterior covariance, the same for both axes.
    covariance: DMatrix<Real>,
}

/// What a static track may hide: the movers it cannot be told from, with their odds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HiddenMotion {
    movers: Vec<Mover>,
    /// Weighted mean of (t − t̄)² over the window: the window's mean position sits ½a·m₂
    /// past where a parabola is at t̄.
    m2: Real,
}

impl HiddenMotion {
    /// Weighs the movers against a still target on the `window` (weights `w`, inverse
    /// variances) about its weighted mean time `t_ref`: constant-velocity and accelerating
    /// movers at each of the [`SPEED_SCALES`], the acceleration prior N(0, `acceleration`²)
    /// per axis. Nothing hidden when no mover can be fitted.
    #[must_use]
    pub fn weigh(window: &[Observation], w: &[Real], t_ref: Seconds, acceleration: Real) -> Self {
        let total: Real = w.iter().sum();
        let m2 = window
            .iter()
            .zip(w)
            .map(|(o, wi)| wi * (o.t - t_ref).powi(2))
            .sum::<Real>()
            / total;
        let fitted: Vec<(Real, DMatrix<Real>, DMatrix<Real>)> = (1..=2)
            .filter_map(|degree| PolyFit::new(window, w, degree, t_ref).map(|f| (degree, f)))
            .flat_map(|(degree, fit)| {
                let (estimate, covariance) = fit.rates();
                SPEED_SCALES.iter().filter_map(move |s| {
                    let priors = [s * s, acceleration * acceleration];
                    let (ln_bf, mean, post) =
                        against_still(&estimate, &covariance, &priors[..degree])?;
                    Some((ln_bf - STILL_ODDS.ln(), mean, post))
                })
            })
            .collect();
        if fitted.is_empty() {
            return HiddenMotion::default();
        }
        // P(k) = odds_k BF_k / (1 + Σ odds_j BF_j), odds against still, in logs against
        // overflow.
        let still = 0.0;
        let top = fitted.iter().map(|f| f.0).fold(still, Real::max);
        let norm = (still - top).exp() + fitted.iter().map(|f| (f.0 - top).exp()).sum::<Real>();
        let movers = fitted
            .into_iter()
            .map(|(ln_w, mean, covariance)| Mover {
                probability: (ln_w - top).exp() / norm,
                mean,
                covariance,
            })
            .collect();
        HiddenMotion { movers, m2 }
    }

    /// The probability that the target moves at all.
    #[must_use]
    pub fn moving(&self) -> Real {
        self.movers.iter().map(|m| m.probability).sum()
    }

    /// The probability that the target accelerates.
    #[must_use]
    pub fn accelerating(&self) -> Real {
        self.movers
            .iter()
            .filter(|m| m.mean.nrows() == 2)
            .map(|m| m.probability)
            .sum()
    }

    /// Whether nothing is hidden: the prediction is the mean position at every time.
    #[must_use]
    pub fn is_none(&self) -> bool {
        self.movers.iter().all(|m| m.probability == 0.0)
    }

    /// E[d dᵀ] of the displacement d from the window's mean position `h` after t̄, over the
    /// still target (d = 0) and the movers: v h + ½a(h² − m₂) under each mover's posterior.
    #[must_use]
    pub fn second_moment(&self, h: Seconds) -> Matrix2<Real> {
        let g = [h, 0.5 * (h * h - self.m2)];
        let mut out = Matrix2::zeros();
        for m in &self.movers {
            let d = m.mean.nrows();
            let along = |axis: usize| (0..d).map(|r| g[r] * m.mean[(r, axis)]).sum::<Real>();
            let spread: Real = (0..d)
                .flat_map(|r| (0..d).map(move |c| (r, c)))
                .map(|(r, c)| g[r] * m.covariance[(r, c)] * g[c])
                .sum();
            let mean = Vector2::new(along(0), along(1));
            out += (mean * mean.transpose() + Matrix2::identity() * spread) * m.probability;
        }
        out
    }
}

/// ln of the Bayes factor of "derivatives θ ~ N(0, diag(`priors`)) per axis" against
/// "θ = 0", from the estimate θ̂ (one column per axis) with covariance Σ per axis:
/// N(θ̂; 0, Σ + Π) / N(θ̂; 0, Σ) over both axes, and θ's posterior N(μ, S) under the first,
/// S = (Σ⁻¹ + Π⁻¹)⁻¹, μ = S Σ⁻¹ θ̂. `None` when Σ is singular.
fn against_still(
    estimate: &DMatrix<Real>,
    sigma: &DMatrix<Real>,
    priors: &[Real],
) -> Option<(Real, DMatrix<Real>, DMatrix<Real>)> {
    let d = priors.len();
    let pi = DMatrix::from_diagonal(&DVector::from_column_slice(priors));
    let sigma_chol = sigma.clone().cholesky()?;
    let wide_chol = (sigma + &pi).cholesky()?;
    let sigma_inv = sigma_chol.inverse();
    let wide_inv = wide_chol.inverse();
    let ln_det =
        |c: &Cholesky<Real, Dyn>| 2.0 * c.l().diagonal().iter().map(|x| x.ln()).sum::<Real>();
    // The Occam factor per axis, then each axis's fit.
    let occam = 0.5 * (ln_det(&sigma_chol) - ln_det(&wide_chol));
    let mut ln_bf = 0.0;
    for axis in 0..2 {
        let th = estimate.column(axis);
        let q_still = (th.transpose() * &sigma_inv * th)[(0, 0)];
        let q_wide = (th.transpose() * &wide_inv * th)[(0, 0)];
        ln_bf += occam + 0.5 * (q_still - q_wide);
    }
    let pi_inv = DMatrix::from_diagonal(&DVector::from_iterator(d, priors.iter().map(|p| 1.0 / p)));
    let posterior = (&sigma_inv + pi_inv).cholesky()?.inverse();
    let mean = &posterior * &sigma_inv * estimate;
    ln_bf.is_finite().then_some((ln_bf, mean, posterior))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    #[test]
    fn one_velocity_reproduces_the_scalar_bayes_factor() {
        // v̂ = (3, 4), c = 1, s₀² = 24: ln BF = 2·½ ln(1/25) + ½·25·(1 − 1/25) = −ln 25 + 12.
        let estimate = DMatrix::from_row_slice(1, 2, &[3.0, 4.0]);
        let sigma = DMatrix::from_element(1, 1, 1.0);
        let (ln_bf, mean, post) = against_still(&estimate, &sigma, &[24.0]).expect("regular");
        assert!((ln_bf - (12.0 - 25.0_f64.ln())).abs() < 1e-12);
        // Shrinkage s₀²/(c + s₀²) = 24/25, posterior variance c·s₀²/(c + s₀²) = 24/25.
        assert!((mean[(0, 0)] - 3.0 * 0.96).abs() < 1e-12);
        assert!((mean[(0, 1)] - 4.0 * 0.96).abs() < 1e-12);
        assert!((post[(0, 0)] - 0.96).abs() < 1e-12);
    }

    fn still_window(n: usize, dt: Real) -> (Vec<Observation>, Vec<Real>, Seconds) {
        // Exactly at rest: fixes at the origin, unit weights, t̄ in the middle.
        let obs: Vec<Observation> = (0..n)
            .map(|i| Observation::at(i as Real * dt, Vec2::zeros()))
            .collect();
        let t_ref = (n - 1) as Real * dt / 2.0;
        (obs, vec![1.0; n], t_ref)
    }

    #[test]
    fn a_still_window_weighs_the_movers_by_their_occam_factors() {
        // θ̂ = 0: each mover's factor is √(det Σ / det(Σ + Π)) per axis, so P(k) follows
        // from the fits' covariances alone.
        let (obs, w, t_ref) = still_window(5, 1.0);
        let hidden = HiddenMotion::weigh(&obs, &w, t_ref, 1.0);
        // Line through t = −2..2, unit weights: var(v) = 1/10, the factor over both axes
        // 0.1/(0.1 + s²).
        let fit = PolyFit::new(&obs, &w, 2, t_ref).expect("fit");
        let (_, s) = fit.rates();
        let factors: Vec<Real> = SPEED_SCALES
            .iter()
            .map(|v| 0.1 / (0.1 + v * v))
            .chain(SPEED_SCALES.iter().map(|v| {
                let wide = &s + DMatrix::from_diagonal(&DVector::from_column_slice(&[v * v, 1.0]));
                s.determinant() / wide.determinant()
            }))
            .map(|f| f / STILL_ODDS)
            .collect();
        let norm = 1.0 + factors.iter().sum::<Real>();
        for (m, f) in hidden.movers.iter().zip(&factors) {
            assert!((m.probability - f / norm).abs() < 1e-12, "{m:?}");
        }
        // The slow movers are the likely ones: a still window cannot rule out 0.5 m/s.
        assert!(hidden.movers[0].probability > 10.0 * hidden.movers[1].probability);
        // m₂ = (4 + 1 + 0 + 1 + 4)/5 = 2; at h = 0 only the acceleration's −½a·m₂ is left.
        assert!((hidden.m2 - 2.0).abs() < 1e-12);
        let at0 = hidden.second_moment(0.0);
        let expected: Real = hidden.movers[3..]
            .iter()
            .map(|m| m.probability * m.covariance[(1, 1)])
            .sum();
        assert!((at0[(0, 0)] - expected).abs() < 1e-12);
        assert!(at0[(0, 1)].abs() < 1e-15);
        assert!((hidden.accelerating() - factors[3..].iter().sum::<Real>() / norm).abs() < 1e-12);
    }

    #[test]
    fn a_target_starting_from_rest_is_an_accelerating_mover() {
        // x = ½·0.5·t² over t = 0..4 s, exact fixes weighed as 0.1 m ones: 1 m/s at t̄ = 2 s,
        // but the acceleration's evidence is what makes the accelerating mover certain.
        let obs: Vec<Observation> = (0..5)
            .map(|i| {
                let t = i as Real;
                Observation::at(t, Vec2::new(0.25 * t * t, 0.0))
            })
            .collect();
        let w = vec![100.0; 5];
        let hidden = HiddenMotion::weigh(&obs, &w, 2.0, 1.0);
        assert!(hidden.accelerating() > 0.999, "{:?}", hidden.movers);
        // The likeliest mover accelerates, and its â is the truth's, barely shrunk.
        let best = hidden
            .movers
            .iter()
            .max_by(|a, b| a.probability.total_cmp(&b.probability))
            .expect("movers");
        assert_eq!(best.mean.nrows(), 2);
        assert!((best.mean[(1, 0)] - 0.5).abs() < 0.01, "{best:?}");
    }
}
