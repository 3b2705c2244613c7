//! Obstacle motion prediction (DESIGN §3): classification, the constant-velocity Kalman
//! filter for steady targets, the CTRA unscented filter for maneuvering ones.

pub mod classify;
pub mod ctra;
pub mod eq32;
pub mod fit;
pub mod kalman;
pub mod noise;
mod obstacle;
pub mod track;
pub mod ukf;

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::math::{Real, Seconds, Vec2, wrap_angle};
pub use classify::Classification;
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
/// (BENCHMARKS.md §4): a steady target's residual wander. Acceleration the track cannot
/// rule out is covered separately ([`UNRESOLVED_ACCELERATION`]).
pub const LINEAR_PROCESS_NOISE: Real = 1e-3;
/// a₀² of the CTRA jerk density ((m/s²)²): the acceleration drift a target with none
/// measured still gets.
pub const CTRA_JERK_NOISE: Real = 0.01;
/// ω₀² of the CTRA yaw-acceleration density ((rad/s)²).
pub const CTRA_YAW_NOISE: Real = 4e-4;
/// τ (s): how long a maneuver takes to change by its own size.
pub const MANEUVER_MEMORY: Real = 10.0;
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
    },
    Linear {
        kf: ConstantVelocityKf,
        t: Seconds,
        /// Variance (per axis) of the acceleration the track cannot rule out.
        unresolved: Real,
        /// Time span of the fitted window.
        span: Seconds,
    },
    Maneuvering {
        ukf: Box<Ukf<{ ctra::DIM }, 2>>,
        t: Seconds,
        q_jerk: Real,
        q_yaw: Real,
    },
}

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
            },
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
        let (class, reason) = match motion {
            Motion::Auto => {
                let c = classify::classify(track, &noise);
                (c.class, c.reason)
            }
            Motion::Static => (MotionClass::Static, "requested".to_string()),
            Motion::Linear => (MotionClass::Linear, "requested".to_string()),
            Motion::Maneuvering => (MotionClass::Maneuvering, "requested".to_string()),
        };
        let model = match class {
            MotionClass::Static => Some(stationary(obs, &noise)),
            MotionClass::Linear => linear(obs, &noise, params),
            MotionClass::Maneuvering if obs.len() < 3 => {
                warnings.push(format!(
                    "maneuvering model needs 3 observations, got {}; used the linear model",
                    obs.len()
                ));
                linear(obs, &noise, params)
            }
            MotionClass::Maneuvering => match fit_ctra(obs, &noise, params) {
                Ok((ukf, q_jerk, q_yaw)) => {
                    warnings.extend(repair_warnings(&ukf));
                    Some(Model::Maneuvering {
                        ukf: Box::new(ukf),
                        t: obs[obs.len() - 1].t,
                        q_jerk,
                        q_yaw,
                    })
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
            Some(m @ Model::Maneuvering { .. }) => (MotionClass::Maneuvering, m),
            Some(m @ Model::Static { .. }) => (MotionClass::Static, m),
            None => (MotionClass::Static, stationary(obs, &noise)),
        };
        Prediction {
            class,
            reason,
            noise: Some(noise),
            warnings,
            model,
        }
    }

    /// The predicted reference-point position and its uncertainty at time `t` (DESIGN §3.4):
    /// closed form for the linear model, the UKF's prediction step for the CTRA model.
    #[must_use]
    pub fn at(&self, t: Seconds) -> PredictedPosition {
        match &self.model {
            Model::Static {
                position,
                covariance,
            } => position_with_cov(t, *position, *covariance),
            Model::Linear {
                kf,
                t: t0,
                unresolved,
                span,
            } => {
                let h = t - t0;
                let (x, p) = kf.predicted(h);
                // An acceleration a held since the middle of the window shifts the position
                // by a (h² + h·span) / 2 against the constant-velocity extrapolation.
                let drift = 0.5 * (h * h + h.abs() * span);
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
                        PredictedPosition {
                            t,
                            position: Vector2::new(x[0], x[1]),
                            covariance: Matrix2::from_diagonal_element(Real::INFINITY),
                            sigma: Real::INFINITY,
                            rotation: wrap_angle(x[ctra::HEADING] - ukf.x[ctra::HEADING]),
                            rotation_sigma: Real::INFINITY,
                        }
                    }
                }
            }
        }
    }

    /// The filter's state estimate after the last observation.
    #[must_use]
    pub fn estimate(&self) -> Estimate {
        match &self.model {
            Model::Static {
                position,
                covariance,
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
        }
    }
}

