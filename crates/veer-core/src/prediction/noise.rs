//! The measurement noise a track is filtered with (DESIGN §3.3): the sensor's own figure
//! when the caller gives one, else an estimate from the track's residuals, else a
//! conservative default for tracks too short to estimate from.

use super::fit::PolyFit;
use super::track::Observation;
use crate::math::{Metres, Real, chi2_quantile};

/// Where the noise a track was filtered with came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseSource {
    /// `tracking.measurement_noise` of the request.
    Given,
    /// The observations' own `sigma`.
    PerObservation,
    /// Estimated from the residuals of a polynomial fit to the track.
    Estimated,
    /// Too short a track to estimate from: [`DEFAULT_SIGMA`].
    Default,
}

/// The noise used for one track.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementNoise {
    /// Position variance of each observation (m², per axis), in track order.
    pub variances: Vec<Real>,
    /// One representative 1-σ (m): the root of the mean variance.
    pub sigma: Metres,
    /// Where it came from.
    pub source: NoiseSource,
    /// Residual degrees of freedom of the estimate (for `Estimated`).
    pub dof: Option<usize>,
}

/// The most recent observations that the batch fits look at: long tracks keep old history
/// that a polynomial in time cannot follow, and the recent motion is what is predicted.
pub const FIT_WINDOW: usize = 30;
/// Noise of a track too short to estimate from (fewer than [`MIN_ESTIMATE_FIXES`]): the
/// upper end of what ADS-B and Remote ID position reports typically carry, so that an
/// unknown sensor is not trusted more than a poor one.
pub const DEFAULT_SIGMA: Metres = 3.0;
/// The smallest estimated noise: no position source is better than a centimetre, and a
/// synthetic track with exact positions must not give a filter infinite confidence.
pub const MIN_SIGMA: Metres = 0.01;
/// The smallest noise a caller's figure is taken at (0.1 mm): below it a variance rounds
/// to zero or its inverse overflows, and no sensor tracks an obstacle that well.
pub const MIN_GIVEN_SIGMA: Metres = 1e-4;
/// Fixes needed for an estimate: a quadratic fit then leaves 2 degrees of freedom.
pub const MIN_ESTIMATE_FIXES: usize = 4;
/// Residuals above this χ² quantile of the given noise mean the given noise is wrong.
const INCONSISTENT_QUANTILE: Real = 0.999;
/// The estimate divides the residual sum by this χ² quantile rather than by its degrees
/// of freedom: with few degrees of freedom an estimate well below the truth is likely, and
/// an underestimated noise makes every filter overconfident.
const ESTIMATE_QUANTILE: Real = 0.5;
/// With 2 degrees of freedom (4 fixes) the estimate divides by this lower quantile instead:
/// the predictive variance of a noise estimated with ν dof, ν/(ν − 2) times the estimate,
/// has no bound at 2, and by the median one such track in 145 would put its noise below a
/// tenth of the truth; by this quantile, one in 2000.
const SHORT_ESTIMATE_QUANTILE: Real = 0.05;

/// The degree of the polynomial whose residuals estimate the noise: high enough that a
/// turn or an acceleration over the window leaves little in the residuals, low enough to
/// leave degrees of freedom. `n` ≥ [`MIN_ESTIMATE_FIXES`].
#[must_use]
pub fn residual_degree(n: usize) -> usize {
    n.saturating_sub(4).clamp(2, 4)
}

/// The recent part of a track the batch fits use.
#[must_use]
pub fn window(obs: &[Observation]) -> &[Observation] {
    &obs[obs.len().saturating_sub(FIT_WINDOW)..]
}

/// Resolves the noise of one track: per-observation sigmas, else the request's variance
/// `given`, else an estimate. A given noise that the residuals contradict is replaced by
/// the estimate, with a warning. Returns the noise and that warning, if any.
#[must_use]
pub fn resolve(obs: &[Observation], given: Option<Real>) -> (MeasurementNoise, Option<String>) {
    let any_own = obs.iter().any(|o| o.sigma.is_some());
    if any_own || given.is_some() {
        // A fix without its own sigma takes the request's figure, else the worst one given.
        let worst = obs.iter().filter_map(|o| o.sigma).fold(0.0, Real::max);
        let fallback = given.unwrap_or(worst * worst);
        let floor = MIN_GIVEN_SIGMA * MIN_GIVEN_SIGMA;
        let variances: Vec<Real> = obs
            .iter()
            .map(|o| o.sigma.map_or(fallback, |s| s * s))
            .collect();
        let raised = variances.iter().any(|v| *v < floor);
        let variances = variances.into_iter().map(|v| v.max(floor)).collect();
        let source = if any_own {
            NoiseSource::PerObservation
        } else {
            NoiseSource::Given
        };
        let noise = summarise(variances, source, None);
        let floor_warning =
            raised.then(|| format!("a given noise below σ {MIN_GIVEN_SIGMA} m was raised to it"));
        return match check_consistency(obs, &noise) {
            Some((scale, dof)) => {
                let estimate = summarise(
                    noise.variances.iter().map(|v| v * scale).collect(),
                    NoiseSource::Estimated,
                    Some(dof),
                );
                let warning = format!(
                    "observations inconsistent with the given noise (σ {:.3} m): their residuals \
                     say σ {:.3} m, which was used",
                    noise.sigma, estimate.sigma
                );
                (estimate, Some(warning))
            }
            None => (noise, floor_warning),
        };
    }
    match estimate(obs) {
        Some((variance, dof)) => (
            summarise(vec![variance; obs.len()], NoiseSource::Estimated, Some(dof)),
            None,
        ),
        None => (
            summarise(
                vec![DEFAULT_SIGMA * DEFAULT_SIGMA; obs.len()],
                NoiseSource::Default,
                None,
            ),
            Some(format!(
                "track of {} fixes is too short to estimate its noise and none was given; \
                 assumed σ {DEFAULT_SIGMA} m",
                obs.len()
            )),
        ),
    }
}

