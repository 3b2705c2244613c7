//! Request validation (DESIGN §6.3): every field checked, every violation named by its path
//! (`obstacles[2].track[5].t`), then converted into domain types. Nothing here panics on
//! any input.

use std::time::Duration;

use crate::geometry::{Polygon, polyline_length};
use crate::math::{COORD_LIMIT, LENGTH_EPS, Real, TimeWindow, Vec2};
use crate::model::{
    EncodingMsg, MotionMsg, ObstacleMsg, OnDeadlineMsg, PlanRequest, PlannerMsg, PointMsg,
    PredictRequest, PresetMsg, SourceMsg, TrackingMsg,
};
use crate::planning::{
    DEFAULT_COMMIT_HORIZON_S, DEFAULT_HARD_HORIZON_S, DEFAULT_HOLD_AFTER_ARRIVAL_S,
    DEFAULT_MAX_RISK, DEFAULT_MAX_TURN_DEG, DEFAULT_MIN_WAYPOINT_SPACING_M, DEFAULT_SWITCH_MARGIN,
    DEFAULT_TIME_BUDGET_MS, DEFAULT_WAYPOINTS, Encoding, Flight, GaParams, MAX_COMMIT_HORIZON_S,
    MAX_HARD_HORIZON_S, MAX_WAYPOINT_SPACING_M, OnDeadline, PlanInput, PlannerParams, Source,
};
use crate::prediction::{
    Intent, IntentSigma, Motion, Observation, ObstacleInput, Track, TrackingParams,
};

/// Bounds on request sizes; the service may configure them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Obstacles per request.
    pub max_obstacles: usize,
    /// Vertices per polygon.
    pub max_vertices: usize,
    /// Observations per track.
    pub max_track: usize,
    /// Global path waypoints.
    pub max_path: usize,
    /// GA generations.
    pub max_generations: u32,
    /// GA population.
    pub max_population: u32,
    /// Interior waypoints per local path.
    pub max_waypoints: u32,
    /// Simulated-annealing iterations.
    pub max_sa_iterations: u32,
    /// Time budget, ms.
    pub max_time_budget_ms: u64,
    /// Prediction times per predict request.
    pub max_times: usize,
    /// UAVs per fleet request.
    pub max_fleet: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_obstacles: 256,
            max_vertices: 1024,
            max_track: 10_000,
            max_path: 10_000,
            max_generations: 100_000,
            max_population: 2_000,
            max_waypoints: 16,
            max_sa_iterations: 100_000,
            max_time_budget_ms: 600_000,
            max_times: 10_000,
            max_fleet: 500,
        }
    }
}

/// Times must stay within this many seconds of 0 (about 30 years).
pub const TIME_LIMIT: Real = 1.0e9;
/// Slowest airspeed a UAV is planned at, m/s: below it a mission's times leave any scale a
/// plan is read at (and at 5e-324 m/s they are not even finite).
pub const MIN_SPEED: Real = 0.01;
/// Fastest airspeed, m/s.
pub const MAX_SPEED: Real = 1.0e4;
/// Largest per-observation sigma (m): a fix worse than 10 km says nothing about an obstacle.
pub const MAX_SIGMA: Real = 1.0e4;
/// Smallest σ of a reported velocity (m/s): a smaller one is taken as this, so that its
/// inverse stays finite.
pub const MIN_VELOCITY_SIGMA: Real = 1.0e-4;

/// One invalid field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldViolation {
    /// Path of the field, e.g. `obstacles[2].polygon`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

/// A request that failed validation, with every violation found (at most [`MAX_VIOLATIONS`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid request: {}", summary(.violations))]
pub struct ValidationError {
    /// The violations.
    pub violations: Vec<FieldViolation>,
}

impl ValidationError {
    /// The error of one invalid field.
    pub fn single(field: impl Into<String>, message: impl Into<String>) -> Self {
        ValidationError {
            violations: vec![FieldViolation {
                field: field.into(),
                message: message.into(),
            }],
        }
    }
}

