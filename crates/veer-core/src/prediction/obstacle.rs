//! An obstacle as a validated request gives it, and the one rule that turns every obstacle
//! into a [`Prediction`] (DESIGN §3.4): the planner, the reports and `predict` all use it.

use super::class::Motion;
use super::intent::Intent;
use super::predictor::Prediction;
use super::track::Track;
use super::tuning::TrackingParams;
use crate::geometry::Polygon;
use crate::math::{Metres, TimeWindow};

/// One obstacle of a validated request.
#[derive(Debug, Clone)]
pub struct ObstacleInput {
    /// Caller's id.
    pub id: String,
    /// World polygon without a track or intent, else relative to the reference point.
    pub polygon: Polygon,
    /// Observation history (may be empty).
    pub track: Track,
    /// Requested motion class.
    pub motion: Motion,
    /// The timed path it declared, if any (DESIGN §3.7).
    pub intent: Option<Intent>,
    /// When it exists, for a static polygon that comes and goes (DESIGN §3.10); `None`:
    /// always.
    pub window: Option<TimeWindow>,
    /// Clearance it needs beyond the safety distance (0 but for a static polygon that asks
    /// for more).
    pub clearance: Metres,
}

impl ObstacleInput {
    /// Whether the obstacle has a track or an intent, so that its polygon is relative to
    /// the reference point rather than in world coordinates.
    #[must_use]
    pub fn is_relative(&self) -> bool {
        !self.track.is_empty() || self.intent.is_some()
    }
}

/// Every obstacle's prediction, with the filters' warnings named by obstacle.
#[derive(Debug, Clone)]
pub struct ObstaclePredictions {
    /// One per obstacle, in request order.
    pub predictions: Vec<Prediction>,
    /// Numerical trouble worked around, as `obstacle ID: what`.
    pub warnings: Vec<String>,
}

/// Fits every obstacle's motion. An obstacle without a track is static, and its reference
/// point is its polygon's centroid: that is what a report shows and what `predict`
/// answers, while the polygon itself stays in world coordinates.
#[must_use]
pub fn predict_obstacles(
    obstacles: &[ObstacleInput],
    tracking: &TrackingParams,
) -> ObstaclePredictions {
    let predictions: Vec<Prediction> = obstacles
        .iter()
        .map(|o| {
            if let Some(intent) = &o.intent {
                Prediction::from_intent(intent, &o.track, o.motion, tracking)
            } else if o.is_relative() {
                Prediction::from_track(&o.track, o.motion, tracking)
            } else {
                Prediction::fixed(o.polygon.centroid(), "no track")
            }
        })
        .collect();
    let warnings = obstacles
        .iter()
        .zip(&predictions)
        .flat_map(|(o, p)| {
            p.warnings
                .iter()
                .map(move |w| format!("obstacle {}: {w}", o.id))
        })
        .collect();
    ObstaclePredictions {
        predictions,
        warnings,
    }
}
