//! The answer's path as F3548 volumes (DESIGN §9.7): stretches of the timed path, each
//! buffered by the lateral error and its times widened by the time error, cut where an
//! intent the flight keeps clear of opens or closes, and merged while that keeps the total
//! area × time small.

use parry2d_f64::transformation::convex_hull;

use super::model::{AltitudeBandMsg, GeoUavMsg};
use super::obstacles_in::CIRCLE_SIDES;
use super::projector::GeoChecker;
use crate::geometry::{Aabb, segments_intersect};
use crate::math::{Metres, Real, Seconds, TimeWindow, Vec2, to_parry};

/// How much earlier (and later) than the time error an intent's window is kept clear of,
/// seconds: the volumes are cut half of it before, so a volume ends before the window opens
/// or lies wholly within the time kept clear.
pub(super) const CUT_SLACK_S: Seconds = 1.0;
/// How much more area × time a merged volume may cover than its stretches do apart.
const MERGE_RATIO: Real = 1.5;
/// The most stretches one volume is merged from (its outline has at most this many + 1
/// circles' vertices).
const MERGE_MAX: usize = 16;

/// Default `uav.lateral_error_m`, metres: GNSS (a few metres, 95 %) and a small multirotor's
/// flight-technical error together.
pub const DEFAULT_LATERAL_ERROR_M: Metres = 10.0;
/// Default `uav.vertical_error_m`, metres.
pub const DEFAULT_VERTICAL_ERROR_M: Metres = 10.0;
/// Default `uav.time_error_s`, seconds: how far a vehicle that replans every second may run
/// from its plan's times.
pub const DEFAULT_TIME_ERROR_S: Seconds = 5.0;
/// The largest lateral and vertical error taken, metres.
const MAX_ERROR_M: Metres = 1000.0;
/// The largest time error taken, seconds.
const MAX_TIME_ERROR_S: Seconds = 3600.0;

/// The UAV's lateral error, vertical error and time error, checked.
pub(super) fn uav_errors(v: &mut GeoChecker, uav: &GeoUavMsg) -> (Metres, Metres, Seconds) {
    let mut take = |field: &str, given: Option<Real>, default: Real, lo_open: bool, hi: Real| {
        let x = given.unwrap_or(default);
        let low = if lo_open { x > 0.0 } else { x >= 0.0 };
        if !(x.is_finite() && low && x <= hi) {
            let bound = if lo_open { "> 0" } else { "≥ 0" };
            v.fail(field, format!("must be {bound} and ≤ {hi}, got {x}"));
            return default;
        }
        x
    };
    (
        take(
            "uav.lateral_error_m",
            uav.lateral_error_m,
            DEFAULT_LATERAL_ERROR_M,
            true,
            MAX_ERROR_M,
        ),
        take(
            "uav.vertical_error_m",
            uav.vertical_error_m,
            DEFAULT_VERTICAL_ERROR_M,
            false,
            MAX_ERROR_M,
        ),
        take(
            "uav.time_error_s",
            uav.time_error_s,
            DEFAULT_TIME_ERROR_S,
            false,
            MAX_TIME_ERROR_S,
        ),
    )
}

/// One volume of another operator's intent, converted.
#[derive(Debug, Clone)]
pub(super) struct IntentVolume {
    /// Its field path, `operational_intents[i].details.volumes[j]`.
    pub(super) field: String,
    /// `<intent id>/volumes[j]` (or `off_nominal_volumes[j]`).
    pub(super) id: String,
    /// The intent's priority.
    pub(super) priority: i64,
    /// The outline in the local frame (a circle's is the polygon that contains it).
    pub(super) outline: Vec<Vec2>,
    /// `outline_polygon` or `outline_circle`.
    pub(super) outline_field: &'static str,
    /// Its floor and ceiling, metres.
    pub(super) band: AltitudeBandMsg,
    /// When it is there, seconds after the epoch.
    pub(super) window: TimeWindow,
}

