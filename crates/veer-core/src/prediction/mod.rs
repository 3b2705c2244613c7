//! Obstacle motion prediction (DESIGN §3): classification, the constant-velocity Kalman
//! filter for steady targets, the CTRA unscented filter for maneuvering ones.

pub(crate) mod ca;
mod class;
pub mod classify;
pub mod ctra;
pub mod eq32;
pub(crate) mod fit;
pub(crate) mod hidden;
pub(crate) mod intent;
pub mod kalman;
mod linear;
mod maneuvering;
mod motion_model;
pub mod noise;
mod obstacle;
mod predicted;
mod predictor;
pub(crate) mod track;
mod tuning;
pub mod ukf;

pub use class::{Motion, MotionClass};
pub use classify::Classification;
pub use intent::{Intent, IntentError, IntentSigma};
pub use motion_model::{largest_sigma, smallest_sigma};
pub use noise::{MeasurementNoise, NoiseSource};
pub use obstacle::{ObstacleInput, ObstaclePredictions, predict_obstacles};
pub use predicted::{Estimate, PredictedPosition};
pub use predictor::{CONFORMANCE_FLOOR_M, CONFORMANCE_K, Prediction};
pub use track::{Observation, Track};
pub use tuning::{
    ACCELERATION_PRIOR, CTRA_JERK_NOISE, CTRA_YAW_NOISE, DEFAULT_CONFIDENCE,
    LINEAR_ACCELERATION_PRIOR, LINEAR_PROCESS_NOISE, MANEUVER_MEMORY, TURN_RATE_PRIOR,
    TrackingParams, UNRESOLVED_ACCELERATION,
};
