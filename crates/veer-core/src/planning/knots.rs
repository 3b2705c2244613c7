//! When a moving obstacle's prediction is sampled (DESIGN §3.5): evenly over the horizon,
//! or, for an intent known exactly, at its own points, between which its motion is exactly
//! linear, so that a few long stretches stand for thousands of short ones.

use crate::math::{Real, Seconds};

/// The times of a moving obstacle's knots: at least two, strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum KnotTimes {
    /// `count` knots `step` apart from `t0`.
    Even {
        t0: Seconds,
        step: Seconds,
        count: usize,
    },
    /// Knots at these times.
    At(Vec<Seconds>),
}

impl KnotTimes {
    /// `count` knots (at least two) `step` apart from `t0`.
    pub fn even(t0: Seconds, step: Seconds, count: usize) -> Self {
        KnotTimes::Even {
            t0,
            step,
            count: count.max(2),
        }
    }

    /// Knots at `t_start`, at every time of `inner` strictly between it and `t_end`, and at
    /// `t_end` (a millisecond after `t_start` when it is not later).
    pub fn at(t_start: Seconds, t_end: Seconds, inner: impl Iterator<Item = Seconds>) -> Self {
        let t_end = t_end.max(t_start + 1e-3);
        let mut times = vec![t_start];
        for t in inner {
            if t > t_start && t < t_end && t > times[times.len() - 1] {
                times.push(t);
            }
        }
        times.push(t_end);
        KnotTimes::At(times)
    }

    /// How many knots there are.
    pub fn count(&self) -> usize {
        match self {
            KnotTimes::Even { count, .. } => *count,
            KnotTimes::At(times) => times.len(),
        }
    }

    /// The time of knot `i`.
    pub fn time(&self, i: usize) -> Seconds {
        match self {
            KnotTimes::Even { t0, step, .. } => t0 + i as Real * step,
            KnotTimes::At(times) => times[i],
        }
    }

    /// The time of the first knot.
    pub fn first(&self) -> Seconds {
        self.time(0)
    }

    /// How long stretch `i` (from knot `i` to knot `i + 1`) lasts.
    pub fn duration(&self, i: usize) -> Seconds {
        match self {
            KnotTimes::Even { step, .. } => *step,
            KnotTimes::At(times) => times[i + 1] - times[i],
        }
    }

    /// The middle of stretch `i`.
    pub fn middle(&self, i: usize) -> Seconds {
        match self {
            KnotTimes::Even { t0, step, .. } => t0 + (i as Real + 0.5) * step,
            KnotTimes::At(times) => 0.5 * (times[i] + times[i + 1]),
        }
    }

    /// Where `t` falls, clamped to the first and last knot: the stretch it lies on and how
    /// far along it (0 to 1).
    #[inline]
    pub fn locate(&self, t: Seconds) -> (usize, Real) {
        let last = self.count() - 1;
        match self {
            KnotTimes::Even { t0, step, .. } => {
                let u = ((t - t0) / step).clamp(0.0, last as Real);
                let i = (u.floor() as usize).min(last - 1);
                (i, u - i as Real)
            }
            KnotTimes::At(times) => {
                if t <= times[0] {
                    return (0, 0.0);
                }
                if t >= times[last] {
                    return (last - 1, 1.0);
                }
                let i = times.partition_point(|&x| x <= t).clamp(1, last) - 1;
                (i, (t - times[i]) / (times[i + 1] - times[i]))
            }
        }
    }

    /// [`KnotTimes::locate`] for a `t` known to lie on stretch `k` or a later one: among a
    /// given list of times the search steps on from `k` instead of bisecting the list, for
    /// the segment checks that walk an intent leg by leg.
    #[inline]
    pub fn locate_from(&self, k: usize, t: Seconds) -> (usize, Real) {
        match self {
            KnotTimes::At(times) if times[k] <= t && t < times[times.len() - 1] => {
                let last = times.len() - 1;
                let mut i = k;
                while i + 1 < last && times[i + 1] <= t {
                    i += 1;
                }
                (i, (t - times[i]) / (times[i + 1] - times[i]))
            }
            _ => self.locate(t),
        }
    }

