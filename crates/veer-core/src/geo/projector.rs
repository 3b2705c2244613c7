//! Positions into local points, refusing those too far from the frame's origin, and the
//! violations found on the way, named by the geographic request's field paths.

use super::frame::{Frame, LatLon, MAX_RANGE_M, WARN_RANGE_M};
use super::model::GeoPositionMsg;
use crate::math::{Metres, Real, Vec2};
use crate::validate::{ValidationError, Violations};

/// Collects violations with the field paths of the geographic request.
#[derive(Default)]
pub(super) struct GeoChecker(pub(super) Violations);

impl GeoChecker {
    pub(super) fn fail(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.fail(field, message);
    }

    pub(super) fn position(&mut self, field: &str, p: &GeoPositionMsg) -> Option<LatLon> {
        self.lat_lon(field, p.latitude_deg, p.longitude_deg)
    }

    pub(super) fn lat_lon(&mut self, field: &str, lat: Real, lon: Real) -> Option<LatLon> {
        self.coordinates(field, lat, lon, ["latitude_deg", "longitude_deg"])
    }

    /// A position whose bad coordinate is named by `names` (latitude's, longitude's): F3548
    /// spells them `lat` and `lng`.
    pub(super) fn coordinates(
        &mut self,
        field: &str,
        lat: Real,
        lon: Real,
        [lat_name, lon_name]: [&str; 2],
    ) -> Option<LatLon> {
        match LatLon::new(lat, lon) {
            Ok(p) => Some(p),
            Err(e) => {
                let which = if matches!(e, super::frame::FrameError::Latitude(_)) {
                    lat_name
                } else {
                    lon_name
                };
                self.fail(format!("{field}.{which}"), e.to_string());
                None
            }
        }
    }

    pub(super) fn count(&mut self, field: &str, n: usize, limit: usize) {
        if n > limit {
            self.fail(
                field,
                format!("must have at most {limit} elements, got {n}"),
            );
        }
    }

    pub(super) fn into_error(self) -> ValidationError {
        self.0.into_error()
    }

    pub(super) fn finish<T>(self, value: T) -> Result<T, ValidationError> {
        self.0.finish(value)
    }
}

/// Turns positions into local points, refusing those too far from the origin.
pub(super) struct Projector<'a> {
    pub(super) frame: &'a Frame,
    pub(super) farthest: (Metres, String),
}

impl Projector<'_> {
    pub(super) fn local(&mut self, v: &mut GeoChecker, field: &str, p: LatLon) -> Vec2 {
        let range = self.frame.range(p);
        if range > MAX_RANGE_M {
            v.fail(
                field,
                format!(
                    "is {:.1} km from the frame's origin; the limit is {:.0} km (plan in \
                     parts, or set `origin` nearer)",
                    range / 1000.0,
                    MAX_RANGE_M / 1000.0
                ),
            );
        } else if range > self.farthest.0 {
            self.farthest = (range, field.to_string());
        }
        self.frame.to_local(p)
    }

    pub(super) fn warnings(&self) -> Vec<String> {
        let (range, field) = &self.farthest;
        if *range > WARN_RANGE_M {
            vec![format!(
                "{field} is {:.1} km from the frame's origin: past {:.0} km the local \
                 frame's scale error exceeds 1e-5 (1 cm per km)",
                range / 1000.0,
                WARN_RANGE_M / 1000.0
            )]
        } else {
            Vec::new()
        }
    }
}
