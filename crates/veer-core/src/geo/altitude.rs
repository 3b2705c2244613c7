//! Altitude in the geographic front end (DESIGN §9.4): planning stays horizontal, but an
//! obstacle whose altitudes stay clear of the UAV's by the vertical safety distance over
//! the whole plan is no threat and is left out of it.

use super::model::{AltitudeBandMsg, GeoFixMsg};
use crate::math::{Metres, Real, Seconds};

/// Largest |altitude| accepted, metres.
pub const MAX_ALTITUDE_M: Metres = 100_000.0;

impl AltitudeBandMsg {
    /// The band holding both.
    #[must_use]
    pub fn union(self, other: AltitudeBandMsg) -> AltitudeBandMsg {
        AltitudeBandMsg {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The vertical gap between two bands (negative when they overlap).
    #[must_use]
    pub fn gap(self, other: AltitudeBandMsg) -> Metres {
        (other.min - self.max).max(self.min - other.max)
    }
}

/// The band a tracked obstacle may occupy until `until` (seconds after the epoch): its fixes'
/// altitudes widened by their vertical accuracy, and by the fastest climb or descent seen
/// between two fixes held from the latest fix on. `None` when no fix has an altitude.
#[must_use]
pub fn track_band(fixes: &[(Seconds, &GeoFixMsg)], until: Seconds) -> Option<AltitudeBandMsg> {
    let with_altitude: Vec<(Seconds, Real, Real)> = fixes
        .iter()
        .filter_map(|(t, f)| f.altitude_m.map(|a| (*t, a, f.accuracy_v_m.unwrap_or(0.0))))
        .collect();
    let (last_t, ..) = *with_altitude.last()?;
    let mut band = with_altitude
        .iter()
        .map(|(_, a, acc)| AltitudeBandMsg {
            min: a - acc,
            max: a + acc,
        })
        .reduce(AltitudeBandMsg::union)?;
    let rate = with_altitude
        .windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .map(|w| (w[1].1 - w[0].1).abs() / (w[1].0 - w[0].0))
        .fold(0.0, Real::max);
    let drift = rate * (until - last_t).max(0.0);
    band.min -= drift;
    band.max += drift;
    Some(band)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(altitude_m: Real, accuracy_v_m: Option<Real>) -> GeoFixMsg {
        GeoFixMsg {
            time: None,
            t: None,
            latitude_deg: 0.0,
            longitude_deg: 0.0,
            accuracy_h_m: None,
            nacp: None,
            accuracy_h: None,
            altitude_m: Some(altitude_m),
            accuracy_v_m,
            heading_deg: None,
            horizontal_velocity_m_s: None,
            tslc_s: None,
            accuracy_velocity_m_s: None,
            nacv: None,
            accuracy_speed: None,
        }
    }

    #[test]
    fn a_climbing_track_widens_by_its_rate_until_the_plan_ends() {
        // 900 m then 910 m a second later (±5 m): 895-915 m, and 10 m/s held for the 30 s
        // from the latest fix to the end: 595-1215 m.
        let a = fix(900.0, Some(5.0));
        let b = fix(910.0, Some(5.0));
        let band = track_band(&[(-1.0, &a), (0.0, &b)], 30.0).expect("a band");
        assert_eq!(
            band,
            AltitudeBandMsg {
                min: 595.0,
                max: 1215.0
            }
        );
        // A level track keeps its band.
        let c = fix(910.0, Some(5.0));
        let band = track_band(&[(-1.0, &b), (0.0, &c)], 30.0).expect("a band");
        assert_eq!(
            band,
            AltitudeBandMsg {
                min: 905.0,
                max: 915.0
            }
        );
        assert_eq!(
            band.gap(AltitudeBandMsg {
                min: 60.0,
                max: 80.0
            }),
            825.0
        );
        assert!(
            band.gap(AltitudeBandMsg {
                min: 900.0,
                max: 1000.0
            }) < 0.0
        );
    }
}
