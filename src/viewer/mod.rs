//! The web viewer (DESIGN §6.4): one static page, its script and its style, embedded in
//! the binary and served same-origin under a strict Content-Security-Policy, with the bundled
//! planning scenarios. Nothing here plans: the page calls the API like any client.

mod tiles;

use std::sync::Arc;

use axum::Router;
use axum::extract::{Path, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

pub use tiles::TileLayer;

/// The page.
const INDEX_HTML: &str = include_str!("index.html");
/// Its script (plain JavaScript, no build step, no library).
const VIEWER_JS: &str = include_str!("viewer.js");
/// Its style.
const VIEWER_CSS: &str = include_str!("viewer.css");

/// The bundled planning scenarios (those with a `request`), by name.
pub const SCENARIOS: &[(&str, &str)] = &[
    (
        "paper-5.1-small-static",
        include_str!("../../scenarios/paper-5.1-small-static.json"),
    ),
    (
        "paper-5.1-large-static",
        include_str!("../../scenarios/paper-5.1-large-static.json"),
    ),
    (
        "paper-5.2-uniform-moving",
        include_str!("../../scenarios/paper-5.2-uniform-moving.json"),
    ),
    (
        "paper-5.2-accelerating",
        include_str!("../../scenarios/paper-5.2-accelerating.json"),
    ),
    (
        "geo-mast-and-survey-drone",
        include_str!("../../scenarios/geo-mast-and-survey-drone.json"),
    ),
    (
        "geo-qgc-mission-with-adsb-traffic",
        include_str!("../../scenarios/geo-qgc-mission-with-adsb-traffic.json"),
    ),
    (
        "geo-utm-intents",
        include_str!("../../scenarios/geo-utm-intents.json"),
    ),
];

/// Only veer itself: no inline script or style, no remote origin, no framing. `blob:` and
/// `data:` images are the page's own PNG export.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'self'; \
     style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; base-uri 'none'; \
     form-action 'none'; frame-ancestors 'none'";

/// The policy with images also from `tiles`' origin.
#[must_use]
pub fn content_security_policy(tiles: Option<&TileLayer>) -> String {
    match tiles {
        None => CONTENT_SECURITY_POLICY.to_owned(),
        Some(t) => CONTENT_SECURITY_POLICY.replacen(
            "img-src 'self' data: blob:;",
            &format!("img-src 'self' data: blob: {};", t.origin()),
            1,
        ),
    }
}

/// What the routes serve: the page with its tile template in a `<meta>` (the script reads
/// it; no inline script), and the policy.
struct Served {
    index: String,
    policy: HeaderValue,
}

/// Every (method, path) the viewer serves, beside the API's routes.
pub const ROUTES: &[(&str, &str)] = &[
    ("GET", "/"),
    ("GET", "/viewer"),
    ("GET", "/viewer/viewer.js"),
    ("GET", "/viewer/viewer.css"),
    ("GET", "/viewer/scenarios"),
    ("GET", "/viewer/scenarios/{name}"),
];

/// The viewer's routes, drawing geographic plans on `tiles` when given.
pub fn router<S: Clone + Send + Sync + 'static>(tiles: Option<&TileLayer>) -> Router<S> {
    let meta = tiles.map_or(String::new(), |t| {
        format!("<meta name=\"veer-tiles\" content=\"{}\">", t.template())
    });
    let policy = content_security_policy(tiles);
    let served = Arc::new(Served {
        index: INDEX_HTML.replacen("<!-- veer-tiles -->", &meta, 1),
        policy: HeaderValue::from_str(&policy)
            .unwrap_or_else(|_| HeaderValue::from_static(CONTENT_SECURITY_POLICY)),
    });
    Router::new()
        .route("/", get(index))
        .route("/viewer", get(index))
        .route("/viewer/viewer.js", get(script))
        .route("/viewer/viewer.css", get(style))
        .route("/viewer/scenarios", get(scenario_list))
        .route("/viewer/scenarios/{name}", get(scenario))
        .with_state(served)
}

/// An answer with the viewer's security headers.
fn asset(served: &Served, content_type: &'static str, body: impl IntoResponse) -> Response {
    let mut resp = body.into_response();
    let headers = resp.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    headers.insert(header::CONTENT_SECURITY_POLICY, served.policy.clone());
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    headers.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    // A new binary may bring a new page: revalidate rather than run a stale script.
    headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    resp
}

type Shared = State<Arc<Served>>;

async fn index(State(s): Shared) -> Response {
    asset(&s, "text/html; charset=utf-8", s.index.clone())
}

async fn script(State(s): Shared) -> Response {
    asset(&s, "text/javascript; charset=utf-8", VIEWER_JS)
}

async fn style(State(s): Shared) -> Response {
    asset(&s, "text/css; charset=utf-8", VIEWER_CSS)
}

/// The names of the bundled scenarios, as a JSON array.
async fn scenario_list(State(s): Shared) -> Response {
    let names: Vec<&str> = SCENARIOS.iter().map(|(n, _)| *n).collect();
    let body = serde_json::to_string(&names).unwrap_or_else(|_| "[]".into());
    asset(&s, "application/json", body)
}

async fn scenario(State(s): Shared, Path(name): Path<String>) -> Response {
    let name = name.strip_suffix(".json").unwrap_or(&name);
    match SCENARIOS.iter().find(|(n, _)| *n == name) {
        Some((_, text)) => asset(&s, "application/json", *text),
        None => (StatusCode::NOT_FOUND, "no such scenario").into_response(),
    }
}
