//! The local frame of the geographic front end (DESIGN §9.1): the ellipsoidal
//! azimuthal-equidistant projection on WGS84 about an origin, as GeographicLib's
//! `AzimuthalEquidistant` defines it. A point's local position is its geodesic distance s
//! from the origin along the geodesic's azimuth α at the origin: x = s·sin α (east),
//! y = s·cos α (north). Distances and azimuths from the origin are exact; between two other
//! points the projected distance differs from the geodesic one by a relative error that
//! grows about as (r/R)²/6 with the distance r from the origin (BENCHMARKS.md §6 gives the
//! measured figures).
//!
//! Directions (courses, velocities, wind) are mapped per point with the projection's own
//! Jacobian, by a central difference along the direction, never with one grid angle.

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

use super::model::GeoPositionMsg;
use crate::math::{Metres, Real, Vec2};

/// A position on the WGS84 ellipsoid, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLon {
    /// Latitude, degrees north, within [−90, 90].
    pub lat: Real,
    /// Longitude, degrees east, within [−180, 180].
    pub lon: Real,
}

/// Why a position cannot anchor or enter a frame.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// The latitude is not within [−90, 90] (or not a number).
    #[error("latitude must be a finite number within [-90, 90], got {0}")]
    Latitude(Real),
    /// The longitude is not within [−180, 180] (or not a number).
    #[error("longitude must be a finite number within [-180, 180], got {0}")]
    Longitude(Real),
    /// The origin is a pole, where the projection's north is undefined.
    #[error("the origin cannot be a pole")]
    PolarOrigin,
}

impl LatLon {
    /// A checked position.
    pub fn new(lat: Real, lon: Real) -> Result<Self, FrameError> {
        if !lat.is_finite() || !(-90.0..=90.0).contains(&lat) {
            return Err(FrameError::Latitude(lat));
        }
        if !lon.is_finite() || !(-180.0..=180.0).contains(&lon) {
            return Err(FrameError::Longitude(lon));
        }
        Ok(LatLon { lat, lon })
    }
}

/// Distance from the origin past which a problem is refused (the projection's scale error
/// there is about 4·10⁻⁵, 4 cm per km).
pub const MAX_RANGE_M: Metres = 100_000.0;
/// Distance from the origin past which the answer carries a warning.
pub const WARN_RANGE_M: Metres = 50_000.0;

/// Half the step of the central difference that maps directions (m): small against the
/// projection's curvature, large against the geodesic routines' nanometre round-off.
const DIRECTION_STEP_M: Metres = 1.0;

/// The azimuthal-equidistant frame about one origin.
#[derive(Debug, Clone)]
pub struct Frame {
    origin: LatLon,
    geodesic: Geodesic,
}

impl Frame {
    /// The frame about `origin`.
    pub fn new(origin: LatLon) -> Result<Self, FrameError> {
        if origin.lat.abs() >= 90.0 {
            return Err(FrameError::PolarOrigin);
        }
        Ok(Frame {
            origin,
            geodesic: Geodesic::wgs84(),
        })
    }

    /// The origin.
    #[must_use]
    pub fn origin(&self) -> LatLon {
        self.origin
    }

    /// The local position (east, north; metres) of `p`.
    #[must_use]
    pub fn to_local(&self, p: LatLon) -> Vec2 {
        let (s, azi1, _azi2, _a12): (Real, Real, Real, Real) =
            self.geodesic
                .inverse(self.origin.lat, self.origin.lon, p.lat, p.lon);
        let (sin, cos) = azi1.to_radians().sin_cos();
        Vec2::new(s * sin, s * cos)
    }

    /// The position whose local coordinates are `v`.
    #[must_use]
    pub fn to_geo(&self, v: Vec2) -> LatLon {
        let s = v.norm();
        if s == 0.0 {
            return self.origin;
        }
        let azi = v.x.atan2(v.y).to_degrees();
        let (lat, lon): (Real, Real) =
            self.geodesic
                .direct(self.origin.lat, self.origin.lon, azi, s);
        LatLon { lat, lon }
    }

