//! Obstacle motion prediction (DESIGN §3): classification, the constant-velocity Kalman
//! filter for steady targets, the CTRA unscented filter for maneuvering ones.

pub mod ca;
pub mod classify;
pub mod ctra;
pub mod eq32;
pub mod fit;
pub mod hidden;
pub mod intent;
pub mod kalman;
pub mod noise;
mod obstacle;
pub mod track;
pub mod ukf;

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::math::{Metres, Real, Seconds, Vec2, wrap_angle};
pub use classify::Classification;
use hidden::HiddenMotion;
pub use intent::{Intent, IntentError};
use kalman::ConstantVelocityKf;
pub use noise::{MeasurementNoise, NoiseSource};
pub use obstacle::{ObstacleInput, ObstaclePredictions, predict_obstacles};
pub use track::{Observation, Track};
use ukf::{SigmaParams, Ukf};

/// How the caller asks an obstacle's motion to be modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// Decide from the track (DESIGN §3.3).
    #[default]
    Auto,
    /// Not moving.
    Static,
    /// Constant velocity (Kalman filter).
    Linear,
    /// Maneuvering (CTRA unscented filter).
    Maneuvering,
}

/// The class actually used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionClass {
    /// Not moving: σ = 0.
    Static,
    /// Constant velocity.
    Linear,
    /// Turning and/or accelerating.
    Maneuvering,
    /// Flying a timed path it declared (DESIGN §3.7).
    Intent,
}

/// Filter tuning shared by all obstacles of a request (DESIGN §3.1, §3.3, §3.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingParams {
    /// q: the caller's white-acceleration density for the constant-velocity model (m²/s³),
    /// also the jerk and yaw-acceleration densities of the CTRA model. `None`: the
    /// calibrated defaults ([`LINEAR_PROCESS_NOISE`], [`CTRA_JERK_NOISE`], [`CTRA_YAW_NOISE`]).
    pub process_noise: Option<Real>,
    /// r: the caller's position variance (m²) for every fix without its own `sigma`.
    /// `None`: estimated from each track (DESIGN §3.3).
    pub measurement_noise: Option<Real>,
    /// p_v: accepted for compatibility and ignored with a warning: velocity now starts from
    /// the data (two-point differencing), not from a prior.
    pub initial_velocity_variance: Option<Real>,
    /// k of the uncertainty margin k·σ(t) (DESIGN §3.5).
    pub confidence: Real,
}

impl Default for TrackingParams {
    fn default() -> Self {
        TrackingParams {
            process_noise: None,
            measurement_noise: None,
            initial_velocity_variance: None,
            confidence: DEFAULT_CONFIDENCE,
        }
    }
}

/// Default q of the constant-velocity model (m²/s³), calibrated on the truth battery
/// (BENCHMARKS.md §5): a steady target's residual wander. Acceleration the track cannot
/// rule out is covered separately ([`UNRESOLVED_ACCELERATION`]).
pub const LINEAR_PROCESS_NOISE: Real = 1e-3;
/// a₀² of the CTRA jerk density ((m/s²)²): the acceleration drift a target with none
/// measured still gets.
pub const CTRA_JERK_NOISE: Real = 0.01;
/// ω₀² of the CTRA yaw-acceleration density ((rad/s)²).
pub const CTRA_YAW_NOISE: Real = 4e-4;
/// τ (s): how long a maneuver takes to change by its own size (DESIGN §3.4: chosen on the
/// truth battery, whose maneuvers are constant).
pub const MANEUVER_MEMORY: Real = 300.0;
/// Prior 1-σ of a maneuvering target's turn rate (rad/s) before its track is seen.
pub const TURN_RATE_PRIOR: Real = 0.2;
/// Prior 1-σ of a maneuvering target's longitudinal acceleration (m/s²).
pub const ACCELERATION_PRIOR: Real = 1.0;
/// How much of the acceleration a constant-velocity track cannot rule out (the quadratic
/// fit's estimate and its standard error) enters the linear model's σ(t) (DESIGN §3.5).
pub const UNRESOLVED_ACCELERATION: Real = 1.0;
/// Prior 1-σ (per axis, m/s²) of the acceleration a target called linear may still have:
/// what keeps a short noisy track from implying an absurd one.
pub const LINEAR_ACCELERATION_PRIOR: Real = 1.0;
/// Default k: two standard deviations.
pub const DEFAULT_CONFIDENCE: Real = 2.0;