    /// The stretch `t` lies on (the first before it, the last after it).
    pub fn stretch(&self, t: Seconds) -> usize {
        self.locate(t).0
    }

    /// The rate of change of `values` (one per knot) over stretch `k`, and that rate's, from
    /// the stretches on either side.
    pub fn rates<V>(&self, values: &[V], k: usize) -> (V, V)
    where
        V: Copy
            + std::ops::Sub<Output = V>
            + std::ops::Add<Output = V>
            + std::ops::Mul<Real, Output = V>
            + std::ops::Div<Real, Output = V>,
    {
        let last = values.len() - 1;
        let (c0, c1) = (values[k], values[(k + 1).min(last)]);
        let slope = |i: usize| (values[i + 1] - values[i]) / self.duration(i);
        let zero = c0 * 0.0;
        let curvature = match self {
            // Evenly spaced: the second difference, as it always was.
            KnotTimes::Even { step, .. } => {
                if k + 2 <= last {
                    (values[k + 2] - c1 * 2.0 + c0) / (step * step)
                } else if k >= 1 {
                    (c1 - c0 * 2.0 + values[k - 1]) / (step * step)
                } else {
                    zero
                }
            }
            KnotTimes::At(_) => {
                let (i, j) = if k + 2 <= last {
                    (k, k + 1)
                } else if k >= 1 {
                    (k - 1, k)
                } else {
                    return (slope(k), zero);
                };
                (slope(j) - slope(i)) / (0.5 * (self.duration(i) + self.duration(j)))
            }
        };
        ((c1 - c0) / self.duration(k), curvature)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_times_keep_only_those_inside_in_order() {
        let k = KnotTimes::at(
            2.0,
            10.0,
            [1.0, 2.0, 4.0, 4.0, 3.0, 9.0, 10.0, 12.0].into_iter(),
        );
        assert_eq!(k, KnotTimes::At(vec![2.0, 4.0, 9.0, 10.0]));
        assert_eq!(KnotTimes::at(5.0, 5.0, std::iter::empty()).count(), 2);
    }

    #[test]
    fn locating_a_time_among_uneven_knots() {
        let k = KnotTimes::At(vec![0.0, 1.0, 5.0]);
        assert_eq!(k.locate(-1.0), (0, 0.0));
        assert_eq!(k.locate(0.5), (0, 0.5));
        assert_eq!(k.locate(1.0), (1, 0.0));
        assert_eq!(k.locate(4.0), (1, 0.75));
        assert_eq!(k.locate(9.0), (1, 1.0));
        assert_eq!(k.duration(1), 4.0);
        for t in [-1.0, 0.0, 0.5, 1.0, 4.0, 5.0, 9.0] {
            assert_eq!(k.locate_from(0, t), k.locate(t), "{t}");
        }
        assert_eq!(k.locate_from(1, 4.0), (1, 0.75));
        assert_eq!(k.middle(1), 3.0);
    }

    #[test]
    fn even_knots_locate_as_arithmetic_does() {
        let k = KnotTimes::even(10.0, 0.5, 5);
        assert_eq!(k.locate(11.25), (2, 0.5));
        assert_eq!(k.locate(20.0), (3, 1.0));
        assert_eq!(k.time(4), 12.0);
    }

    #[test]
    fn rates_of_a_quadratic_over_uneven_knots() {
        // v = t² at t = 0, 1, 3, 6: slopes 1, 4, 9 over stretches of 1, 2, 3 s, so the
        // second derivative 2 everywhere.
        let k = KnotTimes::At(vec![0.0, 1.0, 3.0, 6.0]);
        let v = [0.0, 1.0, 9.0, 36.0];
        assert_eq!(k.rates(&v, 0), (1.0, 2.0));
        assert_eq!(k.rates(&v, 1), (4.0, 2.0));
        assert_eq!(k.rates(&v, 2), (9.0, 2.0));
        let even = KnotTimes::even(0.0, 1.0, 4);
        assert_eq!(even.rates(&[0.0, 1.0, 4.0, 9.0], 0), (1.0, 2.0));
    }
}
