//! The accuracy codes traffic sources send (DESIGN §9.3), as the 95 % horizontal radius
//! they bound: ADS-B's NACp (RTCA DO-260B: the estimated position uncertainty, EPU) and
//! Remote ID's horizontal accuracy (ASTM F3411). A code bounds the error from above, so
//! its bound is the (pessimistic) radius used.

use crate::math::{Metres, Real};

/// One nautical mile, metres.
const NM: Metres = 1852.0;

/// The EPU bound of an ADS-B NACp; `None` for 0 (unknown) and values past 11.
#[must_use]
pub fn nacp_r95(nacp: u32) -> Option<Metres> {
    Some(match nacp {
        1 => 10.0 * NM,
        2 => 4.0 * NM,
        3 => 2.0 * NM,
        4 => NM,
        5 => 0.5 * NM,
        6 => 0.3 * NM,
        7 => 0.1 * NM,
        8 => 0.05 * NM,
        9 => 30.0,
        10 => 10.0,
        11 => 3.0,
        _ => return None,
    })
}

/// The bound of an ASTM F3411 horizontal accuracy category (its enum names, as Remote ID
/// network and broadcast messages spell them); `None` for `HAUnknown`, `HA10NMPlus` and
/// anything else.
#[must_use]
pub fn remote_id_r95(code: &str) -> Option<Metres> {
    Some(match code {
        "HA10NM" => 10.0 * NM,
        "HA4NM" => 4.0 * NM,
        "HA2NM" => 2.0 * NM,
        "HA1NM" => NM,
        "HA05NM" => 0.5 * NM,
        "HA03NM" => 0.3 * NM,
        "HA01NM" => 0.1 * NM,
        "HA005NM" => 0.05 * NM,
        "HA30m" => 30.0,
        "HA10m" => 10.0,
        "HA3m" => 3.0,
        "HA1m" => 1.0,
        _ => return None,
    })
}

/// The bound of an ADS-B NACv (RTCA DO-260B: the horizontal velocity error), m/s; `None`
/// for 0 (unknown) and values past 4.
#[must_use]
pub fn nacv_r95(nacv: u32) -> Option<Real> {
    Some(match nacv {
        1 => 10.0,
        2 => 3.0,
        3 => 1.0,
        4 => 0.3,
        _ => return None,
    })
}

/// The bound of an ASTM F3411 speed accuracy category, m/s; `None` for `SAUnknown` and
/// anything else.
#[must_use]
pub fn remote_id_speed_r95(code: &str) -> Option<Real> {
    Some(match code {
        "SA10mps" => 10.0,
        "SA3mps" => 3.0,
        "SA1mps" => 1.0,
        "SA03mps" => 0.3,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_bound_the_radius_they_name() {
        assert_eq!(nacp_r95(11), Some(3.0));
        assert_eq!(nacp_r95(8), Some(0.05 * 1852.0));
        assert_eq!(nacp_r95(0), None);
        assert_eq!(nacv_r95(2), Some(3.0));
        assert_eq!(nacv_r95(0), None);
        assert_eq!(remote_id_speed_r95("SA03mps"), Some(0.3));
        assert_eq!(remote_id_speed_r95("SAUnknown"), None);
        assert_eq!(nacp_r95(12), None);
        assert_eq!(remote_id_r95("HA10m"), Some(10.0));
        assert_eq!(remote_id_r95("HA05NM"), Some(926.0));
        assert_eq!(nacp_r95(1), Some(18_520.0));
        assert_eq!(remote_id_r95("HAUnknown"), None);
        assert_eq!(
            remote_id_r95("ha10m"),
            None,
            "the enum names are case-sensitive"
        );
    }
}
