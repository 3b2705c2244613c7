//! Absolute time in the geographic front end (DESIGN §9.2): an epoch (RFC 3339) is t = 0,
//! every `time` becomes seconds after it, and every answered t gets its `time` back.

use jiff::{SignedDuration, Timestamp};

use crate::math::Seconds;

/// Parses an RFC 3339 instant (an offset is required: `Z` or `±hh:mm`).
pub fn parse(s: &str) -> Result<Timestamp, String> {
    s.parse::<Timestamp>().map_err(|e| {
        format!("must be an RFC 3339 date-time with an offset, e.g. 2026-05-04T12:00:00Z ({e})")
    })
}

/// Seconds from `epoch` to `at` (negative before it).
#[must_use]
pub fn seconds_after(epoch: Timestamp, at: Timestamp) -> Seconds {
    at.duration_since(epoch).as_secs_f64()
}

/// The instant `t` seconds after `epoch`, RFC 3339 in UTC to the millisecond; `None` when
/// it falls outside the years 0001-9999.
#[must_use]
pub fn format(epoch: Timestamp, t: Seconds) -> Option<String> {
    let d = SignedDuration::try_from_secs_f64(t).ok()?;
    let at = epoch.checked_add(d).ok()?;
    Some(format!("{at:.3}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instants_become_seconds_and_back() {
        let epoch = parse("2026-05-04T12:00:00Z").expect("an instant");
        let later = parse("2026-05-04T14:00:01.5+02:00").expect("an instant");
        // 14:00:01.5 at +02:00 is 12:00:01.5 UTC.
        assert_eq!(seconds_after(epoch, later), 1.5);
        assert_eq!(
            format(epoch, 1.5).as_deref(),
            Some("2026-05-04T12:00:01.500Z")
        );
        assert_eq!(
            format(epoch, -60.0).as_deref(),
            Some("2026-05-04T11:59:00.000Z")
        );
        assert!(parse("2026-05-04T12:00:00").is_err(), "no offset");
        assert!(parse("yesterday").is_err());
        assert_eq!(format(epoch, 1e300), None);
    }
}
