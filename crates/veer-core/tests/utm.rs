//! Other operators' ASTM F3548 operational intents in, the plan's own volumes out (DESIGN
//! §9.7), judged by a geometry of this test's own: the volumes hold every point flown, meet
//! no intent the flight keeps clear of, and a bad volume is named as the API spells it.

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use serde_json::{Value, json};
use veer_core::engine::Control;
use veer_core::error::Error;
use veer_core::geo::{self, model::GeoPlanRequest, model::GeoPlanResponse};
use veer_core::model::StatusMsg;
use veer_core::validate::Limits;

const HOME: (f64, f64) = (47.397_742, 8.545_594);
const EPOCH: &str = "2026-05-04T12:00:00Z";
/// How far the flight's own volumes reach from its path: the 16-gon about the 10 m lateral
/// error, 10/cos(π/16) m (more than the 10 m safety distance).
const REACH: f64 = 10.195_911_582_083_184;

/// (lat, lng) `east` metres east of [`HOME`], then `north` metres north.
fn at(east: f64, north: f64) -> (f64, f64) {
    let g = Geodesic::wgs84();
    let (lat, lon): (f64, f64) = g.direct(HOME.0, HOME.1, 90.0, east);
    g.direct(lat, lon, 0.0, north)
}

/// (east, north) metres of a position from [`HOME`], by an azimuthal projection of this
/// test's own.
fn local(lat: f64, lng: f64) -> (f64, f64) {
    let (s, azi, _, _): (f64, f64, f64, f64) = Geodesic::wgs84().inverse(HOME.0, HOME.1, lat, lng);
    let a = azi.to_radians();
    (s * a.sin(), s * a.cos())
}

fn latlng(east: f64, north: f64) -> Value {
    let (lat, lng) = at(east, north);
    json!({"lat": lat, "lng": lng})
}

fn altitude(value: f64) -> Value {
    json!({"value": value, "reference": "W84", "units": "M"})
}

fn time(seconds: u32) -> Value {
    json!({"value": format!("2026-05-04T12:{:02}:{:02}Z", seconds / 60, seconds % 60), "format": "RFC3339"})
}

/// A box `east` × `north` (min, max), between two altitudes, from `t0` to `t1` seconds.
fn box_volume(east: (f64, f64), north: (f64, f64), alt: (f64, f64), t: (u32, u32)) -> Value {
    json!({
        "volume": {
            "outline_polygon": {"vertices": [
                latlng(east.0, north.0), latlng(east.1, north.0),
                latlng(east.1, north.1), latlng(east.0, north.1),
            ]},
            "altitude_lower": altitude(alt.0),
            "altitude_upper": altitude(alt.1),
        },
        "time_start": time(t.0),
        "time_end": time(t.1),
    })
}

fn intent(id: &str, state: &str, priority: i64, volumes: Value) -> Value {
    let list = if matches!(state, "Accepted" | "Activated") {
        "volumes"
    } else {
        "off_nominal_volumes"
    };
    json!({
        "reference": {
            "id": id, "manager": "uss2", "uss_availability": "Normal", "version": 1,
            "state": state, "time_start": time(0), "time_end": time(1200),
            "uss_base_url": "https://uss2.example.com/utm",
            "subscription_id": "78ea3fe8-71c2-4f5c-9b44-9c02f5563c6f",
        },
        "details": {list: volumes, "priority": priority},
    })
}

/// The square the mission crosses 260-340 m in, there from 20 s to 45 s at 50-150 m.
fn crossing() -> Value {
    intent(
        "crossing",
        "Accepted",
        0,
        json!([box_volume(
            (260.0, 340.0),
            (-60.0, 60.0),
            (50.0, 150.0),
            (20, 45)
        )]),
    )
}

/// The others: one the mission crosses only after it has gone, one above it, and one of a
/// lower priority that is off nominal.
fn others() -> Vec<Value> {
    vec![
        intent(
            "later",
            "Activated",
            0,
            json!([box_volume(
                (430.0, 470.0),
                (-30.0, 30.0),
                (50.0, 150.0),
                (600, 1200)
            )]),
        ),
        intent(
            "above",
            "Accepted",
            5,
            json!([box_volume(
                (100.0, 200.0),
                (-60.0, 60.0),
                (300.0, 400.0),
                (0, 300)
            )]),
        ),
        intent(
            "lower-priority",
            "Contingent",
            -1,
            json!([box_volume(
                (500.0, 540.0),
                (-40.0, 40.0),
                (0.0, 200.0),
                (0, 300)
            )]),
        ),
    ]
}