/// What the volumes are drawn with.
#[derive(Debug, Clone)]
pub(super) struct VolumeSpec {
    /// How far the vehicle may stray sideways, metres.
    pub(super) lateral: Metres,
    /// How far it may stray from its altitudes, metres.
    pub(super) vertical: Metres,
    /// How far ahead of or behind its times it may run, seconds.
    pub(super) time: Seconds,
    /// The UAV's altitudes.
    pub(super) band: AltitudeBandMsg,
    /// The intents it keeps clear of: no volume may meet them.
    pub(super) avoided: Vec<IntentVolume>,
}

impl VolumeSpec {
    /// The circumradius of the polygon that contains a circle of the lateral error.
    pub(super) fn outer_radius(&self) -> Metres {
        self.lateral / (std::f64::consts::PI / CIRCLE_SIDES as Real).cos()
    }

    /// The band every volume spans.
    pub(super) fn volume_band(&self) -> AltitudeBandMsg {
        AltitudeBandMsg {
            min: self.band.min - self.vertical,
            max: self.band.max + self.vertical,
        }
    }
}

/// One volume in the local frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PathVolume {
    /// Counter-clockwise, convex.
    pub outline: Vec<Vec2>,
    /// When.
    pub window: TimeWindow,
}

/// The volumes of a timed path in the local frame, with no intent to keep clear of: what
/// `f3548_volumes` draws for it (DESIGN §9.7), for the closed loop's measure.
#[must_use]
pub fn path_volumes(path: &[(Vec2, Seconds)], lateral: Metres, time: Seconds) -> Vec<PathVolume> {
    let spec = VolumeSpec {
        lateral,
        vertical: 0.0,
        time,
        band: AltitudeBandMsg { min: 0.0, max: 0.0 },
        avoided: Vec::new(),
    };
    volumes(path, &spec)
}

/// A stretch of the path: flown from `a` at `ta` to `b` at `tb`.
#[derive(Debug, Clone, Copy)]
struct Stretch {
    a: Vec2,
    ta: Seconds,
    b: Vec2,
    tb: Seconds,
}

/// The volumes of the timed path `path` (waypoints and arrival times, in order).
pub(super) fn volumes(path: &[(Vec2, Seconds)], spec: &VolumeSpec) -> Vec<PathVolume> {
    let stretches = stretches(path, spec);
    let mut out = Vec::new();
    let mut k = 0;
    while k < stretches.len() {
        let mut end = k + 1;
        let mut best = volume_of(&stretches[k..end], spec);
        let mut apart = cost(&best);
        while end < stretches.len() && end - k < MERGE_MAX {
            let merged = volume_of(&stretches[k..=end], spec);
            let next = cost(&volume_of(&stretches[end..=end], spec));
            if cost(&merged) > MERGE_RATIO * (apart + next) || meets_any(&merged, spec) {
                break;
            }
            apart += next;
            best = merged;
            end += 1;
        }
        out.push(best);
        k = end;
    }
    out
}

/// The path's segments, each cut at the times a kept-clear intent near it opens and closes
/// (its window widened as planning widened it, less half the slack).
fn stretches(path: &[(Vec2, Seconds)], spec: &VolumeSpec) -> Vec<Stretch> {
    let widen = spec.time + 0.5 * CUT_SLACK_S;
    let reach = spec.outer_radius();
    let boxes: Vec<Aabb> = spec
        .avoided
        .iter()
        .map(|iv| Aabb::from_points(&iv.outline))
        .collect();
    let mut out = Vec::new();
    for w in path.windows(2) {
        let ((a, ta), (b, tb)) = (w[0], w[1]);
        // Only an intent this segment's volume could reach cuts it.
        let near = Aabb::of_segment(a, b).expanded(reach);
        let mut cuts: Vec<Seconds> = spec
            .avoided
            .iter()
            .zip(&boxes)
            .filter(|(_, b)| near.distance_to(b) <= 0.0)
            .flat_map(|(iv, _)| [iv.window.start - widen, iv.window.end + widen])
            .collect();
        cuts.sort_by(Real::total_cmp);
        let at = |t: Seconds| {
            if tb > ta {
                a + (b - a) * ((t - ta) / (tb - ta))
            } else {
                b
            }
        };
        let mut from = (a, ta);
        for &t in cuts.iter().filter(|&&t| t > ta && t < tb) {
            let here = at(t);
            out.push(Stretch {
                a: from.0,
                ta: from.1,
                b: here,
                tb: t,
            });
            from = (here, t);
        }
        out.push(Stretch {
            a: from.0,
            ta: from.1,
            b,
            tb,
        });
    }
    out
}