fn summary(v: &[FieldViolation]) -> String {
    v.iter()
        .map(|f| format!("{}: {}", f.field, f.message))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Reporting stops after this many violations so a huge bad array cannot make a huge answer.
pub const MAX_VIOLATIONS: usize = 50;

/// The violations found in one request, in the order found: at most [`MAX_VIOLATIONS`]
/// kept, every failure counted.
#[derive(Debug, Default)]
pub struct Violations {
    kept: Vec<FieldViolation>,
    failures: usize,
}

impl Violations {
    /// Records that `field` is invalid, and why.
    pub fn fail(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.failures += 1;
        if self.kept.len() < MAX_VIOLATIONS {
            self.kept.push(FieldViolation {
                field: field.into(),
                message: message.into(),
            });
        }
    }

    /// The same, unless this very violation was recorded already (a fleet names a field
    /// its UAVs share once, not once per UAV).
    pub fn fail_once(&mut self, field: String, message: String) {
        if !self
            .kept
            .iter()
            .any(|v| v.field == field && v.message == message)
        {
            self.fail(field, message);
        }
    }

    /// Every failure so far, also those past the cap: "did this part fail?" is asked of
    /// this count, never of the capped list.
    #[must_use]
    pub fn failures(&self) -> usize {
        self.failures
    }

    /// Whether nothing failed.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.failures == 0
    }

    /// The error for what was found (empty if nothing was).
    #[must_use]
    pub fn into_error(self) -> ValidationError {
        ValidationError {
            violations: self.kept,
        }
    }

    /// `value` when nothing failed.
    ///
    /// # Errors
    /// The violations found.
    pub fn finish<T>(self, value: T) -> Result<T, ValidationError> {
        if self.is_empty() {
            Ok(value)
        } else {
            Err(self.into_error())
        }
    }
}

/// The request's checks, each recording what it finds.
#[derive(Default)]
struct Checker {
    found: Violations,
}

impl Checker {
    fn fail(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.found.fail(field, message);
    }

    /// A finite number within [lo, hi]; returns it for convenience.
    fn number(&mut self, field: &str, v: Real, lo: Real, hi: Real) -> Real {
        if !v.is_finite() {
            self.fail(field, "must be a finite number");
        } else if v < lo || v > hi {
            self.fail(field, format!("must be within [{lo}, {hi}], got {v}"));
        }
        v
    }

    fn positive(&mut self, field: &str, v: Real, hi: Real) -> Real {
        if !v.is_finite() {
            self.fail(field, "must be a finite number");
        } else if v <= 0.0 || v > hi {
            self.fail(field, format!("must be > 0 and ≤ {hi}, got {v}"));
        }
        v
    }

    fn point(&mut self, field: &str, p: &PointMsg) -> Vec2 {
        self.number(&format!("{field}.x"), p.x, -COORD_LIMIT, COORD_LIMIT);
        self.number(&format!("{field}.y"), p.y, -COORD_LIMIT, COORD_LIMIT);
        Vec2::new(p.x, p.y)
    }

    fn count(&mut self, field: &str, n: usize, lo: usize, hi: usize) -> bool {
        if n < lo || n > hi {
            self.fail(
                field,
                format!("must have between {lo} and {hi} elements, got {n}"),
            );
            return false;
        }
        true
    }

    fn integer(&mut self, field: &str, v: u64, lo: u64, hi: u64) {
        if v < lo || v > hi {
            self.fail(field, format!("must be within [{lo}, {hi}], got {v}"));
        }
    }

    fn finish<T>(self, value: T) -> Result<T, ValidationError> {
        self.found.finish(value)
    }
}

fn tracking(c: &mut Checker, t: Option<&TrackingMsg>) -> TrackingParams {
    let d = TrackingParams::default();
    let t = t.copied().unwrap_or_default();
    TrackingParams {
        process_noise: t
            .process_noise
            .map(|v| c.number("tracking.process_noise", v, 0.0, 1e6)),
        measurement_noise: t
            .measurement_noise
            .map(|v| c.positive("tracking.measurement_noise", v, 1e6)),
        initial_velocity_variance: t
            .initial_velocity_variance
            .map(|v| c.positive("tracking.initial_velocity_variance", v, 1e6)),
        confidence: t.confidence.map_or(d.confidence, |v| {
            c.number("tracking.confidence", v, 0.0, 10.0)
        }),
    }
}

