//! The UAV's time parameterisation under wind (DESIGN §2): constant airspeed, crabbing to
//! hold the track, so ground speed along unit direction u is g = w·u + √(s² − (w×u)²).

use crate::math::{LENGTH_EPS, Metres, Real, Seconds, Vec2, cross};

/// The UAV's airspeed and the wind it flies in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// Airspeed, m/s (> 0).
    pub speed: Real,
    /// Air-mass velocity (where the air moves to), m/s.
    pub wind: Vec2,
}

/// Slowest ground speed a segment is flown at, as a fraction of the airspeed: a headwind
/// that leaves less makes the segment unflyable, so that no time runs to an astronomical
/// (or infinite) value on a wind a hair below the airspeed.
pub const MIN_GROUND_SPEED_RATIO: Real = 1.0e-3;

/// A segment that cannot be flown: the crosswind is at least the airspeed, or the headwind
/// leaves less than [`MIN_GROUND_SPEED_RATIO`] of it as forward ground speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("segment {0} cannot be flown against the wind")]
pub struct Unflyable(pub usize);

impl Flight {
    /// Ground speed along the unit direction `u`, `None` when the segment cannot be flown.
    #[inline]
    #[must_use]
    pub fn ground_speed(&self, u: Vec2) -> Option<Real> {
        let cross_wind = cross(self.wind, u);
        let disc = self.speed * self.speed - cross_wind * cross_wind;
        if disc <= 0.0 {
            return None;
        }
        let g = self.wind.dot(&u) + disc.sqrt();
        (g >= self.speed * MIN_GROUND_SPEED_RATIO).then_some(g)
    }

    /// Time to fly from `a` to `b`; 0 for a zero-length segment.
    #[inline]
    #[must_use]
    pub fn segment_time(&self, a: Vec2, b: Vec2) -> Option<Seconds> {
        let d = b - a;
        let len: Metres = d.norm();
        if len <= LENGTH_EPS {
            return Some(0.0);
        }
        self.ground_speed(d / len).map(|g| len / g)
    }

    /// Arrival time at every waypoint, starting at `start` at `points[0]`.
    pub fn arrival_times(
        &self,
        points: &[Vec2],
        start: Seconds,
    ) -> Result<Vec<Seconds>, Unflyable> {
        let mut times = Vec::with_capacity(points.len());
        let mut t = start;
        times.push(t);
        for (i, w) in points.windows(2).enumerate() {
            t += self.segment_time(w[0], w[1]).ok_or(Unflyable(i))?;
            times.push(t);
        }
        Ok(times)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wind_triangle() {
        let f = Flight {
            speed: 1.0,
            wind: Vec2::new(0.0, 0.6),
        };
        // Crosswind 0.6 on an eastward track: ground speed √(1 − 0.36) = 0.8.
        assert!((f.ground_speed(Vec2::new(1.0, 0.0)).unwrap() - 0.8).abs() < 1e-12);
        // Tailwind adds, headwind subtracts.
        assert!((f.ground_speed(Vec2::new(0.0, 1.0)).unwrap() - 1.6).abs() < 1e-12);
        assert!((f.ground_speed(Vec2::new(0.0, -1.0)).unwrap() - 0.4).abs() < 1e-12);
        let strong = Flight {
            speed: 1.0,
            wind: Vec2::new(0.0, -1.5),
        };
        assert_eq!(strong.ground_speed(Vec2::new(0.0, 1.0)), None);
        assert_eq!(strong.ground_speed(Vec2::new(1.0, 0.0)), None);
        let times = f.arrival_times(
            &[Vec2::zeros(), Vec2::new(0.8, 0.0), Vec2::new(0.8, 1.6)],
            2.0,
        );
        assert_eq!(times.unwrap(), vec![2.0, 3.0, 4.0]);
    }
}
