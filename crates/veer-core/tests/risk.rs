//! The collision risk (DESIGN §3.8) against a Monte-Carlo estimate that samples the
//! obstacle's future from veer's own prediction (`veer_judge::risk`): over random
//! encounters (straight passes, bent paths, paths that end beside the target's track and
//! wait there), ADS-B-class noise included, the computed risk is never below the estimate's
//! 95 % interval, and at most 3× its upper end where it is 1e-4 or more.
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use veer_core::engine;
use veer_core::model::{
    MotionMsg, ObservationMsg, ObstacleMsg, PlanRequest, PlannerMsg, PointMsg, PredictRequest,
    UavMsg,
};
use veer_core::validate::Limits;
use veer_judge::P;
use veer_judge::risk::{LinearFuture, monte_carlo};

const ENCOUNTERS: u64 = 48;
const SAMPLES: usize = 20_000;
const SAFETY: f64 = 5.0;

struct Encounter {
    request: PlanRequest,
    polygon: Vec<P>,
    hold: f64,
}

fn point(p: P) -> PointMsg {
    PointMsg { x: p.0, y: p.1 }
}

/// A target on a straight line tracked for 8 s at 1 Hz through noise of 0.3-10 m, and a
/// vehicle whose path passes its predicted position at a chosen time, offset by a chosen
/// number of σ, straight on, bent at the pass, or ending there.
fn encounter(seed: u64) -> Encounter {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = [0.3, 1.0, 3.0, 10.0][(seed % 4) as usize];
    let (hx, hy) = (rng.random_range(2.0..8.0), rng.random_range(2.0..8.0));
    let polygon = vec![(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)];
    let heading: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let speed = rng.random_range(3.0..20.0);
    let v = (speed * heading.cos(), speed * heading.sin());
    let jitter = Normal::new(0.0, noise).expect("a finite σ");
    let track: Vec<ObservationMsg> = (-7..=0)
        .map(|k| {
            let t = f64::from(k);
            ObservationMsg {
                t,
                x: v.0 * t + jitter.sample(&mut rng),
                y: v.1 * t + jitter.sample(&mut rng),
                sigma: Some(noise),
                velocity: None,
            }
        })
        .collect();
    let obstacle = ObstacleMsg {
        id: Some("target".into()),
        polygon: polygon.iter().map(|p| point(*p)).collect(),
        track,
        motion: Some(MotionMsg::Linear),
        ..ObstacleMsg::default()
    };
    let t_pass: f64 = rng.random_range(2.0..25.0);
    let predicted = engine::predict(
        &PredictRequest {
            obstacles: vec![obstacle.clone()],
            tracking: None,
            times: vec![t_pass],
        },
        &Limits::default(),
        engine::Control::none(),
    )
    .expect("a valid predict request");
    let at = &predicted.obstacles[0].predicted[0];
    let uav_speed = rng.random_range(8.0..16.0);
    let dir: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let (dx, dy) = (dir.cos(), dir.sin());
    // Offset across the pass: from the grown polygon's edge to 4.5σ beyond it, where the
    // risks a plan is allowed (1e-4 to 1e-2) lie.
    let offset = hx.max(hy) + SAFETY + rng.random_range(0.0..4.5) * at.sigma;
    let pass = (at.x - dy * offset, at.y + dx * offset);
    let start = (
        pass.0 - dx * uav_speed * t_pass,
        pass.1 - dy * uav_speed * t_pass,
    );
    let after = rng.random_range(3.0..15.0) * uav_speed;
    let (path, hold) = match seed % 3 {
        0 => (
            vec![start, pass, (pass.0 + dx * after, pass.1 + dy * after)],
            5.0,
        ),
        1 => {
            let bend: f64 = dir + rng.random_range(-1.0..1.0);
            (
                vec![
                    start,
                    pass,
                    (pass.0 + bend.cos() * after, pass.1 + bend.sin() * after),
                ],
                5.0,
            )
        }
        _ => (vec![start, pass], rng.random_range(5.0..20.0)),
    };
    let request = PlanRequest {
        global_path: path.iter().map(|p| point(*p)).collect(),
        obstacles: vec![obstacle],
        wind: None,
        uav: UavMsg {
            speed: uav_speed,
            safety_distance: SAFETY,
            start_time: None,
            max_turn_deg: None,
            min_waypoint_spacing_m: None,
        },
        tracking: None,
        // The error growing to the horizon, as the Monte Carlo samples it.
        planner: Some(PlannerMsg {
            hard_horizon_s: Some(3600.0),
            ..PlannerMsg::default()
        }),
        previous_plan: None,
    };
    Encounter {
        request,
        polygon,
        hold,
    }
}

#[test]
fn the_risk_bounds_a_monte_carlo_estimate_from_the_same_prediction_and_stays_within_3x() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut compared, mut tight) = (0, 0);
    let mut failures = Vec::new();
    for seed in 0..ENCOUNTERS {
        let case = encounter(seed);
        let risk = engine::assess(&case.request, &Limits::default(), case.hold)
            .expect("a valid request")
            .expect("a path flyable without wind");
        let veer = risk.obstacles[0].risk;
        // The path timed at the UAV's speed from t = 0, then the wait.
        let speed = case.request.uav.speed;
        let mut timed: Vec<(P, f64)> = Vec::new();
        let mut t = 0.0;
        for (i, p) in case.request.global_path.iter().enumerate() {
            if i > 0 {
                let q = &case.request.global_path[i - 1];
                t += (p.x - q.x).hypot(p.y - q.y) / speed;
            }
            timed.push(((p.x, p.y), t));
        }
        let until = t + case.hold;
        let times: Vec<f64> = (0..=(until * 10.0).ceil() as usize)
            .map(|i| i as f64 * 0.1)
            .collect();
        let predicted = engine::predict(
            &PredictRequest {
                obstacles: case.request.obstacles.clone(),
                tracking: None,
                times,
            },
            &Limits::default(),
            engine::Control::none(),
        )
        .expect("a valid predict request");
        let future = LinearFuture::new(&predicted.obstacles[0]).expect("a linear prediction");
        let estimate = |samples: usize, rng: &mut ChaCha8Rng| {
            monte_carlo(
                &future,
                &case.polygon,
                &timed,
                until,
                SAFETY,
                samples,
                0.05,
                rng,
            )
        };
        let mut mc = estimate(SAMPLES, &mut rng);
        // Over 48 encounters a few estimates fall outside their 95 % interval by chance: one
        // that puts veer's risk below it is estimated again, ten times as precisely, and
        // that one decides.
        if veer < mc.low {
            mc = estimate(10 * SAMPLES, &mut rng);
        }
        eprintln!(
            "seed {seed:2}: risk {veer:.3e}, Monte Carlo {:.3e} [{:.3e}, {:.3e}]",
            mc.p, mc.low, mc.high
        );
        compared += 1;
        if veer < mc.low {
            failures.push(format!(
                "seed {seed}: {veer:.3e} below [{:.3e}, {:.3e}]",
                mc.low, mc.high
            ));
        }
        if veer >= 1e-4 {
            tight += 1;
            if veer > 3.0 * mc.high {
                failures.push(format!(
                    "seed {seed}: {veer:.3e} over 3x [{:.3e}, {:.3e}]",
                    mc.low, mc.high
                ));
            }
        }
    }
    eprintln!("{compared} encounters, {tight} with a risk of 1e-4 or more");
    assert!(
        tight >= ENCOUNTERS as usize / 2,
        "only {tight} encounters with a risk worth comparing"
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
