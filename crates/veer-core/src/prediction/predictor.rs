//! An obstacle's prediction: its track classified, the model of its class fitted, and
//! positions predicted at any time (DESIGN §3).

use nalgebra::Matrix2;

use super::class::{Motion, MotionClass};
use super::hidden::HiddenMotion;
use super::intent::Intent;
use super::motion_model::Model;
use super::noise::MeasurementNoise;
use super::predicted::{Estimate, PredictedPosition};
use super::track::Track;
use super::tuning::TrackingParams;
use super::{classify, linear, maneuvering, noise};
use crate::math::{Metres, Real, Seconds, Vec2};

/// A track disagrees with its obstacle's intent when the filtered position at the last fix
/// is farther from the intent's position then than this many combined σ (DESIGN §3.7).
pub const CONFORMANCE_K: Real = 3.0;
/// Added to that bound, metres: an intent with σ = 0 and a precise track still allow a
/// path-following error of this size.
pub const CONFORMANCE_FLOOR_M: Metres = 2.0;

/// An obstacle's motion model fitted to its track, able to predict any future time.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// The class used.
    pub class: MotionClass,
    /// Why (DESIGN §3.3), with the statistics.
    pub reason: String,
    /// The measurement noise the track was filtered with (none without a track).
    pub noise: Option<MeasurementNoise>,
    /// What the caller should know: numerical trouble worked around (DESIGN §5.4), a noise
    /// that had to be assumed or replaced.
    pub warnings: Vec<String>,
    model: Model,
}

impl Prediction {
    /// A static obstacle at `position` (its reference point; 0 for world-coordinate polygons).
    #[must_use]
    pub fn fixed(position: Vec2, reason: impl Into<String>) -> Self {
        Prediction {
            class: MotionClass::Static,
            reason: reason.into(),
            noise: None,
            warnings: Vec::new(),
            model: Model::Static {
                position,
                covariance: Matrix2::zeros(),
                t_ref: 0.0,
                hidden: HiddenMotion::default(),
            },
        }
    }

    /// The prediction of an obstacle that declared `intent`; with a `track` (fitted as
    /// [`Prediction::from_track`] would), the track checks that the obstacle conforms, and
    /// one that does not is predicted from its track, with a warning (DESIGN §3.7).
    #[must_use]
    pub fn from_intent(
        intent: &Intent,
        track: &Track,
        motion: Motion,
        params: &TrackingParams,
    ) -> Self {
        let own = |reason: String, noise: Option<MeasurementNoise>| Prediction {
            class: MotionClass::Intent,
            reason,
            noise,
            warnings: Vec::new(),
            model: Model::Intent(intent.clone()),
        };
        let Some(last) = track.observations().last() else {
            return own("intent: the declared timed path".to_string(), None);
        };
        let mut tracked = Prediction::from_track(track, motion, params);
        let here = tracked.at(last.t);
        let noise = tracked.noise.as_ref().map_or(0.0, |n| n.sigma);
        let gap = (here.position - intent.position(last.t)).norm();
        let allowed = CONFORMANCE_K
            * (intent.sigma(last.t).powi(2) + here.sigma.powi(2) + noise.powi(2)).sqrt()
            + CONFORMANCE_FLOOR_M;
        let said = format!(
            "the track is {gap:.1} m from the intent at its last fix (t = {:.2} s; {allowed:.1} m \
             allowed)",
            last.t
        );
        if gap.is_finite() && gap <= allowed {
            let mut out = own(
                format!("intent: conforms to the track ({said})"),
                tracked.noise,
            );
            out.warnings = tracked.warnings;
            out
        } else {
            tracked.warnings.push(format!(
                "intent not followed: {said}; predicted from the track"
            ));
            tracked.reason = format!("{}; intent not followed", tracked.reason);
            tracked
        }
    }

    /// What sampling the prediction only at `t0` and `t1` and moving in a straight line
    /// between misses, metres: the intent's corners in between; 0 for the filters' models,
    /// whose own chord error the planner's field bounds (DESIGN §3.5).
    #[must_use]
    pub fn chord_error(&self, t0: Seconds, t1: Seconds) -> Metres {
        match &self.model {
            Model::Intent(intent) => intent.chord_error(t0, t1),
            _ => 0.0,
        }
    }

    /// The intent this prediction follows, if it is one.
    #[must_use]
    pub fn intent(&self) -> Option<&Intent> {
        match &self.model {
            Model::Intent(intent) => Some(intent),
            _ => None,
        }
    }