fn rows<const N: usize>(m: &SMatrix<Real, N, N>) -> Vec<Vec<Real>> {
    (0..N)
        .map(|r| (0..N).map(|c| m[(r, c)]).collect())
        .collect()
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
/// with that mean's covariance (DESIGN §3.3's calibration: not σ = 0).
fn stationary(obs: &[Observation], noise: &MeasurementNoise) -> Model {
    let start = obs.len().saturating_sub(noise::FIT_WINDOW);
    let (mut sum, mut weight) = (Vec2::zeros(), 0.0);
    for (o, v) in obs[start..].iter().zip(&noise.variances[start..]) {
        sum += o.position / *v;
        weight += 1.0 / v;
    }
    Model::Static {
        position: sum / weight,
        covariance: Matrix2::identity() / weight,
    }
}

/// The constant-velocity filter from two-point differencing over the rest of the track,
/// with the acceleration the window cannot rule out (DESIGN §3.5). `None` for one fix.
fn linear(obs: &[Observation], noise: &MeasurementNoise, params: &TrackingParams) -> Option<Model> {
    let (first, second, last) = (obs.first()?, obs.get(1)?, obs.last()?);
    let r = &noise.variances;
    let q = params.process_noise.unwrap_or(LINEAR_PROCESS_NOISE);
    let mut kf = ConstantVelocityKf::from_two_observations(
        first.position,
        r[0],
        second.position,
        r[1],
        second.t - first.t,
        q,
    );
    for (w, rv) in obs.windows(2).zip(&r[1..]).skip(1) {
        kf.predict(w[1].t - w[0].t);
        let _ = kf.update_with(w[1].position, *rv);
    }
    let recent = noise::window(obs);
    let start = obs.len() - recent.len();
    let weights: Vec<Real> = r[start..].iter().map(|v| 1.0 / v).collect();
    let unresolved = fit::PolyFit::new(recent, &weights, 2, last.t)
        .and_then(|f| f.derivative(2))
        .map_or(0.0, |(a, var)| {
            // The quadratic fit's estimate combined with a prior N(0, A²) per axis: a short
            // noisy track cannot imply an absurd acceleration.
            let prior = LINEAR_ACCELERATION_PRIOR * LINEAR_ACCELERATION_PRIOR;
            let post_var = 1.0 / (1.0 / var + 1.0 / prior);
            let shrink = prior / (prior + var);
            UNRESOLVED_ACCELERATION * (0.5 * a.norm_squared() * shrink * shrink + post_var)
        });
    Some(Model::Linear {
        kf,
        t: last.t,
        unresolved,
        span: last.t - recent[0].t,
    })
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

/// Runs the CTRA UKF over a track of ≥ 3 observations. Heading and speed start from the
/// first two fixes (two-point differencing, DESIGN §3.3), turn rate and acceleration from
/// their priors. Returns the filter and the process-noise densities it used.
fn fit_ctra(
    obs: &[Observation],
    noise: &MeasurementNoise,
    params: &TrackingParams,
) -> Result<(Ukf<{ ctra::DIM }, 2>, Real, Real), ukf::UkfError> {
    let (o0, o1) = (obs[0], obs[1]);
    let r = &noise.variances;
    let dt = o1.t - o0.t;
    let d = o1.position - o0.position;
    let speed = d.norm() / dt;
    let heading = if d.norm() > 0.0 { d.y.atan2(d.x) } else { 0.0 };
    // The two-point velocity's covariance (r₀ + r₁)/Δt² in the heading/speed frame; its
    // heading variance is capped at (π/2)² (a target barely moving has no heading yet),
    // which scales the heading's row and column and keeps P positive semi-definite.
    let v_var = (r[0] + r[1]) / (dt * dt);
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
    let x0 = SVector::<Real, { ctra::DIM }>::from([
        o1.position.x,
        o1.position.y,
        heading,
        speed,
        0.0,
        0.0,
    ]);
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
    let mut ukf = Ukf::new(x0, p0, TRACKING_SIGMA).with_angles(ctra::ANGLES, [false, false]);
    let (q_jerk, q_yaw) = params
        .process_noise
        .map_or_else(|| maneuver_noise(obs, noise), |q| (q, q));
    for (w, rv) in obs.windows(2).zip(&r[1..]).skip(1) {
        let dt = w[1].t - w[0].t;
        let noise = ctra::process_noise(&ukf.x, dt, q_jerk, q_yaw);
        ukf.predict(|s| ctra::transition(s, dt), &noise)?;
        ukf.update(&w[1].position, ctra::measure, &(Matrix2::identity() * *rv))?;
    }
    Ok((ukf, q_jerk, q_yaw))
}
