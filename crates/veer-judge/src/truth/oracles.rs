//! Searches for a detour against what each judge knows: the truth itself, veer's
//! documented prediction, an oracle told the kind of motion and the noise, and the
//! Bayesian mixture told only the noise.

use veer_core::model::{ObservationMsg, SafetyMsg};

use super::battery::{FLY_STEP, Kind, PlanCase, Truth, flown_clearance, point_at, timed};
use crate::{P, check_obstacles, norm, point_polygon, sub, tracking_of};

/// The safety rule an oracle plans under: veer's contract (DESIGN §3.9) told to the judge
/// as numbers. Within `hard_s` of the start the oracle keeps the safety distance + k·σ of
/// its prediction; beyond, the safety distance + z·σ(`hard_s`), the error it could not react
/// to held at the hard horizon's, with Φ(−z) = `max_risk`: the chance that a constant offset
/// of that σ carries the obstacle past the margin of one straight pass. After the arrival it
/// waits `hold_s` at the end under the same rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OracleRule {
    /// How long the hard tier lasts from the start, seconds.
    pub hard_s: f64,
    /// How long the end is held after the arrival, seconds.
    pub hold_s: f64,
    /// The far tier's chance of a pass.
    pub max_risk: f64,
}

impl OracleRule {
    /// One tier: k·σ over the whole flight, no hold (the contract before two tiers).
    pub const SINGLE: OracleRule = OracleRule {
        hard_s: f64::INFINITY,
        hold_s: 0.0,
        max_risk: 0.0,
    };

    /// The rule an answer says it was planned by: its hard horizon (counted from a start at
    /// t = 0, as the battery's plans start), hold and risk budget.
    #[must_use]
    pub fn stated(safety: &SafetyMsg) -> Self {
        OracleRule {
            hard_s: safety.hard_horizon_s.unwrap_or(f64::INFINITY),
            hold_s: safety.hold_after_arrival_s,
            max_risk: safety.max_risk,
        }
    }

    /// z of the far tier: Φ(−z) = `max_risk`.
    fn far_z(&self) -> f64 {
        upper_tail_z(self.max_risk)
    }

    /// The clearance required at time `t` from an obstacle predicted with σ `sd` then and
    /// `sd_hard` at the hard horizon, with `far_z` from [`OracleRule::far_z`] (worked out
    /// once per view, not per sample).
    fn need(&self, safety: f64, k: f64, far_z: f64, t: f64, sd: f64, sd_hard: f64) -> f64 {
        if t <= self.hard_s {
            safety + k * sd
        } else {
            safety + far_z * sd_hard
        }
    }
}