    /// The geodesic distance of `p` from the origin (m): the local position's length.
    #[must_use]
    pub fn range(&self, p: LatLon) -> Metres {
        self.geodesic
            .inverse(self.origin.lat, self.origin.lon, p.lat, p.lon)
    }

    /// The local vector of a velocity (or any direction) of `speed` along the true course
    /// `course_deg` (clockwise from north) at `at`.
    #[must_use]
    pub fn vector_to_local(&self, at: LatLon, course_deg: Real, speed: Real) -> Vec2 {
        let ahead: (Real, Real) =
            self.geodesic
                .direct(at.lat, at.lon, course_deg, DIRECTION_STEP_M);
        let behind: (Real, Real) =
            self.geodesic
                .direct(at.lat, at.lon, course_deg, -DIRECTION_STEP_M);
        let d = self.to_local(LatLon {
            lat: ahead.0,
            lon: ahead.1,
        }) - self.to_local(LatLon {
            lat: behind.0,
            lon: behind.1,
        });
        d * (speed / (2.0 * DIRECTION_STEP_M))
    }

    /// The local vector of a velocity given by its north and east components at `at`.
    #[must_use]
    pub fn north_east_to_local(&self, at: LatLon, north: Real, east: Real) -> Vec2 {
        let speed = north.hypot(east);
        if speed == 0.0 {
            return Vec2::zeros();
        }
        self.vector_to_local(at, east.atan2(north).to_degrees(), speed)
    }
}

