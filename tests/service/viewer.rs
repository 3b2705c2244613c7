//! The web viewer in a real browser: Debian's headless Chromium, driven over the DevTools
//! protocol (chromiumoxide), against the real binary on a loopback port. The page loads with
//! no console error and no request leaving loopback; each bundled scenario, planned from the
//! page, draws exactly the answer's path; the time slider puts each obstacle where the
//! answer predicts it; a 422 and a 401 are shown with what they name. Screenshots go to
//! `target/viewer/`.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use chromiumoxide::browser::{Browser, BrowserConfig};
use chromiumoxide::cdp::browser_protocol::dom::SetFileInputFilesParams;
use chromiumoxide::cdp::browser_protocol::log::EventEntryAdded;
use chromiumoxide::cdp::browser_protocol::network::EventRequestWillBeSent;
use chromiumoxide::cdp::js_protocol::runtime::{EventConsoleApiCalled, EventExceptionThrown};
use chromiumoxide::handler::viewport::Viewport;
use chromiumoxide::page::{Page, ScreenshotParams};
use futures::StreamExt;
use serde_json::Value;

use crate::common::{Binary, get_text, http};

/// The browser: `VEER_TEST_CHROMIUM`, else Debian's package.
fn chromium() -> PathBuf {
    std::env::var_os("VEER_TEST_CHROMIUM")
        .map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from)
}

/// Where the screenshots go.
fn shots() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/viewer");
    std::fs::create_dir_all(&dir).expect("target/viewer");
    dir
}

/// What the page did that a test must see: console errors, exceptions, and every URL it
/// asked for.
#[derive(Default)]
struct Seen {
    errors: Vec<String>,
    urls: Vec<String>,
}

async fn launch() -> (Browser, tokio::task::JoinHandle<()>) {
    // One profile per browser: two tests' browsers may run at once.
    static LAUNCHED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = LAUNCHED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile = std::env::temp_dir().join(format!("veer-chromium-{}-{n}", std::process::id()));
    let config = BrowserConfig::builder()
        .chrome_executable(chromium())
        .no_sandbox()
        .new_headless_mode()
        .window_size(1400, 900)
        .viewport(Viewport {
            width: 1400,
            height: 900,
            ..Viewport::default()
        })
        .user_data_dir(profile)
        .arg("--disable-gpu")
        .arg("--disable-dev-shm-usage")
        .build()
        .expect("a browser configuration");
    let (browser, mut handler) = Browser::launch(config)
        .await
        .unwrap_or_else(|e| panic!("{} does not start: {e}", chromium().display()));
    let driver = tokio::spawn(async move { while handler.next().await.is_some() {} });
    (browser, driver)
}

/// The viewer of the server at `base` in a watched page, its scenario list loaded.
async fn open_viewer(browser: &Browser, seen: &Arc<Mutex<Seen>>, base: &str) -> Page {
    let page = watched_page(browser, seen).await;
    page.goto(format!("{base}/")).await.expect("the page loads");
    until(
        &page,
        "document.querySelectorAll('#scenario option').length > 1",
    )
    .await;
    page
}

/// A page whose console errors, exceptions and requests are recorded in `seen`.
async fn watched_page(browser: &Browser, seen: &Arc<Mutex<Seen>>) -> Page {
    let page = browser.new_page("about:blank").await.expect("a page");
    let mut console = page
        .event_listener::<EventConsoleApiCalled>()
        .await
        .expect("console");
    let mut thrown = page
        .event_listener::<EventExceptionThrown>()
        .await
        .expect("exceptions");
    let mut log = page.event_listener::<EventEntryAdded>().await.expect("log");
    let mut requests = page
        .event_listener::<EventRequestWillBeSent>()
        .await
        .expect("network");
    page.enable_log().await.expect("the log domain");
    let s = seen.clone();
    tokio::spawn(async move {
        loop {
            tokio::select! {
                Some(e) = console.next() => {
                    if format!("{:?}", e.r#type).to_lowercase().contains("error") {
                        s.lock().unwrap().errors.push(format!("console: {:?}", e.args));
                    }
                }
                Some(e) = thrown.next() => {
                    s.lock().unwrap().errors.push(format!("exception: {:?}", e.exception_details));
                }
                Some(e) = log.next() => {
                    let level = format!("{:?}", e.entry.level).to_lowercase();
                    if level.contains("error") {
                        s.lock().unwrap().errors.push(format!("log: {} {:?}", e.entry.text, e.entry.url));
                    }
                }
                Some(e) = requests.next() => s.lock().unwrap().urls.push(e.request.url.clone()),
                else => break,
            }
        }
    });
    page
}

