//! Obstacle motion prediction (DESIGN §3): classification, the constant-velocity Kalman
//! filter for steady targets, the CTRA unscented filter for maneuvering ones.

pub mod classify;
pub mod ctra;
pub mod eq32;
pub mod kalman;
mod obstacle;
pub mod track;
pub mod ukf;

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::math::{Real, Seconds, Vec2};
pub use classify::Classification;
use kalman::ConstantVelocityKf;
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

/// Filter tuning shared by all obstacles of a request (DESIGN §3.1, §3.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingParams {
    /// q: white-acceleration variance density of the constant-velocity model (m²/s³), also
    /// the jerk and yaw-acceleration densities of the CTRA model.
    pub process_noise: Real,
    /// r: position measurement variance (m²).
    pub measurement_noise: Real,
    /// p_v: initial velocity variance ((m/s)²).
    pub initial_velocity_variance: Real,
    /// k of the uncertainty margin k·σ(t) (DESIGN §3.5).
    pub confidence: Real,
}

impl Default for TrackingParams {
    fn default() -> Self {
        TrackingParams {
            process_noise: DEFAULT_PROCESS_NOISE,
            measurement_noise: DEFAULT_MEASUREMENT_NOISE,
            initial_velocity_variance: DEFAULT_INITIAL_VELOCITY_VARIANCE,
            confidence: DEFAULT_CONFIDENCE,
        }
    }
}

/// Default q: random accelerations of about 1 cm/s² — a steady target, not the article's
/// q = 5, whose σ would cover any map within seconds.
pub const DEFAULT_PROCESS_NOISE: Real = 1e-4;
/// Default r: 1 cm position noise, the noise of the article scenarios' synthetic tracks.
/// Callers with a real sensor should send its variance.
pub const DEFAULT_MEASUREMENT_NOISE: Real = 1e-4;
/// Default p_v: speeds up to a few m/s are plausible a priori.
pub const DEFAULT_INITIAL_VELOCITY_VARIANCE: Real = 4.0;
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
    },
    Linear {
        kf: ConstantVelocityKf,
        t: Seconds,
    },
    Maneuvering {
        ukf: Box<Ukf<{ ctra::DIM }, 2>>,
        t: Seconds,
        q: Real,
    },
}