fn obstacles(c: &mut Checker, list: &[ObstacleMsg], limits: &Limits) -> Vec<ObstacleInput> {
    let mut out = Vec::with_capacity(list.len());
    if !c.count("obstacles", list.len(), 0, limits.max_obstacles) {
        return out;
    }
    for (i, o) in list.iter().enumerate() {
        let field = format!("obstacles[{i}]");
        let id = o.id.clone().unwrap_or_else(|| format!("obstacle-{i}"));
        if id.is_empty() || id.len() > 128 {
            c.fail(format!("{field}.id"), "must be 1 to 128 bytes");
        } else if out.iter().any(|p: &ObstacleInput| p.id == id) {
            c.fail(format!("{field}.id"), format!("duplicate id {id:?}"));
        }
        let mut polygon = None;
        if c.count(
            &format!("{field}.polygon"),
            o.polygon.len(),
            3,
            limits.max_vertices,
        ) {
            let before = c.found.failures();
            let pts: Vec<Vec2> = o
                .polygon
                .iter()
                .enumerate()
                .map(|(j, p)| c.point(&format!("{field}.polygon[{j}]"), p))
                .collect();
            if c.found.failures() == before {
                match Polygon::new(&pts) {
                    Ok(p) => polygon = Some(p),
                    Err(e) => c.fail(format!("{field}.polygon"), e.to_string()),
                }
            }
        }
        let mut track = Track::default();
        if c.count(
            &format!("{field}.track"),
            o.track.len(),
            0,
            limits.max_track,
        ) {
            let before = c.found.failures();
            let mut obs = Vec::with_capacity(o.track.len());
            for (j, ob) in o.track.iter().enumerate() {
                let f = format!("{field}.track[{j}]");
                c.number(&format!("{f}.t"), ob.t, -TIME_LIMIT, TIME_LIMIT);
                c.point(&f, &PointMsg { x: ob.x, y: ob.y });
                if j > 0
                    && ob.t.is_finite()
                    && o.track[j - 1].t.is_finite()
                    && ob.t <= o.track[j - 1].t
                {
                    c.fail(format!("{f}.t"), "observation times must strictly increase");
                }
                let sigma = ob
                    .sigma
                    .map(|v| c.positive(&format!("{f}.sigma"), v, MAX_SIGMA));
                let velocity = ob.velocity.map(|v| {
                    c.number(&format!("{f}.velocity.x"), v.x, -MAX_SPEED, MAX_SPEED);
                    c.number(&format!("{f}.velocity.y"), v.y, -MAX_SPEED, MAX_SPEED);
                    let s = c.positive(&format!("{f}.velocity.sigma"), v.sigma, MAX_SPEED);
                    (Vec2::new(v.x, v.y), s.max(MIN_VELOCITY_SIGMA))
                });
                obs.push(Observation {
                    t: ob.t,
                    position: Vec2::new(ob.x, ob.y),
                    sigma,
                    velocity,
                });
            }
            if c.found.failures() == before {
                match Track::new(obs) {
                    Ok(t) => track = t,
                    Err(e) => c.fail(format!("{field}.track"), e.to_string()),
                }
            }
        }
        let motion = match o.motion.unwrap_or_default() {
            MotionMsg::Auto => Motion::Auto,
            MotionMsg::Static => Motion::Static,
            MotionMsg::Linear => Motion::Linear,
            MotionMsg::Maneuvering => Motion::Maneuvering,
        };
        let intent = intent(c, &field, o, limits);
        if intent.is_some() && motion != Motion::Auto {
            c.fail(
                format!("{field}.motion"),
                "an obstacle with an intent moves along it: leave motion out",
            );
        } else if matches!(motion, Motion::Linear | Motion::Maneuvering) && o.track.len() < 2 {
            c.fail(
                format!("{field}.motion"),
                "a moving model needs a track of at least 2 observations",
            );
        }
        let window = o.time_window.map(|w| {
            let f = format!("{field}.time_window");
            if !o.track.is_empty() || intent.is_some() || motion != Motion::Auto {
                c.fail(
                    &f,
                    "only a static polygon comes and goes: leave out `track`, `intent` and `motion`",
                );
            }
            let start = c.number(&format!("{f}.start"), w.start, -TIME_LIMIT, TIME_LIMIT);
            let end = c.number(&format!("{f}.end"), w.end, -TIME_LIMIT, TIME_LIMIT);
            if end < start {
                c.fail(format!("{f}.end"), format!("must not be before `start` ({start})"));
            }
            TimeWindow { start, end }
        });
        let clearance = o.clearance_m.map_or(0.0, |m| {
            let f = format!("{field}.clearance_m");
            if !o.track.is_empty() || intent.is_some() || motion != Motion::Auto {
                c.fail(
                    &f,
                    "only a static polygon asks for more clearance: leave out `track`, `intent` and `motion`",
                );
            }
            c.number(&f, m, 0.0, MAX_SIGMA)
        });
        if let Some(polygon) = polygon {
            out.push(ObstacleInput {
                id,
                polygon,
                track,
                motion,
                intent,
                window,
                clearance,
            });
        }
    }
    out
}

