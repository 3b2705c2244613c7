//! Simulation scenario files (`scenarios/sim-*.json`, DESIGN §10): the mission, the UAV,
//! and each obstacle's TRUE motion and the sensor that sees it.

use serde::{Deserialize, Serialize};

use veer_core::model::{PlannerMsg, PointMsg, TrackingMsg};

/// A closed-loop run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimScenario {
    /// What it is about.
    #[serde(default)]
    pub about: String,
    /// Seeds the sensor noise and every plan: the same seed gives the same run.
    #[serde(default)]
    pub seed: u64,
    /// The mission, ≥ 2 waypoints.
    pub global_path: Vec<PointMsg>,
    /// The UAV.
    pub uav: SimUav,
    /// Wind (where the air goes), m/s.
    #[serde(default)]
    pub wind: Option<PointMsg>,
    /// Seconds between replans (default 1).
    #[serde(default = "default_replan_period")]
    pub replan_period_s: f64,
    /// Longest the run may take, seconds (default: four times the mission's flight time).
    #[serde(default)]
    pub max_duration_s: Option<f64>,
    /// Filter tuning sent with every plan.
    #[serde(default)]
    pub tracking: Option<TrackingMsg>,
    /// Planner options sent with every plan (the seed is the run's).
    #[serde(default)]
    pub planner: Option<PlannerMsg>,
    /// The obstacles.
    pub obstacles: Vec<SimObstacle>,
    /// Whether each request carries the path being flown as `previous_plan` (default
    /// true; `veer simulate --without-previous-plan` turns it off).
    #[serde(default = "yes")]
    pub send_previous_plan: bool,
}

fn yes() -> bool {
    true
}

fn default_replan_period() -> f64 {
    1.0
}

/// The UAV of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimUav {
    /// Airspeed, m/s.
    pub speed: f64,
    /// Required clearance, metres.
    pub safety_distance: f64,
    /// Closest consecutive waypoints of an answer, metres (default veer's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_waypoint_spacing_m: Option<f64>,
}

/// An obstacle's truth and its sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimObstacle {
    /// Its id.
    pub id: String,
    /// Its outline about its reference point at its initial heading, metres.
    pub footprint: Vec<PointMsg>,
    /// Where its reference point is at t = 0.
    pub start: PointMsg,
    /// Its heading at t = 0, degrees counter-clockwise from east.
    #[serde(default)]
    pub heading_deg: f64,
    /// Its speed at t = 0, m/s.
    #[serde(default)]
    pub speed: f64,
    /// How it moves, piece by piece (none: straight on at constant speed).
    #[serde(default)]
    pub motion: Vec<MotionPiece>,
    /// Sees its reference point; none: a static obstacle known exactly, sent as a polygon.
    #[serde(default)]
    pub sensor: Option<Sensor>,
}

/// One piece of an obstacle's true motion, from the end of the previous piece.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionPiece {
    /// How long it lasts, seconds (none: to the end of the run).
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Acceleration along its heading, m/s² (speed stays ≥ 0).
    #[serde(default)]
    pub acceleration: f64,
    /// Turn rate, degrees per second, counter-clockwise (the footprint turns with it).
    #[serde(default)]
    pub turn_rate_deg_s: f64,
}

/// A position sensor: fixes of the reference point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Fixes per second.
    pub rate_hz: f64,
    /// 1-σ position error per axis, metres (sent with each fix).
    pub sigma_m: f64,
    /// How long after it is taken a fix arrives, seconds.
    #[serde(default)]
    pub latency_s: f64,
    /// Probability that a fix is lost.
    #[serde(default)]
    pub dropout: f64,
    /// How much history the track keeps, seconds (default 10).
    #[serde(default = "default_window")]
    pub window_s: f64,
    /// With each fix the sensor reports the velocity, with this 1-σ error per axis, m/s (as
    /// ADS-B does; none: positions only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_sigma_m_s: Option<f64>,
}

fn default_window() -> f64 {
    10.0
}

impl SimScenario {
    /// What is wrong with the scenario, if anything (field, message).
    pub fn check(&self) -> Result<(), String> {
        let finite = |v: f64| v.is_finite();
        if self.global_path.len() < 2 {
            return Err("global_path: needs at least 2 waypoints".into());
        }
        if !(self.uav.speed > 0.0 && finite(self.uav.speed)) {
            return Err("uav.speed: must be > 0".into());
        }
        if !(self.uav.safety_distance >= 0.0 && finite(self.uav.safety_distance)) {
            return Err("uav.safety_distance: must be ≥ 0".into());
        }
        if !(self.replan_period_s >= 0.05 && self.replan_period_s <= 60.0) {
            return Err("replan_period_s: must be between 0.05 and 60".into());
        }
        if let Some(d) = self.max_duration_s
            && !(d > 0.0 && d <= 36_000.0)
        {
            return Err("max_duration_s: must be between 0 and 36000".into());
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            if o.footprint.len() < 3 {
                return Err(format!(
                    "obstacles[{i}].footprint: needs at least 3 vertices"
                ));
            }
            if !(o.speed >= 0.0 && finite(o.speed) && finite(o.heading_deg)) {
                return Err(format!("obstacles[{i}]: speed ≥ 0 and a finite heading"));
            }
            if let Some(s) = o.sensor
                && !(s.rate_hz > 0.0
                    && s.rate_hz <= 100.0
                    && s.sigma_m > 0.0
                    && finite(s.sigma_m)
                    && s.latency_s >= 0.0
                    && (0.0..1.0).contains(&s.dropout)
                    && s.window_s > 0.0
                    && s.velocity_sigma_m_s.is_none_or(|v| v > 0.0 && finite(v)))
            {
                return Err(format!(
                    "obstacles[{i}].sensor: rate 0-100 Hz, σ > 0, latency ≥ 0, dropout in [0, 1), window > 0, velocity σ > 0"
                ));
            }
        }
        Ok(())
    }
}
