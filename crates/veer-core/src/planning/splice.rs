//! Splicing a local path into the global one (DESIGN §5.3).

use super::decision::Legs;
use crate::geometry::point_at_arc_length;
use crate::math::{Metres, SAFETY_SLACK, Vec2, cross};

/// Where a waypoint comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// On the global path (its vertices, and the entry and exit points P and Q).
    Global,
    /// A waypoint of a local detour.
    Local,
}

/// A waypoint with its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabeledPoint {
    /// Where, in the local frame.
    pub position: Vec2,
    /// Whether the caller's global path or a planned detour put it there.
    pub source: Source,
    /// One of the caller's waypoints, which the path must keep visiting (DESIGN §5.3).
    pub waypoint: bool,
}

/// Replaces the stretch between arc lengths `s_entry` and `s_exit` of `path` by
/// P → `interior` → Q, where P and Q are the path's points at those arc lengths. A vertex
/// at P or Q itself is kept (and merged with it), so a caller's waypoint there stays one.
#[must_use]
pub fn splice(
    path: &[LabeledPoint],
    s_entry: Metres,
    s_exit: Metres,
    interior: &[Vec2],
) -> Vec<LabeledPoint> {
    let positions: Vec<Vec2> = path.iter().map(|p| p.position).collect();
    let (p, _) = point_at_arc_length(&positions, s_entry);
    let (q, _) = point_at_arc_length(&positions, s_exit);
    let mut out = Vec::with_capacity(path.len() + interior.len() + 2);
    let mut s = 0.0;
    let mut arc = Vec::with_capacity(path.len());
    for (i, pt) in path.iter().enumerate() {
        if i > 0 {
            s += (pt.position - path[i - 1].position).norm();
        }
        arc.push(s);
    }
    for (pt, s) in path.iter().zip(&arc) {
        if *s <= s_entry {
            out.push(*pt);
        }
    }
    out.push(LabeledPoint {
        position: p,
        source: Source::Global,
        waypoint: false,
    });
    out.extend(interior.iter().map(|w| LabeledPoint {
        position: *w,
        source: Source::Local,
        waypoint: false,
    }));
    out.push(LabeledPoint {
        position: q,
        source: Source::Global,
        waypoint: false,
    });
    for (pt, s) in path.iter().zip(&arc) {
        if *s >= s_exit {
            out.push(*pt);
        }
    }
    simplify(out)
}

/// Removes duplicate consecutive points and points where the path goes straight on; neither
/// changes the path flown nor its timing. A global label wins over a local one on a
/// duplicate, and a caller's waypoint is never removed, even where the path runs straight.
#[must_use]
pub fn simplify(points: Vec<LabeledPoint>) -> Vec<LabeledPoint> {
    let mut dedup: Vec<LabeledPoint> = Vec::with_capacity(points.len());
    for p in points {
        match dedup.last_mut() {
            // Closer than a tenth of the planner's slack: merging cannot make the path unsafe.
            Some(last) if (last.position - p.position).norm() <= 0.1 * SAFETY_SLACK => {
                if p.source == Source::Global {
                    last.source = Source::Global;
                }
                if p.waypoint {
                    last.waypoint = true;
                    last.position = p.position;
                }
            }
            _ => dedup.push(p),
        }
    }
    if dedup.len() < 3 {
        return dedup;
    }
    let mut out: Vec<LabeledPoint> = Vec::with_capacity(dedup.len());
    out.push(dedup[0]);
    for i in 1..dedup.len() - 1 {
        let prev = out[out.len() - 1].position;
        let u = dedup[i].position - prev;
        let v = dedup[i + 1].position - dedup[i].position;
        let straight = cross(u, v).abs() <= 1e-9 * u.norm() * v.norm() && u.dot(&v) > 0.0;
        if !straight || dedup[i].waypoint {
            out.push(dedup[i]);
        }
    }
    out.push(dedup[dedup.len() - 1]);
    out
}

/// The caller's path as a working path: every vertex one of its waypoints.
pub(super) fn caller_path(points: &[Vec2]) -> Vec<LabeledPoint> {
    points
        .iter()
        .map(|p| LabeledPoint {
            position: *p,
            source: Source::Global,
            waypoint: true,
        })
        .collect()
}

/// The caller's waypoints strictly between arc lengths `a` and `b` of the working path.
pub(super) fn waypoints_between(points: &[LabeledPoint], a: Metres, b: Metres) -> Vec<Vec2> {
    let (waypoints, _) = waypoint_arcs(points);
    waypoints
        .into_iter()
        .filter(|(_, s)| *s > a && *s < b)
        .map(|(w, _)| w)
        .collect()
}

/// Where the caller's waypoints lie along the working path.
pub(super) fn legs_of(points: &[LabeledPoint]) -> Legs {
    let (waypoints, total) = waypoint_arcs(points);
    Legs::new(waypoints.into_iter().map(|(_, s)| s).collect(), total)
}

/// The caller's waypoints on the working path with their arc lengths, and its length.
fn waypoint_arcs(points: &[LabeledPoint]) -> (Vec<(Vec2, Metres)>, Metres) {
    let mut s = 0.0;
    let mut out = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            s += (p.position - points[i - 1].position).norm();
        }
        if p.waypoint {
            out.push((p.position, s));
        }
    }
    (out, s)
}

/// The positions of a working path.
pub(super) fn positions_of(points: &[LabeledPoint]) -> Vec<Vec2> {
    points.iter().map(|p| p.position).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(x: f64, y: f64) -> LabeledPoint {
        LabeledPoint {
            position: Vec2::new(x, y),
            source: Source::Global,
            waypoint: false,
        }
    }

    #[test]
    fn splices_between_entry_and_exit() {
        let path = [g(0., 0.), g(10., 0.), g(20., 0.)];
        let out = splice(&path, 4.0, 16.0, &[Vec2::new(10., 3.)]);
        let pos: Vec<Vec2> = out.iter().map(|p| p.position).collect();
        assert_eq!(
            pos,
            vec![
                Vec2::new(0., 0.),
                Vec2::new(4., 0.),
                Vec2::new(10., 3.),
                Vec2::new(16., 0.),
                Vec2::new(20., 0.)
            ]
        );
        assert_eq!(out[2].source, Source::Local);
        assert_eq!(out[1].source, Source::Global);
    }

    #[test]
    fn simplify_drops_collinear_and_duplicates() {
        let out = simplify(vec![g(0., 0.), g(1., 0.), g(1., 0.), g(2., 0.), g(2., 1.)]);
        let pos: Vec<Vec2> = out.iter().map(|p| p.position).collect();
        assert_eq!(
            pos,
            vec![Vec2::new(0., 0.), Vec2::new(2., 0.), Vec2::new(2., 1.)]
        );
    }

    #[test]
    fn waypoints_survive_splicing_and_simplifying() {
        let w = |x, y| LabeledPoint {
            waypoint: true,
            ..g(x, y)
        };
        // A caller's waypoint on a straight stretch stays, and one at P stays a waypoint.
        let path = [w(0., 0.), w(5., 0.), w(10., 0.), w(20., 0.)];
        assert_eq!(simplify(path.to_vec()).len(), 4);
        let out = splice(&path, 10.0, 16.0, &[Vec2::new(13., 3.)]);
        let kept: Vec<(f64, bool)> = out.iter().map(|p| (p.position.x, p.waypoint)).collect();
        assert_eq!(
            kept,
            vec![
                (0., true),
                (5., true),
                (10., true),
                (13., false),
                (16., false),
                (20., true)
            ]
        );
    }
}
