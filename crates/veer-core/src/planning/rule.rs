//! The safety rule every part of planning judges a path by (DESIGN §3.9): hard margins for
//! as long as the vehicle could not react to a surprise, a collision-risk budget beyond.

use crate::math::{Metres, Real, Seconds};

/// The default of [`SafetyRule::hard_horizon`], seconds: a replan period of 1 s and about
/// 2 s to turn away, chosen in closed loop (DESIGN §3.9).
pub const DEFAULT_HARD_HORIZON_S: Seconds = 3.0;
/// The largest hard horizon and hold a request may ask for, seconds.
pub const MAX_HARD_HORIZON_S: Seconds = 3600.0;
/// The default of [`SafetyRule::max_risk`] (DESIGN §3.9).
pub const DEFAULT_MAX_RISK: Real = 1.0e-3;
/// The default of [`SafetyRule::hold`], seconds (DESIGN §3.9).
pub const DEFAULT_HOLD_AFTER_ARRIVAL_S: Seconds = 10.0;
/// Seconds of flight one unit of risk is worth in the cost: a detour 1 s longer that takes
/// 1/30 of risk off is neither better nor worse. Chosen in closed loop against 1000 s
/// (DESIGN §3.9, `docs/decisions.md`).
pub const RISK_WEIGHT_S: Real = 30.0;

/// What a plan must keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyRule {
    /// The UAV's safety distance, kept from every obstacle's predicted polygon throughout.
    pub safety_distance: Metres,
    /// k of the hard tier's margin, safety distance + k·σ.
    pub confidence: Real,
    /// How long after the plan's start the hard tier lasts, seconds.
    pub hard_horizon: Seconds,
    /// The largest total collision risk allowed beyond the hard horizon.
    pub max_risk: Real,
    /// How long the vehicle is taken to wait at the path's end after arriving, seconds.
    pub hold: Seconds,
}

impl SafetyRule {
    /// The margin safety distance + k·σ over the whole horizon, and no risk budget: the rule
    /// of a caller that flies the plan to its end without asking again.
    #[must_use]
    pub fn hard_throughout(safety_distance: Metres, confidence: Real) -> Self {
        SafetyRule {
            safety_distance,
            confidence,
            hard_horizon: Seconds::INFINITY,
            max_risk: 1.0,
            hold: 0.0,
        }
    }
}
