//! The motion model fitted to one track, and how it predicts: the still, linear,
//! maneuvering and intent models behind [`Prediction`](super::Prediction).

use nalgebra::{Matrix2, SMatrix, Vector2};

use super::ca::{ca_noise, ca_rotation};
use super::hidden::HiddenMotion;
use super::intent::Intent;
use super::kalman::ConstantVelocityKf;
use super::predicted::{Estimate, PredictedPosition};
use super::ukf::Ukf;
use super::{ca, ctra};
use crate::math::{Real, Seconds, Vec2, wrap_angle};

#[derive(Debug, Clone)]
pub(super) enum Model {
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

impl Model {
    /// See [`Prediction::at`].
    pub(super) fn at(&self, t: Seconds) -> PredictedPosition {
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
    pub(super) fn estimate(&self) -> Estimate {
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
pub(super) fn mix(a: PredictedPosition, b: PredictedPosition, w: Real) -> PredictedPosition {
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

pub(super) fn rows<const N: usize>(m: &SMatrix<Real, N, N>) -> Vec<Vec<Real>> {
    (0..N)
        .map(|r| (0..N).map(|c| m[(r, c)]).collect())
        .collect()
}

/// The mean alone, with infinite σ so that nothing is ever planned close to it.
pub(super) fn unbounded(t: Seconds, position: Vec2, rotation: Real) -> PredictedPosition {
    PredictedPosition {
        t,
        position,
        covariance: Matrix2::from_diagonal_element(Real::INFINITY),
        sigma: Real::INFINITY,
        rotation,
        rotation_sigma: Real::INFINITY,
    }
}

pub(super) fn position_with_cov(
    t: Seconds,
    position: Vec2,
    cov: Matrix2<Real>,
) -> PredictedPosition {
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
    let (mean, rad) = eigen_spread(c);
    (mean + rad).max(0.0).sqrt()
}

/// √λ_min of a symmetric 2×2 covariance: the smallest standard deviation in any direction.
#[must_use]
pub fn smallest_sigma(c: &Matrix2<Real>) -> Real {
    let (mean, rad) = eigen_spread(c);
    (mean - rad).max(0.0).sqrt()
}

/// The mean of a symmetric 2×2 matrix's eigenvalues and half their difference.
fn eigen_spread(c: &Matrix2<Real>) -> (Real, Real) {
    let (a, d) = (c[(0, 0)], c[(1, 1)]);
    let b = 0.5 * (c[(0, 1)] + c[(1, 0)]);
    (0.5 * (a + d), (0.25 * (a - d) * (a - d) + b * b).sqrt())
}

/// How far the constant-velocity filter falls behind a target with a unit acceleration, h
/// after the last fix: ½h² against the filter's own estimate, at the last fix, of a unit
/// acceleration from rest there (DESIGN §3.4). It is not 0 at h = 0: the estimate lags
/// the parabola's end (by S²/12 for a least-squares line through fixes spread evenly over
/// S, which the filter is with q → 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct FilterLag {
    /// The estimated position at the last fix.
    pub(super) position: Real,
    /// The estimated velocity there.
    pub(super) velocity: Real,
}

impl FilterLag {
    /// The lag at `h` after the last fix, per unit acceleration.
    pub(super) fn at(&self, h: Seconds) -> Real {
        0.5 * h * h - self.position - self.velocity * h
    }
}
