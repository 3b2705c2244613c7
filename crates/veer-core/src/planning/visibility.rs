//! The shortest detour around obstacles that do not move (DESIGN §5.1): a visibility graph
//! over the corners of the margin-inflated polygons, searched with A*. For a window whose
//! obstacles are all static it is close to the exact answer, and it seeds the GA beside the
//! operator's detours; the GA and the cost function still decide.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::cost::LocalProblem;
use super::field::{FieldObstacle, ObstacleField, Windows};
use crate::geometry::Aabb;
use crate::math::{Metres, Real, Vec2};

/// Angular step of the polygon that stands in for an inflated corner's arc: the nodes sit
/// on the circumscribed polygon, so the straight edges between them stay outside the arc
/// and cost at most 1/cos(7.5°) − 1 ≈ 0.9 % of the margin on the way round.
const ARC_STEP: Real = std::f64::consts::PI / 12.0;
/// Margin multiplier: keeps nodes off the boundary, where round-off decides safety.
const MARGIN_SPARE: Real = 1.0 + 1e-3;

/// A node waiting in the A* queue: estimated total length and node index.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Queued(Metres, usize);

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the shortest estimate first.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The corners of every static obstacle's inflated polygon, shared by all the shortest-path
/// queries of one plan. When no obstacle of the field moves, whether two corners see each
/// other does not depend on the query, so each corner-to-corner test is made once per plan
/// (a window's attempts and its opening out ask about the same corners again and again).
#[derive(Debug)]
pub struct Visibility<'f> {
    field: &'f ObstacleField,
    corners: Vec<Vec2>,
    /// The box of all the corners (inverted when there are none).
    extent: Aabb,
    /// Corner-to-corner test results (0 not yet tested, 1 clear, 2 blocked), row-major;
    /// `None` when an obstacle moves (the tests are made at each query's time) or the
    /// corners are too many for a table.
    memo: Option<RefCell<Vec<u8>>>,
}

/// Corner count up to which [`Visibility`] keeps its table (16 MiB at most).
const MEMO_MAX_CORNERS: usize = 4096;

impl<'f> Visibility<'f> {
    /// The corners of `field`'s static obstacles, inflated by their margins.
    #[must_use]
    pub fn new(field: &'f ObstacleField) -> Self {
        let mut corners = Vec::new();
        for o in field.obstacles.iter().filter(|o| !o.is_moving()) {
            corner_nodes(
                o.polygon.vertices(),
                o.max_margin() * MARGIN_SPARE,
                &mut corners,
            );
        }
        let n = corners.len();
        let moves = field.obstacles.iter().any(FieldObstacle::is_moving);
        let memo = (!moves && n <= MEMO_MAX_CORNERS).then(|| RefCell::new(vec![0; n * n]));
        Visibility {
            field,
            extent: Aabb::from_points(&corners),
            corners,
            memo,
        }
    }

    /// The box of all the corners (inverted when there are none).
    #[must_use]
    pub fn extent(&self) -> Aabb {
        self.extent
    }