/// The one volume holding `stretches`: the hull of the lateral error's polygons around
/// their ends, from the first start to the last end, widened by the time error.
fn volume_of(stretches: &[Stretch], spec: &VolumeSpec) -> PathVolume {
    let r = spec.outer_radius();
    let corners: Vec<_> = stretches
        .iter()
        .flat_map(|s| [s.a, s.b])
        .flat_map(|c| {
            (0..CIRCLE_SIDES).map(move |k| {
                let a = k as Real * std::f64::consts::TAU / CIRCLE_SIDES as Real;
                to_parry(c + Vec2::new(r * a.cos(), r * a.sin()))
            })
        })
        .collect();
    let outline = convex_hull(&corners)
        .into_iter()
        .map(|p| Vec2::new(p.x, p.y))
        .collect();
    let (first, last) = (stretches[0], stretches[stretches.len() - 1]);
    PathVolume {
        outline,
        window: TimeWindow {
            start: first.ta - spec.time,
            end: last.tb + spec.time,
        },
    }
}

/// Area × time, m²·s.
fn cost(v: &PathVolume) -> Real {
    area(&v.outline) * (v.window.end - v.window.start)
}

/// Whether `v` meets an intent the flight keeps clear of, in time, altitude and outline.
fn meets_any(v: &PathVolume, spec: &VolumeSpec) -> bool {
    let band = spec.volume_band();
    spec.avoided
        .iter()
        .any(|iv| meets(v, band, &iv.outline, iv.band, iv.window))
}

/// Whether two volumes share a point: their times overlap for more than an instant, their
/// bands overlap, and their outlines meet.
pub(super) fn meets(
    v: &PathVolume,
    band: AltitudeBandMsg,
    outline: &[Vec2],
    other_band: AltitudeBandMsg,
    window: TimeWindow,
) -> bool {
    v.window.start < window.end
        && window.start < v.window.end
        && band.gap(other_band) <= 0.0
        && Aabb::from_points(&v.outline).distance_to(&Aabb::from_points(outline)) <= 0.0
        && outlines_meet(&v.outline, outline)
}

/// The area of a simple polygon, m².
pub fn area(ring: &[Vec2]) -> Real {
    let n = ring.len();
    0.5 * (0..n)
        .map(|i| {
            let (p, q) = (ring[i], ring[(i + 1) % n]);
            p.x * q.y - q.x * p.y
        })
        .sum::<Real>()
        .abs()
}

/// Whether `p` lies inside the simple polygon `ring` (even-odd rule).
pub(super) fn inside(ring: &[Vec2], p: Vec2) -> bool {
    let n = ring.len();
    let mut odd = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            odd = !odd;
        }
    }
    odd
}

