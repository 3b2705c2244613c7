//! Obstacles with known motion and the cases drawn from them: tracks for prediction,
//! plans with their true motion, and the true clearance a flown path keeps.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use veer_core::model::{
    ObservationMsg, ObstacleMsg, PathPointMsg, PlanRequest, PlannerMsg, PointMsg, PredictRequest,
    TrackingMsg, UavMsg,
};

use crate::{P, convex_polygon, norm, pts, segment_polygon, star_polygon, sub};

/// How an obstacle really moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// Does not move.
    Static,
    /// Constant velocity.
    Straight,
    /// Constant acceleration along the heading.
    Accelerating,
    /// Constant speed and turn rate.
    Turning,
    /// Constant acceleration across the heading (the path bends and the speed changes).
    OffHeading,
}

/// Every kind, in table order.
pub const KINDS: [Kind; 5] = [
    Kind::Static,
    Kind::Straight,
    Kind::Accelerating,
    Kind::Turning,
    Kind::OffHeading,
];

/// Sensor noise levels (1-σ per axis, m): survey-grade, then radar, ADS-B and Remote ID.
pub const NOISE_LEVELS: [f64; 4] = [0.01, 0.3, 1.0, 3.0];

/// Prediction horizons of the coverage table (s after the last fix).
pub const HORIZONS: [f64; 4] = [1.0, 5.0, 10.0, 20.0];

/// What the caller tells veer about the noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Told {
    /// Nothing: veer must estimate it.
    Nothing,
    /// Once for the whole request, as `tracking.measurement_noise`.
    Request,
    /// `sigma` on every fix.
    PerFix,
}

/// A known motion: position and heading at any time.
#[derive(Debug, Clone, Copy)]
pub struct Truth {
    /// Which kind of motion.
    pub kind: Kind,
    /// Position at t = 0.
    pub p0: P,
    /// Velocity at t = 0.
    pub v0: P,
    /// Constant acceleration (world frame) for `Accelerating` and `OffHeading`.
    pub a: P,
    /// Turn rate for `Turning`.
    pub omega: f64,
}

impl Truth {
    /// The true reference-point position at `t`.
    pub fn position(&self, t: f64) -> P {
        match self.kind {
            Kind::Static => self.p0,
            Kind::Straight => (self.p0.0 + self.v0.0 * t, self.p0.1 + self.v0.1 * t),
            Kind::Accelerating | Kind::OffHeading => (
                self.p0.0 + self.v0.0 * t + 0.5 * self.a.0 * t * t,
                self.p0.1 + self.v0.1 * t + 0.5 * self.a.1 * t * t,
            ),
            Kind::Turning => {
                let v = norm(self.v0);
                let h = self.v0.1.atan2(self.v0.0);
                let w = self.omega;
                (
                    self.p0.0 + v / w * ((h + w * t).sin() - h.sin()),
                    self.p0.1 - v / w * ((h + w * t).cos() - h.cos()),
                )
            }
        }
    }

    /// The true heading at `t`: the velocity's direction, 0 when static. A target
    /// accelerating along a line keeps its heading even when it slows through zero and
    /// backs up (as a multirotor does): its polygon never flips.
    pub fn heading(&self, t: f64) -> f64 {
        let v = match self.kind {
            Kind::Static => return 0.0,
            Kind::Straight | Kind::Accelerating => self.v0,
            Kind::OffHeading => (self.v0.0 + self.a.0 * t, self.v0.1 + self.a.1 * t),
            Kind::Turning => {
                let h = self.v0.1.atan2(self.v0.0) + self.omega * t;
                return h;
            }
        };
        v.1.atan2(v.0)
    }

    /// The world polygon at `t` for `shape` given relative to the reference point at the
    /// heading of the last fix (t = 0).
    pub fn polygon(&self, shape: &[P], t: f64) -> Vec<P> {
        let turn = self.heading(t) - self.heading(0.0);
        let (s, c) = turn.sin_cos();
        let p = self.position(t);
        shape
            .iter()
            .map(|v| (p.0 + c * v.0 - s * v.1, p.1 + s * v.0 + c * v.1))
            .collect()
    }