    /// The shortest P → Q path around the field's static obstacles within the problem's
    /// bounds whose every segment keeps the margin at the window's start time, as interior
    /// waypoints; `None` when the window has a moving obstacle or no such path exists.
    /// `problem.field` must be the field this graph was built for.
    #[must_use]
    pub fn shortest_detour(
        &self,
        problem: &LocalProblem<'_>,
        obstacles: &[usize],
    ) -> Option<Vec<Vec2>> {
        let field = self.field;
        debug_assert!(std::ptr::eq(field, problem.field));
        if obstacles
            .iter()
            .any(|&i| field.obstacles.get(i).is_none_or(|o| o.is_moving()))
        {
            return None;
        }
        let (p, q, t) = (problem.p, problem.q, problem.t_p);
        // An obstacle that comes and goes is taken as always there: the graph knows no
        // time, and the search that starts from its path times it (DESIGN §3.10).
        let clear = |a: Vec2, b: Vec2| field.is_clear_with(a, t, b, t, Windows::Ignored);
        let mut memo = self.memo.as_ref().map(RefCell::borrow_mut);
        let width = self.corners.len();
        // The test between two corners (by corner index) goes through the table.
        let mut clear_between = |corners: Option<(usize, usize)>, a: Vec2, b: Vec2| {
            let (Some(m), Some((i, j))) = (memo.as_deref_mut(), corners) else {
                return clear(a, b);
            };
            let cell = i.min(j) * width + i.max(j);
            if m[cell] == 0 {
                m[cell] = if clear(a, b) { 1 } else { 2 };
            }
            m[cell] == 1
        };
        // Waypoints must stay inside the bounds (the GA cannot represent others), and a
        // corner inside another obstacle's margin can never be on a safe path.
        let inside = |n: Vec2| Aabb::of_segment(n, n).distance_to(&problem.bounds) == 0.0;
        let mut nodes = vec![p, q];
        // The corner index of node k + 2.
        let mut corner_of = Vec::new();
        for (i, &c) in self.corners.iter().enumerate() {
            if inside(c) && clear_between(Some((i, i)), c, c) {
                nodes.push(c);
                corner_of.push(i);
            }
        }
        let count = nodes.len();
        let mut dist = vec![Real::INFINITY; count];
        let mut from = vec![usize::MAX; count];
        let mut closed = vec![false; count];
        let mut queue = BinaryHeap::new();
        dist[0] = 0.0;
        queue.push(Queued((q - p).norm(), 0));
        while let Some(Queued(_, u)) = queue.pop() {
            if closed[u] {
                continue;
            }
            if u == 1 {
                break;
            }
            closed[u] = true;
            for v in 0..count {
                if closed[v] {
                    continue;
                }
                let d = dist[u] + (nodes[v] - nodes[u]).norm();
                let corners = (u >= 2 && v >= 2).then(|| (corner_of[u - 2], corner_of[v - 2]));
                // The segment test is the expensive part: only for an edge that would improve.
                if d < dist[v] && clear_between(corners, nodes[u], nodes[v]) {
                    dist[v] = d;
                    from[v] = u;
                    queue.push(Queued(d + (q - nodes[v]).norm(), v));
                }
            }
        }
        if !dist[1].is_finite() {
            return None;
        }
        let mut interior = Vec::new();
        let mut at = from[1];
        while at != 0 {
            interior.push(nodes[at]);
            at = from[at];
        }
        interior.reverse();
        Some(interior)
    }
}

