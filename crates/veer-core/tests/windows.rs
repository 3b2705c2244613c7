//! Obstacles that exist only for a time (DESIGN §3.10): planned around only when the vehicle
//! would meet them while they are there, the answer checked by a sampler of its own.
use veer_core::engine;
use veer_core::error::Error;
use veer_core::model::{
    ObservationMsg, ObstacleMsg, PathPointMsg, PlanRequest, PlannerMsg, PointMsg, StatusMsg,
    TimeWindowMsg, UavMsg,
};
use veer_core::validate::Limits;

/// The square 280-320 m east, 40 m either side of the path.
const SQUARE: (f64, f64, f64, f64) = (280.0, 320.0, -40.0, 40.0);
const SAFETY: f64 = 10.0;

/// A 600 m mission east at 10 m/s through the square, there only within `window`: flown
/// straight, the vehicle is within the safety distance of it from 27 s to 33 s.
fn through_square(window: Option<TimeWindowMsg>) -> PlanRequest {
    let (x0, x1, y0, y1) = SQUARE;
    PlanRequest {
        global_path: vec![PointMsg { x: 0.0, y: 0.0 }, PointMsg { x: 600.0, y: 0.0 }],
        obstacles: vec![ObstacleMsg {
            id: Some("reserved".into()),
            polygon: [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
                .into_iter()
                .map(|(x, y)| PointMsg { x, y })
                .collect(),
            time_window: window,
            ..ObstacleMsg::default()
        }],
        wind: None,
        uav: UavMsg {
            speed: 10.0,
            safety_distance: SAFETY,
            start_time: None,
            max_turn_deg: None,
            min_waypoint_spacing_m: None,
        },
        tracking: None,
        planner: Some(PlannerMsg {
            seed: Some(3),
            ..PlannerMsg::default()
        }),
        previous_plan: None,
    }
}

fn window(start: f64, end: f64) -> Option<TimeWindowMsg> {
    Some(TimeWindowMsg { start, end })
}

/// The distance from `(x, y)` to the square (0 inside).
fn to_square(x: f64, y: f64) -> f64 {
    let (x0, x1, y0, y1) = SQUARE;
    let dx = (x0 - x).max(x - x1).max(0.0);
    let dy = (y0 - y).max(y - y1).max(0.0);
    dx.hypot(dy)
}

/// The least distance to the square over the times the path spends within `[start, end]`,
/// sampled every millisecond of flight.
fn closest_while_there(path: &[PathPointMsg], start: f64, end: f64) -> f64 {
    let mut closest = f64::INFINITY;
    for w in path.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let steps = ((b.t - a.t) * 1000.0).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let f = k as f64 / steps as f64;
            let t = a.t + (b.t - a.t) * f;
            if (start..=end).contains(&t) {
                closest = closest.min(to_square(a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f));
            }
        }
    }
    closest
}

fn plan(req: &PlanRequest) -> veer_core::model::PlanResponse {
    engine::plan(req, &Limits::default(), engine::Control::none()).expect("a valid request")
}

#[test]
fn a_window_the_vehicle_meets_is_planned_around_and_kept_while_it_lasts() {
    let answer = plan(&through_square(window(20.0, 40.0)));
    assert_eq!(answer.status, StatusMsg::Replanned, "{:?}", answer.reason);
    let closest = closest_while_there(&answer.path, 20.0, 40.0);
    assert!(
        closest >= SAFETY - 1e-6,
        "{closest} m from the square while it is there"
    );
    // The detour goes round the square's side (40 m off the path plus the safety distance),
    // and costs little more than that.
    assert!(
        answer.length > 600.0 && answer.length < 700.0,
        "{}",
        answer.length
    );
}

#[test]
fn a_window_that_has_passed_or_has_not_begun_is_no_threat() {
    for (start, end) in [(100.0, 200.0), (-50.0, 20.0), (34.0, 1e6)] {
        let answer = plan(&through_square(window(start, end)));
        assert_eq!(answer.status, StatusMsg::Clear, "window {start}-{end}");
        assert!(!answer.obstacles[0].threat, "window {start}-{end}");
        assert_eq!(answer.length, 600.0);
    }
}

#[test]
fn a_window_over_the_whole_flight_plans_as_an_obstacle_that_is_always_there() {
    let always = plan(&through_square(None));
    let windowed = plan(&through_square(window(-1e6, 1e6)));
    assert_eq!(always.status, StatusMsg::Replanned);
    let points = |a: &veer_core::model::PlanResponse| -> Vec<(f64, f64, f64)> {
        a.path.iter().map(|p| (p.x, p.y, p.t)).collect()
    };
    assert_eq!(points(&always), points(&windowed));
}

#[test]
fn a_window_only_on_a_static_polygon_with_its_end_after_its_start() {
    let fields = |req: &PlanRequest| -> Vec<String> {
        match engine::plan(req, &Limits::default(), engine::Control::none()) {
            Err(Error::Invalid(e)) => e.violations.into_iter().map(|v| v.field).collect(),
            other => panic!("expected a validation error, got {other:?}"),
        }
    };
    assert_eq!(
        fields(&through_square(window(40.0, 20.0))),
        ["obstacles[0].time_window.end"]
    );
    assert_eq!(
        fields(&through_square(window(f64::NAN, 20.0))),
        ["obstacles[0].time_window.start"]
    );
    let mut tracked = through_square(window(20.0, 40.0));
    tracked.obstacles[0].track = (0..3)
        .map(|k| ObservationMsg {
            t: f64::from(k),
            x: 300.0,
            y: 0.0,
            sigma: None,
            velocity: None,
        })
        .collect();
    assert_eq!(fields(&tracked), ["obstacles[0].time_window"]);
}

#[test]
fn a_polygon_that_asks_for_more_clearance_gets_it_on_top_of_the_safety_distance() {
    let mut req = through_square(window(20.0, 40.0));
    req.obstacles[0].clearance_m = Some(15.0);
    let answer = plan(&req);
    assert_eq!(answer.status, StatusMsg::Replanned, "{:?}", answer.reason);
    let closest = closest_while_there(&answer.path, 20.0, 40.0);
    assert!(
        closest >= SAFETY + 15.0 - 1e-6,
        "{closest} m from the square while it is there"
    );
}