/// An obstacle's intent, checked point by point (DESIGN §3.7); `None` without one.
fn intent(c: &mut Checker, field: &str, o: &ObstacleMsg, limits: &Limits) -> Option<Intent> {
    if o.intent.is_empty() {
        for (name, given) in [
            ("intent_sigma_m", o.intent_sigma_m.is_some()),
            (
                "intent_sigma_growth_m_s",
                o.intent_sigma_growth_m_s.is_some(),
            ),
        ] {
            if given {
                c.fail(format!("{field}.{name}"), "applies only with an intent");
            }
        }
        return None;
    }
    let before = c.found.failures();
    if !c.count(
        &format!("{field}.intent"),
        o.intent.len(),
        2,
        limits.max_path,
    ) {
        return None;
    }
    let mut points = Vec::with_capacity(o.intent.len());
    for (j, p) in o.intent.iter().enumerate() {
        let f = format!("{field}.intent[{j}]");
        c.number(&format!("{f}.t"), p.t, -TIME_LIMIT, TIME_LIMIT);
        let at = c.point(&f, &PointMsg { x: p.x, y: p.y });
        if j > 0 && p.t.is_finite() && o.intent[j - 1].t.is_finite() && p.t <= o.intent[j - 1].t {
            c.fail(format!("{f}.t"), "intent times must strictly increase");
        }
        points.push((p.t, at));
    }
    let sigma = intent_sigma(c, field, o);
    if c.found.failures() > before {
        return None;
    }
    match Intent::with_sigma(points, sigma) {
        Ok(i) => Some(i),
        Err(e) => {
            c.fail(format!("{field}.intent"), e.to_string());
            None
        }
    }
}

/// An intent's σ: per point when its points give it (every one, and then no obstacle-wide
/// σ), else the obstacle's `intent_sigma_m` growing by `intent_sigma_growth_m_s`.
fn intent_sigma(c: &mut Checker, field: &str, o: &ObstacleMsg) -> IntentSigma {
    let given = o.intent.iter().filter(|p| p.sigma_m.is_some()).count();
    if given == 0 {
        let sigma = o.intent_sigma_m.map_or(0.0, |v| {
            c.number(&format!("{field}.intent_sigma_m"), v, 0.0, MAX_SIGMA)
        });
        let growth = o.intent_sigma_growth_m_s.map_or(0.0, |v| {
            c.number(&format!("{field}.intent_sigma_growth_m_s"), v, 0.0, 1e3)
        });
        return IntentSigma::Growing { sigma, growth };
    }
    for (name, also) in [
        ("intent_sigma_m", o.intent_sigma_m.is_some()),
        (
            "intent_sigma_growth_m_s",
            o.intent_sigma_growth_m_s.is_some(),
        ),
    ] {
        if also {
            c.fail(
                format!("{field}.{name}"),
                "the intent's points give their own sigma_m: leave this out",
            );
        }
    }
    let values = o
        .intent
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let f = format!("{field}.intent[{j}].sigma_m");
            match p.sigma_m {
                Some(v) => c.number(&f, v, 0.0, MAX_SIGMA),
                None => {
                    c.fail(f, "give sigma_m on every intent point or on none");
                    0.0
                }
            }
        })
        .collect();
    IntentSigma::PerPoint(values)
}

