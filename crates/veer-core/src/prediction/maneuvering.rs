//! The fits of a maneuvering track (DESIGN §3.2): the CTRA and constant-acceleration
//! unscented filters, their noise densities, and their mixture.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use super::ca::ca_noise;
use super::motion_model::Model;
use super::noise::MeasurementNoise;
use super::track::Observation;
use super::tuning::{
    ACCELERATION_PRIOR, CTRA_JERK_NOISE, CTRA_YAW_NOISE, MANEUVER_MEMORY, TRACKING_SIGMA,
    TURN_RATE_PRIOR, TrackingParams,
};
use super::ukf::Ukf;
use super::{ca, ctra, fit, noise, ukf};
use crate::math::{Real, Seconds, Vec2};

pub(super) fn repair_warnings<const N: usize, const M: usize>(ukf: &Ukf<N, M>) -> Vec<String> {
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
pub(super) fn maneuver_noise(obs: &[Observation], noise: &MeasurementNoise) -> (Real, Real) {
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
pub(super) struct TwoPoint {
    position: Vec2,
    velocity: Vec2,
    dt: Seconds,
    velocity_var: Real,
}

impl TwoPoint {
    pub(super) fn new(obs: &[Observation], r: &[Real]) -> Self {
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
pub(super) fn fit_ctra(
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
    let log_likelihood = filter_track(
        &mut ukf,
        obs,
        r,
        ctra::transition,
        |s, dt| ctra::process_noise(s, dt, q_jerk, q_yaw),
        |s| Vector2::new(s[3] * s[2].cos(), s[3] * s[2].sin()),
    )?;
    Ok((ukf, log_likelihood))
}

/// Runs `ukf` (initialised at the second fix) over the rest of the track, each fix with its
/// own variance and, where the fix reports one, its velocity (`velocity`: the state's,
/// DESIGN §3.1) from the second fix on, and returns the track's log-likelihood
/// Σ ln N(ν; 0, S) without the constant (the model comparison of DESIGN §3.2).
pub(super) fn filter_track<const N: usize>(
    ukf: &mut Ukf<N, 2>,
    obs: &[Observation],
    r: &[Real],
    transition: impl Fn(&SVector<Real, N>, Seconds) -> SVector<Real, N>,
    noise: impl Fn(&SVector<Real, N>, Seconds) -> SMatrix<Real, N, N>,
    velocity: impl Fn(&SVector<Real, N>) -> Vector2<Real>,
) -> Result<Real, ukf::UkfError> {
    let mut log_likelihood = 0.0;
    let reported = |ukf: &mut Ukf<N, 2>, o: &Observation| -> Result<Real, ukf::UkfError> {
        let Some((v, sigma)) = o.velocity else {
            return Ok(0.0);
        };
        let i = ukf.update_at_same_time(&v, &velocity, &(Matrix2::identity() * (sigma * sigma)))?;
        Ok(log_likelihood_of(&i))
    };
    if let Some(second) = obs.get(1) {
        log_likelihood += reported(ukf, second)?;
    }
    for (w, rv) in obs.windows(2).zip(&r[1..]).skip(1) {
        let dt = w[1].t - w[0].t;
        let q = noise(&ukf.x, dt);
        ukf.predict(|s| transition(s, dt), &q)?;
        let measure = |s: &SVector<Real, N>| Vector2::new(s[0], s[1]);
        let i = ukf.update(&w[1].position, measure, &(Matrix2::identity() * *rv))?;
        log_likelihood += log_likelihood_of(&i);
        log_likelihood += reported(ukf, &w[1])?;
    }
    Ok(log_likelihood)
}

/// ln N(ν; 0, S) of one innovation, without the constant.
fn log_likelihood_of(i: &ukf::UkfInnovation<2>) -> Real {
    -0.5 * (i.nis + i.covariance.determinant().max(Real::MIN_POSITIVE).ln())
}

/// Runs the constant-acceleration UKF over a track of ≥ 3 observations with the turn-rate
/// model's densities `q` (see [`ca_noise`]): position and velocity from the first two
/// fixes with their exact covariance, acceleration from its prior. Returns the filter and
/// the track's log-likelihood under it.
pub(super) fn fit_ca(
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
    let log_likelihood = filter_track(
        &mut ukf,
        obs,
        r,
        ca::transition,
        |s, dt| ca_noise(s, dt, q_jerk, q_yaw),
        |s| Vector2::new(s[2], s[3]),
    )?;
    Ok((ukf, log_likelihood))
}

/// The maneuvering model (DESIGN §3.2): the turn-rate and the constant-acceleration
/// filters mixed by the likelihood of their innovations (both have six states, so the
/// likelihoods compare directly), or the one that ran when the other failed. Returns the
/// model, the reason and the filters' warnings.
pub(super) fn model(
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