    /// `q` in the obstacle's body frame at `t` (where its polygon is `shape`).
    fn in_body_frame(&self, q: P, t: f64) -> P {
        let turn = self.heading(t) - self.heading(0.0);
        let (s, c) = (-turn).sin_cos();
        let d = sub(q, self.position(t));
        (c * d.0 - s * d.1, s * d.0 + c * d.1)
    }
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// A random motion of `kind` passing through `at` at time `t_at`, with speed `speed`
/// then.
pub fn motion(rng: &mut ChaCha8Rng, kind: Kind, at: P, t_at: f64, speed: f64) -> Truth {
    let h = uniform(rng, 0.0, std::f64::consts::TAU);
    let dir = (h.cos(), h.sin());
    let v_at = (speed * dir.0, speed * dir.1);
    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
    let (a, omega) = match kind {
        Kind::Static | Kind::Straight => ((0.0, 0.0), 0.0),
        Kind::Accelerating => {
            let mag = sign * uniform(rng, 0.2, 1.5);
            ((mag * dir.0, mag * dir.1), 0.0)
        }
        Kind::OffHeading => {
            let mag = uniform(rng, 0.2, 1.5);
            let ang = h + sign * uniform(rng, 0.5, 2.6);
            ((mag * ang.cos(), mag * ang.sin()), 0.0)
        }
        Kind::Turning => ((0.0, 0.0), sign * uniform(rng, 3.0, 15.0).to_radians()),
    };
    // Velocity at 0 from the velocity at t_at.
    let (v0, p0) = match kind {
        Kind::Static => ((0.0, 0.0), at),
        Kind::Straight => (v_at, (at.0 - v_at.0 * t_at, at.1 - v_at.1 * t_at)),
        Kind::Accelerating | Kind::OffHeading => {
            let v0 = (v_at.0 - a.0 * t_at, v_at.1 - a.1 * t_at);
            (
                v0,
                (
                    at.0 - v0.0 * t_at - 0.5 * a.0 * t_at * t_at,
                    at.1 - v0.1 * t_at - 0.5 * a.1 * t_at * t_at,
                ),
            )
        }
        Kind::Turning => {
            let h0 = h - omega * t_at;
            let v0 = (speed * h0.cos(), speed * h0.sin());
            let probe = Truth {
                kind,
                p0: (0.0, 0.0),
                v0,
                a,
                omega,
            };
            let d = probe.position(t_at);
            (v0, (at.0 - d.0, at.1 - d.1))
        }
    };
    Truth {
        kind,
        p0,
        v0,
        a,
        omega,
    }
}

/// A track of `n` fixes, `dt` apart, the last at t = 0, with Gaussian noise `sigma`.
pub fn observe(
    rng: &mut ChaCha8Rng,
    truth: &Truth,
    n: usize,
    dt: f64,
    sigma: f64,
    told: Told,
) -> Vec<ObservationMsg> {
    (0..n)
        .map(|i| {
            let t = -((n - 1 - i) as f64) * dt;
            let p = truth.position(t);
            ObservationMsg {
                t,
                x: p.0 + sigma * gauss(rng),
                y: p.1 + sigma * gauss(rng),
                sigma: (told == Told::PerFix).then_some(sigma),
                velocity: None,
            }
        })
        .collect()
}

fn told(rng: &mut ChaCha8Rng) -> Told {
    match rng.random_range(0..4) {
        0 | 1 => Told::Nothing,
        2 => Told::Request,
        _ => Told::PerFix,
    }
}

fn tracking(told: Told, sigma: f64) -> Option<TrackingMsg> {
    (told == Told::Request).then(|| TrackingMsg {
        measurement_noise: Some(sigma * sigma),
        ..TrackingMsg::default()
    })
}

/// One prediction case: a track and its truth.
#[derive(Debug, Clone)]
pub struct TrackCase {
    /// The true motion.
    pub truth: Truth,
    /// The fixes' noise, metres.
    pub sigma: f64,
    /// What the request tells veer of that noise.
    pub told: Told,
    /// The prediction request veer is asked.
    pub request: PredictRequest,
}

/// A random prediction case of `kind` at noise `sigma`.
pub fn track_case(seed: u64, kind: Kind, sigma: f64) -> TrackCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let speed = uniform(&mut rng, 2.0, 15.0);
    let truth = motion(&mut rng, kind, (0.0, 0.0), 0.0, speed);
    let n = rng.random_range(4..=10);
    let dt = uniform(&mut rng, 0.5, 1.0);
    let told = told(&mut rng);
    let track = observe(&mut rng, &truth, n, dt, sigma, told);
    let request = PredictRequest {
        obstacles: vec![ObstacleMsg {
            id: Some("target".into()),
            polygon: pts(&convex_polygon((0.0, 0.0), 2.0, 1.0, 6, 0.0)),
            track,
            motion: None,
            ..ObstacleMsg::default()
        }],
        tracking: tracking(told, sigma),
        times: HORIZONS.to_vec(),
    };
    TrackCase {
        truth,
        sigma,
        told,
        request,
    }
}

