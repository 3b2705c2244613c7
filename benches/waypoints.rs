//! Waypoints an autopilot keeps (DESIGN §5.3): how close consecutive waypoints of veer's
//! answers are with the default spacing (1 m) and without it (0), on the article's
//! scenarios, the truth battery's plans and the bundled closed-loop sims, and whether every
//! margin still holds: against the prediction (the answer's own clearance), against the true
//! motion (the truth judge) and in the loop (the sims' true clearance).
//!
//! `cargo bench --bench waypoints` (about 5 minutes; `VEER_WAYPOINT_PLANS=N` truth plans).
use veer_judge as support;

use support::env_or;
use support::truth::{self, Outcome};
use veer_core::engine;
use veer_core::model::{PlanRequest, PlanResponse, StatusMsg};
use veer_core::validate::Limits;

const SPACING: f64 = 1.0;

fn plan(req: &PlanRequest, spacing: f64) -> PlanResponse {
    let mut req = req.clone();
    req.uav.min_waypoint_spacing_m = Some(spacing);
    engine::plan(&req, &Limits::default(), engine::Control::none()).expect("a valid request")
}

/// The closest two consecutive waypoints, metres, from the first after the start (the start
/// is where the vehicle is, not a waypoint it flies to).
fn closest(resp: &PlanResponse) -> f64 {
    resp.path
        .windows(2)
        .skip(1)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .fold(f64::INFINITY, f64::min)
}

/// Per spacing: replanned answers, those with waypoints closer than 1 m, the closest pair,
/// the summed length, answers inside the safety distance of the truth (or their prediction).
#[derive(Default, Clone, Copy)]
struct Tally {
    replanned: usize,
    too_close: usize,
    closest: f64,
    length: f64,
    unsafe_answers: usize,
}

impl Tally {
    fn add(&mut self, resp: &PlanResponse, unsafe_answer: bool) {
        if self.replanned == 0 {
            self.closest = f64::INFINITY;
        }
        if resp.status != StatusMsg::Replanned {
            return;
        }
        self.replanned += 1;
        let c = closest(resp);
        self.too_close += usize::from(c < SPACING);
        self.closest = self.closest.min(c);
        self.length += resp.length;
        self.unsafe_answers += usize::from(unsafe_answer);
    }
}

fn row(what: &str, spacing: f64, t: &Tally, base: &Tally) {
    println!(
        "| {what} | {spacing} | {} | {} | {:.3} | {:+.3} % | {} |",
        t.replanned,
        t.too_close,
        t.closest,
        100.0 * (t.length / base.length - 1.0),
        t.unsafe_answers
    );
}

fn main() {
    println!(
        "| cases | spacing (m) | replanned | with waypoints < 1 m apart | closest pair (m) | length vs spacing 0 | inside the safety distance |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut article = [Tally::default(); 2];
    for name in support::SCENARIOS {
        let (req, _) = support::load_scenario(name);
        for (k, spacing) in [0.0, SPACING].into_iter().enumerate() {
            let resp = plan(&req, spacing);
            let margin = resp
                .min_clearance
                .is_some_and(|c| c < req.uav.safety_distance - 1e-6);
            article[k].add(&resp, margin);
        }
    }
    row("article (4)", 0.0, &article[0], &article[0]);
    row("article (4)", SPACING, &article[1], &article[0]);

    let plans: u64 = env_or("VEER_WAYPOINT_PLANS", 300);
    let mut battery = [Tally::default(); 2];
    for seed in 0..plans {
        let case = truth::plan_case(seed);
        let answers = [plan(&case.request, 0.0), plan(&case.request, SPACING)];
        // Lengths are compared on the cases both replanned.
        if answers.iter().any(|r| r.status != StatusMsg::Replanned) {
            continue;
        }
        for (k, resp) in answers.iter().enumerate() {
            let flown = truth::judge(&case, resp);
            let close = matches!(flown, Outcome::Collision(_) | Outcome::InsideSafety(_));
            battery[k].add(resp, close);
        }
    }
    let what = format!("truth battery ({plans}, both replanned)");
    row(&what, 0.0, &battery[0], &battery[0]);
    row(&what, SPACING, &battery[1], &battery[0]);

    println!();
    println!(
        "| sim | replans | replanned answers with waypoints closer than its spacing | collided | min true clearance (m) |"
    );
    println!("|---|---|---|---|---|");
    let dir = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenarios")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("sim-"))
        .collect();
    names.sort();
    for name in names {
        let text = std::fs::read_to_string(format!("{dir}/{name}")).expect("a sim");
        let sim: veer_lab::simulate::scenario::SimScenario =
            serde_json::from_str(&text).expect("a sim scenario");
        let run = veer_lab::simulate::run(&sim).expect("a run");
        let s = &run.summary;
        println!(
            "| {name} | {} | {} | {} | {:.2} |",
            s.replans, s.waypoints_too_close, s.collided, s.min_true_clearance_m
        );
    }
}
