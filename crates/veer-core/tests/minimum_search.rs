//! The parabolic minimum search (eq. 34).
use veer_core::math::Vec2;
use veer_core::planning::{minimize_1d, minimize_point, parabola_vertex};

#[test]
fn parabola_vertex_is_exact_on_a_quadratic() {
    let f = |x: f64| 3.0 * (x - 1.7).powi(2) + 2.0;
    let (x, d) = (0.2, 0.5);
    let v = parabola_vertex(x, d, f(x - d), f(x), f(x + d)).unwrap();
    assert!((v - 1.7).abs() < 1e-12, "{v}");
    // A parabola opening downwards has no minimum.
    assert_eq!(parabola_vertex(0.0, 1.0, -1.0, 0.0, -1.0), None);
}

#[test]
fn search_lands_on_a_quadratic_minimum_in_one_step() {
    let f = |x: f64| 0.5 * (x + 4.25).powi(2) - 1.0;
    let r = minimize_1d(f, -3.0, 0.75, 1e-12, 1);
    assert!((r.x + 4.25).abs() < 1e-12, "{}", r.x);
    assert_eq!(r.evaluations, 4);
}

#[test]
fn search_converges_on_non_quadratic_costs() {
    let r = minimize_1d(|x: f64| x.exp() - 2.0 * x, 3.0, 0.5, 1e-10, 200);
    assert!((r.x - 2f64.ln()).abs() < 1e-6, "{}", r.x);
    // A kinked cost (|x|-like) is handled by shrinking Δ.
    let r = minimize_1d(
        |x: f64| (x - 0.3).abs() + 0.1 * x * x,
        -2.0,
        0.4,
        1e-10,
        400,
    );
    assert!((r.x - 0.3).abs() < 1e-6, "{}", r.x);
    // A coupled 2-D cost: alternating x and y searches converge to the joint minimum.
    let f =
        |p: Vec2| (p.x - 1.0).powi(2) + 2.0 * (p.y + 2.0).powi(2) + 0.5 * (p.x - 1.0) * (p.y + 2.0);
    let (p, fp, _) = minimize_point(f, Vec2::new(-1.0, 1.0), 0.5, 1e-9);
    assert!((p - Vec2::new(1.0, -2.0)).norm() < 1e-3, "{p}");
    assert!(fp < 1e-6);
}