/// A 600 m mission east at 10 m/s and 100 m, the intents given, its volumes asked for.
fn request(intents: Vec<Value>) -> GeoPlanRequest {
    let (lat0, lon0) = at(0.0, 0.0);
    let (lat1, lon1) = at(600.0, 0.0);
    serde_json::from_value(json!({
        "epoch": EPOCH,
        "global_path": [
            {"latitude_deg": lat0, "longitude_deg": lon0},
            {"latitude_deg": lat1, "longitude_deg": lon1},
        ],
        "uav": {"speed": 10.0, "safety_distance": 10.0, "altitude_m": 100.0},
        "planner": {"seed": 7},
        "outputs": ["f3548_volumes"],
        "operational_intents": intents,
    }))
    .expect("the request parses")
}

fn plan(req: &GeoPlanRequest) -> Result<GeoPlanResponse, Error> {
    geo::plan(req, &Limits::default(), Control::none())
}

/// A volume of the answer as this test reads it: outline (east, north), band, window.
struct Volume {
    outline: Vec<(f64, f64)>,
    band: (f64, f64),
    window: (f64, f64),
}

fn seconds(t: &Value) -> f64 {
    let s = t["value"].as_str().expect("a time");
    let epoch: jiff::Timestamp = EPOCH.parse().expect("the epoch");
    let at: jiff::Timestamp = s.parse().expect("an RFC 3339 time");
    assert!(s.ends_with('Z'), "{s}");
    assert_eq!(t["format"], "RFC3339");
    at.duration_since(epoch).as_secs_f64()
}

fn read(v: &Value) -> Volume {
    let shape = &v["volume"];
    let outline = shape["outline_polygon"]["vertices"]
        .as_array()
        .expect("vertices")
        .iter()
        .map(|q| {
            local(
                q["lat"].as_f64().expect("lat"),
                q["lng"].as_f64().expect("lng"),
            )
        })
        .collect();
    for side in ["altitude_lower", "altitude_upper"] {
        assert_eq!(shape[side]["reference"], "W84");
        assert_eq!(shape[side]["units"], "M");
    }
    Volume {
        outline,
        band: (
            shape["altitude_lower"]["value"].as_f64().expect("a floor"),
            shape["altitude_upper"]["value"]
                .as_f64()
                .expect("a ceiling"),
        ),
        window: (seconds(&v["time_start"]), seconds(&v["time_end"])),
    }
}

/// Even-odd point in polygon.
fn inside(ring: &[(f64, f64)], (x, y): (f64, f64)) -> bool {
    let mut odd = false;
    for i in 0..ring.len() {
        let ((ax, ay), (bx, by)) = (ring[i], ring[(i + 1) % ring.len()]);
        if (ay > y) != (by > y) && x < ax + (y - ay) / (by - ay) * (bx - ax) {
            odd = !odd;
        }
    }
    odd
}

/// Whether two convex-or-not rings share a point, by sampling each one's edges every
/// 10 cm against the other (a miss would need an overlap thinner than that).
fn rings_meet(a: &[(f64, f64)], b: &[(f64, f64)]) -> bool {
    let samples = |r: &[(f64, f64)]| -> Vec<(f64, f64)> {
        (0..r.len())
            .flat_map(|i| {
                let ((ax, ay), (bx, by)) = (r[i], r[(i + 1) % r.len()]);
                let n = ((bx - ax).hypot(by - ay) / 0.1).ceil().max(1.0) as usize;
                (0..n).map(move |k| {
                    let f = k as f64 / n as f64;
                    (ax + (bx - ax) * f, ay + (by - ay) * f)
                })
            })
            .collect()
    };
    samples(a).into_iter().any(|p| inside(b, p)) || samples(b).into_iter().any(|p| inside(a, p))
}

/// The answer's path flown: (east, north, t) every 50 ms.
fn flown(answer: &GeoPlanResponse) -> Vec<(f64, f64, f64)> {
    let p = &answer.path;
    let mut out = Vec::new();
    for w in p.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (ax, ay) = local(a.latitude_deg, a.longitude_deg);
        let (bx, by) = local(b.latitude_deg, b.longitude_deg);
        let n = ((b.t - a.t) / 0.05).ceil().max(1.0) as usize;
        for k in 0..=n {
            let f = k as f64 / n as f64;
            out.push((
                ax + (bx - ax) * f,
                ay + (by - ay) * f,
                a.t + (b.t - a.t) * f,
            ));
        }
    }
    out
}