/// One row of the coverage table.
#[derive(Debug, Clone, Copy, Default)]
pub struct Coverage {
    /// Predictions judged.
    pub count: usize,
    /// Of those, how many had the truth inside the k·σ circle.
    pub inside: usize,
    /// Σ of squared position errors.
    pub sum_err2: f64,
    /// Σ of σ² (per axis).
    pub sum_sigma2: f64,
}

impl Coverage {
    /// Adds one prediction: error vector length `err`, predicted σ `sigma`, margin `k`.
    pub fn add(&mut self, err: f64, sigma: f64, k: f64) {
        self.count += 1;
        self.inside += usize::from(err <= k * sigma);
        self.sum_err2 += err * err;
        self.sum_sigma2 += sigma * sigma;
    }

    /// Fraction of true positions within k·σ.
    pub fn fraction(&self) -> f64 {
        self.inside as f64 / self.count.max(1) as f64
    }

    /// RMS σ over the per-axis RMS error (1 when calibrated, for isotropic errors).
    pub fn ratio(&self) -> f64 {
        (self.sum_sigma2 / (self.sum_err2 / 2.0)).sqrt()
    }
}

/// The k of the coverage table: σ is calibrated against the 2σ circle's nominal 86.5 %,
/// whatever k the planner keeps.
pub const COVERAGE_K: f64 = 2.0;

/// Nominal 2-D coverage of a circle of k standard deviations: 1 − e^(−k²/2).
pub fn nominal(k: f64) -> f64 {
    1.0 - (-0.5 * k * k).exp()
}

/// A planning case: a request and the true motion of each obstacle (same order).
#[derive(Debug, Clone)]
pub struct PlanCase {
    /// The plan request veer is asked.
    pub request: PlanRequest,
    /// Each obstacle's true motion.
    pub truths: Vec<Truth>,
    /// Each obstacle's outline about its reference point.
    pub shapes: Vec<Vec<P>>,
    /// Each obstacle's kind of motion.
    pub kinds: Vec<Kind>,
    /// The fixes' noise, metres.
    pub sigma: f64,
}

/// A random planning case: a straight or bent 80-140 m global path flown at 6-14 m/s,
/// 1-3 obstacles of 2-8 m that meet the path near when the UAV gets there (1.7-19 s
/// ahead: tactical avoidance, not a forecast), noisy tracks.
pub fn plan_case(seed: u64) -> PlanCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let length = uniform(&mut rng, 80.0, 140.0);
    let bent = rng.random::<bool>();
    let path: Vec<P> = if bent {
        let k = uniform(&mut rng, -0.5, 0.5) * length;
        vec![(0.0, 0.0), (0.5 * length, k), (length, 0.0)]
    } else {
        vec![(0.0, 0.0), (length, 0.0)]
    };
    let speed = uniform(&mut rng, 6.0, 14.0);
    let safety = uniform(&mut rng, 2.0, 5.0);
    let wind = rng
        .random_bool(0.3)
        .then(|| (uniform(&mut rng, -2.0, 2.0), uniform(&mut rng, -2.0, 2.0)));
    let sigma = NOISE_LEVELS[rng.random_range(0..NOISE_LEVELS.len())];
    let told = told(&mut rng);
    let count = rng.random_range(1..=3);
    let total: f64 = path.windows(2).map(|w| norm(sub(w[1], w[0]))).sum();
    let mut obstacles = Vec::new();
    let (mut truths, mut shapes, mut kinds) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..count {
        let kind = KINDS[rng.random_range(0..KINDS.len())];
        // Where and when it meets the path (ignoring wind: close enough to threaten).
        let s = uniform(&mut rng, 0.3, 0.8) * total;
        let at = point_at(&path, s);
        let at = (
            at.0 + uniform(&mut rng, -4.0, 4.0),
            at.1 + uniform(&mut rng, -4.0, 4.0),
        );
        let t_meet = s / speed;
        let obstacle_speed = uniform(&mut rng, 1.0, 10.0);
        let truth = motion(&mut rng, kind, at, t_meet, obstacle_speed);
        let size = uniform(&mut rng, 2.0, 8.0);
        let shape = if rng.random::<bool>() {
            convex_polygon(
                (0.0, 0.0),
                size,
                size * uniform(&mut rng, 0.4, 1.0),
                rng.random_range(3..8),
                uniform(&mut rng, 0.0, 6.3),
            )
        } else {
            star_polygon(
                (0.0, 0.0),
                size,
                size * 0.5,
                rng.random_range(3..6),
                uniform(&mut rng, 0.0, 6.3),
            )
        };
        let n = rng.random_range(4..=10);
        let dt = uniform(&mut rng, 0.5, 1.0);
        let track = observe(&mut rng, &truth, n, dt, sigma, told);
        obstacles.push(ObstacleMsg {
            id: Some(format!("o{i}")),
            polygon: pts(&shape),
            track,
            motion: None,
            ..ObstacleMsg::default()
        });
        truths.push(truth);
        shapes.push(shape);
        kinds.push(kind);
    }
    let request = PlanRequest {
        global_path: pts(&path),
        obstacles,
        wind: wind.map(|w| PointMsg { x: w.0, y: w.1 }),
        uav: UavMsg {
            speed,
            safety_distance: safety,
            start_time: None,
            max_turn_deg: None,
            min_waypoint_spacing_m: None,
        },
        tracking: tracking(told, sigma),
        previous_plan: None,
        planner: Some(PlannerMsg {
            seed: Some(seed),
            ..PlannerMsg::default()
        }),
    };
    PlanCase {
        request,
        truths,
        shapes,
        kinds,
        sigma,
    }
}

