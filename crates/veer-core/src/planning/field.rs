//! The obstacle set prepared once per request: every obstacle's polygon with its predicted
//! trajectory sampled into knots and the required clearance (safety distance + k·σ(t),
//! DESIGN §3.5) per stretch, so that a candidate segment is checked without any filtering.
//!
//! Moving obstacles are checked in the obstacle's own frame: between two knots both the UAV
//! and the obstacle's reference point move linearly, so the UAV's path relative to the
//! obstacle is a straight segment and its distance to the polygon is exact. For the linear
//! model the trajectory is exactly linear and σ(t)² is convex in t (so the larger end value
//! bounds the stretch); for the CTRA model the chord error between knots is added to the
//! margin. With the CTRA model the polygon also turns with the predicted heading: each
//! stretch is checked in the frame turned by its mid-stretch heading, and the margin grows by
//! what the turn within the stretch and k times the heading's σ can move the polygon.

use std::ops::{Add, Mul, Sub};
use std::sync::OnceLock;

use nalgebra::Matrix2;
use smallvec::SmallVec;

use super::knots::KnotTimes;
use super::risk::{CERTAIN_SIGMA, FAR_Z, Outline};
use super::rule::SafetyRule;
use crate::geometry::space_time::{FOREVER_S, SpaceTimeIndex};
use crate::geometry::{Aabb, Polygon, point_segment_distance2};
use crate::math::{Metres, Real, SAFETY_SLACK, Seconds, TimeWindow, Vec2};
use crate::prediction::{MotionClass, Prediction, largest_sigma, smallest_sigma};

/// One obstacle ready for collision queries.
#[derive(Debug, Clone)]
pub struct FieldObstacle {
    /// Static obstacles: the world polygon. Moving ones: the polygon relative to the
    /// reference point.
    pub polygon: Polygon,
    motion: FieldMotion,
    /// Everything the inflated obstacle can cover over the horizon.
    reach: Aabb,
    /// The polygon's hull grown by `grow`, for the collision risk: made when first asked
    /// for, since most obstacles of a crowded field never are (a fleet's other UAVs, whose
    /// hard tier lasts the whole horizon, only in the answer's risk).
    outline: OnceLock<Outline>,
    /// The safety distance, by which `outline` grows the polygon.
    grow: Metres,
    /// Everything within [`FAR_Z`] σ of the grown polygon over the horizon: where the risk
    /// can be more than nothing.
    risk_reach: Aabb,
    /// When this obstacle's hard tier ends: the field's, or the horizon for one whose
    /// motion is known exactly.
    hard_until: Seconds,
    /// When a static obstacle exists (DESIGN §3.10); `None`: always.
    window: Option<TimeWindow>,
}

/// Whether a check honours the obstacles' time windows, or takes every obstacle as always
/// there (what a test that knows no time, as the visibility graph's, needs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Windows {
    /// A windowed obstacle is there only within its window.
    Honoured,
    /// Every obstacle is there at all times.
    Ignored,
}

#[derive(Debug, Clone)]
#[allow(
    clippy::large_enum_variant,
    reason = "one per obstacle of a plan, read in the hottest loop: no box to follow"
)]
enum FieldMotion {
    Static {
        margin: Metres,
        /// The position's covariance (0 without a track).
        covariance: Matrix2<Real>,
    },
    Moving {
        knots: KnotTimes,
        centers: Vec<Vec2>,
        /// Polygon rotation at each knot (empty: the polygon only translates).
        angles: Vec<Real>,
        /// Required clearance on the stretch from knot i to knot i + 1.
        margins: Vec<Metres>,
        /// The reference point's covariance at each knot, a heading error's reach included
        /// as an isotropic part (what the collision risk is computed from).
        covariances: Vec<Matrix2<Real>>,
        /// How far the polygon reaches from the reference point, however it turns.
        radius: Metres,
        /// The largest σ of each knot's covariance (∞ where it is not finite).
        sigmas: Vec<Metres>,
        /// The largest of `sigmas` up to each knot: a bound on the largest over any
        /// stretch ending there, to skip hours of a long mission far from the obstacle in
        /// a few steps.
        sigmas_so_far: Vec<Metres>,
        /// The reference point's highest speed between knots.
        top_speed: Real,
        /// The error beyond the hard horizon, when the horizon ends within the prediction.
        frozen: Option<Frozen>,
        /// Per [`BLOCK`] stretches: the box of their knots' reference points and their
        /// largest clearance, to pass over a whole block the UAV stays far from.
        blocks: Vec<(Aabb, Metres)>,
    },
}

/// A moving obstacle's error from the first knot beyond the hard horizon on: what it is at
/// the hard horizon (DESIGN §3.9), so that a stretch over which the vehicle's motion
/// relative to the polygon is straight has its risk in closed form.
#[derive(Debug, Clone)]
struct Frozen {
    /// The first knot beyond the hard horizon.
    from: usize,
    covariance: Matrix2<Real>,
    /// Its smallest σ.
    sigma_lo: Metres,
    /// Whether the reference point moves on a straight line at a constant speed from
    /// `from` on, and the polygon does not turn: then no stretch needs splitting.
    straight: bool,
}

/// One stretch of a segment between prediction knots, as [`FieldObstacle::for_each_piece`]
/// hands it out: the UAV relative to the obstacle's reference point (world positions for a
/// static obstacle), in the frame turned by the stretch's mid heading.
#[derive(Debug, Clone, Copy)]
struct Piece {
    r0: Vec2,
    r1: Vec2,
    /// The clearance required on the stretch.
    margin: Metres,
}

/// The longest slice of an exact intent's leg that one box of the field's index bounds,
/// metres: about a candidate segment's length, so that a box meets few segments that do not
/// come near.
const SLICE_M: Metres = 100.0;
/// The most slices a leg is cut into, however long.
const MAX_SLICES: Real = 256.0;

/// Stretches per block of [`FieldMotion::Moving::blocks`].
const BLOCK: usize = 16;

/// `v` turned by `angle` radians counter-clockwise.
fn rotate(v: Vec2, angle: Real) -> Vec2 {
    if angle == 0.0 {
        return v;
    }
    let (s, c) = angle.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The result of checking one segment against one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentCheck {
    /// Largest shortfall of clearance below the required margin (0 when safe).
    pub penetration: Metres,
}

/// All obstacles of a request, prepared for the planner.
#[derive(Debug, Clone)]
pub struct ObstacleField {
    /// The obstacles, in request order.
    pub obstacles: Vec<FieldObstacle>,
    /// The horizon: no prediction is trusted after this time.
    pub t_end: Seconds,
    /// The UAV's safety distance, which every obstacle's margin includes.
    pub safety_distance: Metres,
    /// The rule the field was built for (DESIGN §3.9).
    pub rule: SafetyRule,
    /// When the hard tier ends: k·σ is kept up to here, the risk is counted from here on.
    pub hard_until: Seconds,
    /// The obstacles' boxes in space and time, from [`BROAD_PHASE_MIN`] obstacles on: a
    /// segment is then checked only against the obstacles that can be near it while it is
    /// flown, instead of against every one.
    broad_phase: Option<SpaceTimeIndex>,
}

/// Obstacle count from which [`ObstacleField::penetration`] goes through the index. Measured
/// with `cargo bench --bench plan -- 'crowded|intents'` (BENCHMARKS.md): among 16-40 timed
/// paths or 16-50 boxes a plan takes as long either way, among 128 and 256 timed paths the
/// index makes it 6-7 times, among 128 and 256 boxes 1.2-1.3 times as fast.
pub const BROAD_PHASE_MIN: usize = 16;

/// The error a motion known exactly is given for its risk, metres: small enough that the
/// risk is 0 for a path that keeps the margin and about 1 for each entry into it.
pub const EXACT_SIGMA: Metres = 0.01;

/// How an obstacle enters the field.
pub struct FieldInput<'a> {
    /// Polygon in world coordinates (static, no track) or relative to the reference point.
    pub polygon: &'a Polygon,
    /// The fitted motion model.
    pub prediction: &'a Prediction,
    /// Whether `polygon` is relative to the track's reference point.
    pub relative: bool,
    /// When a static obstacle exists (DESIGN §3.10); `None`: always.
    pub window: Option<TimeWindow>,
    /// What a static obstacle needs beyond the safety distance (DESIGN §3.10).
    pub clearance: Metres,
}