/// Evaluates `js` (awaiting a promise) as JSON.
async fn eval(page: &Page, js: &str) -> Value {
    page.evaluate(js)
        .await
        .unwrap_or_else(|e| panic!("{js}: {e}"))
        .into_value()
        .unwrap_or(Value::Null)
}

/// Waits until `js` is truthy (bounded).
async fn until(page: &Page, js: &str) {
    let start = Instant::now();
    loop {
        let v = eval(page, js).await;
        if v.as_bool() == Some(true) {
            return;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "never: {js}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Picks scenario `name` in the page's list, presses Plan and waits for the answer (or the
/// error box).
async fn plan_from_page(page: &Page, name: &str) {
    eval(
        page,
        &format!(
            "(() => {{ window.veer.state.response = null; document.getElementById('problem').hidden = true;
                 // What the editor held came from elsewhere until this scenario has loaded.
                 document.getElementById('request').dataset.from = '';
                 const s = document.getElementById('scenario'); s.value = {name:?};
                 s.dispatchEvent(new Event('change')); return true; }})()"
        ),
    )
    .await;
    until(page, &format!("document.getElementById('request').value.length > 0 && document.getElementById('request').dataset.from === {name:?}")).await;
    press_plan(page).await;
}

async fn press_plan(page: &Page) {
    eval(
        page,
        "(() => { window.veer.state.response = null; document.getElementById('problem').hidden = true;
             document.getElementById('plan').click(); return true; })()",
    )
    .await;
    until(
        page,
        "window.veer.state.response !== null || !document.getElementById('problem').hidden",
    )
    .await;
}

/// The answer veer gives the same request directly (the viewer adds `outputs: geojson` to a
/// geographic one, which changes no path).
async fn direct(base: &str, name: &str) -> Value {
    let (_, text) = veer::viewer::SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .expect("a bundled scenario");
    let doc: Value = serde_json::from_str(text).expect("a scenario");
    let req = &doc["request"];
    let geo = req.get("qgc_plan").is_some() || req["global_path"][0].get("latitude_deg").is_some();
    let route = if geo { "/v1/geo/plan" } else { "/v1/plan" };
    let resp: Value = http()
        .post(format!("{base}{route}"))
        .json(req)
        .send()
        .await
        .expect("an answer")
        .json()
        .await
        .expect("JSON");
    if geo { resp["local"].clone() } else { resp }
}

/// Moves the time slider to `t` as a user does, then reads where obstacle `id` and the UAV
/// are drawn: `[x, y, uav x, uav y, extra]`, `extra` the value of a JS expression.
async fn slide(page: &Page, t: f64, id: &Value, extra: &str) -> Value {
    eval(
        page,
        &format!(
            "(() => {{ const s = document.getElementById('time'); s.value = '{t}';
                s.dispatchEvent(new Event('input'));
                const g = document.querySelector('#dynamic g.obstacle[data-id={id}]');
                const u = document.getElementById('uav');
                return [Number(g.dataset.x), Number(g.dataset.y), Number(u.dataset.x),
                        Number(u.dataset.y), {extra}]; }})()"
        ),
    )
    .await
}

/// The vertices of the drawn path, as the page keeps them in `data-path`.
async fn drawn_path(page: &Page) -> Vec<(f64, f64)> {
    let text = eval(page, "document.getElementById('plan-path').dataset.path").await;
    xy(&serde_json::from_str(text.as_str().expect("data-path")).expect("JSON"))
}

