//! The truth battery (DESIGN §3.6): obstacles with known motion, observed through a noisy
//! sensor, and every answer judged against the TRUE motion — true position and true heading
//! (the polygon turns with the velocity), sampled densely, with the exact segment–polygon
//! distance of `support`. Nothing here uses veer's prediction, geometry or planner.

mod battery;
mod oracles;
mod verdict;

pub use battery::{
    COVERAGE_K, Coverage, HORIZONS, KINDS, Kind, NOISE_LEVELS, PlanCase, Told, TrackCase, Truth,
    flown_clearance, flown_until, motion, nominal, observe, plan_case, timed, track_case,
};
pub use oracles::{
    ORACLE_ACCELERATION_PRIOR, ORACLE_TURN_RATE_PRIOR, OracleRule, detour_clearance,
    mixture_aware_detour, mixture_prediction, model_aware_detour, oracle_aware_detour,
    oracle_prediction, straight_prediction, truth_aware_detour,
};
pub use verdict::{Outcome, judge, prediction_errors, reported};