/// `sides` points at geodesic distance `radius` from `centre`, clockwise from north: a
/// polygon inscribed in the circle (a caller wanting one that contains it passes
/// radius / cos(π / sides)). A centre that is no position is returned three times, for the
/// position check that names its field to refuse.
#[must_use]
pub fn geodesic_ring(centre: GeoPositionMsg, radius: Metres, sides: usize) -> Vec<GeoPositionMsg> {
    if LatLon::new(centre.latitude_deg, centre.longitude_deg).is_err() {
        return vec![centre; 3];
    }
    let g = Geodesic::wgs84();
    (0..sides)
        .map(|k| {
            let azimuth = 360.0 * k as Real / sides as Real;
            let (lat, lon): (Real, Real) =
                g.direct(centre.latitude_deg, centre.longitude_deg, azimuth, radius);
            GeoPositionMsg {
                latitude_deg: lat,
                longitude_deg: lon,
                altitude_m: None,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(lat: Real, lon: Real) -> LatLon {
        LatLon::new(lat, lon).expect("a valid position")
    }

    #[test]
    fn distance_and_azimuth_from_the_origin_are_the_geodesics() {
        // 1 km due east of (47°, 8°) lies on the x axis at exactly 1000 m; 2 km at azimuth
        // 30° has x = 2000·sin 30° = 1000 m and y = 2000·cos 30° = 1732.05 m.
        let frame = Frame::new(at(47.0, 8.0)).expect("a frame");
        let g = Geodesic::wgs84();
        let (lat, lon): (Real, Real) = g.direct(47.0, 8.0, 90.0, 1000.0);
        let v = frame.to_local(at(lat, lon));
        assert!((v.x - 1000.0).abs() < 1e-6 && v.y.abs() < 1e-6, "{v:?}");
        let (lat, lon): (Real, Real) = g.direct(47.0, 8.0, 30.0, 2000.0);
        let v = frame.to_local(at(lat, lon));
        assert!((v.x - 1000.0).abs() < 1e-6, "{v:?}");
        assert!(
            (v.y - 2000.0 * 30f64.to_radians().cos()).abs() < 1e-6,
            "{v:?}"
        );
    }

    #[test]
    fn a_round_trip_drifts_less_than_a_ten_millionth_of_a_degree() {
        let frame = Frame::new(at(-33.9, 151.2)).expect("a frame");
        let mut worst: Real = 0.0;
        for i in 0..400 {
            let r = 100_000.0 * Real::from(i) / 400.0;
            let a = Real::from(i) * 2.399_963;
            let v = Vec2::new(r * a.sin(), r * a.cos());
            let p = frame.to_geo(v);
            let back = frame.to_local(p);
            let again = frame.to_geo(back);
            worst = worst
                .max((again.lat - p.lat).abs())
                .max((again.lon - p.lon).abs());
            assert!((back - v).norm() < 1e-6, "{v:?} → {p:?} → {back:?}");
        }
        println!("worst round-trip drift {worst:.1e} degrees");
        assert!(worst < 1e-7, "{worst}");
    }

    #[test]
    fn a_course_at_a_distant_point_turns_with_the_meridians() {
        // 50 km east of the origin at 60° N, true north is not the grid's north: the
        // meridian there leans towards the pole by about Δλ·sin φ. A northbound velocity maps
        // to a local vector turned anticlockwise (towards −x) by that angle, and keeps its
        // length to the projection's scale error.
        let origin = at(60.0, 10.0);
        let frame = Frame::new(origin).expect("a frame");
        let g = Geodesic::wgs84();
        let (lat, lon): (Real, Real) = g.direct(60.0, 10.0, 90.0, 50_000.0);
        let v = frame.vector_to_local(at(lat, lon), 0.0, 10.0);
        let convergence = ((lon - 10.0).to_radians() * 60f64.to_radians().sin()).to_degrees();
        let angle = (-v.x).atan2(v.y).to_degrees();
        assert!(
            (angle - convergence).abs() < 0.01,
            "{angle} vs {convergence}"
        );
        assert!((v.norm() - 10.0).abs() < 1e-3, "{}", v.norm());
        // At the origin the frame's axes are true north and east.
        let w = frame.north_east_to_local(origin, 3.0, 4.0);
        assert!((w - Vec2::new(4.0, 3.0)).norm() < 1e-6, "{w:?}");
    }

    #[test]
    fn bad_positions_are_refused() {
        assert_eq!(LatLon::new(91.0, 0.0), Err(FrameError::Latitude(91.0)));
        assert!(matches!(
            LatLon::new(0.0, Real::NAN),
            Err(FrameError::Longitude(_))
        ));
        assert!(matches!(
            Frame::new(at(90.0, 0.0)),
            Err(FrameError::PolarOrigin)
        ));
    }

    /// The largest relative error of a projected 1 km distance at `range` from the origin,
    /// over 72 directions from the origin and 36 headings of the segment.
    fn scale_error(frame: &Frame, range: Metres) -> Real {
        let g = Geodesic::wgs84();
        let o = frame.origin();
        let mut worst: Real = 0.0;
        for i in 0..72 {
            let azi = Real::from(i) * 5.0;
            let (lat, lon): (Real, Real) = g.direct(o.lat, o.lon, azi, range);
            for j in 0..36 {
                let heading = Real::from(j) * 10.0;
                let (lat2, lon2): (Real, Real) = g.direct(lat, lon, heading, 1000.0);
                let d = (frame.to_local(at(lat2, lon2)) - frame.to_local(at(lat, lon))).norm();
                worst = worst.max((d / 1000.0 - 1.0).abs());
            }
        }
        worst
    }

    #[test]
    fn the_scale_error_grows_as_the_square_of_the_range() {
        // Azimuthal equidistant: radial scale 1, azimuthal scale s / m₁₂ ≈ 1 + (s/R)²/6.
        let frame = Frame::new(at(47.4, 8.5)).expect("a frame");
        let r_earth = 6_371_000.0;
        for range in [1_000.0, 10_000.0, 20_000.0, 50_000.0, 100_000.0] {
            let e = scale_error(&frame, range);
            let model = (range / r_earth).powi(2) / 6.0;
            println!(
                "range {:.0} km: worst relative error {e:.2e} (model {model:.2e})",
                range / 1000.0
            );
            assert!(
                e <= 1.05 * model && e >= 0.95 * model,
                "{range}: {e} vs {model}"
            );
        }
    }
}