#[test]
fn three_other_intents_only_the_one_met_in_space_and_time_is_planned_around() {
    let all: Vec<Value> = std::iter::once(crossing()).chain(others()).collect();
    let answer = plan(&request(all)).expect("a valid request");
    assert_eq!(
        answer.local.status,
        StatusMsg::Replanned,
        "{:?}",
        answer.local.reason
    );
    let by_id = |id: &str| {
        answer
            .obstacles
            .iter()
            .find(|o| o.id == id)
            .unwrap_or_else(|| panic!("{id} in {:?}", answer.obstacles))
    };
    let crossing = by_id("crossing/volumes[0]");
    assert!(crossing.threat, "{crossing:?}");
    assert_eq!(crossing.priority, Some(0));
    let later = by_id("later/volumes[0]");
    assert!(!later.threat, "{later:?}");
    assert_eq!(later.reason, "the path stays clear of it while it is there");
    let above = by_id("above/volumes[0]");
    assert!(
        !above.threat && above.reason.starts_with("altitude 300-400 m"),
        "{above:?}"
    );
    let lower = by_id("lower-priority/off_nominal_volumes[0]");
    assert!(
        !lower.threat && lower.reason.contains("below this flight's 0"),
        "{lower:?}"
    );
    // The crossing square is kept by the safety distance, and by the reach of the flight's
    // own volumes where that is more (the lateral error's 10 m, drawn as the 16-gon about
    // it), for as long as it is there, widened by the time error (5 s) either side.
    let path = flown(&answer);
    let square_gap = |(x, y): (f64, f64)| {
        let dx = (260.0 - x).max(x - 340.0).max(0.0);
        let dy = (-60.0 - y).max(y - 60.0).max(0.0);
        dx.hypot(dy)
    };
    let closest = path
        .iter()
        .filter(|(_, _, t)| (15.0..=50.0).contains(t))
        .map(|&(x, y, _)| square_gap((x, y)))
        .fold(f64::INFINITY, f64::min);
    // The projection of this test and the planner's agree to well under a centimetre.
    assert!(
        closest >= REACH - 0.005,
        "{closest} m from the crossing square"
    );
    // The volumes: every point flown is in one, at its time and altitude (100 m).
    let volumes: Vec<Volume> = answer
        .f3548_volumes
        .iter()
        .map(|v| read(&serde_json::to_value(v).expect("serializes")))
        .collect();
    assert!(!volumes.is_empty());
    for &(x, y, t) in &path {
        assert!(
            volumes.iter().any(|v| v.window.0 <= t
                && t <= v.window.1
                && v.band.0 <= 100.0
                && 100.0 <= v.band.1
                && inside(&v.outline, (x, y))),
            "({x:.2}, {y:.2}) at {t:.2} s is in no volume"
        );
    }
    // None meets an intent of equal or higher priority: the crossing one (there 20-45 s,
    // 50-150 m), the later one, the one above.
    let kept: [[(f64, f64); 4]; 3] = [
        [(260.0, 340.0), (-60.0, 60.0), (50.0, 150.0), (20.0, 45.0)],
        [
            (430.0, 470.0),
            (-30.0, 30.0),
            (50.0, 150.0),
            (600.0, 1200.0),
        ],
        [(100.0, 200.0), (-60.0, 60.0), (300.0, 400.0), (0.0, 300.0)],
    ];
    for [east, north, alt, window] in kept {
        let ring = [
            (east.0, north.0),
            (east.1, north.0),
            (east.1, north.1),
            (east.0, north.1),
        ];
        for v in &volumes {
            let meets = v.window.0 < window.1
                && window.0 < v.window.1
                && v.band.0 <= alt.1
                && alt.0 <= v.band.1
                && rings_meet(&v.outline, &ring);
            assert!(
                !meets,
                "a volume {:?} meets the intent at {east:?}",
                v.window
            );
        }
    }
    // As small as practical: their area × time is under half that of the one box in space
    // and time that holds the whole flight (its extent widened by the lateral error, its
    // times by the time error).
    let area = |r: &[(f64, f64)]| {
        0.5 * (0..r.len())
            .map(|i| {
                let ((ax, ay), (bx, by)) = (r[i], r[(i + 1) % r.len()]);
                ax * by - bx * ay
            })
            .sum::<f64>()
            .abs()
    };
    let total: f64 = volumes
        .iter()
        .map(|v| area(&v.outline) * (v.window.1 - v.window.0))
        .sum();
    let (x0, x1) = path
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    let (y0, y1) = path
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let duration = path.last().map_or(0.0, |p| p.2) - path[0].2 + 10.0;
    let extent = (x1 - x0 + 20.0) * (y1 - y0 + 20.0) * duration;
    assert!(
        total < 0.5 * extent,
        "{} volumes: {total:.3e} m²·s against {extent:.3e} for one box",
        volumes.len()
    );
}