fn planner(c: &mut Checker, p: Option<&PlannerMsg>, limits: &Limits) -> PlannerParams {
    let p = p.copied().unwrap_or_default();
    let mut ga = match p.preset.unwrap_or_default() {
        PresetMsg::Default => GaParams::default_preset(),
        PresetMsg::Paper => GaParams::paper(),
    };
    // A preset never exceeds the operator's limits: an explicit value past a limit is the
    // caller's error (422), a default past it is capped.
    ga.population = ga.population.min(limits.max_population as usize).max(2);
    ga.generations = ga.generations.min(limits.max_generations).max(1);
    ga.sa_iterations = ga.sa_iterations.min(limits.max_sa_iterations);
    if let Some(stall) = ga.stall_generations {
        ga.stall_generations = Some(stall.min(limits.max_generations));
    }
    if let Some(v) = p.population {
        c.integer(
            "planner.population",
            v.into(),
            2,
            limits.max_population.into(),
        );
        ga.population = v as usize;
    }
    if let Some(v) = p.generations {
        c.integer(
            "planner.generations",
            v.into(),
            1,
            limits.max_generations.into(),
        );
        ga.generations = v;
    }
    if let Some(v) = p.crossover_rate {
        ga.crossover_rate = c.number("planner.crossover_rate", v, 0.0, 1.0);
    }
    if let Some(v) = p.mutation_rate {
        ga.mutation_rate = c.number("planner.mutation_rate", v, 0.0, 1.0);
    }
    if let Some(v) = p.sa_iterations {
        c.integer(
            "planner.sa_iterations",
            v.into(),
            0,
            limits.max_sa_iterations.into(),
        );
        ga.sa_iterations = v;
    }
    if let Some(v) = p.sa_temperature {
        ga.sa_temperature = c.positive("planner.sa_temperature", v, 1e9);
    }
    if let Some(e) = p.encoding {
        ga.encoding = match e {
            EncodingMsg::Binary => Encoding::Binary,
            EncodingMsg::Real => Encoding::Real,
        };
    }
    if let Some(v) = p.stall_generations {
        c.integer(
            "planner.stall_generations",
            v.into(),
            0,
            limits.max_generations.into(),
        );
        ga.stall_generations = (v > 0).then_some(v);
    }
    let waypoints = p.waypoints.unwrap_or(DEFAULT_WAYPOINTS);
    c.integer(
        "planner.waypoints",
        waypoints.into(),
        1,
        limits.max_waypoints.into(),
    );
    let budget = p
        .time_budget_ms
        .unwrap_or(DEFAULT_TIME_BUDGET_MS.min(limits.max_time_budget_ms));
    c.integer(
        "planner.time_budget_ms",
        budget,
        1,
        limits.max_time_budget_ms,
    );
    PlannerParams {
        ga,
        waypoints: waypoints as usize,
        time_budget: Duration::from_millis(budget),
        on_deadline: match p.on_deadline.unwrap_or_default() {
            OnDeadlineMsg::Fail => OnDeadline::Fail,
            OnDeadlineMsg::BestEffort => OnDeadline::BestEffort,
        },
        seed: p.seed,
        switch_margin: p.switch_margin.map_or(DEFAULT_SWITCH_MARGIN, |v| {
            c.number("planner.switch_margin", v, 0.0, 1.0)
        }),
        commit_horizon: p.commit_horizon_s.map_or(DEFAULT_COMMIT_HORIZON_S, |v| {
            c.number("planner.commit_horizon_s", v, 0.0, MAX_COMMIT_HORIZON_S)
        }),
        hard_horizon: p.hard_horizon_s.map_or(DEFAULT_HARD_HORIZON_S, |v| {
            c.number("planner.hard_horizon_s", v, 0.0, MAX_HARD_HORIZON_S)
        }),
        max_risk: p.max_risk.map_or(DEFAULT_MAX_RISK, |v| {
            c.number("planner.max_risk", v, 1e-9, 1.0)
        }),
        hold_after_arrival: p
            .hold_after_arrival_s
            .map_or(DEFAULT_HOLD_AFTER_ARRIVAL_S, |v| {
                c.number("planner.hold_after_arrival_s", v, 0.0, MAX_HARD_HORIZON_S)
            }),
    }
}