fn xy(points: &Value) -> Vec<(f64, f64)> {
    points
        .as_array()
        .expect("points")
        .iter()
        .map(|p| {
            p.as_array().map_or_else(
                || (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()),
                |a| (a[0].as_f64().unwrap(), a[1].as_f64().unwrap()),
            )
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_viewer_plans_and_draws_every_bundled_scenario_in_a_real_browser() {
    let started = Instant::now();
    let server = Binary::spawn(&[]);
    let base = format!("http://{}", server.http_addr);
    let (mut browser, driver) = launch().await;
    let seen = Arc::new(Mutex::new(Seen::default()));
    let page = open_viewer(&browser, &seen, &base).await;
    let names: Vec<String> = serde_json::from_value(
        eval(
            &page,
            "Array.from(document.querySelectorAll('#scenario option')).slice(1).map(o => o.value)",
        )
        .await,
    )
    .expect("names");
    assert_eq!(names.len(), veer::viewer::SCENARIOS.len());
    for name in &names {
        plan_from_page(&page, name).await;
        let problem = eval(&page, "document.getElementById('problem').hidden ? null : document.getElementById('problem').textContent").await;
        assert!(problem.is_null(), "{name}: {problem}");
        let drawn = drawn_path(&page).await;
        let want = direct(&base, name).await;
        assert_eq!(drawn, xy(&want["path"]), "{name}: drawn path");
        assert!(
            !want["path"].as_array().unwrap().is_empty(),
            "{name}: a path"
        );
        // Every waypoint's time label placed clear of the others (or left out).
        let overlapping = eval(
            &page,
            "(() => { const b = Array.from(document.querySelectorAll('#labels text')).map((t) => t.getBBox());
                let n = 0;
                for (let i = 0; i < b.length; i += 1) for (let j = i + 1; j < b.length; j += 1)
                    if (b[i].x < b[j].x + b[j].width && b[j].x < b[i].x + b[i].width
                        && b[i].y < b[j].y + b[j].height && b[j].y < b[i].y + b[i].height) n += 1;
                return [n, b.length]; })()",
        )
        .await;
        assert_eq!(
            overlapping[0], 0,
            "{name}: overlapping labels {overlapping}"
        );
        assert!(overlapping[1].as_u64() > Some(0), "{name}: no label at all");
        // "Fit" fits the mission: its path spans most of the view, whatever traffic is
        // far away (which is marked at the edge instead).
        let fill = eval(
            &page,
            "(() => { const p = document.getElementById('plan-path').getBoundingClientRect();
                const m = document.getElementById('map').getBoundingClientRect();
                return Math.max(p.width / m.width, p.height / m.height); })()",
        )
        .await;
        assert!(
            fill.as_f64() > Some(0.5),
            "{name}: the path fills {fill} of the view"
        );
        if name == "geo-qgc-mission-with-adsb-traffic" {
            let marks = eval(&page, "document.querySelectorAll('.edge-mark').length").await;
            assert!(marks.as_u64() > Some(0), "{name}: far traffic not marked");
        }
        // The drawn stretches join the same vertices.
        let stretches = eval(
            &page,
            "document.querySelectorAll('#world line.stretch').length",
        )
        .await;
        assert_eq!(
            stretches.as_u64().unwrap() as usize,
            want["path"].as_array().unwrap().len() - 1
        );
        page.save_screenshot(
            ScreenshotParams::builder().build(),
            shots().join(format!("{name}.png")),
        )
        .await
        .expect("a screenshot");
    }

    // Files the operator opens: a QGroundControl `.plan`, then GeoJSON traffic added to it,
    // planned as the geographic request they make.
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    for file in ["mission.plan", "traffic.geojson"] {
        let input = page.find_element("#file").await.expect("the file input");
        page.execute(
            SetFileInputFilesParams::builder()
                .file(examples.join(file).to_string_lossy())
                .backend_node_id(input.backend_node_id)
                .build()
                .expect("parameters"),
        )
        .await
        .expect("a file chosen");
    }
    until(
        &page,
        "(() => { try { const r = JSON.parse(document.getElementById('request').value);
            return Boolean(r.qgc_plan && r.obstacles_geojson); } catch (_) { return false; } })()",
    )
    .await;
    press_plan(&page).await;
    let sent = eval(&page, "window.veer.state.request").await;
    let answer: Value = http()
        .post(format!("{base}/v1/geo/plan"))
        .json(&sent)
        .send()
        .await
        .expect("an answer")
        .json()
        .await
        .expect("JSON");
    let drawn = drawn_path(&page).await;
    assert_eq!(drawn, xy(&answer["local"]["path"]), "the .plan's path");
    // The picture exports as SVG and, through a canvas under the page's policy, as PNG.
    let svg = eval(&page, "window.veer.exportSvg()").await;
    assert!(
        svg.as_str()
            .is_some_and(|s| s.starts_with("<svg") && s.contains("plan-path"))
    );
    let png = eval(
        &page,
        "(async () => { const b = await window.veer.pngBlob(); return [b.type, b.size]; })()",
    )
    .await;
    assert_eq!(png[0], "image/png");
    assert!(png[1].as_u64().unwrap() > 10_000, "{png}");

    // Other operators' intent volumes are drawn only while they are there (dashed outlines
    // otherwise), and the answer's own F3548 volumes with the ones holding the UAV filled.
    plan_from_page(&page, "geo-utm-intents").await;
    let count = |t: f64| {
        format!(
            "(() => {{ const s = document.getElementById('time'); s.value = '{t}';
                s.dispatchEvent(new Event('input'));
                const crossing = document.querySelector('#dynamic g.obstacle[data-id^=\"1e4b9cfd\"]');
                return [crossing.classList.contains('absent'),
                        document.querySelectorAll('#dynamic g.obstacle.absent').length,
                        document.querySelectorAll('#world polygon.own-volume:not(.current)').length,
                        document.querySelectorAll('#dynamic polygon.own-volume.current').length]; }})()"
        )
    };
    let volumes = eval(&page, "window.veer.state.response.f3548_volumes.length").await;
    assert!(volumes.as_u64() > Some(1), "{volumes}");
    // At 30 s the crossing volume is there (the later survey's is not); at 5 s it is not.
    let at30 = eval(&page, &count(30.0)).await;
    assert_eq!(at30[0], false, "{at30}");
    assert_eq!(at30[1], 1, "{at30}");
    assert_eq!(at30[2], volumes, "{at30}");
    assert!(at30[3].as_u64() > Some(0), "{at30}");
    let at5 = eval(&page, &count(5.0)).await;
    assert_eq!(at5[0], true, "{at5}");
    assert_eq!(at5[1], 2, "{at5}");

    // The slider puts each moving obstacle at its predicted position for that time, and the
    // UAV on the path.
    plan_from_page(&page, "paper-5.2-uniform-moving").await;
    let local = eval(&page, "window.veer.state.local").await;
    let moving: Vec<&Value> = local["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["predicted"].as_array().is_some_and(|p| p.len() > 2))
        .collect();
    assert!(!moving.is_empty(), "a moving obstacle");
    for o in moving {
        let pred = o["predicted"].as_array().unwrap();
        let q = &pred[pred.len() / 2];
        let t = q["t"].as_f64().unwrap();
        let at = slide(
            &page,
            t,
            &o["id"],
            "document.getElementById('time-label').textContent",
        )
        .await;
        let (x, y) = (at[0].as_f64().unwrap(), at[1].as_f64().unwrap());
        assert!(
            (x - q["x"].as_f64().unwrap()).abs() < 1e-9
                && (y - q["y"].as_f64().unwrap()).abs() < 1e-9,
            "{}: at t = {t}: {at}",
            o["id"]
        );
        // The UAV where the path puts it at t.
        let path = xy(&local["path"]);
        let times: Vec<f64> = local["path"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["t"].as_f64().unwrap())
            .collect();
        let k = times.partition_point(|s| *s <= t).clamp(1, times.len() - 1);
        let f = (t - times[k - 1]) / (times[k] - times[k - 1]);
        let want = (
            path[k - 1].0 + f * (path[k].0 - path[k - 1].0),
            path[k - 1].1 + f * (path[k].1 - path[k - 1].1),
        );
        let got = (at[2].as_f64().unwrap(), at[3].as_f64().unwrap());
        assert!(
            (got.0 - want.0).abs() < 1e-6 && (got.1 - want.1).abs() < 1e-6,
            "UAV at {got:?}, want {want:?}"
        );
        assert!(at[4].as_str().unwrap().contains(&format!("{t:.2}")), "{at}");
    }

    // Under two tiers the page marks where the hard tier ends and draws the k·σ margin only
    // up to there; the summary gives the risk the answer reports.
    eval(
        &page,
        "(() => { const box = document.getElementById('request'); const r = JSON.parse(box.value);
             r.planner = Object.assign(r.planner || {}, { hard_horizon_s: 5, max_risk: 0.1 });
             box.value = JSON.stringify(r); return true; })()",
    )
    .await;
    press_plan(&page).await;
    let local = eval(&page, "window.veer.state.local").await;
    let problem = eval(&page, "document.getElementById('problem').textContent").await;
    let start = local["path"][0]["t"]
        .as_f64()
        .unwrap_or_else(|| panic!("{problem} {local}"));
    assert_eq!(local["safety"]["hard_horizon_s"].as_f64(), Some(5.0));
    let marker = eval(
        &page,
        "(() => { const m = document.getElementById('hard-horizon');
             return m ? [Number(m.dataset.t), document.getElementById('risk').textContent] : null; })()",
    )
    .await;
    assert_eq!(marker[0].as_f64(), Some(start + 5.0), "{marker}");
    let risk = local["safety"]["risk"]
        .as_f64()
        .expect("a planned answer's risk");
    let label = marker[1].as_str().expect("the marker's risk label");
    assert!(
        label.starts_with(&format!("{risk:.1e}")),
        "{marker} against {risk}"
    );
    let blind = local["safety"]["risk_flown_blind"]
        .as_f64()
        .expect("a planned answer's blind risk");
    assert!(blind >= risk, "{blind} against {risk}");
    assert!(
        label.contains(&format!("flown blind {blind:.1e}")),
        "{marker} against {blind}"
    );
    let id = &local["obstacles"][0]["id"];
    let safety = local["safety"]["safety_distance_m"].as_f64().unwrap();
    for (t, tier) in [(start + 1.0, "hard"), (start + 9.0, "soft")] {
        let at = slide(
            &page,
            t,
            id,
            &format!("[document.querySelector('#dynamic g.obstacle[data-id={id}]').dataset.tier,
                Number(document.querySelector('#dynamic g.obstacle[data-id={id}]').dataset.margin)]"),
        )
        .await;
        assert_eq!(at[4][0], tier, "at {t}: {at}");
        let margin = at[4][1].as_f64().unwrap();
        if tier == "soft" {
            assert_eq!(
                margin, safety,
                "beyond the hard horizon only the safety distance"
            );
        } else {
            assert!(margin > safety, "within it safety + k·σ: {margin}");
        }
    }

    // A simulation's replay: the slider moves each obstacle along its true trail and the
    // vehicle along its flown one.
    let out = std::env::temp_dir().join(format!("veer-viewer-sim-{}", std::process::id()));
    let status = crate::support::veer_command()
        .args(["simulate", "scenarios/sim-head-on.json", "--out"])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .status()
        .expect("veer simulate runs");
    assert!(status.success());
    let replay = std::fs::read_to_string(out.join("replay.json")).expect("replay.json");
    std::fs::remove_dir_all(&out).ok();
    let doc: Value = serde_json::from_str(&replay).expect("JSON");
    eval(
        &page,
        &format!("(() => {{ window.veer.loadText({replay:?}, 'replay.json'); return true; }})()"),
    )
    .await;
    let trail = doc["obstacles"][0]["trail"].as_array().expect("a trail");
    let sample = &trail[trail.len() / 3];
    let t = sample[0].as_f64().unwrap();
    let flown = doc["flown"].as_array().expect("the flown trail");
    let f = flown
        .iter()
        .find(|f| (f[0].as_f64().unwrap() - t).abs() < 1e-9)
        .expect("a flown sample at that time");
    let at = slide(
        &page,
        t,
        &doc["obstacles"][0]["id"],
        "document.querySelectorAll('#overlay circle.replan').length",
    )
    .await;
    for (k, want) in [
        sample[1].as_f64(),
        sample[2].as_f64(),
        f[1].as_f64(),
        f[2].as_f64(),
    ]
    .into_iter()
    .enumerate()
    {
        assert!(
            (at[k].as_f64().unwrap() - want.unwrap()).abs() < 1e-9,
            "{k}: {at}"
        );
    }
    assert_eq!(
        at[4].as_u64().unwrap() as usize,
        doc["replans"].as_array().unwrap().len()
    );
    page.save_screenshot(
        ScreenshotParams::builder().build(),
        shots().join("sim-head-on-replay.png"),
    )
    .await
    .expect("a screenshot");

    // Loading, planning every scenario and moving the slider logged no error at all.
    {
        let seen = seen.lock().unwrap();
        assert!(seen.errors.is_empty(), "console errors: {:?}", seen.errors);
    }

    // A 422 shows the fields it names: the first answer names the string where a number
    // belongs, the second (with that fixed) the negative speed.
    let problem = "[document.getElementById('problem').dataset.status,
        Array.from(document.querySelectorAll('#field-errors li')).map(l => l.dataset.field)]";
    let edit = |change: &str| {
        format!(
            "(() => {{ const r = JSON.parse(document.getElementById('request').value); {change};
                document.getElementById('request').value = JSON.stringify(r); return true; }})()"
        )
    };
    eval(
        &page,
        &edit("r.uav.speed = -1; r.global_path[1].x = 'east'"),
    )
    .await;
    press_plan(&page).await;
    assert_eq!(
        eval(&page, problem).await,
        serde_json::json!(["422", ["global_path[1].x"]])
    );
    eval(&page, &edit("r.global_path[1].x = 100")).await;
    press_plan(&page).await;
    let shown = eval(&page, problem).await;
    assert_eq!(shown[0], "422");
    assert!(
        shown[1]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "uav.speed"),
        "{shown}"
    );
    page.save_screenshot(
        ScreenshotParams::builder().build(),
        shots().join("error-422.png"),
    )
    .await
    .expect("a screenshot");

    // With access control on, the page still loads, and a plan without a token is a 401 the
    // page says so; with the token it plans.
    let guarded = Binary::spawn(&[("VEER_API_TOKENS", "viewer-test-token")]);
    let guarded_base = format!("http://{}", guarded.http_addr);
    page.goto(format!("{guarded_base}/viewer"))
        .await
        .expect("the page loads without a token");
    until(
        &page,
        "document.querySelectorAll('#scenario option').length > 1",
    )
    .await;
    plan_from_page(&page, "paper-5.1-small-static").await;
    let status = eval(&page, "document.getElementById('problem').dataset.status").await;
    assert_eq!(status, "401");
    let text = eval(&page, "document.getElementById('problem').textContent").await;
    assert!(text.as_str().unwrap().contains("token"), "{text}");
    eval(
        &page,
        "(() => { document.getElementById('token').value = 'viewer-test-token'; return true; })()",
    )
    .await;
    press_plan(&page).await;
    let status = eval(&page, "document.getElementById('status').textContent").await;
    assert_eq!(status, "replanned");

    // Nothing went wrong in the page, and nothing left loopback.
    tokio::time::sleep(Duration::from_millis(200)).await;
    let (errors, urls) = {
        let seen = seen.lock().unwrap();
        (seen.errors.clone(), seen.urls.clone())
    };
    // Only the browser's own note of each refusal provoked above.
    for e in &errors {
        assert!(
            e.starts_with("log: Failed to load resource")
                && (e.contains("status of 422") || e.contains("status of 401")),
            "console error: {e}"
        );
    }
    assert_eq!(errors.len(), 3, "{errors:?}");
    let hosts = [base.as_str(), guarded_base.as_str()];
    for url in &urls {
        assert!(
            url == "about:blank"
                || url.starts_with("data:")
                || url.starts_with("blob:")
                || hosts.iter().any(|h| url.starts_with(&format!("{h}/"))),
            "a request left loopback: {url}"
        );
    }
    assert!(urls.iter().any(|u| u.ends_with("/v1/geo/plan")));
    browser.close().await.expect("the browser closes");
    driver.abort();
    eprintln!(
        "browser tests took {:.1} s",
        started.elapsed().as_secs_f64()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_viewer_is_static_same_origin_and_can_be_turned_off() {
    let on = Binary::spawn(&[("VEER_API_TOKENS", "t0k3n")]);
    for path in [
        "/",
        "/viewer",
        "/viewer/viewer.js",
        "/viewer/viewer.css",
        "/viewer/scenarios",
        "/viewer/scenarios/paper-5.1-small-static",
    ] {
        let resp = http()
            .get(format!("http://{}{path}", on.http_addr))
            .send()
            .await
            .expect("an answer");
        assert_eq!(resp.status(), 200, "{path} without a token");
        let h = resp.headers();
        assert_eq!(
            h["content-security-policy"],
            veer::viewer::CONTENT_SECURITY_POLICY,
            "{path}"
        );
        assert_eq!(h["x-content-type-options"], "nosniff", "{path}");
    }
    let csp = veer::viewer::CONTENT_SECURITY_POLICY;
    assert!(
        csp.contains("script-src 'self';") && !csp.contains("unsafe") && !csp.contains("http"),
        "{csp}"
    );
    // The page has no inline script or style for that policy to refuse.
    let page = get_text(&format!("http://{}/", on.http_addr)).await;
    assert!(
        !page.contains("<script>") && !page.contains("style=") && !page.contains("<style"),
        "{page}"
    );
    // API calls still need the token.
    let resp = http()
        .post(format!("http://{}/v1/plan", on.http_addr))
        .json(&serde_json::json!({}))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 401);
    let missing = http()
        .get(format!("http://{}/viewer/scenarios/nope", on.http_addr))
        .send()
        .await
        .unwrap();
    assert_eq!(missing.status(), 404);

    let off = Binary::spawn(&[("VEER_VIEWER", "false")]);
    for path in ["/", "/viewer", "/viewer/viewer.js"] {
        let resp = http()
            .get(format!("http://{}{path}", off.http_addr))
            .send()
            .await
            .unwrap();
        assert_eq!(resp.status(), 404, "{path} with the viewer off");
    }
}