#[test]
fn without_the_crossing_intent_the_mission_is_flown_as_it_is() {
    let answer = plan(&request(others())).expect("a valid request");
    assert_eq!(
        answer.local.status,
        StatusMsg::Clear,
        "{:?}",
        answer.local.reason
    );
    assert!(answer.obstacles.iter().all(|o| !o.threat));
}

/// The fields a request's error names.
fn fields(req: &GeoPlanRequest) -> Vec<String> {
    match plan(req) {
        Err(Error::Invalid(e)) => e.violations.into_iter().map(|v| v.field).collect(),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn a_bad_volume_is_named_as_the_api_spells_it() {
    let base = || (crossing(), ());
    let with = |edit: &dyn Fn(&mut Value)| {
        let (mut i, ()) = base();
        edit(&mut i["details"]["volumes"][0]);
        fields(&request(vec![i]))
    };
    let v0 = "operational_intents[0].details.volumes[0]";
    assert_eq!(
        with(&|v| {
            v["volume"]["outline_polygon"]["vertices"]
                .as_array_mut()
                .expect("vertices")
                .truncate(2);
        }),
        [format!("{v0}.volume.outline_polygon.vertices")]
    );
    assert_eq!(
        with(&|v| {
            let first = v["volume"]["outline_polygon"]["vertices"][0].clone();
            v["volume"]["outline_polygon"]["vertices"]
                .as_array_mut()
                .expect("vertices")
                .push(first);
        }),
        [format!("{v0}.volume.outline_polygon.vertices[4]")]
    );
    assert_eq!(
        with(&|v| v["time_start"]["value"] = json!("2026-05-04T14:00:20+02:00")),
        [format!("{v0}.time_start.value")]
    );
    assert_eq!(
        with(&|v| v["time_end"] = time(10)),
        [format!("{v0}.time_end")]
    );
    assert_eq!(
        with(&|v| v["volume"]["altitude_lower"]["units"] = json!("FT")),
        [format!("{v0}.volume.altitude_lower.units")]
    );
    assert_eq!(
        with(&|v| v["volume"]["altitude_upper"]["reference"] = json!("AMSL")),
        [format!("{v0}.volume.altitude_upper.reference")]
    );
    assert_eq!(
        with(&|v| v["volume"]["outline_circle"] =
            json!({"center": latlng(0.0, 0.0), "radius": {"value": 5.0, "units": "M"}})),
        [format!("{v0}.volume")]
    );
    assert_eq!(
        with(&|v| v["volume"]["outline_polygon"]["vertices"][1]["lat"] = json!(91.0)),
        [format!("{v0}.volume.outline_polygon.vertices[1].lat")]
    );
    // A bow tie: the core's polygon check, named where the outline was given.
    assert_eq!(
        with(&|v| {
            let vs = &mut v["volume"]["outline_polygon"]["vertices"];
            let (a, b) = (vs[1].clone(), vs[2].clone());
            vs[1] = b;
            vs[2] = a;
        }),
        [format!("{v0}.volume.outline_polygon")]
    );
    let (mut i, ()) = base();
    i["reference"]["state"] = json!("Ended");
    assert_eq!(
        fields(&request(vec![i])),
        ["operational_intents[0].reference.state"]
    );
    let (mut i, ()) = base();
    i["reference"]["state"] = json!("Contingent");
    assert_eq!(
        fields(&request(vec![i])),
        ["operational_intents[0].details.off_nominal_volumes"]
    );
    let mut no_epoch = request(vec![crossing()]);
    no_epoch.epoch = None;
    assert_eq!(fields(&no_epoch), ["epoch"]);
}

#[test]
fn a_circle_and_bare_details_are_taken_too() {
    // The crossing intent as a circle of 40 m about 300 m east, given as details alone.
    let circle = json!({"details": {"volumes": [{
        "volume": {
            "outline_circle": {"center": latlng(300.0, 0.0), "radius": {"value": 40.0, "units": "M"}},
            "altitude_lower": altitude(0.0),
            "altitude_upper": altitude(200.0),
        },
        "time_start": time(0),
        "time_end": time(120),
    }]}});
    let answer = plan(&request(vec![circle])).expect("a valid request");
    assert_eq!(answer.local.status, StatusMsg::Replanned);
    let o = &answer.obstacles[0];
    assert_eq!(o.id, "intent-0/volumes[0]");
    assert!(o.threat);
    // The circle is kept by the volumes' reach at every point flown (it is there all the
    // time).
    for (x, y, _) in flown(&answer) {
        let d = (x - 300.0).hypot(y) - 40.0;
        assert!(d >= REACH - 0.005, "{d} m from the circle at ({x}, {y})");
    }
}