/// Sigma-point parameters for obstacle tracking: α = 1 keeps every weight non-negative
/// (except none), which is the most robust choice for a 6-state CTRA filter.
const TRACKING_SIGMA: SigmaParams = SigmaParams {
    alpha: 1.0,
    beta: 2.0,
    kappa: 0.0,
};

/// A predicted reference-point position with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictedPosition {
    /// Time of the prediction.
    pub t: Seconds,
    /// Predicted reference-point position.
    pub position: Vec2,
    /// Position covariance.
    pub covariance: Matrix2<Real>,
    /// √(largest eigenvalue of the covariance) (DESIGN §3.5).
    pub sigma: Real,
    /// Predicted heading change since the last observation (rad, counter-clockwise): the
    /// polygon turns by it (maneuvering model; 0 otherwise, DESIGN §3.4).
    pub rotation: Real,
    /// 1-σ of that heading change (rad).
    pub rotation_sigma: Real,
}

/// The filter's current estimate, for the `predict` endpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Time of the estimate (the last observation, or none for a static obstacle).
    pub t: Option<Seconds>,
    /// Names of the state components.
    pub labels: &'static [&'static str],
    /// State vector.
    pub state: Vec<Real>,
    /// Covariance, row-major.
    pub covariance: Vec<Vec<Real>>,
}