impl ObstacleField {
    /// Samples each prediction from `t_start` to `t_end` (DESIGN §3.4–3.5) for `rule`
    /// (DESIGN §3.9).
    #[must_use]
    pub fn new(
        inputs: &[FieldInput<'_>],
        rule: SafetyRule,
        t_start: Seconds,
        t_end: Seconds,
    ) -> Self {
        let hard_until = t_start + rule.hard_horizon;
        let obstacles = inputs
            .iter()
            .map(|input| prepare(input, &rule, hard_until, t_start, t_end))
            .collect::<Vec<FieldObstacle>>();
        let broad_phase = (obstacles.len() >= BROAD_PHASE_MIN).then(|| {
            SpaceTimeIndex::new(obstacles.iter().enumerate().flat_map(|(i, o)| {
                o.swept_boxes()
                    .into_iter()
                    .map(move |(plane, from, to)| (i, plane, from, to))
            }))
        });
        ObstacleField {
            obstacles,
            t_end,
            safety_distance: rule.safety_distance,
            rule,
            hard_until,
            broad_phase,
        }
    }

    /// The collision risk the segment runs beyond the hard horizon, summed over the moving
    /// obstacles: what the risk budget counts (DESIGN §3.9). A static obstacle's σ does not
    /// grow, and its k·σ margin is kept over the whole path instead.
    #[must_use]
    pub fn soft_risk(&self, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> Real {
        if tb <= self.hard_until {
            return 0.0;
        }
        self.obstacles
            .iter()
            .map(|o| self.soft_risk_of(o, a, ta, b, tb))
            .sum()
    }

    /// [`ObstacleField::soft_risk`] against one of the field's obstacles.
    #[must_use]
    pub fn soft_risk_of(
        &self,
        o: &FieldObstacle,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
    ) -> Real {
        if !o.is_moving() || tb <= o.hard_until {
            return 0.0;
        }
        o.risk_with_peak(a, ta, b, tb.min(self.t_end), self.hard_until)
            .0
    }

    /// Checks the segment flown from `a` at time `ta` to `b` at `tb` against obstacle `i`.
    #[inline]
    #[must_use]
    pub fn check(&self, i: usize, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> SegmentCheck {
        self.obstacles[i].check(a, ta, b, tb, self.t_end, Windows::Honoured)
    }

    /// Whether some of `obstacles` (indices into the field) move along paths known exactly
    /// and none of them moves in a way only predicted: past such obstacles a detour is
    /// searched for with less effort (DESIGN §5.2).
    #[must_use]
    pub fn only_known_motion(&self, obstacles: &[usize]) -> bool {
        let of = |i: &usize| &self.obstacles[*i];
        obstacles
            .iter()
            .all(|i| !of(i).is_moving() || of(i).is_known_exactly())
            && obstacles.iter().any(|i| of(i).is_known_exactly())
    }

    /// Whether no obstacle moves or comes and goes: then a segment's penetration does not
    /// depend on when it is flown.
    #[must_use]
    pub fn is_static(&self) -> bool {
        self.obstacles.iter().all(|o| !o.is_timed())
    }

    /// Sum over obstacles of the clearance shortfall of one segment (0 when it is safe).
    #[inline]
    #[must_use]
    pub fn penetration(&self, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> Metres {
        let check = |o: &FieldObstacle| {
            o.check(a, ta, b, tb, self.t_end, Windows::Honoured)
                .penetration
        };
        match self.near(a, ta, b, tb) {
            None => self.obstacles.iter().map(check).sum(),
            Some(near) => near.iter().map(|&i| check(&self.obstacles[i])).sum(),
        }
    }

    /// The obstacles, in order, that the segment flown from `a` at `ta` to `b` at `tb` can
    /// come near by the index; `None`: every one, without an index or for a segment that ends
    /// past the horizon (which every moving obstacle answers, wherever it is).
    fn near(&self, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> Option<SmallVec<[usize; 16]>> {
        let index = self.broad_phase.as_ref()?;
        if tb > self.t_end + 1e-9 {
            return None;
        }
        let mut near = SmallVec::new();
        index.for_each_meeting(&Aabb::of_segment(a, b), ta.min(tb), ta.max(tb), |i| {
            near.push(i);
        });
        near.sort_unstable();
        near.dedup();
        Some(near)
    }

    /// Whether the segment keeps every obstacle's margin: [`ObstacleField::penetration`] is
    /// 0, found without measuring past the first obstacle it violates.
    #[must_use]
    pub fn is_clear(&self, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> bool {
        self.is_clear_with(a, ta, b, tb, Windows::Honoured)
    }

    /// [`ObstacleField::is_clear`], with the time windows honoured or not.
    #[must_use]
    pub fn is_clear_with(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
        windows: Windows,
    ) -> bool {
        let clear =
            |o: &FieldObstacle| o.check(a, ta, b, tb, self.t_end, windows).penetration <= 0.0;
        match self.near(a, ta, b, tb) {
            None => self.obstacles.iter().all(clear),
            Some(near) => near.iter().all(|&i| clear(&self.obstacles[i])),
        }
    }
}

impl FieldObstacle {
    /// The polygon's hull grown by the safety distance, for the collision risk.
    fn outline(&self) -> &Outline {
        self.outline
            .get_or_init(|| Outline::new(&self.polygon, self.grow))
    }

    /// The world polygon at time `t` and the clearance required from it then.
    #[must_use]
    pub fn at(&self, t: Seconds) -> (Polygon, Metres) {
        match &self.motion {
            FieldMotion::Static { margin, .. } => (self.polygon.clone(), *margin),
            FieldMotion::Moving { .. } => {
                let (c, m) = self.center_and_margin(t);
                (self.polygon.rotated(self.angle_at(t)).translated(c), m)
            }
        }
    }

    /// The polygon's rotation at `t` (0 unless it turns with a maneuvering target).
    fn angle_at(&self, t: Seconds) -> Real {
        match &self.motion {
            FieldMotion::Moving { knots, angles, .. } if !angles.is_empty() => {
                let (i, f) = knots.locate(t);
                angles[i] + (angles[i + 1] - angles[i]) * f
            }
            _ => 0.0,
        }
    }

    /// The polygon's box relative to its reference point under any rotation it may take.
    fn local_box(&self) -> Aabb {
        match &self.motion {
            FieldMotion::Moving { angles, .. } if !angles.is_empty() => {
                let r = self.polygon.radius();
                Aabb {
                    min: Vec2::new(-r, -r),
                    max: Vec2::new(r, r),
                }
            }
            _ => *self.polygon.aabb(),
        }
    }

    /// Boxes over spans of time that hold every place where this obstacle requires clearance
    /// then: a static one's reach at all times (its time window is the check's to honour);
    /// a moving one's per [`BLOCK`] stretches, or for an exact intent per slice of a leg
    /// at most [`SLICE_M`] long, the first reaching back and the last on for ever, since the
    /// prediction is held at its ends.
    fn swept_boxes(&self) -> Vec<(Aabb, Seconds, Seconds)> {
        let FieldMotion::Moving {
            knots,
            centers,
            margins,
            blocks,
            ..
        } = &self.motion
        else {
            return vec![(self.reach, -FOREVER_S, FOREVER_S)];
        };
        let local = self.local_box();
        let grown = |plane: Aabb, margin: Metres| {
            Aabb {
                min: plane.min + local.min,
                max: plane.max + local.max,
            }
            .expanded(margin.min(1e12) + SAFETY_SLACK)
        };
        let mut boxes: Vec<(Aabb, Seconds, Seconds)> = match knots {
            KnotTimes::At(_) => margins
                .iter()
                .enumerate()
                .flat_map(|(k, &margin)| {
                    let (a, b) = (centers[k], centers[k + 1]);
                    let (t0, dt) = (knots.time(k), knots.duration(k));
                    let slices = ((b - a).norm() / SLICE_M).ceil().clamp(1.0, MAX_SLICES);
                    (0..slices as usize).map(move |j| {
                        let (u0, u1) = (j as Real / slices, (j + 1) as Real / slices);
                        let plane = Aabb::of_segment(a + (b - a) * u0, a + (b - a) * u1);
                        (grown(plane, margin), t0 + dt * u0, t0 + dt * u1)
                    })
                })
                .collect(),
            KnotTimes::Even { .. } => blocks
                .iter()
                .enumerate()
                .map(|(b, &(plane, margin))| {
                    let end = ((b + 1) * BLOCK).min(margins.len());
                    (grown(plane, margin), knots.time(b * BLOCK), knots.time(end))
                })
                .collect(),
        };
        if let Some(first) = boxes.first_mut() {
            first.1 = -FOREVER_S;
        }
        if let Some(last) = boxes.last_mut() {
            last.2 = FOREVER_S;
        }
        boxes
    }

    /// The world bounding box at time `t` and the clearance required from it then, without
    /// moving the polygon itself.
    #[must_use]
    pub fn aabb_at(&self, t: Seconds) -> (Aabb, Metres) {
        let b = self.local_box();
        match &self.motion {
            FieldMotion::Static { margin, .. } => (b, *margin),
            FieldMotion::Moving { .. } => {
                let (c, m) = self.center_and_margin(t);
                (
                    Aabb {
                        min: b.min + c,
                        max: b.max + c,
                    },
                    m,
                )
            }
        }
    }

    /// The reference point (world origin for static obstacles) and required margin at `t`.
    #[must_use]
    pub fn center_and_margin(&self, t: Seconds) -> (Vec2, Metres) {
        match &self.motion {
            FieldMotion::Static { margin, .. } => (Vec2::zeros(), *margin),
            FieldMotion::Moving {
                knots,
                centers,
                margins,
                ..
            } => {
                let (c, i) = interpolate(knots, centers, t);
                (c, margins[i])
            }
        }
    }

    /// The largest σ of the error the risk is judged with at `t` (the error at the hard
    /// horizon beyond it, DESIGN §3.9); ∞ where it is not finite.
    #[must_use]
    pub fn sigma_at(&self, t: Seconds) -> Metres {
        match &self.motion {
            FieldMotion::Static { covariance, .. } => largest_sigma(covariance),
            FieldMotion::Moving { knots, sigmas, .. } => {
                let (i, f) = knots.locate(t);
                sigmas[i] + (sigmas[i + 1] - sigmas[i]) * f
            }
        }
    }

    /// Whether it moves along a path known exactly (an intent without error): then its knots
    /// are that path's own points (DESIGN §3.5).
    #[must_use]
    pub fn is_known_exactly(&self) -> bool {
        matches!(
            &self.motion,
            FieldMotion::Moving {
                knots: KnotTimes::At(_),
                ..
            }
        )
    }

    /// Whether the obstacle moves.
    #[must_use]
    pub fn is_moving(&self) -> bool {
        matches!(self.motion, FieldMotion::Moving { .. })
    }

    /// Whether where the obstacle is depends on the time: it moves, or it comes and goes.
    #[must_use]
    pub fn is_timed(&self) -> bool {
        self.is_moving() || self.window.is_some()
    }

    /// The largest margin this obstacle ever requires.
    #[must_use]
    pub fn max_margin(&self) -> Metres {
        match &self.motion {
            FieldMotion::Static { margin, .. } => *margin,
            FieldMotion::Moving { margins, .. } => margins.iter().copied().fold(0.0, Real::max),
        }
    }

    fn check(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
        t_end: Seconds,
        windows: Windows,
    ) -> SegmentCheck {
        if Aabb::of_segment(a, b).distance_to(&self.reach) > 0.0 {
            return SegmentCheck { penetration: 0.0 };
        }
        // Beyond the horizon nothing is known: treat it as a collision so that no plan
        // relies on it (a GA candidate that slow is never the answer).
        if self.is_moving() && tb > t_end + 1e-9 {
            return SegmentCheck {
                penetration: self.max_margin().min(1e12) + (tb - t_end),
            };
        }
        let mut worst: Metres = 0.0;
        self.for_each_piece(a, ta, b, tb, true, windows, |piece| {
            let need = piece.margin + SAFETY_SLACK;
            let d = self
                .polygon
                .distance_to_segment_within(piece.r0, piece.r1, need);
            worst = worst.max(need - d);
        });
        SegmentCheck {
            penetration: worst.max(0.0),
        }
    }

    /// The collision risk of the segment flown from `a` at `ta` to `b` at `tb`, counted from
    /// time `from` on: the expected number of entries into the polygon grown by the safety
    /// distance (DESIGN §3.8).
    /// Also gives the middle of the stretch that contributes most (its start when none does).
    #[must_use]
    pub fn risk_with_peak(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
        from: Seconds,
    ) -> (Real, Seconds) {
        if tb <= from || Aabb::of_segment(a, b).distance_to(&self.risk_reach) > 0.0 {
            return (0.0, ta);
        }
        let (a, ta) = if ta < from {
            (a + (b - a) * ((from - ta) / (tb - ta)), from)
        } else {
            (a, ta)
        };
        match &self.motion {
            FieldMotion::Moving { .. } => self.moving_risk(a, ta, b, tb),
            FieldMotion::Static { covariance, .. } => match self.window {
                None => self.frozen_risk(a, ta, b, tb, covariance),
                Some(w) => match w.clip(a, ta, b, tb) {
                    Some((a, ta, b, tb)) => self.frozen_risk(a, ta, b, tb, covariance),
                    None => (0.0, ta),
                },
            },
        }
    }

    /// Whether a segment from `a` to `b` can run any risk against the obstacle at all: it
    /// touches the box of everything within [`FAR_Z`] σ of the grown polygon over the
    /// horizon.
    #[must_use]
    pub fn within_risk_reach(&self, a: Vec2, b: Vec2) -> bool {
        Aabb::of_segment(a, b).distance_to(&self.risk_reach) <= 0.0
    }

    /// An upper bound on the chance that a vehicle at `p` at time `t` is within the safety
    /// distance of the obstacle, under its prediction (1 past the horizon `t_end`).
    #[must_use]
    pub fn inside_chance(&self, p: Vec2, t: Seconds, t_end: Seconds) -> Real {
        match &self.motion {
            FieldMotion::Static { covariance, .. } => {
                if !self.within_risk_reach(p, p) || self.window.is_some_and(|w| !w.contains(t)) {
                    return 0.0;
                }
                self.outline().inside_bound(p, covariance)
            }
            FieldMotion::Moving {
                knots,
                centers,
                covariances,
                ..
            } => {
                if t > t_end {
                    return 1.0;
                }
                let (k, u) = knots.locate(t);
                let c = along(centers, (k, u));
                let cov = along(covariances, (k, u));
                let r = p - c;
                if r.norm() > self.outline().radius + FAR_Z * largest_sigma(&cov) {
                    return 0.0;
                }
                let turn = -self.angle_at(t);
                self.outline()
                    .inside_bound(rotate(r, turn), &rotated_matrix(cov, turn))
            }
        }
    }

    /// The risk of a segment past a moving obstacle. Stretches that cannot come within
    /// [`FAR_Z`] σ of K are skipped whole. Where the error no longer changes (beyond the
    /// hard horizon), a stretch over which the vehicle's path in the polygon's frame stays
    /// within [`CHORD_SIGMAS`] σ of its chord has its risk in closed form. Elsewhere time is
    /// integrated in steps of its own: each as long as the relative motion takes to cover
    /// [`RISK_STEP_SIGMAS`] σ (at least [`RISK_STEP_MIN`], at most [`RISK_STEP_MAX`] and a
    /// tenth of the time since the first knot, over which σ grows little), two
    /// Gauss–Legendre nodes each.
    fn moving_risk(&self, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> (Real, Seconds) {
        let FieldMotion::Moving {
            knots,
            centers,
            angles,
            covariances,
            sigmas,
            sigmas_so_far,
            top_speed,
            frozen,
            ..
        } = &self.motion
        else {
            return (0.0, ta);
        };
        let outline = self.outline();
        let duration = tb - ta;
        let v_uav = if duration > 0.0 {
            (b - a) / duration
        } else {
            Vec2::zeros()
        };
        let knot = |t: Seconds| knots.stretch(t);
        let (mut total, mut peak) = (0.0, (0.0, ta));
        let uav_at = |t: Seconds| a + v_uav * (t - ta);
        let center_at = |t: Seconds| interpolate(knots, centers, t).0;
        // The vehicle in the polygon's own frame.
        let relative = |t: Seconds| {
            let r = uav_at(t) - center_at(t);
            if angles.is_empty() {
                r
            } else {
                rotate(r, -self.angle_at(t))
            }
        };
        // Nothing moves apart faster than this.
        let closing = v_uav.norm() + top_speed;
        let mut span = tb - ta;
        let mut t = ta;
        while t < tb {
            let k = knot(t);
            // Skipped: as long as the vehicle cannot reach 6σ of K (σ the largest over the
            // next [`SKIP_MAX`] seconds).
            let ahead = (t + SKIP_MAX).min(tb);
            let widest = sigmas[k..=(knot(ahead) + 1)]
                .iter()
                .copied()
                .fold(0.0, Real::max);
            if !widest.is_finite() {
                return (1.0, t);
            }
            let far = |widest: Metres| {
                (uav_at(t) - center_at(t)).norm() - outline.radius - FAR_Z * widest
            };
            let gap = far(widest);
            if gap > 0.0 {
                let mut skip = if closing > 0.0 {
                    (gap / closing).min(ahead - t)
                } else {
                    ahead - t
                };
                // Far enough to skip the whole look-ahead: look twice as far, with the
                // largest σ so far standing for the largest over the longer stretch, while
                // the gap still covers it.
                let mut window = ahead - t;
                while skip >= window && t + window < tb {
                    window *= 2.0;
                    let until = (t + window).min(tb);
                    let gap = far(sigmas_so_far[knot(until) + 1].min(Real::MAX));
                    let longer = if closing > 0.0 {
                        (gap / closing).min(until - t)
                    } else {
                        until - t
                    };
                    if longer <= skip {
                        break;
                    }
                    skip = longer;
                }
                if t + skip >= tb {
                    break;
                }
                if skip >= RISK_STEP_MIN {
                    t += skip;
                    continue;
                }
            }
            let v_obstacle = (centers[k + 1] - centers[k]) / knots.duration(k);
            let v_rel = v_uav - v_obstacle;
            let frozen_here = frozen.as_ref().filter(|f| k >= f.from);
            let (sigma_lo, sigma_hi) = (sigmas[k].min(sigmas[k + 1]), sigmas[k].max(sigmas[k + 1]));
            let h = (RISK_STEP_SIGMAS * sigma_lo.max(CERTAIN_SIGMA) / v_rel.norm().max(1e-9))
                .min(RISK_STEP_MAX)
                .min(0.1 * (t - knots.first()).max(10.0 * RISK_STEP_MIN))
                .max(RISK_STEP_MIN)
                .min(tb - t);
            if sigma_hi < CERTAIN_SIGMA {
                t += h;
                continue;
            }
            if let Some(f) = frozen_here {
                // The longest stretch (from twice the last one, halving) whose path in the
                // polygon's frame stays near its chord, if longer than a time step.
                let allowed = CHORD_SIGMAS * f.sigma_lo.max(CERTAIN_SIGMA);
                span = if f.straight {
                    tb - t
                } else {
                    (2.0 * span).min(tb - t)
                };
                // The chord's ends, once the stretch is longer than a time step. Halving
                // reuses the samples: the old quarter and half points are the new half point
                // and end.
                let mut chord = None;
                if span > h {
                    let r0 = relative(t);
                    let mut end = relative(t + span);
                    if f.straight {
                        chord = Some((r0, end));
                    } else {
                        let mut inner = [0.25, 0.5, 0.75].map(|u| relative(t + span * u));
                        loop {
                            let bend = [0.25, 0.5, 0.75]
                                .iter()
                                .zip(&inner)
                                .map(|(&u, r)| (r - (r0 + (end - r0) * u)).norm())
                                .fold(0.0, Real::max);
                            if bend <= allowed {
                                chord = Some((r0, end));
                                break;
                            }
                            span *= 0.5;
                            if span <= h {
                                break;
                            }
                            end = inner[1];
                            inner = [
                                relative(t + span * 0.25),
                                inner[0],
                                relative(t + span * 0.75),
                            ];
                        }
                    }
                }
                if let Some((r0, r1)) = chord {
                    let reach = outline.radius + FAR_Z * sigma_hi;
                    if point_segment_distance2(Vec2::zeros(), r0, r1) <= reach * reach {
                        let turn = -self.angle_at(t + 0.5 * span);
                        let (here, after) = outline.straight_pass(
                            r0,
                            (r1 - r0) / span,
                            span,
                            &rotated_matrix(f.covariance, turn),
                        );
                        total += here;
                        if here > peak.0 {
                            peak = (here, t + after);
                        }
                    }
                    t += span;
                    continue;
                }
            }
            let mid = t + 0.5 * h;
            let r_mid = a + v_uav * (mid - ta) - interpolate(knots, centers, mid).0;
            let reach = outline.radius + FAR_Z * sigma_hi + 0.5 * h * v_rel.norm();
            if r_mid.norm() <= reach {
                let (rate, curvature) = knots.rates(covariances, k);
                let spin = if angles.is_empty() {
                    0.0
                } else {
                    (angles[k + 1] - angles[k]) / knots.duration(k)
                };
                let mut here = 0.0;
                for (x, w) in RISK_NODES {
                    let s = t + h * x;
                    let (kk, u) = knots.locate(s);
                    let c = along(centers, (kk, u));
                    let turn = -self.angle_at(s);
                    let cov = along(covariances, (kk, u));
                    let r = rotate(a + v_uav * (s - ta) - c, turn);
                    // In the polygon's turning frame the vehicle also moves by −ω × r.
                    let v = rotate(v_rel, turn) - Vec2::new(-r.y, r.x) * spin;
                    let turned = |m: Matrix2<Real>| rotated_matrix(m, turn);
                    here += w
                        * h
                        * outline.entry_rate(r, v, &turned(cov), &turned(rate), &turned(curvature));
                }
                total += here;
                if here > peak.0 {
                    peak = (here, mid);
                }
            }
            t += h;
        }
        (total, peak.1)
    }

    /// The risk of a segment past a static obstacle, whose error stays what it is now
    /// (`cov`): a straight pass against a constant error, in closed form.
    fn frozen_risk(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
        cov: &Matrix2<Real>,
    ) -> (Real, Seconds) {
        let dt = tb - ta;
        if dt <= 0.0 {
            return (0.0, ta);
        }
        if !cov.iter().all(|c| c.is_finite()) {
            // Nothing is known of where the obstacle is: no plan may count on missing it.
            return (1.0, ta);
        }
        if largest_sigma(cov) < CERTAIN_SIGMA {
            return (0.0, ta);
        }
        let (risk, after) = self.outline().straight_pass(a, (b - a) / dt, dt, cov);
        (risk, ta + after)
    }

    /// The smallest distance between the UAV on this segment and the (uninflated) obstacle,
    /// negative (minus the depth at the sampled deepest point) when the segment enters it.
    #[must_use]
    pub fn clearance(&self, a: Vec2, ta: Seconds, b: Vec2, tb: Seconds) -> Metres {
        let mut best = Real::INFINITY;
        self.for_each_piece(a, ta, b, tb, false, Windows::Honoured, |piece| {
            let (r0, r1) = (piece.r0, piece.r1);
            let d = self.polygon.distance_to_segment(r0, r1);
            if d > 0.0 {
                best = best.min(d);
            } else {
                // Inside: report how deep the piece goes, sampled finely along it.
                let depth = (0..=64)
                    .map(|i| {
                        self.polygon
                            .signed_distance(r0 + (r1 - r0) * (i as Real / 64.0))
                    })
                    .fold(Real::INFINITY, Real::min);
                best = best.min(depth.min(0.0));
            }
        });
        best
    }

    /// Whether the UAV on this segment comes within `distance` (at most the safety distance)
    /// of the predicted polygon.
    #[must_use]
    pub fn comes_within(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
        distance: Metres,
    ) -> bool {
        if Aabb::of_segment(a, b).distance_to(&self.reach) > 0.0 {
            return false;
        }
        let mut near = false;
        // The pieces' margins are at least the safety distance, so skipping by them skips
        // nothing within `distance`.
        self.for_each_piece(a, ta, b, tb, true, Windows::Honoured, |piece| {
            near = near
                || self
                    .polygon
                    .distance_to_segment_within(piece.r0, piece.r1, distance)
                    < distance.max(Real::MIN_POSITIVE);
        });
        near
    }

    /// Calls `f` for each [`Piece`] of the segment between prediction knots. With `only_near`,
    /// stretches that stay farther from the reference point than the polygon's radius plus
    /// the clearance (and the slack) are left out: they keep the clearance, however the
    /// polygon is turned, and most stretches of most segments are such. A windowed static
    /// obstacle hands out the part flown within its window (DESIGN §3.10), unless `windows`
    /// says to ignore it.
    #[allow(
        clippy::too_many_arguments,
        reason = "a segment in time, and how to walk it"
    )]
    fn for_each_piece(
        &self,
        a: Vec2,
        ta: Seconds,
        b: Vec2,
        tb: Seconds,
        only_near: bool,
        windows: Windows,
        mut f: impl FnMut(&Piece),
    ) {
        match &self.motion {
            FieldMotion::Static { margin, .. } => {
                let (r0, r1) = match (self.window, windows) {
                    (Some(w), Windows::Honoured) => match w.clip(a, ta, b, tb) {
                        Some((r0, _, r1, _)) => (r0, r1),
                        None => return,
                    },
                    _ => (a, b),
                };
                f(&Piece {
                    r0,
                    r1,
                    margin: *margin,
                });
            }
            FieldMotion::Moving {
                knots,
                centers,
                angles,
                margins,
                radius,
                blocks,
                ..
            } => {
                let duration = tb - ta;
                let last = centers.len() - 1;
                let per_second = if duration > 0.0 { 1.0 / duration } else { 0.0 };
                let uav_at = |t: Seconds| a + (b - a) * ((t - ta) * per_second);
                // The reference point at `t`, on stretch `k` or a later one.
                let center_on = |k: usize, t: Seconds| along(centers, knots.locate_from(k, t));
                let mut s0 = ta;
                let mut k = knots.stretch(ta);
                let mut block_checked = usize::MAX;
                // The UAV relative to the reference point at s0, when the last stretch ended
                // there.
                let mut at_s0: Option<Vec2> = None;
                loop {
                    let block = k / BLOCK;
                    if only_near && block != block_checked {
                        block_checked = block;
                        // Where the UAV is while the obstacle is on this block's stretches
                        // (the last one goes on to the segment's end, the obstacle at its
                        // last knot): if that stays far from every reference point of the
                        // block, no stretch of it can come near.
                        let k_end = ((block + 1) * BLOCK).min(last);
                        let s_end = if k_end >= last {
                            tb
                        } else {
                            knots.time(k_end).min(tb)
                        };
                        let (box_, margin) = &blocks[block];
                        let uav = Aabb::of_segment(uav_at(s0), uav_at(s_end));
                        if uav.distance_to(box_) > radius + margin + SAFETY_SLACK {
                            if s_end >= tb {
                                break;
                            }
                            s0 = s_end;
                            k = k_end;
                            at_s0 = None;
                            continue;
                        }
                    }
                    let knot_end = knots.time(k + 1);
                    let at_knot = k + 1 < last && knot_end < tb;
                    let s1 = if at_knot { knot_end } else { tb };
                    let u0 = at_s0.unwrap_or_else(|| uav_at(s0) - center_on(k, s0));
                    // At a knot the reference point is the knot's own.
                    let u1 = uav_at(s1)
                        - if at_knot {
                            centers[k + 1]
                        } else {
                            center_on(k, s1)
                        };
                    at_s0 = Some(u1);
                    let reach = radius + margins[k] + SAFETY_SLACK;
                    if !only_near || point_segment_distance2(Vec2::zeros(), u0, u1) <= reach * reach
                    {
                        // Into the frame turned by the stretch's mid heading, where the
                        // UAV's relative motion is still a straight segment.
                        let turn = if angles.is_empty() {
                            0.0
                        } else {
                            -0.5 * (angles[k] + angles[k + 1])
                        };
                        f(&Piece {
                            r0: rotate(u0, turn),
                            r1: rotate(u1, turn),
                            margin: margins[k],
                        });
                    }
                    if s1 >= tb {
                        break;
                    }
                    s0 = s1;
                    k += 1;
                }
            }
        }
    }
}

/// Gauss–Legendre nodes and weights on [0, 1] for the risk's time integral.
const RISK_NODES: [(Real, Real); 2] = [
    (0.211_324_865_405_187_1, 0.5),
    (0.788_675_134_594_812_9, 0.5),
];

/// How many σ of relative motion one time step of a moving obstacle's risk integral spans:
/// within 1.2 % of steps of one σ on the Monte-Carlo encounters, for half the work
/// (DESIGN §3.8).
const RISK_STEP_SIGMAS: Real = 2.0;
/// How far, in the error's smallest σ, the vehicle's path in the polygon's frame may leave
/// a straight line for the closed-form straight pass to stand for it: a shift of 0.02σ
/// changes the density at 4σ by 8 % at most, at the stretch's middle only.
const CHORD_SIGMAS: Real = 0.02;
/// The longest stretch skipped in one go when the vehicle stays far from an obstacle,
/// seconds: over longer ones the largest σ would be taken over too much of the prediction.
const SKIP_MAX: Seconds = 2.0;
/// Shortest time step of a moving obstacle's risk integral, seconds.
const RISK_STEP_MIN: Seconds = 0.02;
/// Longest time step of a moving obstacle's risk integral, seconds.
const RISK_STEP_MAX: Seconds = 4.0;

/// `m` in the frame turned by `angle`.
fn rotated_matrix(m: Matrix2<Real>, angle: Real) -> Matrix2<Real> {
    if angle == 0.0 {
        return m;
    }
    let (s, c) = angle.sin_cos();
    let r = Matrix2::new(c, -s, s, c);
    r * m * r.transpose()
}

/// The reference point at `t`, linear between knots (clamped to the first and last), and
/// the index of the stretch it lies on.
fn interpolate(knots: &KnotTimes, centers: &[Vec2], t: Seconds) -> (Vec2, usize) {
    let at = knots.locate(t);
    (along(centers, at), at.0)
}

/// The value fraction `f` of the way along stretch `i` of per-knot `values` (reference
/// points, covariances), linear between knots.
fn along<T>(values: &[T], (i, f): (usize, Real)) -> T
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Real, Output = T>,
{
    values[i] + (values[i + 1] - values[i]) * f
}

/// Knot spacing: fine enough for the CTRA chord error to stay small (the linear model is
/// exact between knots, so only σ's growth matters there), coarse enough to keep the knot
/// count bounded over long horizons.
fn knot_step(horizon: Seconds, nonlinear: bool) -> Seconds {
    let finest = if nonlinear { 0.1 } else { 0.5 };
    (horizon / 2000.0).max(finest)
}

fn prepare(
    input: &FieldInput<'_>,
    rule: &SafetyRule,
    hard_until: Seconds,
    t_start: Seconds,
    t_end: Seconds,
) -> FieldObstacle {
    let (safety, k) = (rule.safety_distance, rule.confidence);
    let prediction = input.prediction;
    if prediction.is_fixed() || !input.relative {
        // A static obstacle seen through a noisy track keeps its position's σ; one whose
        // track cannot rule out a slow drift goes through the knots below, its σ growing.
        let now = prediction.at(t_start);
        let offset = if input.relative {
            now.position
        } else {
            Vec2::zeros()
        };
        let margin = safety + input.clearance + k * now.sigma;
        let polygon = input.polygon.translated(offset);
        let reach = polygon.aabb().expanded(margin + SAFETY_SLACK);
        let covariance = if input.relative && now.covariance.iter().all(|c| c.is_finite()) {
            now.covariance
        } else {
            Matrix2::zeros()
        };
        let risk_reach = polygon
            .aabb()
            .expanded(safety + FAR_Z * now.sigma.min(1e12));
        return FieldObstacle {
            outline: OnceLock::new(),
            grow: safety,
            polygon,
            motion: FieldMotion::Static { margin, covariance },
            reach,
            risk_reach,
            hard_until: t_end,
            window: input.window,
        };
    }
    // A motion known exactly (an intent without error) leaves nothing for a budget to weigh:
    // its margin is kept over the whole horizon, and its risk only says whether that margin
    // is broken, from an error of [`EXACT_SIGMA`] (DESIGN §3.9).
    let exact = match prediction.intent() {
        Some(intent) => intent.is_exact(),
        None => [t_start, t_end].into_iter().all(|t| {
            let p = prediction.at(t);
            p.sigma == 0.0 && p.rotation_sigma == 0.0
        }),
    };
    let hard_until = if exact { t_end } else { hard_until };
    let horizon = (t_end - t_start).max(1e-3);
    let nonlinear = prediction.class == MotionClass::Maneuvering;
    let times = match prediction.intent() {
        // Exactly linear between its points: those are all the knots it needs.
        Some(intent) if exact => KnotTimes::at(t_start, t_end, intent.times()),
        _ => {
            let step = knot_step(horizon, nonlinear);
            KnotTimes::even(t_start, step, (horizon / step).ceil() as usize + 1)
        }
    };
    let n = times.count();
    let radius = input.polygon.radius();
    // A rotation by α moves a point at distance ρ from the reference point by 2ρ sin(α/2).
    let turn_reach = |alpha: Real| 2.0 * radius * (0.5 * alpha.min(std::f64::consts::PI)).sin();
    // Beyond the hard horizon the vehicle will have asked again before it gets there: the
    // error it cannot react to is that of a prediction made a hard horizon ahead, which is
    // what σ is at the hard horizon now (DESIGN §3.9).
    let reacted = (hard_until < t_end).then(|| prediction.at(hard_until.max(t_start)));
    let exact_floor = if exact { EXACT_SIGMA } else { 0.0 };
    let sample = |t: Seconds| {
        let p = prediction.at(t);
        let error = match reacted {
            Some(at_hard) if t > hard_until => at_hard,
            _ => p,
        };
        // Beyond the hard horizon only the safety distance is a margin; the uncertainty is
        // the risk's (DESIGN §3.9).
        let uncertainty = if t <= hard_until + 1e-9 {
            k * p.sigma + turn_reach(k * p.rotation_sigma)
        } else {
            0.0
        };
        (
            p.position,
            safety + uncertainty,
            p.rotation,
            // A heading error δ moves a point at distance ρ by about ρ·δ, in any direction.
            error.covariance
                + Matrix2::identity()
                    * ((radius * error.rotation_sigma).powi(2) + exact_floor * exact_floor),
        )
    };
    let knots: Vec<(Vec2, Metres, Real, Matrix2<Real>)> =
        (0..n).map(|i| sample(times.time(i))).collect();
    let frozen = reacted.and_then(|_| {
        let from = (0..n).find(|&i| times.time(i) > hard_until)?;
        let covariance = knots[from].3;
        // Straight: the polygon does not turn (only the nonlinear model turns it), and every
        // later knot is where the first and last put it, to a micrometre.
        let (first, end) = (knots[from].0, knots[n - 1].0);
        let straight = !nonlinear
            && (from..n).all(|i| {
                let u = match &times {
                    KnotTimes::Even { .. } => (i - from) as Real / (n - 1 - from).max(1) as Real,
                    KnotTimes::At(_) => {
                        let span = times.time(n - 1) - times.time(from);
                        if span > 0.0 {
                            (times.time(i) - times.time(from)) / span
                        } else {
                            0.0
                        }
                    }
                };
                (knots[i].0 - (first + (end - first) * u)).norm() <= 1e-6
            });
        Some(Frozen {
            from,
            covariance,
            sigma_lo: smallest_sigma(&covariance),
            straight,
        })
    });
    let margins: Vec<Metres> = knots
        .windows(2)
        .enumerate()
        .map(|(i, w)| {
            let base = w[0].1.max(w[1].1);
            if let Some(intent) = prediction.intent() {
                // Between knots the intent's corners leave the chord (DESIGN §3.7), and a
                // per-point σ may peak at a point in between.
                let (t0, t1) = (times.time(i), times.time(i) + times.duration(i));
                let peak = if t0 <= hard_until + 1e-9 {
                    safety + k * intent.sigma_peak(t0, t1)
                } else {
                    safety
                };
                base.max(peak) + prediction.chord_error(t0, t1)
            } else if nonlinear {
                // The midpoint's deviation from the chord bounds a near-quadratic arc's
                // deviation anywhere on the stretch; σ is not convex here, so include it.
                // Checking at the mid heading misses at most half the stretch's turn.
                let (mid, mid_margin, _, _) = sample(times.middle(i));
                let chord = (mid - (w[0].0 + w[1].0) * 0.5).norm();
                let swing = turn_reach(0.5 * (w[1].2 - w[0].2).abs());
                base.max(mid_margin) + 2.0 * chord + swing
            } else {
                base
            }
        })
        .map(|m| if m.is_finite() { m } else { Real::MAX / 4.0 })
        .collect();
    let centers: Vec<Vec2> = knots.iter().map(|k| k.0).collect();
    // Unwrapped, so that interpolating between knots never turns the long way round.
    let angles: Vec<Real> = if nonlinear {
        let mut out = Vec::with_capacity(knots.len());
        let mut prev: Real = 0.0;
        for kn in &knots {
            let a = prev + crate::math::wrap_angle(kn.2 - prev);
            out.push(a);
            prev = a;
        }
        out
    } else {
        Vec::new()
    };
    let max_margin = margins.iter().copied().fold(0.0, Real::max);
    let blocks: Vec<(Aabb, Metres)> = margins
        .chunks(BLOCK)
        .enumerate()
        .map(|(b, m)| {
            let first = b * BLOCK;
            let knots = &centers[first..=first + m.len()];
            (
                Aabb::from_points(knots),
                m.iter().copied().fold(0.0, Real::max),
            )
        })
        .collect();
    let swept = Aabb::from_points(&centers);
    let r = input.polygon.radius();
    let poly_box = if nonlinear {
        Aabb {
            min: Vec2::new(-r, -r),
            max: Vec2::new(r, r),
        }
    } else {
        *input.polygon.aabb()
    };
    let reach = Aabb {
        min: swept.min + poly_box.min,
        max: swept.max + poly_box.max,
    }
    .expanded(max_margin.min(1e12) + SAFETY_SLACK);
    let covariances: Vec<Matrix2<Real>> = knots.iter().map(|k| k.3).collect();
    let sigmas: Vec<Metres> = covariances
        .iter()
        .map(|c| {
            if c.iter().all(|x| x.is_finite()) {
                largest_sigma(c)
            } else {
                Real::INFINITY
            }
        })
        .collect();
    let sigmas_so_far: Vec<Metres> = sigmas
        .iter()
        .scan(0.0, |most: &mut Real, &s| {
            *most = if s.is_nan() {
                Real::INFINITY
            } else {
                most.max(s)
            };
            Some(*most)
        })
        .collect();
    let top_speed = centers
        .windows(2)
        .enumerate()
        .map(|(i, w)| (w[1] - w[0]).norm() / times.duration(i))
        .fold(0.0, Real::max);
    let widest = covariances
        .iter()
        .map(largest_sigma)
        .fold(0.0, Real::max)
        .min(1e12);
    let risk_reach = Aabb {
        min: swept.min - Vec2::new(radius, radius),
        max: swept.max + Vec2::new(radius, radius),
    }
    .expanded(safety + FAR_Z * widest);
    FieldObstacle {
        outline: OnceLock::new(),
        grow: safety,
        polygon: input.polygon.clone(),
        motion: FieldMotion::Moving {
            knots: times,
            centers,
            angles,
            margins,
            covariances,
            radius,
            sigmas,
            sigmas_so_far,
            top_speed,
            frozen,
            blocks,
        },
        reach,
        risk_reach,
        hard_until,
        // Only a static polygon comes and goes (validation says so).
        window: None,
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::prediction::{Intent, Motion, Observation, Track, TrackingParams};

    /// The index answers what testing every obstacle answers, for static obstacles, moving
    /// ones and exact intents whose legs are sliced, and segments near, across and far from
    /// them, within the horizon and past it.
    #[test]
    fn broad_phase_twin_of_the_linear_sum() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let square = |h: Real| {
            Polygon::new(&[
                Vec2::new(-h, -h),
                Vec2::new(h, -h),
                Vec2::new(h, h),
                Vec2::new(-h, h),
            ])
            .unwrap()
        };
        let mut polygons = Vec::new();
        let mut predictions = Vec::new();
        for i in 0..80 {
            let c = Vec2::new(rng.random_range(0.0..200.0), rng.random_range(-50.0..50.0));
            let h = rng.random_range(1.0..5.0);
            if i % 4 == 2 {
                // Across the whole area and back within the horizon, in legs of 100-300 m.
                let ends = [Vec2::new(-50.0, c.y), c, Vec2::new(250.0, -c.y)];
                let t0 = rng.random_range(-10.0..40.0);
                let points = ends
                    .iter()
                    .enumerate()
                    .map(|(k, &p)| (t0 + 25.0 * Real::from(k as u8), p))
                    .collect();
                let intent = Intent::new(points, 0.0, 0.0).unwrap();
                let params = TrackingParams::default();
                predictions.push(Prediction::from_intent(
                    &intent,
                    &Track::default(),
                    Motion::Auto,
                    &params,
                ));
                polygons.push((square(h), true));
            } else if i % 4 == 3 {
                let v = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                let obs = (0..4)
                    .map(|k| Observation::at(Real::from(k) - 3.0, c + v * (Real::from(k) - 3.0)))
                    .collect();
                let track = Track::new(obs).unwrap();
                let params = TrackingParams::default();
                predictions.push(Prediction::from_track(&track, Motion::Linear, &params));
                polygons.push((square(h), true));
            } else {
                predictions.push(Prediction::fixed(c, "no track"));
                polygons.push((square(h).translated(c), false));
            }
        }
        let inputs: Vec<FieldInput<'_>> = polygons
            .iter()
            .zip(&predictions)
            .map(|((polygon, relative), prediction)| FieldInput {
                polygon,
                prediction,
                relative: *relative,
                window: None,
                clearance: 0.0,
            })
            .collect();
        let field = ObstacleField::new(&inputs, SafetyRule::hard_throughout(1.5, 2.0), 0.0, 120.0);
        assert!(field.broad_phase.is_some());
        let mut hits = 0;
        for _ in 0..2000 {
            let a = Vec2::new(
                rng.random_range(-10.0..210.0),
                rng.random_range(-60.0..60.0),
            );
            let b = a + Vec2::new(rng.random_range(-30.0..30.0), rng.random_range(-30.0..30.0));
            let ta = rng.random_range(0.0..110.0);
            let tb = ta + rng.random_range(0.0..20.0);
            let linear: Metres = field
                .obstacles
                .iter()
                .map(|o| {
                    o.check(a, ta, b, tb, field.t_end, Windows::Honoured)
                        .penetration
                })
                .sum();
            let tree = field.penetration(a, ta, b, tb);
            assert_eq!(tree, linear, "{a:?}–{b:?} over {ta}–{tb}");
            assert_eq!(field.is_clear(a, ta, b, tb), linear <= 0.0);
            hits += usize::from(linear > 0.0);
        }
        // Both kinds of segment occur, or the twin would prove little.
        assert!(hits > 100 && hits < 1900, "{hits} of 2000 segments hit");
    }

    /// Passing over far stretches and blocks changes no penetration: the check equals the
    /// same check made on every stretch, for straight and turning movers (CTRA, whose
    /// polygon turns) and segments that pass near them, cross them and stay far.
    #[test]
    fn skipping_far_stretches_twins_checking_every_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let shape = Polygon::new(&[
            Vec2::new(-3.0, -1.0),
            Vec2::new(3.0, -1.0),
            Vec2::new(3.0, 1.0),
            Vec2::new(0.0, 2.5),
            Vec2::new(-3.0, 1.0),
        ])
        .unwrap();
        let mut predictions = Vec::new();
        for turning in [false, true] {
            for _ in 0..4 {
                let c = Vec2::new(rng.random_range(20.0..80.0), rng.random_range(-20.0..20.0));
                let v = Vec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
                let w: Real = if turning { 0.3 } else { 0.0 };
                let obs = (0..8)
                    .map(|k| {
                        let t = 0.5 * Real::from(k) - 3.5;
                        let turn = Vec2::new(-v.y, v.x) * (0.5 * w * t * t);
                        Observation::at(t, c + v * t + turn)
                    })
                    .collect();
                let track = Track::new(obs).unwrap();
                let motion = if turning {
                    Motion::Maneuvering
                } else {
                    Motion::Linear
                };
                predictions.push(Prediction::from_track(
                    &track,
                    motion,
                    &TrackingParams::default(),
                ));
            }
        }
        let inputs: Vec<FieldInput<'_>> = predictions
            .iter()
            .map(|prediction| FieldInput {
                polygon: &shape,
                prediction,
                relative: true,
                window: None,
                clearance: 0.0,
            })
            .collect();
        let field = ObstacleField::new(&inputs, SafetyRule::hard_throughout(1.0, 2.0), 0.0, 40.0);
        let mut hits = 0;
        for _ in 0..3000 {
            let a = Vec2::new(rng.random_range(0.0..100.0), rng.random_range(-40.0..40.0));
            let b = a + Vec2::new(rng.random_range(-40.0..40.0), rng.random_range(-40.0..40.0));
            let ta: Real = rng.random_range(0.0..30.0);
            let tb = (ta + rng.random_range(0.0..15.0)).min(field.t_end);
            for o in &field.obstacles {
                let fast = o
                    .check(a, ta, b, tb, field.t_end, Windows::Honoured)
                    .penetration;
                let mut every: Metres = 0.0;
                o.for_each_piece(a, ta, b, tb, false, Windows::Honoured, |p| {
                    let need = p.margin + SAFETY_SLACK;
                    every =
                        every.max(need - o.polygon.distance_to_segment_within(p.r0, p.r1, need));
                });
                assert_eq!(fast, every.max(0.0), "{a:?} at {ta} – {b:?} at {tb}");
                hits += usize::from(fast > 0.0);
            }
        }
        assert!(hits > 100 && hits < 20000, "{hits} of 24000 checks hit");
    }

    /// Beyond the hard horizon the risk is judged with the error a prediction a hard horizon
    /// ahead has: the same pass ahead of a uniformly moving target runs the same risk at 20 s
    /// as at 40 s, and less than where the error keeps growing.
    #[test]
    fn beyond_the_hard_horizon_the_error_stops_growing() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let v = Vec2::new(0.0, -3.0);
        let obs = (0..10)
            .map(|k| {
                let t = Real::from(k) - 9.0;
                let noise = Vec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
                let mut o = Observation::at(t, Vec2::new(100.0, 0.0) + v * t + noise);
                o.sigma = Some(0.5);
                o
            })
            .collect();
        let track = Track::new(obs).unwrap();
        let prediction = Prediction::from_track(&track, Motion::Linear, &TrackingParams::default());
        let square = Polygon::new(&[
            Vec2::new(-2.0, -2.0),
            Vec2::new(2.0, -2.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(-2.0, 2.0),
        ])
        .unwrap();
        let input = || FieldInput {
            polygon: &square,
            prediction: &prediction,
            relative: true,
            window: None,
            clearance: 0.0,
        };
        let rule = |hard: Seconds| SafetyRule {
            hard_horizon: hard,
            max_risk: 1e-3,
            hold: 0.0,
            ..SafetyRule::hard_throughout(5.0, 2.0)
        };
        // Across the target's predicted track 12 m ahead of it, at 10 m/s, reaching the
        // track at `t`.
        let pass = |field: &ObstacleField, t: Seconds| {
            let c = prediction.at(t).position + Vec2::new(0.0, -12.0);
            let o = &field.obstacles[0];
            o.risk_with_peak(
                c - Vec2::new(50.0, 0.0),
                t - 5.0,
                c + Vec2::new(50.0, 0.0),
                t + 5.0,
                0.0,
            )
            .0
        };
        let growing = ObstacleField::new(&[input()], rule(Seconds::INFINITY), 0.0, 120.0);
        let reacting = ObstacleField::new(&[input()], rule(5.0), 0.0, 120.0);
        let (at_20, at_40) = (pass(&reacting, 20.0), pass(&reacting, 40.0));
        assert!(at_20 > 1e-9, "a pass 12 m ahead runs a risk: {at_20}");
        assert!(
            (at_20 - at_40).abs() <= 1e-9 * at_20,
            "the same risk at 20 s and 40 s: {at_20} and {at_40}"
        );
        let grown = pass(&growing, 40.0);
        assert!(
            grown > 2.0 * at_40,
            "σ(40 s) > σ(5 s): {grown} against {at_40}"
        );
    }

    /// Beyond the hard horizon the closed-form straight stretches give the risk that time
    /// steps of the same frozen error give, to 3 %, for a target on a straight track and
    /// for one speeding up along it at 1.5 m/s² (whose stretches the bend splits), on
    /// random passes.
    #[test]
    fn closed_form_stretches_twin_time_steps_beyond_the_hard_horizon() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let square = Polygon::new(&[
            Vec2::new(-3.0, -2.0),
            Vec2::new(3.0, -2.0),
            Vec2::new(3.0, 2.0),
            Vec2::new(-3.0, 2.0),
        ])
        .unwrap();
        let rule = SafetyRule {
            hard_horizon: 5.0,
            max_risk: 1e-3,
            hold: 0.0,
            ..SafetyRule::hard_throughout(5.0, 2.0)
        };
        for (motion, accel) in [(Motion::Linear, 0.0), (Motion::Maneuvering, 1.5)] {
            let (speed, noise): (Real, Real) = (12.0, 1.0);
            let obs = (0..12)
                .map(|k| {
                    let t = Real::from(k) - 11.0;
                    let at = Vec2::new(speed * t + 0.5 * accel * t * t, 0.0);
                    let jitter = Vec2::new(
                        rng.random_range(-noise..noise),
                        rng.random_range(-noise..noise),
                    );
                    let mut o = Observation::at(t, at + jitter);
                    o.sigma = Some(noise);
                    o
                })
                .collect();
            let track = Track::new(obs).unwrap();
            let prediction = Prediction::from_track(&track, motion, &TrackingParams::default());
            let input = FieldInput {
                polygon: &square,
                prediction: &prediction,
                relative: true,
                window: None,
                clearance: 0.0,
            };
            let field = ObstacleField::new(&[input], rule, 0.0, 60.0);
            let closed = &field.obstacles[0];
            let mut stepped = closed.clone();
            if let FieldMotion::Moving { frozen, .. } = &mut stepped.motion {
                *frozen = None;
            }
            let (mut compared, mut split) = (0, 0);
            for _ in 0..60 {
                let t_pass = rng.random_range(8.0..30.0);
                let sigma = prediction.at(5.0).sigma;
                let offset = 5.0 + 3.0 + rng.random_range(0.0..3.0) * sigma;
                let dir: Real = rng.random_range(0.0..std::f64::consts::TAU);
                let along = Vec2::new(dir.cos(), dir.sin());
                let pass = prediction.at(t_pass).position + Vec2::new(-along.y, along.x) * offset;
                let uav = rng.random_range(6.0..15.0);
                let before = rng.random_range(2.0..6.0);
                let after = rng.random_range(2.0..6.0);
                let (a, b) = (pass - along * uav * before, pass + along * uav * after);
                let (ta, tb) = (t_pass - before, t_pass + after);
                let (want, _) = stepped.risk_with_peak(a, ta, b, tb, 5.0);
                let (got, peak) = closed.risk_with_peak(a, ta, b, tb, 5.0);
                assert!((ta..=tb).contains(&peak));
                if want > 1e-8 {
                    split += usize::from(got != want);
                    compared += 1;
                    assert!(
                        (got - want).abs() <= 0.03 * want,
                        "{motion:?}: {got} against {want} passing at {t_pass} s"
                    );
                }
            }
            assert!(compared >= 20, "{motion:?}: only {compared} passes at risk");
            // Not a twin by construction: most passes do go through the closed form.
            assert!(
                2 * split > compared,
                "{motion:?}: {split} of {compared} passes in closed form"
            );
        }
    }
}
