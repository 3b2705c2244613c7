//! `auto` classification of an obstacle's motion from its track (DESIGN §3.3).
//!
//! Run the constant-velocity filter over the track; its normalised innovation squared
//! (NIS) is χ² with 2 dof per update when the model fits. The mean NIS over K updates is
//! compared with the 95 % bound χ²₂ₖ/K; the final velocity with its own covariance decides
//! whether the target moves at all.

use nalgebra::{Matrix2, Vector2};

use super::kalman::ConstantVelocityKf;
use super::track::Track;
use super::{MotionClass, TrackingParams};
use crate::math::{CHI2_2DOF_95, Real, chi2_quantile_95};

/// The class chosen and the evidence for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// The class.
    pub class: MotionClass,
    /// A human-readable reason with the statistics used.
    pub reason: String,
    /// Mean NIS of the constant-velocity filter, when it ran.
    pub mean_nis: Option<Real>,
}

/// The constant-velocity filter run over a whole track, with its NIS values.
#[derive(Debug, Clone)]
pub struct CvRun {
    /// The filter after the last observation.
    pub filter: ConstantVelocityKf,
    /// NIS of each update (observation 1 onwards).
    pub nis: Vec<Real>,
}

/// Runs the constant-velocity filter over a track of ≥ 1 observation (DESIGN §3.1's
/// initialisation). Returns `None` for an empty track.
#[must_use]
pub fn run_cv(track: &Track, params: &TrackingParams) -> Option<CvRun> {
    let obs = track.observations();
    let first = obs.first()?;
    let mut kf = ConstantVelocityKf::at_first_observation(
        first.position,
        params.process_noise,
        params.measurement_noise,
        params.initial_velocity_variance,
    );
    let mut nis = Vec::with_capacity(obs.len().saturating_sub(1));
    for w in obs.windows(2) {
        kf.predict(w[1].t - w[0].t);
        if let Some(innov) = kf.update(w[1].position) {
            nis.push(innov.nis);
        }
    }
    Some(CvRun { filter: kf, nis })
}

/// Classifies a track (DESIGN §3.3).
#[must_use]
pub fn classify(track: &Track, params: &TrackingParams) -> Classification {
    let Some(run) = run_cv(track, params).filter(|_| track.len() >= 2) else {
        let reason = if track.is_empty() {
            "no track"
        } else {
            "a single observation"
        };
        return Classification {
            class: MotionClass::Static,
            reason: reason.to_string(),
            mean_nis: None,
        };
    };
    // The first update only initialises the velocity; judge the fit on the rest when there are any.
    let judged = if run.nis.len() >= 2 {
        &run.nis[1..]
    } else {
        &run.nis[..]
    };
    let k = judged.len().max(1);
    let mean_nis = judged.iter().sum::<Real>() / k as Real;
    let bound = chi2_quantile_95(2 * k) / k as Real;
    let consistent = mean_nis <= bound;

    let v = Vector2::new(run.filter.x[2], run.filter.x[3]);
    let pv: Matrix2<Real> = run.filter.p.fixed_view::<2, 2>(2, 2).into_owned();
    let speed_test = pv
        .try_inverse()
        .map_or(Real::INFINITY, |inv| (v.transpose() * inv * v)[(0, 0)]);
    let moving = speed_test > CHI2_2DOF_95;

    let (class, reason) = match (consistent, moving) {
        (true, false) => (
            MotionClass::Static,
            format!(
                "speed {:.3} m/s not significant (test {:.2} < {:.2}); NIS {:.2} within bound {:.2}",
                v.norm(),
                speed_test,
                CHI2_2DOF_95,
                mean_nis,
                bound
            ),
        ),
        (true, true) => (
            MotionClass::Linear,
            format!("NIS {mean_nis:.2} within bound {bound:.2} over {k} updates"),
        ),
        (false, _) => (
            MotionClass::Maneuvering,
            format!("NIS {mean_nis:.2} exceeds bound {bound:.2} over {k} updates"),
        ),
    };
    Classification {
        class,
        reason,
        mean_nis: Some(mean_nis),
    }
}