/// z with Φ(−z) = p, by bisection (p in (0, ½]).
fn upper_tail_z(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, 40.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if 0.5 * erfc(mid / std::f64::consts::SQRT_2) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The complementary error function, to 1.2·10⁻⁷ relative (Numerical Recipes' Chebyshev
/// fit, `erfcc`).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// A truth-aware search for a safe detour: the global path with the stretch between arc
/// lengths s₁ ≤ s₂ replaced by the two points offset sideways by d, over a grid of s₁, s₂
/// and d. Returns the first path whose flown clearance is at least the safety distance.
pub fn truth_aware_detour(case: &PlanCase) -> Option<Vec<P>> {
    let need = case.request.uav.safety_distance;
    grid_search(case, |pts| {
        detour_clearance(case, pts).is_some_and(|c| c >= need)
    })
}

/// Room the model-aware search keeps beyond the required clearance at its samples (m): the
/// UAV moves at most 0.7 m and a target 0.5 m between them.
const MODEL_SLACK: f64 = 0.5;

/// The same search against veer's own documented prediction instead of the truth: each
/// obstacle's predicted polygon (turned by the predicted rotation) every 0.05 s, and the
/// clearance the contract requires from it (safety distance + k·σ + what k·σ of the heading
/// can turn the farthest vertex). When this finds a detour, `infeasible` is the planner's
/// miss; when only the truth-aware search does, the track could not tell where the target
/// goes.
pub fn model_aware_detour(case: &PlanCase) -> Option<Vec<P>> {
    let req = &case.request;
    let safety = req.uav.safety_distance;
    let k = tracking_of(req).confidence;
    let samples = horizon_samples(case)?;
    let view: Vec<Vec<(Vec<P>, f64)>> = check_obstacles(req)
        .iter()
        .map(|o| match &o.prediction {
            None => vec![(o.polygon.clone(), safety)],
            Some(_) => (0..samples)
                .map(|i| o.required_at(i as f64 * FLY_STEP, safety, k))
                .collect(),
        })
        .collect();
    margin_aware_detour(case, &view, 0.0)
}

/// The same search against the best prediction a planner could have short of the truth: an
/// oracle told each obstacle's kind of motion and the sensor's true noise. A target that
/// is static, straight or accelerating (along or off its heading) moves on a polynomial of
/// known degree (0, 1, 2) in time, so the least-squares fit of that degree to its track,
/// with a prior N(0, [`ORACLE_ACCELERATION_PRIOR`]²) per axis on the acceleration, is the
/// exact Gaussian posterior of its position: mean b(t)ᵀĉ, per-axis variance
/// σ² b(t)ᵀ(XᵀX + Λ)⁻¹b(t). A turning target is fitted with its own model (position,
/// heading, speed and rate, a prior N(0, [`ORACLE_TURN_RATE_PRIOR`]²) on the rate), the
/// covariance linearised at the fit. Polygons turn with the true heading; required: safety
/// distance + k·σ. What veer answers `infeasible` beyond this oracle is the price of not
/// knowing the kind of motion (and of allowing maneuvers to change); what the oracle cannot
/// plan either, no planner can that keeps k·σ of an honest prediction: the track leaves the
/// way open to motions the truth did not take.
pub fn oracle_aware_detour(case: &PlanCase, rule: OracleRule) -> Option<Vec<P>> {
    predicted_aware_detour(case, rule, |i, times| {
        oracle_prediction(
            &case.request.obstacles[i].track,
            &case.truths[i],
            case.sigma,
            times,
        )
    })
}

/// The grid search against a prediction of each obstacle `i` given as (mean, σ) at each
/// sample time: the true polygon (turning with the true heading) moved to the mean, and the
/// clearance `rule` requires from it.
fn predicted_aware_detour(
    case: &PlanCase,
    rule: OracleRule,
    predict: impl Fn(usize, &[f64]) -> Vec<(P, f64)>,
) -> Option<Vec<P>> {
    let req = &case.request;
    let safety = req.uav.safety_distance;
    let k = tracking_of(req).confidence;
    let samples = horizon_samples(case)?;
    let times: Vec<f64> = (0..samples).map(|j| j as f64 * FLY_STEP).collect();
    // The hard horizon rides along as one more time, so that each prediction is made once.
    let hard = rule.hard_s.is_finite().then_some(rule.hard_s);
    let asked: Vec<f64> = times.iter().copied().chain(hard).collect();
    let far_z = rule.far_z();
    let view: Vec<Vec<(Vec<P>, f64)>> = (0..case.truths.len())
        .map(|i| {
            let (truth, shape) = (&case.truths[i], &case.shapes[i]);
            let mut predicted = predict(i, &asked);
            let sd_hard = match hard {
                Some(_) => predicted.pop().map_or(0.0, |(_, sd)| sd),
                None => 0.0,
            };
            times
                .iter()
                .zip(predicted)
                .map(|(&t, (mean, sd))| {
                    let at = truth.position(t);
                    let poly = truth
                        .polygon(shape, t)
                        .iter()
                        .map(|v| (v.0 - at.0 + mean.0, v.1 - at.1 + mean.1))
                        .collect();
                    (poly, rule.need(safety, k, far_z, t, sd, sd_hard))
                })
                .collect()
        })
        .collect();
    margin_aware_detour(case, &view, rule.hold_s)
}

/// The oracle's prediction (see [`oracle_aware_detour`]) of the target moving as `truth`
/// from its `track` at noise `sigma`: mean and σ (per axis, the larger) at each of `times`.
pub fn oracle_prediction(
    track: &[ObservationMsg],
    truth: &Truth,
    sigma: f64,
    times: &[f64],
) -> Vec<(P, f64)> {
    let degree = match truth.kind {
        Kind::Static => 0,
        Kind::Straight => 1,
        Kind::Accelerating | Kind::OffHeading => 2,
        Kind::Turning => {
            let fit = TurnFit::new(track, truth, sigma);
            return times.iter().map(|&t| fit.at(t)).collect();
        }
    };
    let fit = PolyFit::new(track, degree, sigma);
    times.iter().map(|&t| fit.at(t)).collect()
}

/// The prediction of an oracle told that the target flies straight at constant speed and
/// told the noise `sigma`: the least-squares line through `track`, mean and σ per axis at
/// each of `times` (the closed-loop oracle of DESIGN §10).
pub fn straight_prediction(track: &[ObservationMsg], sigma: f64, times: &[f64]) -> Vec<(P, f64)> {
    let fit = PolyFit::new(track, 1, sigma);
    times.iter().map(|&t| fit.at(t)).collect()
}

/// The same search against an oracle told the sensor's true noise but not the kind of
/// motion: the Bayesian mixture over the battery's own kinds at their own odds (static,
/// straight, constant acceleration along or off the heading, constant turn at 3-15 °/s
/// either way), each a linear-Gaussian model of the position and velocity at the last fix
/// (and the acceleration), weighed by its marginal likelihood, collapsed to its mean and
/// covariance at each time; σ is the root of the largest eigenvalue, as veer's. Polygons
/// turn with the true heading. What veer answers `infeasible` beyond this oracle is veer's
/// to recover; what it shares with it is what not knowing the kind costs.
pub fn mixture_aware_detour(case: &PlanCase, rule: OracleRule) -> Option<Vec<P>> {
    predicted_aware_detour(case, rule, |i, times| {
        mixture_prediction(&case.request.obstacles[i].track, case.sigma, times)
    })
}

/// Prior 1-σ per axis of the mixture oracle's velocity at the last fix (m/s): the
/// battery's speeds are 1-10 m/s where the target meets the path, and an accelerating one
/// may have been faster before.
const MIXTURE_VELOCITY_PRIOR: f64 = 10.0;

/// Prior 1-σ per axis of its acceleration (m/s²): the battery's magnitudes are 0.2-1.5.
const MIXTURE_ACCELERATION_PRIOR: f64 = 1.0;

/// Prior 1-σ of the position at the last fix about that fix (m): uninformative, and the
/// same for every model, so that it cancels from their odds.
const MIXTURE_POSITION_PRIOR: f64 = 1000.0;

/// Turn rates of the mixture's constant-turn components: a coarse grid over 3-15 °/s per
/// sign, refined around the likeliest rate (a rate between grid points misplaces a 1 cm
/// track's turn by metres at 10 s).
const MIXTURE_TURN_RATES: usize = 25;

/// The mixture oracle's prediction (see [`mixture_aware_detour`]) from `track` at noise
/// `sigma`: mean and σ at each of `times`.
pub fn mixture_prediction(track: &[ObservationMsg], sigma: f64, times: &[f64]) -> Vec<(P, f64)> {
    use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
    // A model: the 2×d design at t, the prior variances of its parameters, its prior odds.
    type Design = Box<dyn Fn(f64) -> DMatrix<f64>>;
    let eye = |c: f64| DMatrix::from_row_slice(2, 2, &[c, 0.0, 0.0, c]);
    let block = |parts: Vec<DMatrix<f64>>| {
        let d: usize = parts.iter().map(|m| m.ncols()).sum();
        let mut g = DMatrix::zeros(2, d);
        let mut col = 0;
        for m in parts {
            g.view_mut((0, col), (2, m.ncols())).copy_from(&m);
            col += m.ncols();
        }
        g
    };
    let (p, v, a) = (
        MIXTURE_POSITION_PRIOR.powi(2),
        MIXTURE_VELOCITY_PRIOR.powi(2),
        MIXTURE_ACCELERATION_PRIOR.powi(2),
    );
    let turning = move |w: f64, odds: f64| -> (Design, Vec<f64>, f64) {
        let turn = move |t: f64| {
            let (s, c) = (w * t).sin_cos();
            DMatrix::from_row_slice(2, 2, &[s / w, -(1.0 - c) / w, (1.0 - c) / w, s / w])
        };
        (
            Box::new(move |t| block(vec![eye(1.0), turn(t)])),
            vec![p, p, v, v],
            odds,
        )
    };
    let mut models: Vec<(Design, Vec<f64>, f64)> = vec![
        (Box::new(move |_| eye(1.0)), vec![p, p], 0.2),
        (
            Box::new(move |t| block(vec![eye(1.0), eye(t)])),
            vec![p, p, v, v],
            0.2,
        ),
        (
            Box::new(move |t| block(vec![eye(1.0), eye(t), eye(0.5 * t * t)])),
            vec![p, p, v, v, a, a],
            0.4,
        ),
    ];
    // The turn rate is uniform over ±[lo, hi]; each grid point stands for its spacing.
    let (lo, hi) = (3f64.to_radians(), 15f64.to_radians());
    let step = (hi - lo) / (MIXTURE_TURN_RATES - 1) as f64;
    let density = 0.2 / (2.0 * (hi - lo));
    for sign in [1.0, -1.0] {
        for j in 0..MIXTURE_TURN_RATES {
            models.push(turning(sign * (lo + step * j as f64), density * step));
        }
    }
    let last = track.last().map_or((0.0, 0.0), |o| (o.x, o.y));
    let r = sigma * sigma;
    // A model's posterior mean, covariance and log evidence (constants common to all models
    // dropped).
    let fit = |design: &Design, prior: &[f64]| -> (DVector<f64>, DMatrix<f64>, f64) {
        let d = prior.len();
        let mut mu0 = DVector::zeros(d);
        mu0[0] = last.0;
        mu0[1] = last.1;
        let mut precision =
            DMatrix::from_diagonal(&DVector::from_iterator(d, prior.iter().map(|q| 1.0 / q)));
        let mut b = &precision * &mu0;
        let mut zz = 0.0;
        for o in track {
            let g = design(o.t);
            let z = DVector::from_column_slice(&[o.x, o.y]);
            precision += g.transpose() * &g / r;
            b += g.transpose() * &z / r;
            zz += z.norm_squared() / r;
        }
        let chol = precision
            .cholesky()
            .expect("a posterior precision is positive definite");
        let cov = chol.inverse();
        let mean = &cov * &b;
        let log_det_prior: f64 = prior.iter().map(|q| q.ln()).sum();
        let log_det_precision = 2.0 * chol.l().diagonal().iter().map(|x| x.ln()).sum::<f64>();
        let mu_term: f64 = mu0.iter().zip(prior).map(|(m, q)| m * m / q).sum();
        let evidence = -0.5 * (zz + mu_term - b.dot(&mean) + log_det_prior + log_det_precision);
        (mean, cov, evidence)
    };
    let mut fitted: Vec<(DVector<f64>, DMatrix<f64>, f64)> =
        models.iter().map(|(d, prior, _)| fit(d, prior)).collect();
    // Refine around the likeliest coarse turn rate: 40 points across its two neighbouring
    // spacings replace it, each standing for its own share of the prior.
    let coarse = 3..models.len();
    // The signed rate of coarse turn component `k`: positive rates first.
    let coarse_rate = |k: usize| {
        let j = k - 3;
        let sign = if j < MIXTURE_TURN_RATES { 1.0 } else { -1.0 };
        sign * (lo + step * (j % MIXTURE_TURN_RATES) as f64)
    };
    if let Some(i) = coarse
        .clone()
        .max_by(|&x, &y| fitted[x].2.total_cmp(&fitted[y].2))
    {
        let (sign, centre) = (coarse_rate(i).signum(), coarse_rate(i).abs());
        let (from, to) = ((centre - step).max(lo), (centre + step).min(hi));
        // The coarse points inside the refined span give up their share to it.
        for k in coarse {
            let rate = coarse_rate(k);
            if rate.signum() == sign && (from - 1e-12..=to + 1e-12).contains(&rate.abs()) {
                models[k].2 = 0.0;
            }
        }
        let fine = 40;
        let fine_step = (to - from) / fine as f64;
        for m in 0..fine {
            let w = sign * (from + fine_step * (m as f64 + 0.5));
            let model = turning(w, density * fine_step);
            fitted.push(fit(&model.0, &model.1));
            models.push(model);
        }
    }
    let best = fitted.iter().map(|f| f.2).fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = models
        .iter()
        .zip(&fitted)
        .map(|((_, _, odds), f)| odds * (f.2 - best).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    times
        .iter()
        .map(|&t| {
            let parts: Vec<(f64, Vector2<f64>, Matrix2<f64>)> = models
                .iter()
                .zip(&fitted)
                .zip(&weights)
                .filter(|(_, w)| **w > 1e-12 * total)
                .map(|(((design, _, _), (mean, cov, _)), w)| {
                    let g = design(t);
                    let m = &g * mean;
                    let c = &g * cov * g.transpose();
                    (
                        w / total,
                        Vector2::new(m[0], m[1]),
                        Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]),
                    )
                })
                .collect();
            let mean: Vector2<f64> = parts.iter().map(|(w, m, _)| m * *w).sum();
            let cov: Matrix2<f64> = parts
                .iter()
                .map(|(w, m, c)| (c + (m - mean) * (m - mean).transpose()) * *w)
                .sum();
            let largest = cov.symmetric_eigenvalues().max();
            ((mean.x, mean.y), largest.max(0.0).sqrt())
        })
        .collect()
}

/// Samples (every [`FLY_STEP`]) covering any detour of the grid, `None` when the wind
/// leaves no ground speed.
fn horizon_samples(case: &PlanCase) -> Option<usize> {
    let req = &case.request;
    let wind = req.wind.map_or((0.0, 0.0), |w| (w.x, w.y));
    let path: Vec<P> = req.global_path.iter().map(|p| (p.x, p.y)).collect();
    let total: f64 = path.windows(2).map(|w| norm(sub(w[1], w[0]))).sum();
    let ground = req.uav.speed - norm(wind);
    if ground <= 0.0 {
        return None;
    }
    let t_end = (total + 4.0 * 95.0) / ground + 1.0;
    Some((t_end / FLY_STEP).ceil() as usize + 1)
}

/// The grid search against per-obstacle, per-sample (polygon, required clearance), the end
/// held for `hold_s` after the arrival.
fn margin_aware_detour(
    case: &PlanCase,
    view: &[Vec<(Vec<P>, f64)>],
    hold_s: f64,
) -> Option<Vec<P>> {
    let req = &case.request;
    let wind = req.wind.map_or((0.0, 0.0), |w| (w.x, w.y));
    let clear = |q: P, t: f64| {
        let i = (t / FLY_STEP).round() as usize;
        view.iter().all(|o| {
            let (poly, need) = &o[i.min(o.len() - 1)];
            point_polygon(q, poly) >= need + MODEL_SLACK
        })
    };
    grid_search(case, |pts| {
        let Some(tp) = timed(pts, req.uav.speed, wind) else {
            return false;
        };
        let flown = tp.windows(2).all(|w| {
            let ((a, ta), (b, tb)) = (w[0], w[1]);
            let steps = (((tb - ta) / FLY_STEP).ceil() as usize).max(1);
            (0..=steps).all(|j| {
                let f = j as f64 / steps as f64;
                let q = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
                clear(q, ta + (tb - ta) * f)
            })
        });
        let Some(&(end, arrival)) = tp.last() else {
            return false;
        };
        let held = (0..=(hold_s / FLY_STEP).ceil() as usize)
            .all(|j| clear(end, arrival + (j as f64 * FLY_STEP).min(hold_s)));
        flown && held
    })
}

/// Prior 1-σ per axis (m/s²) of the oracle's acceleration: wider than the battery's, whose
/// accelerations are 0.2-1.5 m/s² in magnitude (0.66 m/s² RMS per axis).
pub const ORACLE_ACCELERATION_PRIOR: f64 = 1.0;

/// A least-squares polynomial fit of a track, per axis, with its exact covariance for
/// equal, known noise and the acceleration prior (the oracle of [`oracle_aware_detour`]).
struct PolyFit {
    /// Coefficients per axis, lowest degree first.
    coef: [Vec<f64>; 2],
    /// (XᵀX)⁻¹ times the noise variance.
    cov: Vec<Vec<f64>>,
}

impl PolyFit {
    fn new(track: &[ObservationMsg], degree: usize, sigma: f64) -> Self {
        let m = degree + 1;
        let basis = |t: f64| (0..m).map(|j| t.powi(j as i32)).collect::<Vec<f64>>();
        let mut xtx = vec![vec![0.0; m]; m];
        let mut xty = [vec![0.0; m], vec![0.0; m]];
        for o in track {
            let b = basis(o.t);
            for r in 0..m {
                for c in 0..m {
                    xtx[r][c] += b[r] * b[c];
                }
                xty[0][r] += b[r] * o.x;
                xty[1][r] += b[r] * o.y;
            }
        }
        if degree == 2 {
            // The coefficient of t² is a/2.
            xtx[2][2] += (sigma / (0.5 * ORACLE_ACCELERATION_PRIOR)).powi(2);
        }
        let inv = invert(&xtx);
        let solve = |y: &[f64]| {
            (0..m)
                .map(|r| (0..m).map(|c| inv[r][c] * y[c]).sum())
                .collect::<Vec<f64>>()
        };
        let coef = [solve(&xty[0]), solve(&xty[1])];
        let cov = inv
            .iter()
            .map(|row| row.iter().map(|v| v * sigma * sigma).collect())
            .collect();
        PolyFit { coef, cov }
    }

    /// Mean position and per-axis standard deviation at `t`.
    fn at(&self, t: f64) -> (P, f64) {
        let m = self.coef[0].len();
        let b: Vec<f64> = (0..m).map(|j| t.powi(j as i32)).collect();
        let dot = |c: &[f64]| c.iter().zip(&b).map(|(c, b)| c * b).sum::<f64>();
        let var: f64 = (0..m)
            .map(|r| (0..m).map(|c| b[r] * self.cov[r][c] * b[c]).sum::<f64>())
            .sum();
        (
            (dot(&self.coef[0]), dot(&self.coef[1])),
            var.max(0.0).sqrt(),
        )
    }
}

/// Prior 1-σ (rad/s) of the oracle's turn rate: the battery's are 3-15 °/s.
pub const ORACLE_TURN_RATE_PRIOR: f64 = 0.2;

/// The constant-turn fit of a track (position, heading and speed at t = 0 and the turn
/// rate), by Gauss-Newton from the true parameters, with its linearised covariance for
/// known noise and the turn-rate prior (the oracle of [`oracle_aware_detour`]).
struct TurnFit {
    theta: [f64; 5],
    cov: Vec<Vec<f64>>,
}

impl TurnFit {
    /// Position at `t` of the constant turn `theta` = (x, y, heading, speed, ω) at t = 0.
    fn position(theta: &[f64; 5], t: f64) -> P {
        let [x, y, h, v, w] = *theta;
        if w.abs() < 1e-9 {
            return (x + v * t * h.cos(), y + v * t * h.sin());
        }
        (
            x + v / w * ((h + w * t).sin() - h.sin()),
            y - v / w * ((h + w * t).cos() - h.cos()),
        )
    }

    /// ∂position/∂theta at `t` by central differences.
    fn jacobian(theta: &[f64; 5], t: f64) -> [[f64; 5]; 2] {
        let mut j = [[0.0; 5]; 2];
        for k in 0..5 {
            let e = 1e-6 * (1.0 + theta[k].abs());
            let (mut hi, mut lo) = (*theta, *theta);
            hi[k] += e;
            lo[k] -= e;
            let (a, b) = (Self::position(&hi, t), Self::position(&lo, t));
            j[0][k] = (a.0 - b.0) / (2.0 * e);
            j[1][k] = (a.1 - b.1) / (2.0 * e);
        }
        j
    }

    fn new(track: &[ObservationMsg], truth: &Truth, sigma: f64) -> Self {
        let p = truth.position(0.0);
        let v = truth.v0;
        let h0 = v.1.atan2(v.0);
        let mut theta = [p.0, p.1, h0, norm(v), truth.omega];
        let prior = (sigma / ORACLE_TURN_RATE_PRIOR).powi(2);
        let mut normal = vec![vec![0.0; 5]; 5];
        for _ in 0..20 {
            normal = vec![vec![0.0; 5]; 5];
            let mut rhs = [0.0; 5];
            for o in track {
                let f = Self::position(&theta, o.t);
                let j = Self::jacobian(&theta, o.t);
                let r = [o.x - f.0, o.y - f.1];
                for a in 0..5 {
                    for b in 0..5 {
                        normal[a][b] += j[0][a] * j[0][b] + j[1][a] * j[1][b];
                    }
                    rhs[a] += j[0][a] * r[0] + j[1][a] * r[1];
                }
            }
            normal[4][4] += prior;
            rhs[4] -= prior * theta[4];
            let inv = invert(&normal);
            let mut step = 0.0;
            for a in 0..5 {
                let d: f64 = (0..5).map(|b| inv[a][b] * rhs[b]).sum();
                theta[a] += d;
                step += d * d;
            }
            if step < 1e-20 {
                break;
            }
        }
        let cov = invert(&normal)
            .iter()
            .map(|row| row.iter().map(|v| v * sigma * sigma).collect())
            .collect();
        TurnFit { theta, cov }
    }

    /// Mean position and the larger per-axis standard deviation at `t`.
    fn at(&self, t: f64) -> (P, f64) {
        let j = Self::jacobian(&self.theta, t);
        let mut c = [[0.0; 2]; 2];
        for (r, jr) in j.iter().enumerate() {
            for (s, js) in j.iter().enumerate() {
                c[r][s] = (0..5)
                    .map(|a| (0..5).map(|b| jr[a] * self.cov[a][b] * js[b]).sum::<f64>())
                    .sum();
            }
        }
        let (tr, det) = (c[0][0] + c[1][1], c[0][0] * c[1][1] - c[0][1] * c[1][0]);
        let largest = 0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt();
        (Self::position(&self.theta, t), largest.max(0.0).sqrt())
    }
}

/// The inverse of a small symmetric positive-definite matrix (the oracles' normal
/// equations, regularised by their priors).
fn invert(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    let inverse = nalgebra::DMatrix::from_fn(n, n, |r, c| a[r][c])
        .cholesky()
        .expect("normal equations with a prior are positive definite")
        .inverse();
    (0..n)
        .map(|r| (0..n).map(|c| inverse[(r, c)]).collect())
        .collect()
}

/// The global path if `safe`, else the first grid detour that is.
fn grid_search(case: &PlanCase, safe: impl Fn(&[P]) -> bool) -> Option<Vec<P>> {
    let req = &case.request;
    let path: Vec<P> = req.global_path.iter().map(|p| (p.x, p.y)).collect();
    let total: f64 = path.windows(2).map(|w| norm(sub(w[1], w[0]))).sum();
    if safe(&path) {
        return Some(path);
    }
    let offsets = [4.0, 8.0, 12.0, 18.0, 25.0, 35.0, 50.0, 70.0, 95.0];
    let fractions: Vec<f64> = (0..=20).map(|i| f64::from(i) / 20.0).collect();
    for &d in &offsets {
        for sign in [1.0, -1.0] {
            for (i, &f1) in fractions.iter().enumerate() {
                for &f2 in &fractions[i..] {
                    let candidate = offset_path(&path, total, f1 * total, f2 * total, sign * d);
                    if safe(&candidate) {
                        return Some(candidate);
                    }
                }
            }
        }
    }
    None
}

/// `path` with the stretch between arc lengths s1 and s2 replaced by its two ends offset by
/// `d` to the left of the local direction.
fn offset_path(path: &[P], total: f64, s1: f64, s2: f64, d: f64) -> Vec<P> {
    let normal_at = |s: f64| {
        let mut left = s.min(total - 1e-9);
        for w in path.windows(2) {
            let v = sub(w[1], w[0]);
            let l = norm(v);
            if left <= l {
                return (-v.1 / l, v.0 / l);
            }
            left -= l;
        }
        (0.0, 1.0)
    };
    let shift = |s: f64| {
        let p = point_at(path, s);
        let n = normal_at(s);
        (p.0 + n.0 * d, p.1 + n.1 * d)
    };
    let mut out = vec![path[0]];
    let mut arc = 0.0;
    let mut placed = false;
    for w in path.windows(2) {
        let l = norm(sub(w[1], w[0]));
        if !placed && arc + l >= s1 {
            out.push(shift(s1));
            out.push(shift(s2));
            placed = true;
        }
        arc += l;
        if placed && arc > s2 {
            out.push(w[1]);
        }
    }
    if out.last() != path.last() {
        out.push(path[path.len() - 1]);
    }
    out
}

/// The flown clearance (as [`flown_clearance`]) of a path of the grid search, flown at the
/// UAV's speed in the case's wind; `None` when it cannot be flown.
pub fn detour_clearance(case: &PlanCase, path: &[P]) -> Option<f64> {
    let req = &case.request;
    let wind = req.wind.map_or((0.0, 0.0), |w| (w.x, w.y));
    timed(path, req.uav.speed, wind).map(|tp| flown_clearance(&tp, &case.truths, &case.shapes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_far_tier_keeps_the_one_sided_normal_quantile_of_the_budget() {
        // Tables: erfc(1) = 0.157 299 2, erfc(0.5) = 0.479 500 1; Φ⁻¹(0.999) = 3.090 232,
        // Φ⁻¹(0.99) = 2.326 348.
        assert!((erfc(1.0) - 0.157_299_2).abs() < 1e-6);
        assert!((erfc(-0.5) - (2.0 - 0.479_500_1)).abs() < 1e-6);
        assert!((upper_tail_z(1e-3) - 3.090_232).abs() < 1e-4);
        assert!((upper_tail_z(1e-2) - 2.326_348).abs() < 1e-4);
        let rule = OracleRule {
            hard_s: 3.0,
            hold_s: 10.0,
            max_risk: 1e-3,
        };
        // Within the hard horizon k·σ of the moment, beyond it z·σ of the hard horizon.
        let z = rule.far_z();
        assert_eq!(rule.need(5.0, 2.0, z, 2.0, 1.5, 4.0), 8.0);
        assert!((rule.need(5.0, 2.0, z, 20.0, 99.0, 4.0) - (5.0 + 4.0 * 3.090_232)).abs() < 1e-3);
        let single = OracleRule::SINGLE;
        assert_eq!(single.need(5.0, 2.0, single.far_z(), 1e6, 3.0, 0.0), 11.0);
    }
}
