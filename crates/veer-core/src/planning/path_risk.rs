//! The collision risk a timed path runs, obstacle by obstacle (DESIGN §3.8), the wait at
//! its last point included.

use super::field::ObstacleField;
use crate::math::{Real, Seconds, Vec2};

/// The risk a path runs against one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleRisk {
    /// The expected number of entries into the polygon grown by the safety distance, which
    /// bounds the probability of coming within the safety distance.
    pub risk: Real,
    /// When the largest contribution is run.
    pub peak_t: Seconds,
}

/// The risk a path runs, per obstacle (request order) and in total.
#[derive(Debug, Clone, PartialEq)]
pub struct PathRisk {
    /// The sum over the obstacles (a bound on the chance of any of them, by the union).
    pub total: Real,
    /// Per obstacle, in the request's order.
    pub obstacles: Vec<ObstacleRisk>,
}

/// The risk of flying `path` (positions with arrival times) and then waiting at its last
/// point for `hold` seconds, counted from time `from` on and up to the field's horizon.
#[must_use]
pub(super) fn path_risk(
    field: &ObstacleField,
    path: &[(Vec2, Seconds)],
    hold: Seconds,
    from: Seconds,
) -> PathRisk {
    let mut legs: Vec<((Vec2, Seconds), (Vec2, Seconds))> =
        path.windows(2).map(|w| (w[0], w[1])).collect();
    if let Some(&(end, t)) = path.last() {
        let until = (t + hold).min(field.t_end);
        if until > t {
            legs.push(((end, t), (end, until)));
        }
    }
    let obstacles: Vec<ObstacleRisk> = field
        .obstacles
        .iter()
        .map(|o| {
            let (mut risk, mut peak) = (0.0, (0.0, from));
            for &((a, ta), (b, tb)) in &legs {
                let (r, t) = o.risk_with_peak(a, ta, b, tb.min(field.t_end), from);
                risk += r;
                if r > peak.0 {
                    peak = (r, t);
                }
            }
            ObstacleRisk {
                risk,
                peak_t: peak.1,
            }
        })
        .collect();
    PathRisk {
        total: obstacles.iter().map(|o| o.risk).sum(),
        obstacles,
    }
}