/// A tile server on loopback: every `/{z}/{x}/{y}.svg` is a generated SVG tile naming itself;
/// the paths asked for are kept.
async fn tile_server() -> (String, Arc<Mutex<Vec<String>>>, tokio::task::JoinHandle<()>) {
    use axum::extract::Path as UrlPath;
    let asked = Arc::new(Mutex::new(Vec::new()));
    let log = asked.clone();
    let app = axum::Router::new().route(
        "/{z}/{x}/{y}",
        axum::routing::get(move |UrlPath((z, x, y)): UrlPath<(u32, u32, String)>| {
            let log = log.clone();
            async move {
                let y = y.trim_end_matches(".svg").to_owned();
                log.lock().unwrap().push(format!("{z}/{x}/{y}"));
                let body = format!(
                    "<svg xmlns='http://www.w3.org/2000/svg' width='256' height='256'>\
                     <rect width='256' height='256' fill='#d8e8d0' stroke='#889'/>\
                     <text x='8' y='20' font-size='14'>{z}/{x}/{y}</text></svg>"
                );
                ([("content-type", "image/svg+xml")], body)
            }
        }),
    );
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    let task = tokio::spawn(async move {
        axum::serve(listener, app).await.ok();
    });
    (base, asked, task)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_geographic_plan_is_drawn_on_the_configured_tiles_under_its_policy() {
    let (tiles, asked, tile_task) = tile_server().await;
    let server = Binary::spawn(&[(
        "VEER_VIEWER_TILES",
        &format!("{tiles}/{{z}}/{{x}}/{{y}}.svg"),
    )]);
    let base = format!("http://{}", server.http_addr);
    // The policy grows by exactly the tile server's origin, for images only.
    let resp = http().get(format!("{base}/")).send().await.unwrap();
    let csp = resp.headers()["content-security-policy"]
        .to_str()
        .unwrap()
        .to_owned();
    assert_eq!(
        csp,
        veer::viewer::CONTENT_SECURITY_POLICY.replace(
            "img-src 'self' data: blob:;",
            &format!("img-src 'self' data: blob: {tiles};")
        )
    );
    let (mut browser, driver) = launch().await;
    let seen = Arc::new(Mutex::new(Seen::default()));
    let page = open_viewer(&browser, &seen, &base).await;
    plan_from_page(&page, "geo-mast-and-survey-drone").await;
    until(
        &page,
        "document.querySelectorAll('#tiles image').length > 0",
    )
    .await;
    // The tile holding the plan's origin, at the page's zoom, is asked for and drawn.
    let z = eval(&page, "Number(document.getElementById('tiles').dataset.z)")
        .await
        .as_u64()
        .expect("a zoom");
    let origin = eval(&page, "window.veer.state.origin").await;
    let (lat, lon) = (
        origin["latitude_deg"].as_f64().unwrap(),
        origin["longitude_deg"].as_f64().unwrap(),
    );
    let n = 2f64.powi(z as i32);
    let x = ((lon + 180.0) / 360.0 * n).floor();
    let y = ((1.0 - lat.to_radians().tan().asinh() / std::f64::consts::PI) / 2.0 * n).floor();
    let home = format!("{z}/{x}/{y}");
    // The plan's scale (a 700 m mission on a ~1000 px view) needs street-level tiles.
    assert!((14..=18).contains(&z), "zoom {z}");
    let drawn: Vec<String> = serde_json::from_value(
        eval(
            &page,
            "Array.from(document.querySelectorAll('#tiles image')).map((i) => i.dataset.tile)",
        )
        .await,
    )
    .unwrap();
    assert!(drawn.contains(&home), "{home} not in {drawn:?}");
    for _ in 0..100 {
        if asked.lock().unwrap().contains(&home) {
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(
        asked.lock().unwrap().contains(&home),
        "{home} never asked for"
    );
    // Under the plan: the tile layer is painted first, the plan's world after it.
    let under = eval(
        &page,
        "(() => { const t = document.getElementById('tiles'), w = document.getElementById('world');
            return Boolean(t.compareDocumentPosition(w) & Node.DOCUMENT_POSITION_FOLLOWING); })()",
    )
    .await;
    assert_eq!(under, Value::Bool(true));
    // The tile under the origin covers the origin's place on the screen.
    let covers = eval(
        &page,
        &format!(
            "(() => {{ const i = Array.from(document.querySelectorAll('#tiles image')).find((i) => i.dataset.tile === {home:?});
                const [sx, sy] = window.veer.toScreen([0, 0]);
                const x = Number(i.getAttribute('x')), y = Number(i.getAttribute('y'));
                return sx >= x && sx <= x + Number(i.getAttribute('width')) && sy >= y && sy <= y + Number(i.getAttribute('height')); }})()"
        ),
    )
    .await;
    assert_eq!(covers, Value::Bool(true), "the origin's tile is elsewhere");
    page.save_screenshot(
        ScreenshotParams::builder().build(),
        shots().join("geo-on-tiles.png"),
    )
    .await
    .expect("a screenshot");
    // Nothing refused by the policy, no console error.
    let errors = seen.lock().unwrap().errors.clone();
    assert!(errors.is_empty(), "{errors:?}");
    // A local plan draws no tiles.
    plan_from_page(&page, "paper-5.1-small-static").await;
    let count = eval(&page, "document.querySelectorAll('#tiles image').length").await;
    assert_eq!(count.as_u64(), Some(0));
    browser.close().await.expect("the browser closes");
    driver.abort();
    tile_task.abort();
}