    /// Fits the model the caller asked for (or the one `auto` picks) to the track.
    #[must_use]
    pub fn from_track(track: &Track, motion: Motion, params: &TrackingParams) -> Self {
        let obs = track.observations();
        if obs.is_empty() {
            return Prediction::fixed(Vec2::zeros(), "no track");
        }
        let (noise, noise_warning) = noise::resolve(obs, params.measurement_noise);
        let mut warnings: Vec<String> = noise_warning.into_iter().collect();
        if params.initial_velocity_variance.is_some() {
            warnings.push(
                "tracking.initial_velocity_variance is ignored: velocity starts from the \
                 first two observations"
                    .to_string(),
            );
        }
        let (class, mut reason) = match motion {
            Motion::Auto => {
                let c = classify::classify(track, &noise);
                (c.class, c.reason)
            }
            Motion::Static => (MotionClass::Static, "requested".to_string()),
            Motion::Linear => (MotionClass::Linear, "requested".to_string()),
            Motion::Maneuvering => (MotionClass::Maneuvering, "requested".to_string()),
        };
        let model = match class {
            // A track alone is never classed as an intent.
            MotionClass::Static | MotionClass::Intent => Some(linear::still(obs, &noise)),
            MotionClass::Linear => linear::model(obs, &noise, params),
            MotionClass::Maneuvering if obs.len() < 3 => {
                warnings.push(format!(
                    "maneuvering model needs 3 observations, got {}; used the linear model",
                    obs.len()
                ));
                linear::model(obs, &noise, params)
            }
            MotionClass::Maneuvering => match maneuvering::model(obs, &noise, params) {
                Ok((model, why, ukf_warnings)) => {
                    warnings.extend(ukf_warnings);
                    reason = format!("{reason}; {why}");
                    Some(model)
                }
                Err(e) => {
                    warnings.push(format!(
                        "unscented filter failed ({e}); used the linear model"
                    ));
                    linear::model(obs, &noise, params)
                }
            },
        };
        let (class, model) = match model {
            Some(m @ Model::Linear { .. }) => (MotionClass::Linear, m),
            Some(
                m
                @ (Model::Maneuvering { .. } | Model::Accelerating { .. } | Model::Mixture { .. }),
            ) => (MotionClass::Maneuvering, m),
            Some(m @ Model::Static { .. }) => (MotionClass::Static, m),
            Some(m @ Model::Intent(_)) => (MotionClass::Intent, m),
            None => (MotionClass::Static, linear::still(obs, &noise)),
        };
        if let Model::Static { hidden, .. } = &model
            && hidden.moving() >= 0.005
        {
            reason = format!(
                "{reason}; may still move: P {:.2} (accelerating {:.2})",
                hidden.moving(),
                hidden.accelerating()
            );
        }
        Prediction {
            class,
            reason,
            noise: Some(noise),
            warnings,
            model,
        }
    }

    /// The predicted reference-point position and its uncertainty at time `t` (DESIGN §3.4):
    /// closed form for the linear model, the UKF's prediction step for the maneuvering ones.
    #[must_use]
    pub fn at(&self, t: Seconds) -> PredictedPosition {
        self.model.at(t)
    }

    /// Whether the prediction is the same at every time: a static obstacle with no velocity
    /// left to rule out (no track, or one precise enough).
    #[must_use]
    pub fn is_fixed(&self) -> bool {
        matches!(&self.model, Model::Static { hidden, .. } if hidden.is_none())
    }