/// Validates a plan request and converts it into the planner's input, every default and
/// preset resolved (a missing seed stays `None`: the front end draws one).
pub fn plan_input(req: &PlanRequest, limits: &Limits) -> Result<PlanInput, ValidationError> {
    let mut c = Checker::default();
    let mut global_path = Vec::new();
    if c.count("global_path", req.global_path.len(), 2, limits.max_path) {
        for (i, p) in req.global_path.iter().enumerate() {
            let v = c.point(&format!("global_path[{i}]"), p);
            if let Some(prev) = global_path.last() {
                let prev: &Vec2 = prev;
                if (v - prev).norm() <= LENGTH_EPS {
                    c.fail(
                        format!("global_path[{i}]"),
                        "duplicates the previous waypoint",
                    );
                }
            }
            global_path.push(v);
        }
    }
    let obstacles = obstacles(&mut c, &req.obstacles, limits);
    // A UAV that already sits inside an obstacle has no safe plan to ask for: the request
    // is wrong, not the corridor (unlike a goal inside one, which is `infeasible`, §5.4).
    // Only static obstacles are known at the start time without predicting, and only a
    // request whose obstacles are otherwise valid is worth the check.
    if let (Some(start), true) = (global_path.first(), c.found.failures() == 0) {
        for o in &obstacles {
            if !o.is_relative() && o.polygon.contains(*start) {
                c.fail(
                    "global_path[0]",
                    format!("the start lies inside obstacle {:?}", o.id),
                );
            }
        }
    }
    let wind = req.wind.map_or(Vec2::zeros(), |w| c.point("wind", &w));
    let speed = c.number("uav.speed", req.uav.speed, MIN_SPEED, MAX_SPEED);
    let safety_distance = c.number("uav.safety_distance", req.uav.safety_distance, 0.0, 1e6);
    let start_time = req.uav.start_time.map_or(0.0, |v| {
        c.number("uav.start_time", v, -TIME_LIMIT, TIME_LIMIT)
    });
    let max_turn_deg = req.uav.max_turn_deg.map_or(DEFAULT_MAX_TURN_DEG, |v| {
        c.number("uav.max_turn_deg", v, 1.0, 180.0)
    });
    let min_waypoint_spacing = req
        .uav
        .min_waypoint_spacing_m
        .map_or(DEFAULT_MIN_WAYPOINT_SPACING_M, |v| {
            c.number("uav.min_waypoint_spacing_m", v, 0.0, MAX_WAYPOINT_SPACING_M)
        });
    if speed.is_finite() && wind.norm() >= MAX_SPEED {
        c.fail("wind", format!("must be slower than {MAX_SPEED} m/s"));
    }
    // Every time of the answer follows from the mission's: it has to stay in range.
    let mission_s = polyline_length(&global_path) / speed;
    let in_range = |v: &Vec2| v.x.abs() <= COORD_LIMIT && v.y.abs() <= COORD_LIMIT;
    if (MIN_SPEED..=MAX_SPEED).contains(&speed)
        && global_path.iter().all(in_range)
        && start_time.abs() + mission_s > TIME_LIMIT
    {
        c.fail(
            "uav.speed",
            format!(
                "flying the global path at {speed} m/s takes {mission_s:.3e} s, past the {TIME_LIMIT:e} s that times may reach"
            ),
        );
    }
    let tracking = tracking(&mut c, req.tracking.as_ref());
    let planner = planner(&mut c, req.planner.as_ref(), limits);
    let previous = req.previous_plan.as_ref().map(|p| {
        let mut out = Vec::with_capacity(p.path.len());
        if c.count("previous_plan.path", p.path.len(), 2, limits.max_path) {
            for (i, q) in p.path.iter().enumerate() {
                let f = format!("previous_plan.path[{i}]");
                let at = c.point(&f, &PointMsg { x: q.x, y: q.y });
                let t = c.number(&format!("{f}.t"), q.t, -TIME_LIMIT, TIME_LIMIT);
                if out.last().is_some_and(|&(_, before, _)| t < before) {
                    c.fail(format!("{f}.t"), "must not be before the previous point's");
                }
                let source = match q.source {
                    SourceMsg::Global => Source::Global,
                    SourceMsg::Local => Source::Local,
                };
                out.push((at, t, source));
            }
        }
        out
    });
    c.finish(PlanInput {
        global_path,
        obstacles,
        flight: Flight { speed, wind },
        safety_distance,
        start_time,
        max_turn_deg,
        min_waypoint_spacing,
        tracking,
        planner,
        previous,
    })
}

/// A validated predict request.
#[derive(Debug, Clone)]
pub struct PredictInput {
    /// The obstacles, validated, in request order.
    pub obstacles: Vec<ObstacleInput>,
    /// Filter tuning.
    pub tracking: TrackingParams,
    /// Times to predict at.
    pub times: Vec<Real>,
}

/// Validates a predict request.
pub fn predict_input(
    req: &PredictRequest,
    limits: &Limits,
) -> Result<PredictInput, ValidationError> {
    let mut c = Checker::default();
    let obstacles = obstacles(&mut c, &req.obstacles, limits);
    let tracking = tracking(&mut c, req.tracking.as_ref());
    if c.count("times", req.times.len(), 0, limits.max_times) {
        for (i, t) in req.times.iter().enumerate() {
            c.number(&format!("times[{i}]"), *t, -TIME_LIMIT, TIME_LIMIT);
        }
    }
    c.finish(PredictInput {
        obstacles,
        tracking,
        times: req.times.clone(),
    })
}