/// An obstacle's motion model fitted to its track, able to predict any future time.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// The class used.
    pub class: MotionClass,
    /// Why (DESIGN §3.3), e.g. the NIS.
    pub reason: String,
    /// Numerical trouble that was worked around (DESIGN §5.4).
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
            warnings: Vec::new(),
            model: Model::Static { position },
        }
    }

    /// Fits the model the caller asked for (or the one `auto` picks) to the track.
    #[must_use]
    pub fn from_track(track: &Track, motion: Motion, params: &TrackingParams) -> Self {
        let Some(last) = track.last() else {
            return Prediction::fixed(Vec2::zeros(), "no track");
        };
        let (class, reason) = match motion {
            Motion::Auto => {
                let c = classify::classify(track, params);
                (c.class, c.reason)
            }
            Motion::Static => (MotionClass::Static, "requested".to_string()),
            Motion::Linear => (MotionClass::Linear, "requested".to_string()),
            Motion::Maneuvering => (MotionClass::Maneuvering, "requested".to_string()),
        };
        let mean = track
            .observations()
            .iter()
            .map(|o| o.position)
            .sum::<Vec2>()
            / track.len() as Real;
        match class {
            MotionClass::Static => Prediction::fixed(mean, reason),
            MotionClass::Linear => linear(track, params, reason, Vec::new()),
            MotionClass::Maneuvering => {
                if track.len() < 3 {
                    let warn = format!(
                        "maneuvering model needs 3 observations, got {}; used the linear model",
                        track.len()
                    );
                    return linear(track, params, reason, vec![warn]);
                }
                match fit_ctra(track, params) {
                    Ok(ukf) => Prediction {
                        class,
                        reason,
                        warnings: repair_warnings(&ukf),
                        model: Model::Maneuvering {
                            ukf: Box::new(ukf),
                            t: last.t,
                            q: params.process_noise,
                        },
                    },
                    Err(e) => {
                        let warn = format!("unscented filter failed ({e}); used the linear model");
                        linear(track, params, reason, vec![warn])
                    }
                }
            }
        }
    }

    /// The predicted reference-point position and its uncertainty at time `t` (DESIGN §3.4):
    /// closed form for the linear model, the UKF's prediction step for the CTRA model.
    #[must_use]
    pub fn at(&self, t: Seconds) -> PredictedPosition {
        match &self.model {
            Model::Static { position } => PredictedPosition {
                t,
                position: *position,
                covariance: Matrix2::zeros(),
                sigma: 0.0,
            },
            Model::Linear { kf, t: t0 } => {
                let (x, p) = kf.predicted(t - t0);
                position_with_cov(
                    t,
                    Vector2::new(x[0], x[1]),
                    p.fixed_view::<2, 2>(0, 0).into(),
                )
            }
            Model::Maneuvering { ukf, t: t0, q } => {
                let dt = t - t0;
                let noise = ctra::process_noise(&ukf.x, dt, *q, *q);
                match ukf.predicted(|s| ctra::transition(s, dt), &noise) {
                    Ok((x, p)) => position_with_cov(
                        t,
                        Vector2::new(x[0], x[1]),
                        ctra::position_covariance(&p),
                    ),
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
            Model::Static { position } => Estimate {
                t: None,
                labels: &["x", "y"],
                state: vec![position.x, position.y],
                covariance: vec![vec![0.0, 0.0], vec![0.0, 0.0]],
            },
            Model::Linear { kf, t } => Estimate {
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

fn linear(
    track: &Track,
    params: &TrackingParams,
    reason: String,
    warnings: Vec<String>,
) -> Prediction {
    let last_t = track.last().map_or(0.0, |o| o.t);
    match classify::run_cv(track, params) {
        Some(run) => Prediction {
            class: MotionClass::Linear,
            reason,
            warnings,
            model: Model::Linear {
                kf: run.filter,
                t: last_t,
            },
        },
        None => Prediction::fixed(Vec2::zeros(), "no track"),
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

/// Runs the CTRA UKF over a track of ≥ 3 observations. Initial heading and speed come
/// from the first displacement; turn rate and acceleration start at 0 with wide variances.
fn fit_ctra(
    track: &Track,
    params: &TrackingParams,
) -> Result<Ukf<{ ctra::DIM }, 2>, ukf::UkfError> {
    let obs = track.observations();
    let (o0, o1) = (obs[0], obs[1]);
    let d = o1.position - o0.position;
    let dt = o1.t - o0.t;
    let speed = d.norm() / dt;
    let heading = if d.norm() > 0.0 { d.y.atan2(d.x) } else { 0.0 };
    let r = params.measurement_noise;
    let x0 = SVector::<Real, { ctra::DIM }>::from([
        o0.position.x,
        o0.position.y,
        heading,
        speed,
        0.0,
        0.0,
    ]);
    let p0 = SMatrix::<Real, { ctra::DIM }, { ctra::DIM }>::from_diagonal(&SVector::from([
        r,
        r,
        0.5_f64.powi(2),
        params.initial_velocity_variance,
        0.25,
        1.0,
    ]));
    let mut ukf = Ukf::new(x0, p0, TRACKING_SIGMA).with_angles(ctra::ANGLES, [false, false]);
    let rm = Matrix2::identity() * r;
    let q = params.process_noise;
    for w in obs.windows(2) {
        let dt = w[1].t - w[0].t;
        let noise = ctra::process_noise(&ukf.x, dt, q, q);
        ukf.predict(|s| ctra::transition(s, dt), &noise)?;
        ukf.update(&w[1].position, ctra::measure, &rm)?;
    }
    Ok(ukf)
}