/// Whether two simple polygons share a point: an edge of one crosses an edge of the other,
/// or one holds a vertex of the other.
fn outlines_meet(a: &[Vec2], b: &[Vec2]) -> bool {
    let edges = |r: &[Vec2]| {
        let n = r.len();
        (0..n)
            .map(move |i| (r[i], r[(i + 1) % n]))
            .collect::<Vec<_>>()
    };
    let (ea, eb) = (edges(a), edges(b));
    ea.iter()
        .any(|&(p, q)| eb.iter().any(|&(r, s)| segments_intersect(p, q, r, s)))
        || a.first().is_some_and(|&p| inside(b, p))
        || b.first().is_some_and(|&p| inside(a, p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(avoided: Vec<IntentVolume>) -> VolumeSpec {
        VolumeSpec {
            lateral: 10.0,
            vertical: 5.0,
            time: 5.0,
            band: AltitudeBandMsg {
                min: 100.0,
                max: 100.0,
            },
            avoided,
        }
    }

    #[test]
    fn a_straight_leg_is_one_volume_and_a_long_one_is_cut_by_its_cost() {
        // 100 m in 10 s: its stretches merge, the area × time of one volume being about
        // that of its two halves.
        let path = [
            (Vec2::new(0.0, 0.0), 0.0),
            (Vec2::new(50.0, 0.0), 5.0),
            (Vec2::new(100.0, 0.0), 10.0),
        ];
        let v = volumes(&path, &spec(Vec::new()));
        assert_eq!(v.len(), 1);
        assert_eq!(
            v[0].window,
            TimeWindow {
                start: -5.0,
                end: 15.0
            }
        );
        // The hull of two 16-gons of circumradius 10/cos(π/16) 100 m apart: the stadium of
        // radius 10 m around the leg is inside it, and it is at most 2 % wider.
        let r = 10.0 / (std::f64::consts::PI / 16.0).cos();
        let stadium = 100.0 * 20.0 + std::f64::consts::PI * 100.0;
        let a = area(&v[0].outline);
        assert!(a > stadium && a < 1.04 * stadium, "{a} against {stadium}");
        assert!(inside(&v[0].outline, Vec2::new(50.0, 9.99)));
        assert!(!inside(&v[0].outline, Vec2::new(50.0, r + 0.01)));
        // 10 km in 1000 s: one volume for the whole is ~2× its halves' area × time.
        let path = [
            (Vec2::new(0.0, 0.0), 0.0),
            (Vec2::new(5000.0, 0.0), 500.0),
            (Vec2::new(10_000.0, 0.0), 1000.0),
        ];
        assert_eq!(volumes(&path, &spec(Vec::new())).len(), 2);
    }

    #[test]
    fn a_leg_is_cut_where_a_kept_clear_intent_opens_and_no_volume_meets_it() {
        // The leg crosses a square at 45-55 s, which is there from 100 s on: the volume
        // ends before the square is there (widened by the time error and half the slack).
        let square = IntentVolume {
            field: "operational_intents[0].details.volumes[0]".into(),
            id: "other/volumes[0]".into(),
            priority: 0,
            outline_field: "outline_polygon",
            outline: vec![
                Vec2::new(450.0, -50.0),
                Vec2::new(550.0, -50.0),
                Vec2::new(550.0, 50.0),
                Vec2::new(450.0, 50.0),
            ],
            band: AltitudeBandMsg {
                min: 0.0,
                max: 200.0,
            },
            window: TimeWindow {
                start: 100.0,
                end: 200.0,
            },
        };
        let path = [(Vec2::new(0.0, 0.0), 0.0), (Vec2::new(1500.0, 0.0), 150.0)];
        let s = spec(vec![square.clone()]);
        let v = volumes(&path, &s);
        // Cut at 100 − 5 − 0.5 = 94.5 s: the stretch before ends its volume at 99.5 s.
        assert!(
            v.iter().any(|v| (v.window.end - 99.5).abs() < 1e-9),
            "{v:?}"
        );
        for v in &v {
            let meets_it = meets(
                v,
                s.volume_band(),
                &square.outline,
                square.band,
                square.window,
            );
            // Flown straight, the later stretch (94.5-150 s, 945-1500 m) stays clear of it.
            assert!(!meets_it, "{v:?}");
        }
    }
}
