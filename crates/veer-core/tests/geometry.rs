//! Naive-vs-optimised twins: the closed-form segment and point distances agree with parry's
//! GJK on every triangle and with the independent checker in veer-judge, on random
//! convex and concave polygons and segments near, across, inside and far from them.
use veer_judge as support;

use proptest::prelude::*;
use support::*;
use veer_core::geometry::Polygon;
use veer_core::math::Vec2;

fn polygon() -> impl Strategy<Value = Vec<P>> {
    (
        (-3.0f64..3.0, -3.0f64..3.0),
        0.3f64..3.0,
        3usize..9,
        0.0f64..std::f64::consts::TAU,
        any::<bool>(),
    )
        .prop_map(|(c, r, n, phase, concave)| {
            if concave {
                star_polygon(c, r * 1.4, r * 0.45, n, phase)
            } else {
                convex_polygon(c, r, r * 0.7, n, phase)
            }
        })
}

fn point() -> impl Strategy<Value = P> {
    (-8.0f64..8.0, -8.0f64..8.0)
}

fn v(p: P) -> Vec2 {
    Vec2::new(p.0, p.1)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 2000,
        rng_seed: proptest::test_runner::RngSeed::Fixed(2026),
        ..ProptestConfig::default()
    })]

    #[test]
    fn segment_distance_matches_gjk_and_the_checker(shape in polygon(), a in point(), b in point(), limit in 0.0f64..4.0) {
        let poly = Polygon::new(&shape.iter().map(|p| v(*p)).collect::<Vec<_>>()).unwrap();
        let fast = poly.distance_to_segment(v(a), v(b));
        let gjk = poly.distance_to_segment_gjk(v(a), v(b));
        let naive = segment_polygon(a, b, &shape);
        prop_assert!((fast - gjk).abs() <= 1e-9 * (1.0 + gjk), "fast {fast} gjk {gjk}");
        prop_assert!((fast - naive).abs() <= 1e-9 * (1.0 + naive), "fast {fast} naive {naive}");
        // The bounded query is exact below its limit and never reports less than the truth.
        let within = poly.distance_to_segment_within(v(a), v(b), limit);
        if fast < limit {
            prop_assert!((within - fast).abs() <= 1e-12 * (1.0 + fast));
        } else {
            prop_assert!(within >= limit.min(fast) - 1e-12);
        }
    }

    #[test]
    fn point_distance_matches_the_checker(shape in polygon(), p in point()) {
        let poly = Polygon::new(&shape.iter().map(|q| v(*q)).collect::<Vec<_>>()).unwrap();
        let fast = poly.distance_to_point(v(p));
        let naive = point_polygon(p, &shape);
        prop_assert!((fast - naive).abs() <= 1e-9 * (1.0 + naive), "fast {fast} naive {naive}");
        prop_assert_eq!(poly.contains(v(p)), naive <= 0.0);
    }
}

#[test]
fn touching_and_inside_are_zero() {
    let square =
        Polygon::new(&[v((0.0, 0.0)), v((2.0, 0.0)), v((2.0, 2.0)), v((0.0, 2.0))]).unwrap();
    // Entirely inside: no edge is crossed.
    assert_eq!(
        square.distance_to_segment(v((0.5, 0.5)), v((1.5, 1.5))),
        0.0
    );
    // Touching a vertex, and grazing an edge.
    assert_eq!(
        square.distance_to_segment(v((2.0, 2.0)), v((3.0, 3.0))),
        0.0
    );
    assert_eq!(
        square.distance_to_segment(v((-1.0, 2.0)), v((3.0, 2.0))),
        0.0
    );
    // Parallel above the top edge, 0.5 away; then a limit below that.
    assert!((square.distance_to_segment(v((-1.0, 2.5)), v((3.0, 2.5))) - 0.5).abs() < 1e-15);
    assert_eq!(
        square.distance_to_segment_within(v((-1.0, 2.5)), v((3.0, 2.5)), 0.2),
        0.2
    );
    // A concave notch: the segment passes through the notch without touching.
    let u = Polygon::new(&[
        v((0.0, 0.0)),
        v((3.0, 0.0)),
        v((3.0, 3.0)),
        v((2.0, 3.0)),
        v((2.0, 1.0)),
        v((1.0, 1.0)),
        v((1.0, 3.0)),
        v((0.0, 3.0)),
    ])
    .unwrap();
    assert!((u.distance_to_segment(v((1.5, 1.25)), v((1.5, 4.0))) - 0.25).abs() < 1e-15);
}