/// Pushes, for every convex corner of the counter-clockwise `ring`, the corners of the
/// polygon circumscribing its inflated arc of radius `margin` (reflex corners are never on
/// a shortest path).
fn corner_nodes(ring: &[Vec2], margin: Metres, out: &mut Vec<Vec2>) {
    let n = ring.len();
    let outward = |e: Vec2| {
        let l = e.norm();
        Vec2::new(e.y / l, -e.x / l)
    };
    for i in 0..n {
        let (prev, v, next) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
        if crate::math::cross(v - prev, next - v) <= 0.0 {
            continue;
        }
        let (n1, n2) = (outward(v - prev), outward(next - v));
        let a1 = n1.y.atan2(n1.x);
        let mut sweep = n2.y.atan2(n2.x) - a1;
        if sweep < 0.0 {
            sweep += std::f64::consts::TAU;
        }
        let steps = (sweep / ARC_STEP).ceil().max(1.0);
        let step = sweep / steps;
        let r = margin / (0.5 * step).cos();
        for k in 0..=steps as usize {
            let a = a1 + step * k as Real;
            out.push(v + Vec2::new(a.cos(), a.sin()) * r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Polygon;
    use crate::planning::field::{FieldInput, ObstacleField};
    use crate::planning::rule::SafetyRule;
    use crate::planning::timing::Flight;
    use crate::prediction::Prediction;

    /// [`Visibility::shortest_detour`] on a graph built for this one query.
    fn shortest_detour(problem: &LocalProblem<'_>, obstacles: &[usize]) -> Option<Vec<Vec2>> {
        Visibility::new(problem.field).shortest_detour(problem, obstacles)
    }

    /// The window (0, 0) → (10, 0) at 5 m/s in still air, with room 5 m around.
    fn across(field: &ObstacleField) -> LocalProblem<'_> {
        LocalProblem {
            p: Vec2::new(0.0, 0.0),
            q: Vec2::new(10.0, 0.0),
            t_p: 0.0,
            dir_in: None,
            dir_out: None,
            flight: Flight {
                speed: 5.0,
                wind: Vec2::zeros(),
            },
            max_turn: std::f64::consts::PI,
            field,
            bounds: Aabb::of_segment(Vec2::new(-5.0, -5.0), Vec2::new(15.0, 5.0)),
            risk_budget: 1.0,
            hold_at_q: 0.0,
            turn_weight: 1.0,
        }
    }

    #[test]
    fn the_detour_round_a_square_matches_the_tangent_and_arc_length() {
        // P (0, 0) → Q (10, 0) past the square [4, 6] × [−1, 1] inflated by m = 0.5. Over
        // the top: tangent from P to the circle about (4, 1), d = √17, tangent √(d² − m²);
        // the arc turns from the tangent's normal to straight up, atan2(1, 4) + asin(m/d);
        // then 2 m along the top, and the mirror image down to Q.
        let square = Polygon::new(&[
            Vec2::new(4.0, -1.0),
            Vec2::new(6.0, -1.0),
            Vec2::new(6.0, 1.0),
            Vec2::new(4.0, 1.0),
        ])
        .expect("a square");
        let prediction = Prediction::fixed(Vec2::zeros(), "no track");
        let inputs = [FieldInput {
            polygon: &square,
            prediction: &prediction,
            relative: false,
            window: None,
            clearance: 0.0,
        }];
        let m = 0.5;
        let field = ObstacleField::new(&inputs, SafetyRule::hard_throughout(m, 2.0), 0.0, 100.0);
        let problem = across(&field);
        let interior = shortest_detour(&problem, &[0]).expect("a way round");
        let mut path = vec![problem.p];
        path.extend_from_slice(&interior);
        path.push(problem.q);
        let length: Real = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let d = 17.0_f64.sqrt();
        let arc = m * (1.0_f64.atan2(4.0) + (m / d).asin());
        let exact = 2.0 * ((d * d - m * m).sqrt() + arc) + 2.0;
        assert!((exact - 10.5520).abs() < 1e-3, "{exact}");
        // The nodes sit on polygons circumscribing the arcs, 0.1 % out: never shorter, and
        // longer by less than the arcs' share of that.
        assert!(
            length >= exact && length <= exact * 1.002,
            "{length} vs {exact}"
        );
        // Every segment keeps the margin.
        assert!(
            path.windows(2)
                .all(|w| field.penetration(w[0], 0.0, w[1], 0.0) <= 0.0)
        );
    }

    #[test]
    fn a_graph_shared_by_many_queries_answers_each_as_a_fresh_one() {
        // Three squares in a row; queries between different P and Q reuse the corner
        // tests of earlier ones and must find the same paths as a graph built for each.
        let squares: Vec<Polygon> = [3.0, 7.0, 11.0]
            .iter()
            .map(|&x| {
                Polygon::new(&[
                    Vec2::new(x, -1.0),
                    Vec2::new(x + 1.5, -1.0),
                    Vec2::new(x + 1.5, 1.0 + 0.3 * x),
                    Vec2::new(x, 1.0),
                ])
                .expect("a quadrilateral")
            })
            .collect();
        let prediction = Prediction::fixed(Vec2::zeros(), "no track");
        let inputs: Vec<FieldInput<'_>> = squares
            .iter()
            .map(|polygon| FieldInput {
                polygon,
                prediction: &prediction,
                relative: false,
                window: None,
                clearance: 0.0,
            })
            .collect();
        let field = ObstacleField::new(&inputs, SafetyRule::hard_throughout(0.4, 2.0), 0.0, 100.0);
        let shared = Visibility::new(&field);
        assert!(shared.memo.is_some());
        let mut found = 0;
        for (px, qx, qy) in [
            (0.0, 16.0, 0.0),
            (1.0, 10.0, -0.2),
            (0.0, 16.0, 0.0),
            (2.0, 15.0, 0.5),
        ] {
            let mut problem = across(&field);
            problem.p = Vec2::new(px, 0.0);
            problem.q = Vec2::new(qx, qy);
            problem.bounds = Aabb::of_segment(Vec2::new(-5.0, -6.0), Vec2::new(20.0, 10.0));
            let fresh = shortest_detour(&problem, &[0, 1, 2]);
            assert_eq!(shared.shortest_detour(&problem, &[0, 1, 2]), fresh);
            found += usize::from(fresh.is_some_and(|w| !w.is_empty()));
        }
        assert_eq!(found, 4);
    }

    #[test]
    fn a_window_with_a_moving_obstacle_gets_no_static_shortcut() {
        use crate::prediction::{Motion, Observation, Track, TrackingParams};
        let square = Polygon::new(&[
            Vec2::new(-1.0, -1.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(-1.0, 1.0),
        ])
        .expect("a square");
        let track = Track::new(
            (0..4)
                .map(|k| Observation::at(Real::from(k) - 3.0, Vec2::new(5.0, Real::from(k))))
                .collect(),
        )
        .expect("a track");
        let prediction = Prediction::from_track(&track, Motion::Linear, &TrackingParams::default());
        let inputs = [FieldInput {
            polygon: &square,
            prediction: &prediction,
            relative: true,
            window: None,
            clearance: 0.0,
        }];
        let field = ObstacleField::new(&inputs, SafetyRule::hard_throughout(0.5, 2.0), 0.0, 100.0);
        let problem = across(&field);
        assert!(shortest_detour(&problem, &[0]).is_none());
    }
}