#[derive(Debug, Clone)]
enum Model {
    Static {
        position: Vec2,
        /// Covariance of the estimated position (0 without a track).
        covariance: Matrix2<Real>,
        /// Time the position estimate refers to (the track's weighted mean time).
        t_ref: Seconds,
        /// The movers the track cannot rule out (none without a track).
        hidden: HiddenMotion,
    },
    Linear {
        kf: ConstantVelocityKf,
        t: Seconds,
        /// Variance (per axis) of the acceleration the track cannot rule out.
        unresolved: Real,
        /// How far the filter falls behind a unit acceleration.
        lag: FilterLag,
    },
    Maneuvering {
        ukf: Box<Ukf<{ ctra::DIM }, 2>>,
        t: Seconds,
        q_jerk: Real,
        q_yaw: Real,
    },
    /// Maneuvering, with the acceleration fixed in the world frame.
    Accelerating {
        ukf: Box<Ukf<{ ca::DIM }, 2>>,
        t: Seconds,
        q_jerk: Real,
        q_yaw: Real,
    },
    /// Both maneuvering models, predicting as their mixture: `turn` with probability
    /// `w_turn`, `line` with the rest (DESIGN §3.2).
    Mixture {
        turn: Box<Model>,
        line: Box<Model>,
        w_turn: Real,
    },
    /// The obstacle's own timed path (DESIGN §3.7).
    Intent(Intent),
}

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
            MotionClass::Static | MotionClass::Intent => Some(stationary(obs, &noise)),
            MotionClass::Linear => linear(obs, &noise, params),
            MotionClass::Maneuvering if obs.len() < 3 => {
                warnings.push(format!(
                    "maneuvering model needs 3 observations, got {}; used the linear model",
                    obs.len()
                ));
                linear(obs, &noise, params)
            }
            MotionClass::Maneuvering => match maneuvering(obs, &noise, params) {
                Ok((model, why, ukf_warnings)) => {
                    warnings.extend(ukf_warnings);
                    reason = format!("{reason}; {why}");
                    Some(model)
                }
                Err(e) => {
                    warnings.push(format!(
                        "unscented filter failed ({e}); used the linear model"
                    ));
                    linear(obs, &noise, params)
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
            None => (MotionClass::Static, stationary(obs, &noise)),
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

impl Model {
    /// See [`Prediction::at`].
    fn at(&self, t: Seconds) -> PredictedPosition {
        match self {
            Model::Static {
                position,
                covariance,
                t_ref,
                hidden,
            } => {
                let cov = covariance + hidden.second_moment(t - t_ref);
                position_with_cov(t, *position, cov)
            }
            Model::Linear {
                kf,
                t: t0,
                unresolved,
                lag,
            } => {
                let h = t - t0;
                let (x, p) = kf.predicted(h);
                let drift = lag.at(h);
                let cov: Matrix2<Real> = p.fixed_view::<2, 2>(0, 0).into_owned()
                    + Matrix2::identity() * (unresolved * drift * drift);
                position_with_cov(t, Vector2::new(x[0], x[1]), cov)
            }
            Model::Maneuvering {
                ukf,
                t: t0,
                q_jerk,
                q_yaw,
            } => {
                let dt = t - t0;
                let noise = ctra::process_noise(&ukf.x, dt, *q_jerk, *q_yaw);
                match ukf.predicted(|s| ctra::transition(s, dt), &noise) {
                    Ok((x, p)) => {
                        let mut out = position_with_cov(
                            t,
                            Vector2::new(x[0], x[1]),
                            ctra::position_covariance(&p),
                        );
                        let w = ukf.x[ctra::TURN_RATE];
                        let w_sigma = ukf.p[(ctra::TURN_RATE, ctra::TURN_RATE)].max(0.0).sqrt();
                        // The polygon turns only with a turn the track shows (|ω| > 2σ_ω): a
                        // heading that merely wanders, as it does at a standstill or a
                        // reversal, says nothing about which way the body points.
                        if w.abs() > 2.0 * w_sigma {
                            out.rotation = wrap_angle(x[ctra::HEADING] - ukf.x[ctra::HEADING]);
                            out.rotation_sigma = p[(ctra::HEADING, ctra::HEADING)].max(0.0).sqrt();
                        }
                        out
                    }
                    // The filter's own covariance was finite, so this is only reached for
                    // absurd horizons; propagate the mean alone and report infinite σ so
                    // that nothing is ever planned close to it.
                    Err(_) => {
                        let x = ctra::transition(&ukf.x, dt);
                        let turn = wrap_angle(x[ctra::HEADING] - ukf.x[ctra::HEADING]);
                        unbounded(t, Vector2::new(x[0], x[1]), turn)
                    }
                }
            }
            Model::Accelerating {
                ukf,
                t: t0,
                q_jerk,
                q_yaw,
            } => {
                let dt = t - t0;
                let noise = ca_noise(&ukf.x, dt, *q_jerk, *q_yaw);
                match ukf.predicted(|s| ca::transition(s, dt), &noise) {
                    Ok((x, p)) => {
                        let mut out = position_with_cov(
                            t,
                            Vector2::new(x[0], x[1]),
                            ca::position_covariance(&p),
                        );
                        if let Some((rotation, sigma)) = ca_rotation(ukf, dt, &x, &p) {
                            out.rotation = rotation;
                            out.rotation_sigma = sigma;
                        }
                        out
                    }
                    Err(_) => {
                        let x = ca::transition(&ukf.x, dt);
                        unbounded(t, Vector2::new(x[0], x[1]), 0.0)
                    }
                }
            }
            Model::Mixture { turn, line, w_turn } => mix(turn.at(t), line.at(t), *w_turn),
            Model::Intent(intent) => {
                let sigma = intent.sigma(t);
                position_with_cov(
                    t,
                    intent.position(t),
                    Matrix2::from_diagonal_element(sigma * sigma),
                )
            }
        }
    }

    /// See [`Prediction::estimate`].
    fn estimate(&self) -> Estimate {
        match self {
            Model::Static {
                position,
                covariance,
                ..
            } => Estimate {
                t: None,
                labels: &["x", "y"],
                state: vec![position.x, position.y],
                covariance: rows(covariance),
            },
            Model::Linear { kf, t, .. } => Estimate {
                t: Some(*t),
                labels: &["x", "y", "vx", "vy"],
                state: kf.x.iter().copied().collect(),
                covariance: rows(&kf.p),
            },
            Model::Maneuvering { ukf, t, .. } => Estimate {
                t: Some(*t),
                labels: &["x", "y", "heading", "speed", "turn_rate", "acceleration"],
                state: ukf.x.iter().copied().collect(),
                covariance: rows(&ukf.p),
            },
            Model::Accelerating { ukf, t, .. } => Estimate {
                t: Some(*t),
                labels: &["x", "y", "vx", "vy", "ax", "ay"],
                state: ukf.x.iter().copied().collect(),
                covariance: rows(&ukf.p),
            },
            // A state vector cannot be mixed across two parameterisations: the likelier
            // model's.
            Model::Mixture { turn, line, w_turn } => {
                if *w_turn >= 0.5 {
                    turn.estimate()
                } else {
                    line.estimate()
                }
            }
            // Where the intent puts the obstacle at its first point, and how fast it goes.
            Model::Intent(intent) => {
                let t = intent.start();
                let (p, v) = (intent.position(t), intent.velocity(t));
                let var = intent.sigma(t).powi(2);
                Estimate {
                    t: Some(t),
                    labels: &["x", "y", "vx", "vy"],
                    state: vec![p.x, p.y, v.x, v.y],
                    covariance: rows(&nalgebra::Matrix4::from_diagonal(&nalgebra::Vector4::new(
                        var, var, 0.0, 0.0,
                    ))),
                }
            }
        }
    }
}

/// The two-component Gaussian mixture `w·a + (1 − w)·b` collapsed to its mean and
/// covariance: Σ wᵢ (Pᵢ + (mᵢ − m)(mᵢ − m)ᵀ). The spread term is what covers the truth
/// when the likelihoods cannot tell the models apart. Headings mix the same way, on the
/// circle about `a`'s.
fn mix(a: PredictedPosition, b: PredictedPosition, w: Real) -> PredictedPosition {
    if w >= 1.0 {
        return a;
    }
    if w <= 0.0 {
        return b;
    }
    let position = a.position * w + b.position * (1.0 - w);
    let (da, db) = (a.position - position, b.position - position);
    let covariance =
        (a.covariance + da * da.transpose()) * w + (b.covariance + db * db.transpose()) * (1.0 - w);
    let b_rotation = a.rotation + wrap_angle(b.rotation - a.rotation);
    let rotation = a.rotation * w + b_rotation * (1.0 - w);
    let rotation_var = (a.rotation_sigma.powi(2) + (a.rotation - rotation).powi(2)) * w
        + (b.rotation_sigma.powi(2) + (b_rotation - rotation).powi(2)) * (1.0 - w);
    PredictedPosition {
        t: a.t,
        position,
        covariance,
        sigma: largest_sigma(&covariance),
        rotation: wrap_angle(rotation),
        rotation_sigma: rotation_var.sqrt(),
    }
}

fn rows<const N: usize>(m: &SMatrix<Real, N, N>) -> Vec<Vec<Real>> {
    (0..N)
        .map(|r| (0..N).map(|c| m[(r, c)]).collect())
        .collect()
}

/// The mean alone, with infinite σ so that nothing is ever planned close to it.
fn unbounded(t: Seconds, position: Vec2, rotation: Real) -> PredictedPosition {
    PredictedPosition {
        t,
        position,
        covariance: Matrix2::from_diagonal_element(Real::INFINITY),
        sigma: Real::INFINITY,
        rotation,
        rotation_sigma: Real::INFINITY,
    }
}

fn position_with_cov(t: Seconds, position: Vec2, cov: Matrix2<Real>) -> PredictedPosition {
    PredictedPosition {
        t,
        position,
        covariance: cov,
        sigma: largest_sigma(&cov),
        rotation: 0.0,
        rotation_sigma: 0.0,
    }
}

/// √λ_max of a symmetric 2×2 covariance (closed form; clamped at 0 against round-off).
#[must_use]
pub fn largest_sigma(c: &Matrix2<Real>) -> Real {
    let a = c[(0, 0)];
    let d = c[(1, 1)];
    let b = 0.5 * (c[(0, 1)] + c[(1, 0)]);
    let mean = 0.5 * (a + d);
    let rad = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    (mean + rad).max(0.0).sqrt()
}

/// A static obstacle seen through a noisy track: the weighted mean of its recent fixes,
/// with that mean's covariance (not σ = 0), and the motion the track cannot rule out.
///
/// "Static" means the speed test could not tell the velocity from zero, not that it is
/// zero: a slow mover, or one starting from rest, hides in a short noisy track. A still
/// target, a constant-velocity mover and an accelerating one are weighed by the Bayes
/// factors of the window's own fits (DESIGN §3.4); a precise track makes the movers'
/// odds vanish, a noisy one keeps them.
fn stationary(obs: &[Observation], noise: &MeasurementNoise) -> Model {
    let recent = noise::window(obs);
    let start = obs.len() - recent.len();
    let variances = &noise.variances[start..];
    let (mut sum, mut weight, mut t_sum) = (Vec2::zeros(), 0.0, 0.0);
    for (o, v) in recent.iter().zip(variances) {
        sum += o.position / *v;
        t_sum += o.t / *v;
        weight += 1.0 / v;
    }
    let t_ref = t_sum / weight;
    let weights: Vec<Real> = variances.iter().map(|v| 1.0 / v).collect();
    let hidden = HiddenMotion::weigh(recent, &weights, t_ref, LINEAR_ACCELERATION_PRIOR);
    Model::Static {
        position: sum / weight,
        covariance: Matrix2::identity() / weight,
        t_ref,
        hidden,
    }
}

/// Variance (per axis) of the acceleration a window cannot rule out: the quadratic fit's
/// estimate and its variance combined with a prior N(0, A²) per axis, so that a short
/// noisy track cannot imply an absurd acceleration (DESIGN §3.4). 0 when the window
/// cannot be fitted.
fn unresolved_acceleration(recent: &[Observation], weights: &[Real], t_ref: Seconds) -> Real {
    fit::PolyFit::new(recent, weights, 2, t_ref)
        .and_then(|f| f.derivative(2))
        .map_or(0.0, |(a, var)| {
            let prior = LINEAR_ACCELERATION_PRIOR * LINEAR_ACCELERATION_PRIOR;
            let post_var = 1.0 / (1.0 / var + 1.0 / prior);
            let shrink = prior / (prior + var);
            UNRESOLVED_ACCELERATION * (0.5 * a.norm_squared() * shrink * shrink + post_var)
        })
}

/// The constant-velocity filter from two-point differencing over the rest of the track,
/// with the acceleration the window cannot rule out (DESIGN §3.5). `None` for one fix.
fn linear(obs: &[Observation], noise: &MeasurementNoise, params: &TrackingParams) -> Option<Model> {
    let last = obs.last()?;
    let r = &noise.variances;
    let q = params.process_noise.unwrap_or(LINEAR_PROCESS_NOISE);
    let kf = cv_filter(obs, r, q, |o| o.position)?;
    // The same filter fed the positions of a unit acceleration from rest at the last fix:
    // it is linear in its inputs, so its shortfall is exactly how far it falls behind any
    // acceleration.
    let twin = cv_filter(obs, r, q, |o| {
        let s = o.t - last.t;
        Vec2::new(0.5 * s * s, 0.0)
    })?;
    let recent = noise::window(obs);
    let start = obs.len() - recent.len();
    let weights: Vec<Real> = r[start..].iter().map(|v| 1.0 / v).collect();
    // Not weighed by the odds that there is any acceleration (as a static track's velocity
    // is): the track is here because the F-test found its acceleration insignificant, which
    // biases those odds low.
    let unresolved = unresolved_acceleration(recent, &weights, last.t);
    Some(Model::Linear {
        kf,
        t: last.t,
        unresolved,
        lag: FilterLag {
            position: twin.x[0],
            velocity: twin.x[2],
        },
    })
}

/// A constant-velocity filter from two-point differencing over the rest of the track, fed
/// `z` of each observation. `None` for one fix.
fn cv_filter(
    obs: &[Observation],
    r: &[Real],
    q: Real,
    z: impl Fn(&Observation) -> Vec2,
) -> Option<ConstantVelocityKf> {
    let (first, second) = (obs.first()?, obs.get(1)?);
    let mut kf = ConstantVelocityKf::from_two_observations(
        z(first),
        r[0],
        z(second),
        r[1],
        second.t - first.t,
        q,
    );
    for (w, rv) in obs.windows(2).zip(&r[1..]).skip(1) {
        kf.predict(w[1].t - w[0].t);
        let _ = kf.update_with(z(&w[1]), *rv);
    }
    Some(kf)
}

/// How far the constant-velocity filter falls behind a target with a unit acceleration, h
/// after the last fix: ½h² against the filter's own estimate, at the last fix, of a unit
/// acceleration from rest there (DESIGN §3.4). It is not 0 at h = 0: the estimate lags
/// the parabola's end (by S²/12 for a least-squares line through fixes spread evenly over
/// S, which the filter is with q → 0).
#[derive(Debug, Clone, Copy, PartialEq)]
struct FilterLag {
    /// The estimated position at the last fix.
    position: Real,
    /// The estimated velocity there.
    velocity: Real,
}

impl FilterLag {
    /// The lag at `h` after the last fix, per unit acceleration.
    fn at(&self, h: Seconds) -> Real {
        0.5 * h * h - self.position - self.velocity * h
    }
}

fn repair_warnings<const N: usize, const M: usize>(ukf: &Ukf<N, M>) -> Vec<String> {
    if ukf.repairs == 0 {
        Vec::new()
    } else {
        vec![format!(
            "unscented filter covariance was not positive definite {} time(s); repaired with jitter",
            ukf.repairs
        )]
    }
}

/// The CTRA process noise scaled to the maneuver the track shows (DESIGN §3.5): the
/// acceleration â and turn rate ω̂ of the window's quadratic fit drift by their own size
/// over [`MANEUVER_MEMORY`] (jerk density (|â|² + a₀²)/τ, yaw-acceleration density
/// (ω̂² + ω₀²)/τ). An absolute density is either too wide for a slow target or too narrow
/// for a fast one.
fn maneuver_noise(obs: &[Observation], noise: &MeasurementNoise) -> (Real, Real) {
    let recent = noise::window(obs);
    let start = obs.len() - recent.len();
    let weights: Vec<Real> = noise.variances[start..].iter().map(|v| 1.0 / v).collect();
    let t_ref = recent.last().map_or(0.0, |o| o.t);
    let fit = fit::PolyFit::new(recent, &weights, 2, t_ref);
    let (v, a) = fit
        .and_then(|f| Some((f.derivative(1)?.0, f.derivative(2)?.0)))
        .unwrap_or((Vec2::zeros(), Vec2::zeros()));
    let omega = if v.norm_squared() > 0.0 {
        crate::math::cross(v, a) / v.norm_squared()
    } else {
        0.0
    };
    (
        (a.norm_squared() + CTRA_JERK_NOISE) / MANEUVER_MEMORY,
        (omega * omega + CTRA_YAW_NOISE) / MANEUVER_MEMORY,
    )
}

/// The first two fixes of a track: the second fix, the velocity differenced from both, the
/// time between them and the velocity's per-axis variance (r₀ + r₁)/Δt² (DESIGN §3.3).
struct TwoPoint {
    position: Vec2,
    velocity: Vec2,
    dt: Seconds,
    velocity_var: Real,
}

impl TwoPoint {
    fn new(obs: &[Observation], r: &[Real]) -> Self {
        let (o0, o1) = (obs[0], obs[1]);
        let dt = o1.t - o0.t;
        Self {
            position: o1.position,
            velocity: (o1.position - o0.position) / dt,
            dt,
            velocity_var: (r[0] + r[1]) / (dt * dt),
        }
    }
}

/// Runs the CTRA UKF over a track of ≥ 3 observations with jerk and yaw-acceleration
/// densities `q`. Heading and speed start from the first two fixes (two-point
/// differencing, DESIGN §3.3), turn rate and acceleration from their priors. Returns the
/// filter and the track's log-likelihood under it.
fn fit_ctra(
    obs: &[Observation],
    noise: &MeasurementNoise,
    (q_jerk, q_yaw): (Real, Real),
) -> Result<(Ukf<{ ctra::DIM }, 2>, Real), ukf::UkfError> {
    let r = &noise.variances;
    let TwoPoint {
        position,
        velocity,
        dt,
        velocity_var: v_var,
    } = TwoPoint::new(obs, r);
    let speed = velocity.norm();
    let heading = if speed > 0.0 {
        velocity.y.atan2(velocity.x)
    } else {
        0.0
    };
    // The two-point velocity's covariance in the heading/speed frame; its heading
    // variance is capped at (π/2)² (a target barely moving has no heading yet), which
    // scales the heading's row and column and keeps P positive semi-definite.
    let heading_sigma = if speed > 0.0 {
        (v_var.sqrt() / speed).min(FRAC_PI_2)
    } else {
        FRAC_PI_2
    };
    let heading_scale = if speed > 0.0 && v_var > 0.0 {
        heading_sigma * speed / v_var.sqrt()
    } else {
        0.0
    };
    let along = Vector2::new(heading.cos(), heading.sin());
    let across = Vector2::new(-heading.sin(), heading.cos());
    let x0 =
        SVector::<Real, { ctra::DIM }>::from([position.x, position.y, heading, speed, 0.0, 0.0]);
    let mut p0 = SMatrix::<Real, { ctra::DIM }, { ctra::DIM }>::zeros();
    p0[(0, 0)] = r[1];
    p0[(1, 1)] = r[1];
    for i in 0..2 {
        // cov(position, speed) = r₁/Δt along, cov(position, heading) = r₁/(Δt v) across.
        p0[(i, 3)] = r[1] / dt * along[i];
        p0[(3, i)] = p0[(i, 3)];
        let h = if speed > 0.0 {
            r[1] / (dt * speed) * across[i] * heading_scale
        } else {
            0.0
        };
        p0[(i, 2)] = h;
        p0[(2, i)] = h;
    }
    p0[(2, 2)] = heading_sigma * heading_sigma;
    p0[(3, 3)] = v_var;
    p0[(4, 4)] = TURN_RATE_PRIOR * TURN_RATE_PRIOR;
    p0[(5, 5)] = ACCELERATION_PRIOR * ACCELERATION_PRIOR;
    // The chord gives heading and speed at the middle of the first interval; at the second
    // fix they are off by ω·Δt/2 and a·Δt/2, with ω and a still unknown.
    for (state, rate) in [(2, 4), (3, 5)] {
        let prior = p0[(rate, rate)];
        p0[(state, rate)] = 0.5 * dt * prior;
        p0[(rate, state)] = 0.5 * dt * prior;
        p0[(state, state)] += 0.25 * dt * dt * prior;
    }
    let mut ukf = Ukf::new(x0, p0, TRACKING_SIGMA).with_angles(ctra::ANGLES, [false, false]);
    let log_likelihood = filter_track(&mut ukf, obs, r, ctra::transition, |s, dt| {
        ctra::process_noise(s, dt, q_jerk, q_yaw)
    })?;
    Ok((ukf, log_likelihood))
}

/// Runs `ukf` (initialised at the second fix) over the rest of the track, each fix with its
/// own variance, and returns the track's log-likelihood Σ ln N(ν; 0, S) without the
/// constant (the model comparison of DESIGN §3.2).
fn filter_track<const N: usize>(
    ukf: &mut Ukf<N, 2>,
    obs: &[Observation],
    r: &[Real],
    transition: impl Fn(&SVector<Real, N>, Seconds) -> SVector<Real, N>,
    noise: impl Fn(&SVector<Real, N>, Seconds) -> SMatrix<Real, N, N>,
) -> Result<Real, ukf::UkfError> {
    let mut log_likelihood = 0.0;
    for (w, rv) in obs.windows(2).zip(&r[1..]).skip(1) {
        let dt = w[1].t - w[0].t;
        let q = noise(&ukf.x, dt);
        ukf.predict(|s| transition(s, dt), &q)?;
        let measure = |s: &SVector<Real, N>| Vector2::new(s[0], s[1]);
        let i = ukf.update(&w[1].position, measure, &(Matrix2::identity() * *rv))?;
        log_likelihood += -0.5 * (i.nis + i.covariance.determinant().max(Real::MIN_POSITIVE).ln());
    }
    Ok(log_likelihood)
}

/// Runs the constant-acceleration UKF over a track of ≥ 3 observations with the turn-rate
/// model's densities `q` (see [`ca_noise`]): position and velocity from the first two
/// fixes with their exact covariance, acceleration from its prior. Returns the filter and
/// the track's log-likelihood under it.
fn fit_ca(
    obs: &[Observation],
    noise: &MeasurementNoise,
    (q_jerk, q_yaw): (Real, Real),
) -> Result<(Ukf<{ ca::DIM }, 2>, Real), ukf::UkfError> {
    let r = &noise.variances;
    let TwoPoint {
        position,
        velocity: v,
        dt,
        velocity_var,
    } = TwoPoint::new(obs, r);
    let x0 = SVector::<Real, { ca::DIM }>::from([position.x, position.y, v.x, v.y, 0.0, 0.0]);
    let mut p0 = SMatrix::<Real, { ca::DIM }, { ca::DIM }>::zeros();
    for axis in 0..2 {
        p0[(axis, axis)] = r[1];
        p0[(axis, axis + 2)] = r[1] / dt;
        p0[(axis + 2, axis)] = r[1] / dt;
        p0[(axis + 2, axis + 2)] = velocity_var;
    }
    // The same prior as the turn-rate model's: ACCELERATION_PRIOR along the motion, and
    // across it what TURN_RATE_PRIOR implies at this speed (a = ω v), so that neither model
    // wins the likelihood comparison by a looser prior alone.
    let speed = v.norm();
    let along = if speed > 0.0 {
        v / speed
    } else {
        Vector2::new(1.0, 0.0)
    };
    let across = Vector2::new(-along.y, along.x);
    let lateral = (TURN_RATE_PRIOR * speed).powi(2);
    let a_prior = along * along.transpose() * ACCELERATION_PRIOR.powi(2)
        + across * across.transpose() * lateral;
    p0.fixed_view_mut::<2, 2>(4, 4).copy_from(&a_prior);
    // The chord gives the velocity at the middle of the first interval; at the second fix it
    // is off by a·Δt/2, with a still unknown.
    let velocity_acceleration = a_prior * (0.5 * dt);
    p0.fixed_view_mut::<2, 2>(2, 4)
        .copy_from(&velocity_acceleration);
    p0.fixed_view_mut::<2, 2>(4, 2)
        .copy_from(&velocity_acceleration);
    let v_block = p0.fixed_view::<2, 2>(2, 2).into_owned() + a_prior * (0.25 * dt * dt);
    p0.fixed_view_mut::<2, 2>(2, 2).copy_from(&v_block);
    let mut ukf = Ukf::new(x0, p0, TRACKING_SIGMA);
    let log_likelihood = filter_track(&mut ukf, obs, r, ca::transition, |s, dt| {
        ca_noise(s, dt, q_jerk, q_yaw)
    })?;
    Ok((ukf, log_likelihood))
}

/// The constant-acceleration process noise with the turn-rate model's densities: jerk
/// `q_jerk` along the velocity, and across it what yaw acceleration `q_yaw` does at this
/// speed (q_yaw v²), so that the two models are compared on their structure, not on how
/// much noise each was given.
fn ca_noise(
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

/// The maneuvering model (DESIGN §3.2): the turn-rate and the constant-acceleration
/// filters mixed by the likelihood of their innovations (both have six states, so the
/// likelihoods compare directly), or the one that ran when the other failed. Returns the
/// model, the reason and the filters' warnings.
fn maneuvering(
    obs: &[Observation],
    noise: &MeasurementNoise,
    params: &TrackingParams,
) -> Result<(Model, String, Vec<String>), ukf::UkfError> {
    let t = obs[obs.len() - 1].t;
    let (q_jerk, q_yaw) = params
        .process_noise
        .map_or_else(|| maneuver_noise(obs, noise), |q| (q, q));
    let turn = fit_ctra(obs, noise, (q_jerk, q_yaw));
    let line = fit_ca(obs, noise, (q_jerk, q_yaw));
    let turn_model = |ukf: Ukf<{ ctra::DIM }, 2>| {
        let warnings = repair_warnings(&ukf);
        let model = Model::Maneuvering {
            ukf: Box::new(ukf),
            t,
            q_jerk,
            q_yaw,
        };
        (model, warnings)
    };
    let line_model = |ukf: Ukf<{ ca::DIM }, 2>| {
        let warnings = repair_warnings(&ukf);
        let model = Model::Accelerating {
            ukf: Box::new(ukf),
            t,
            q_jerk,
            q_yaw,
        };
        (model, warnings)
    };
    match (turn, line) {
        (Ok((turn, ll_turn)), Ok((line, ll_line))) => {
            // Equal prior odds: P(turn | track) = 1 / (1 + L_line / L_turn).
            let w_turn = 1.0 / (1.0 + (ll_line - ll_turn).exp());
            // Likelihoods that are not numbers say nothing about which model fits better.
            let w_turn = if w_turn.is_nan() { 0.5 } else { w_turn };
            let why = format!(
                "constant turn (ln L {ll_turn:.2}) and constant acceleration (ln L {ll_line:.2}) \
                 mixed {:.0} % / {:.0} %",
                100.0 * w_turn,
                100.0 * (1.0 - w_turn)
            );
            let (turn, mut warnings) = turn_model(turn);
            let (line, line_warnings) = line_model(line);
            warnings.extend(line_warnings);
            let model = Model::Mixture {
                turn: Box::new(turn),
                line: Box::new(line),
                w_turn,
            };
            Ok((model, why, warnings))
        }
        (Ok((ukf, _)), Err(_)) => {
            let (model, warnings) = turn_model(ukf);
            Ok((model, "constant turn".to_string(), warnings))
        }
        (Err(_), Ok((ukf, _))) => {
            let (model, warnings) = line_model(ukf);
            Ok((model, "constant acceleration".to_string(), warnings))
        }
        (Err(e), Err(_)) => Err(e),
    }
}

/// How far the polygon of a constant-acceleration target has turned `dt` after the last
/// fix, and the σ of that turn: the change of the velocity's direction. Only when the track
/// shows a turn (the acceleration across the velocity exceeds 2σ) and the speed stays
/// clear of zero (above 2σ) the whole way: through a stop the heading says nothing about
/// which way the body points.
fn ca_rotation(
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
    use std::f64::consts::PI;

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
        let Some(Model::Linear { lag, .. }) = linear(&obs, &given(&[1.0; 3]), &with_q(1e-12))
        else {
            panic!("a linear model");
        };
        for h in [0.0, 1.0, 5.0] {
            assert!((lag.at(h) - 0.5 * (h * h + 2.0 * h + 1.0 / 3.0)).abs() < 1e-9);
        }
        // Two fixes: the line goes through both, so there is no lag at the last one.
        let Some(Model::Linear { lag, .. }) = linear(&obs[1..], &given(&[1.0; 2]), &with_q(1e-12))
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
            linear(&obs, &given(&r), &with_q(LINEAR_PROCESS_NOISE))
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
