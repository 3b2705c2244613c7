//! `auto` classification of an obstacle's motion from its track (DESIGN §3.3).
//!
//! Two questions, each answered on the recent window of the track:
//! 1. Does it move? The constant-velocity fit's velocity against its own covariance, which
//!    comes from the resolved noise (χ²₂, 95 %).
//! 2. Does it maneuver? Constant velocity against constant acceleration (which a turn also
//!    shows as, perpendicular to the motion) by an F-test: the residual sum the quadratic
//!    term removes, per degree of freedom, over the residual variance of a higher-degree
//!    fit. Both sums scale with the noise, so the ratio does not depend on the noise level
//!    that was assumed or estimated. Three fixes leave no residual to compare with; there
//!    the constant-velocity residual is tested against the resolved noise (χ²₂, 99 %).

use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use super::class::MotionClass;
use super::fit::PolyFit;
use super::noise::{self, MeasurementNoise};
use super::track::{Observation, Track};
use crate::math::{Real, Vec2, chi2_quantile};

/// Confidence of "it moves".
const MOVING_LEVEL: Real = 0.95;
/// Confidence of "it maneuvers": a false alarm costs a wider prediction, a miss is covered
/// by the linear model's allowance for unresolved acceleration (DESIGN §3.5).
const MANEUVER_LEVEL: Real = 0.95;

/// The class chosen and the evidence for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// The class.
    pub class: MotionClass,
    /// A human-readable reason with the statistics used.
    pub reason: String,
}

fn quantile_f(d1: Real, d2: Real, p: Real) -> Real {
    FisherSnedecor::new(d1, d2).map_or(Real::INFINITY, |d| d.inverse_cdf(p))
}

/// The weighted mean of the velocities `recent` reports and its variance per axis; `None`
/// without any.
fn reported_velocity(recent: &[Observation]) -> Option<(Vec2, Real)> {
    let (sum, weight) = recent.iter().filter_map(|o| o.velocity).fold(
        (Vec2::zeros(), 0.0),
        |(sum, weight), (v, sigma)| {
            let w = 1.0 / (sigma * sigma);
            (sum + v * w, weight + w)
        },
    );
    (weight > 0.0).then(|| (sum / weight, 1.0 / weight))
}

/// Classifies a track whose noise has been resolved (DESIGN §3.3).
#[must_use]
pub fn classify(track: &Track, noise: &MeasurementNoise) -> Classification {
    let static_because = |reason: &str| Classification {
        class: MotionClass::Static,
        reason: reason.to_string(),
    };
    let obs = track.observations();
    let start = obs.len().saturating_sub(noise::FIT_WINDOW);
    let recent = &obs[start..];
    let weights: Vec<Real> = noise.variances[start..].iter().map(|v| 1.0 / v).collect();
    let (Some(last), true) = (recent.last(), recent.len() >= 2) else {
        return static_because(if obs.is_empty() {
            "no track"
        } else {
            "a single observation"
        });
    };
    let Some(line) = PolyFit::new(recent, &weights, 1, last.t) else {
        return static_because("the constant-velocity fit is singular");
    };
    let Some((v, v_var)) = line.derivative(1) else {
        return static_because("the constant-velocity fit is singular");
    };
    // Reported velocities (DESIGN §3.1) measure it independently: their weighted mean joins
    // the line's by inverse variance.
    let (v, v_var) = match reported_velocity(recent) {
        Some((r, r_var)) => (
            (v * r_var + r * v_var) / (v_var + r_var),
            v_var * r_var / (v_var + r_var),
        ),
        None => (v, v_var),
    };
    let speed_test = v.norm_squared() / v_var;
    // An estimated noise carries its own uncertainty: then |v|²/(2 var) is F(2, dof).
    let speed_bound = match noise.dof {
        Some(dof) if dof > 0 => 2.0 * quantile_f(2.0, dof as Real, MOVING_LEVEL),
        _ => chi2_quantile(2.0, MOVING_LEVEL).unwrap_or(Real::INFINITY),
    };
    if speed_test <= speed_bound {
        return static_because(&format!(
            "speed {:.3} m/s not significant (χ² {speed_test:.2} ≤ {speed_bound:.2})",
            v.norm()
        ));
    }
    let moving = format!("speed {:.3} m/s (χ² {speed_test:.2})", v.norm());
    let n = recent.len();
    if n == 2 {
        return Classification {
            class: MotionClass::Linear,
            reason: format!("{moving}; two observations"),
        };
    }
    let Some(parabola) = PolyFit::new(recent, &weights, 2, last.t) else {
        return Classification {
            class: MotionClass::Linear,
            reason: format!("{moving}; the acceleration fit is singular"),
        };
    };
    let gain = (line.rss - parabola.rss).max(0.0);
    let (statistic, bound, test) = if n == 3 {
        let bound = chi2_quantile(2.0, MANEUVER_LEVEL).unwrap_or(Real::INFINITY);
        (
            line.rss,
            bound,
            "χ²₂ of the constant-velocity residual".to_string(),
        )
    } else {
        let degree = noise::residual_degree(n);
        let Some(full) =
            PolyFit::new(recent, &weights, degree, last.t).filter(|f| f.dof > 0 && f.rss > 0.0)
        else {
            return Classification {
                class: if gain > 0.0 {
                    MotionClass::Maneuvering
                } else {
                    MotionClass::Linear
                },
                reason: format!("{moving}; the track is fitted exactly"),
            };
        };
        let d2 = full.dof as Real;
        let f = (gain / 2.0) / (full.rss / d2);
        (
            f,
            quantile_f(2.0, d2, MANEUVER_LEVEL),
            format!("F(2, {}) of the acceleration term", full.dof),
        )
    };
    if statistic > bound {
        Classification {
            class: MotionClass::Maneuvering,
            reason: format!("{moving}; {test} {statistic:.2} > {bound:.2}"),
        }
    } else {
        Classification {
            class: MotionClass::Linear,
            reason: format!("{moving}; {test} {statistic:.2} ≤ {bound:.2}"),
        }
    }
}