    /// The filter's state estimate after the last observation.
    #[must_use]
    pub fn estimate(&self) -> Estimate {
        self.model.estimate()
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::super::motion_model::mix;
    use super::super::track::Observation;
    use super::super::tuning::LINEAR_PROCESS_NOISE;
    use super::*;

    fn at(x: Real, rotation: Real, rotation_sigma: Real) -> PredictedPosition {
        PredictedPosition {
            t: 3.0,
            position: Vec2::new(x, 0.0),
            covariance: Matrix2::identity(),
            sigma: 1.0,
            rotation,
            rotation_sigma,
        }
    }

    #[test]
    fn mixture_moments_match_hand_derivation() {
        // Means 0 and 4 with weights ¾ and ¼: mean 1; covariance
        // ¾(I + 1·e₁e₁ᵀ) + ¼(I + 9·e₁e₁ᵀ) = diag(4, 1), so σ = 2. Headings 0.1 and −0.1:
        // mean 0.05, variance ¾·0.05² + ¼·0.15² = 0.0075.
        let m = mix(at(0.0, 0.1, 0.0), at(4.0, -0.1, 0.0), 0.75);
        assert!((m.position - Vec2::new(1.0, 0.0)).norm() < 1e-12);
        assert!((m.covariance - Matrix2::new(4.0, 0.0, 0.0, 1.0)).norm() < 1e-12);
        assert!((m.sigma - 2.0).abs() < 1e-12);
        assert!((m.rotation - 0.05).abs() < 1e-12);
        assert!((m.rotation_sigma - 0.0075_f64.sqrt()).abs() < 1e-12);
        assert_eq!(m.t, 3.0);
    }

    #[test]
    fn mixture_headings_average_on_the_circle() {
        // 3.1 and −3.1 rad are 0.083 rad apart across ±π, not 6.2 apart through 0.
        let m = mix(at(0.0, 3.1, 0.0), at(0.0, -3.1, 0.0), 0.5);
        assert!((m.rotation.abs() - PI).abs() < 1e-9, "{}", m.rotation);
        assert!((m.rotation_sigma - (PI - 3.1)).abs() < 1e-9);
    }

    #[test]
    fn a_certain_component_is_returned_unchanged() {
        let (a, b) = (at(0.0, 0.1, 0.2), at(4.0, -0.1, 0.3));
        assert_eq!(mix(a, b, 1.0), a);
        assert_eq!(mix(a, b, 0.0), b);
    }

    fn given(variances: &[Real]) -> MeasurementNoise {
        MeasurementNoise {
            variances: variances.to_vec(),
            sigma: 1.0,
            source: noise::NoiseSource::Given,
            dof: None,
        }
    }

    fn with_q(q: Real) -> TrackingParams {
        TrackingParams {
            process_noise: Some(q),
            ..TrackingParams::default()
        }
    }

    #[test]
    fn a_still_noisy_track_may_hide_a_mover_and_a_precise_one_does_not() {
        // Five fixes of a target at rest with alternating errors of a fifth of the noise
        // told: at 1 m the speed test cannot see a slow mover, so σ grows past the mean's
        // and the reason says why; at 1 cm the movers are ruled out.
        let still = |e: Real| {
            let obs: Vec<_> = (0..5)
                .map(|i| {
                    let e = if i % 2 == 0 { e } else { -e };
                    Observation::at(i as Real, Vec2::new(10.0 + e, -e))
                })
                .collect();
            Track::new(obs).expect("a valid track")
        };
        let told = |r: Real| TrackingParams {
            measurement_noise: Some(r),
            ..TrackingParams::default()
        };
        let noisy = Prediction::from_track(&still(0.2), Motion::Auto, &told(1.0));
        assert_eq!(noisy.class, MotionClass::Static);
        assert!(noisy.reason.contains("may still move"), "{}", noisy.reason);
        // The mean's σ is 1/√5 at every time; the movers add to it, more the farther out.
        let (now, later) = (noisy.at(4.0).sigma, noisy.at(14.0).sigma);
        assert!(
            now > 1.0 / 5.0_f64.sqrt() && later > 3.0 * now,
            "{now} {later}"
        );
        let precise = Prediction::from_track(&still(0.002), Motion::Auto, &told(1e-4));
        assert_eq!(precise.class, MotionClass::Static);
        assert!(
            !precise.reason.contains("may still move"),
            "{}",
            precise.reason
        );
        assert!(precise.at(14.0).sigma < 0.01, "{}", precise.at(14.0).sigma);
    }

    #[test]
    fn the_lag_of_three_fixes_without_process_noise_is_the_least_squares_one() {
        // s = −2, −1, 0: the least-squares line through s² is −1/3 − 2s, so a unit
        // acceleration is missed by ½(h² + 2h + 1/3); at q → 0 the filter is that line.
        let obs: Vec<_> = (0..3)
            .map(|i| Observation::at(i as Real, Vec2::zeros()))
            .collect();
        let Some(Model::Linear { lag, .. }) =
            linear::model(&obs, &given(&[1.0; 3]), &with_q(1e-12))
        else {
            panic!("a linear model");
        };
        for h in [0.0, 1.0, 5.0] {
            assert!((lag.at(h) - 0.5 * (h * h + 2.0 * h + 1.0 / 3.0)).abs() < 1e-9);
        }
        // Two fixes: the line goes through both, so there is no lag at the last one.
        let Some(Model::Linear { lag, .. }) =
            linear::model(&obs[1..], &given(&[1.0; 2]), &with_q(1e-12))
        else {
            panic!("a linear model");
        };
        assert!(lag.at(0.0).abs() < 1e-9 && (lag.at(2.0) - 3.0).abs() < 1e-9);
    }

    #[test]
    fn the_lag_is_how_far_the_filter_falls_behind_an_acceleration() {
        // An exact parabola, a = 0.8 m/s² along x, unequal weights, the default process
        // noise: the filter is linear in its inputs, so its error at h is a·lag(h).
        let a = 0.8;
        let r = [0.5, 1.0, 2.0, 1.0, 0.25, 1.0, 0.5];
        let obs: Vec<_> = (0..7)
            .map(|i| {
                let t = 0.7 * i as Real;
                Observation::at(t, Vec2::new(3.0 + 2.0 * t + 0.5 * a * t * t, -t))
            })
            .collect();
        let Some(Model::Linear { kf, t, lag, .. }) =
            linear::model(&obs, &given(&r), &with_q(LINEAR_PROCESS_NOISE))
        else {
            panic!("a linear model");
        };
        for h in [0.0, 2.0, 10.0] {
            let (x, _) = kf.predicted(h);
            let s = t + h;
            let truth = 3.0 + 2.0 * s + 0.5 * a * s * s;
            assert!(
                ((truth - x[0]) - a * lag.at(h)).abs() < 1e-9,
                "h {h}: {} against {}",
                truth - x[0],
                a * lag.at(h)
            );
        }
    }
}