pub(crate) fn point_at(path: &[P], s: f64) -> P {
    let mut left = s;
    for w in path.windows(2) {
        let l = norm(sub(w[1], w[0]));
        if left <= l {
            let f = left / l;
            return (
                w[0].0 + (w[1].0 - w[0].0) * f,
                w[0].1 + (w[1].1 - w[0].1) * f,
            );
        }
        left -= l;
    }
    path[path.len() - 1]
}

/// The timed path of an answer up to `t_end`, cut there, for [`flown_clearance`].
#[must_use]
pub fn flown_until(path: &[PathPointMsg], t_end: f64) -> Vec<(P, f64)> {
    let mut out: Vec<(P, f64)> = Vec::new();
    for w in path.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if out.is_empty() {
            out.push(((a.x, a.y), a.t));
        }
        if b.t <= t_end {
            out.push(((b.x, b.y), b.t));
        } else {
            if a.t < t_end {
                let u = (t_end - a.t) / (b.t - a.t);
                out.push(((a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)), t_end));
            }
            break;
        }
    }
    out
}

/// Time step of the flown check.
pub(crate) const FLY_STEP: f64 = 0.05;

/// The smallest distance between the UAV flying the timed path and any true obstacle
/// (0 when it touches or enters one). Between samples 0.05 s apart both move linearly, so
/// the UAV's motion in the obstacle's body frame is a segment whose distance to the polygon
/// is exact.
pub fn flown_clearance(path: &[(P, f64)], truths: &[Truth], shapes: &[Vec<P>]) -> f64 {
    let mut best = f64::INFINITY;
    for w in path.windows(2) {
        let ((a, ta), (b, tb)) = (w[0], w[1]);
        let steps = (((tb - ta) / FLY_STEP).ceil() as usize).max(1);
        let at = |k: usize| {
            let f = k as f64 / steps as f64;
            (
                (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f),
                ta + (tb - ta) * f,
            )
        };
        for (truth, shape) in truths.iter().zip(shapes) {
            let mut prev = {
                let (q, t) = at(0);
                truth.in_body_frame(q, t)
            };
            for k in 1..=steps {
                let (q, t) = at(k);
                let cur = truth.in_body_frame(q, t);
                best = best.min(segment_polygon(prev, cur, shape));
                prev = cur;
            }
        }
    }
    best
}

/// The path flown at airspeed `speed` in `wind`: arrival time at each point from t = 0
/// (ground speed along each leg from the wind triangle). `None` when the wind is too strong.
pub fn timed(points: &[P], speed: f64, wind: P) -> Option<Vec<(P, f64)>> {
    let mut t = 0.0;
    let mut out = vec![(points[0], 0.0)];
    for w in points.windows(2) {
        let d = sub(w[1], w[0]);
        let l = norm(d);
        if l > 0.0 {
            let u = (d.0 / l, d.1 / l);
            let along = wind.0 * u.0 + wind.1 * u.1;
            let across = wind.0 * u.1 - wind.1 * u.0;
            let g = along + (speed * speed - across * across).max(0.0).sqrt();
            if g <= 1e-6 {
                return None;
            }
            t += l / g;
        }
        out.push((w[1], t));
    }
    Some(out)
}