fn summarise(variances: Vec<Real>, source: NoiseSource, dof: Option<usize>) -> MeasurementNoise {
    let mean = variances.iter().sum::<Real>() / variances.len().max(1) as Real;
    MeasurementNoise {
        sigma: mean.sqrt(),
        variances,
        source,
        dof,
    }
}

/// The residual fit of the recent window with the given weights.
fn residual_fit(obs: &[Observation], weights: &[Real]) -> Option<PolyFit> {
    let n = obs.len();
    if n < MIN_ESTIMATE_FIXES {
        return None;
    }
    let start = n.saturating_sub(FIT_WINDOW);
    let recent = &obs[start..];
    let t_ref = recent.last()?.t;
    PolyFit::new(
        recent,
        &weights[start..],
        residual_degree(recent.len()),
        t_ref,
    )
}

/// A variance estimate σ̂² = RSS / χ²_dof(0.5) from the residuals (χ²₂(0.05) with 2 dof),
/// floored at [`MIN_SIGMA`]², with its degrees of freedom.
fn estimate(obs: &[Observation]) -> Option<(Real, usize)> {
    let fit = residual_fit(obs, &vec![1.0; obs.len()])?;
    let p = if fit.dof <= 2 {
        SHORT_ESTIMATE_QUANTILE
    } else {
        ESTIMATE_QUANTILE
    };
    let q = chi2_quantile(fit.dof as Real, p)?;
    Some(((fit.rss / q).max(MIN_SIGMA * MIN_SIGMA), fit.dof))
}

/// When the residuals, weighted with the given variances, exceed the 99.9 % χ² bound:
/// the factor the variances must be scaled by and the degrees of freedom behind it.
fn check_consistency(obs: &[Observation], noise: &MeasurementNoise) -> Option<(Real, usize)> {
    let weights: Vec<Real> = noise.variances.iter().map(|v| 1.0 / v).collect();
    let fit = residual_fit(obs, &weights)?;
    let bound = chi2_quantile(fit.dof as Real, INCONSISTENT_QUANTILE)?;
    let median = chi2_quantile(fit.dof as Real, ESTIMATE_QUANTILE)?;
    (fit.rss > bound).then(|| (fit.rss / median, fit.dof))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    /// A straight track with alternating ±e offsets across it: residual variance ≈ e².
    fn zigzag(n: usize, e: Real) -> Vec<Observation> {
        (0..n)
            .map(|i| {
                let s = if i % 2 == 0 { e } else { -e };
                Observation::at(i as Real, Vec2::new(2.0 * i as Real, s))
            })
            .collect()
    }

    #[test]
    fn a_short_track_without_noise_gets_the_default_and_a_warning() {
        let (noise, warning) = resolve(&zigzag(3, 0.5), None);
        assert_eq!(noise.source, NoiseSource::Default);
        assert!((noise.sigma - DEFAULT_SIGMA).abs() < 1e-12);
        assert!(warning.is_some_and(|w| w.contains("too short")));
    }

    #[test]
    fn the_estimate_follows_the_residuals() {
        let (noise, warning) = resolve(&zigzag(12, 1.0), None);
        assert_eq!(noise.source, NoiseSource::Estimated);
        assert!(warning.is_none());
        // ±1 m zigzag about a straight line: the degree-4 fit leaves most of it.
        assert!(noise.sigma > 0.7 && noise.sigma < 1.6, "σ {}", noise.sigma);
        let (exact, _) = resolve(&zigzag(12, 0.0), None);
        assert!((exact.sigma - MIN_SIGMA).abs() < 1e-12);
    }

    #[test]
    fn given_noise_is_kept_when_consistent_and_replaced_when_not() {
        let (noise, warning) = resolve(&zigzag(12, 1.0), Some(1.0));
        assert_eq!((noise.source, warning), (NoiseSource::Given, None));
        let (noise, warning) = resolve(&zigzag(12, 1.0), Some(1e-4));
        assert_eq!(noise.source, NoiseSource::Estimated);
        assert!(noise.sigma > 0.5);
        assert!(warning.is_some_and(|w| w.contains("inconsistent")));
    }

    #[test]
    fn per_observation_sigma_wins_and_fills_the_gaps_with_the_worst() {
        let mut obs = zigzag(3, 0.0);
        obs[0].sigma = Some(0.5);
        obs[2].sigma = Some(2.0);
        let (noise, _) = resolve(&obs, Some(100.0));
        assert_eq!(noise.source, NoiseSource::PerObservation);
        assert_eq!(noise.variances, vec![0.25, 100.0, 4.0]);
        let (noise, _) = resolve(&obs, None);
        assert_eq!(noise.variances, vec![0.25, 4.0, 4.0]);
    }

    #[test]
    fn a_given_noise_too_small_to_invert_is_raised_to_the_floor() {
        // 5e-324² rounds to 0: its inverse weight would make every estimate NaN.
        let mut obs = zigzag(1, 0.0);
        obs[0].sigma = Some(5e-324);
        let (noise, warning) = resolve(&obs, None);
        assert_eq!(noise.variances, vec![MIN_GIVEN_SIGMA * MIN_GIVEN_SIGMA]);
        assert!(warning.is_some_and(|w| w.contains("raised")));
        let (noise, warning) = resolve(&zigzag(3, 0.0), Some(1e-300));
        assert!((noise.sigma - MIN_GIVEN_SIGMA).abs() < 1e-18);
        assert!(warning.is_some());
    }
}
