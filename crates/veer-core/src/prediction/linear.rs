//! The fits of a track that is still or moves in a straight line (DESIGN §3.1, §3.4): the
//! weighted mean with the movers it cannot rule out, and the constant-velocity filter with
//! the acceleration it cannot rule out.

use nalgebra::Matrix2;

use super::hidden::HiddenMotion;
use super::kalman::ConstantVelocityKf;
use super::motion_model::{FilterLag, Model};
use super::noise::MeasurementNoise;
use super::track::Observation;
use super::tuning::{
    LINEAR_ACCELERATION_PRIOR, LINEAR_PROCESS_NOISE, TrackingParams, UNRESOLVED_ACCELERATION,
};
use super::{fit, noise};
use crate::math::{Real, Seconds, Vec2};

/// A static obstacle seen through a noisy track: the weighted mean of its recent fixes,
/// with that mean's covariance (not σ = 0), and the motion the track cannot rule out.
///
/// "Static" means the speed test could not tell the velocity from zero, not that it is
/// zero: a slow mover, or one starting from rest, hides in a short noisy track. A still
/// target, a constant-velocity mover and an accelerating one are weighed by the Bayes
/// factors of the window's own fits (DESIGN §3.4); a precise track makes the movers'
/// odds vanish, a noisy one keeps them.
pub(super) fn still(obs: &[Observation], noise: &MeasurementNoise) -> Model {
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
pub(super) fn unresolved_acceleration(
    recent: &[Observation],
    weights: &[Real],
    t_ref: Seconds,
) -> Real {
    let from_positions = fit::PolyFit::new(recent, weights, 2, t_ref).and_then(|f| f.derivative(2));
    // Reported velocities measure the acceleration independently of the positions: their
    // slope's estimate joins the quadratic's by inverse variance (DESIGN §3.1).
    let estimate = match (from_positions, velocity_slope(recent)) {
        (Some((a, var)), Some((b, var_b))) => {
            let w = var_b / (var + var_b);
            Some((a * w + b * (1.0 - w), var * var_b / (var + var_b)))
        }
        (one, other) => one.or(other),
    };
    estimate.map_or(0.0, |(a, var)| {
        let prior = LINEAR_ACCELERATION_PRIOR * LINEAR_ACCELERATION_PRIOR;
        let post_var = 1.0 / (1.0 / var + 1.0 / prior);
        let shrink = prior / (prior + var);
        UNRESOLVED_ACCELERATION * (0.5 * a.norm_squared() * shrink * shrink + post_var)
    })
}

/// The acceleration the reported velocities of `recent` show: the weighted least-squares
/// slope of velocity against time and its variance per axis. `None` below two reports or
/// when they share one time.
pub(super) fn velocity_slope(recent: &[Observation]) -> Option<(Vec2, Real)> {
    let reports: Vec<(Seconds, Vec2, Real)> = recent
        .iter()
        .filter_map(|o| o.velocity.map(|(v, s)| (o.t, v, 1.0 / (s * s))))
        .collect();
    if reports.len() < 2 {
        return None;
    }
    let w_sum: Real = reports.iter().map(|r| r.2).sum();
    let t_mean = reports.iter().map(|r| r.0 * r.2).sum::<Real>() / w_sum;
    let v_mean = reports.iter().map(|r| r.1 * r.2).sum::<Vec2>() / w_sum;
    let stt: Real = reports.iter().map(|r| r.2 * (r.0 - t_mean).powi(2)).sum();
    if !(stt > 0.0 && stt.is_finite()) {
        return None;
    }
    let stv: Vec2 = reports
        .iter()
        .map(|r| (r.1 - v_mean) * (r.2 * (r.0 - t_mean)))
        .sum();
    Some((stv / stt, 1.0 / stt))
}

/// The constant-velocity filter from two-point differencing over the rest of the track,
/// with the acceleration the window cannot rule out (DESIGN §3.5). `None` for one fix.
pub(super) fn model(
    obs: &[Observation],
    noise: &MeasurementNoise,
    params: &TrackingParams,
) -> Option<Model> {
    let last = obs.last()?;
    let r = &noise.variances;
    let q = params.process_noise.unwrap_or(LINEAR_PROCESS_NOISE);
    let kf = cv_filter(obs, r, q, |o| o.position, |o| o.velocity)?;
    // The same filter fed the positions of a unit acceleration from rest at the last fix:
    // it is linear in its inputs, so its shortfall is exactly how far it falls behind any
    // acceleration.
    let twin = cv_filter(
        obs,
        r,
        q,
        |o| {
            let s = o.t - last.t;
            Vec2::new(0.5 * s * s, 0.0)
        },
        // A reported velocity of that acceleration, with the report's own accuracy.
        |o| {
            o.velocity
                .map(|(_, sigma)| (Vec2::new(o.t - last.t, 0.0), sigma))
        },
    )?;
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
/// `z` of each observation and `zv`, the velocity it reports with its 1-σ, from the second
/// on. `None` for one fix.
pub(super) fn cv_filter(
    obs: &[Observation],
    r: &[Real],
    q: Real,
    z: impl Fn(&Observation) -> Vec2,
    zv: impl Fn(&Observation) -> Option<(Vec2, Real)>,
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
    let velocity = |kf: &mut ConstantVelocityKf, o: &Observation| {
        if let Some((v, sigma)) = zv(o) {
            let _ = kf.update_velocity(v, sigma * sigma);
        }
    };
    velocity(&mut kf, second);
    for (w, rv) in obs.windows(2).zip(&r[1..]).skip(1) {
        kf.predict(w[1].t - w[0].t);
        let _ = kf.update_with(z(&w[1]), *rv);
        velocity(&mut kf, &w[1]);
    }
    Some(kf)
}
