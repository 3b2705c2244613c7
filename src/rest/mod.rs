//! The REST transport (axum): decodes JSON, calls [`Service`], encodes JSON or problem+json.
//! Routes are listed in [`ROUTES`] and described in `openapi.yaml`; a test keeps the two
//! equal.

pub mod problem;
mod too_large;

use std::sync::Arc;
use std::time::Instant;

use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{DefaultBodyLimit, MatchedPath, Query, Request, State};
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::de::DeserializeOwned;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::timeout::RequestBodyTimeoutLayer;

use crate::auth::{AuthPolicy, Endpoint};
use crate::error::Error;
use crate::metrics::Transport;
use crate::service::Service;
use problem::Problem;
use veer_core::geo::model::{
    GeoFleetPlanRequest, GeoFleetPlanResponse, GeoPlanRequest, GeoPlanResponse, GeoPredictRequest,
    GeoPredictResponse, OutputMsg,
};
use veer_core::model::{
    FleetPlanRequest, FleetPlanResponse, PlanRequest, PlanResponse, PredictRequest, PredictResponse,
};
use veer_core::validate::ValidationError;

/// The OpenAPI document served at `GET /openapi.yaml`.
pub const OPENAPI_YAML: &str = include_str!("../../openapi.yaml");

/// Every (method, path) the router serves.
pub const ROUTES: &[(&str, &str)] = &[
    ("POST", "/v1/plan"),
    ("POST", "/v1/predict"),
    ("POST", "/v1/fleet/plan"),
    ("POST", "/v1/geo/plan"),
    ("POST", "/v1/geo/predict"),
    ("POST", "/v1/geo/fleet/plan"),
    ("GET", "/healthz"),
    ("GET", "/readyz"),
    ("GET", "/metrics"),
    ("GET", "/openapi.yaml"),
];

/// REST settings.
#[derive(Debug, Clone, Default)]
pub struct RestOptions {
    /// Body size limit, bytes.
    pub max_body_bytes: usize,
    /// CORS origins (`*` for any); empty = no CORS headers at all.
    pub cors_origins: Vec<String>,
    /// Who may call which route.
    pub auth: AuthPolicy,
    /// Serve the web viewer at `/` (DESIGN §6.4).
    pub viewer: bool,
    /// The map tiles it draws geographic plans on.
    pub viewer_tiles: Option<crate::viewer::TileLayer>,
}

#[derive(Clone)]
struct AppState {
    service: Service,
    max_body_bytes: usize,
    auth: Arc<AuthPolicy>,
}

/// The REST router.
pub fn router(service: Service, options: &RestOptions) -> Router {
    let state = AppState {
        service: service.clone(),
        max_body_bytes: options.max_body_bytes,
        auth: Arc::new(options.auth.clone()),
    };
    let mut app = Router::new()
        .route("/v1/plan", post(plan))
        .route("/v1/predict", post(predict))
        .route("/v1/fleet/plan", post(plan_fleet))
        .route("/v1/geo/plan", post(plan_geo))
        .route("/v1/geo/predict", post(predict_geo))
        .route("/v1/geo/fleet/plan", post(plan_geo_fleet))
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics))
        .route("/openapi.yaml", get(openapi))
        .route_layer(middleware::from_fn_with_state(state.clone(), authorize))
        .route_layer(middleware::from_fn_with_state(state.clone(), count));
    // The viewer's static files answer without a token (its API calls carry one).
    if options.viewer {
        app = app.merge(crate::viewer::router(options.viewer_tiles.as_ref()));
    }
    let mut app = app
        .method_not_allowed_fallback(method_not_allowed)
        .fallback(not_found)
        .layer(DefaultBodyLimit::max(options.max_body_bytes))
        .layer(middleware::from_fn_with_state(
            options.max_body_bytes,
            too_large::readable,
        ))
        // A client that sends its body too slowly cannot hold a connection for ever.
        .layer(RequestBodyTimeoutLayer::new(service.request_timeout()))
        .with_state(state);
    if let Some(cors) = cors_layer(&options.cors_origins) {
        app = app.layer(cors);
    }
    app
}

fn cors_layer(origins: &[String]) -> Option<CorsLayer> {
    if origins.is_empty() {
        return None;
    }
    let allow = if origins.iter().any(|o| o == "*") {
        AllowOrigin::any()
    } else {
        AllowOrigin::list(
            origins
                .iter()
                .filter_map(|o| HeaderValue::from_str(o.trim()).ok()),
        )
    };
    Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods([Method::GET, Method::POST])
            .allow_headers([header::CONTENT_TYPE, header::AUTHORIZATION])
            .expose_headers([header::HeaderName::from_static("x-request-id")]),
    )
}

/// Refuses a request without a valid token (401) unless its route is open.
async fn authorize(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let endpoint = match req.uri().path() {
        "/healthz" | "/readyz" => Endpoint::Health,
        "/metrics" => Endpoint::Metrics,
        _ => Endpoint::Api,
    };
    if state.auth.allows(endpoint, req.headers()) {
        next.run(req).await
    } else {
        Error::Unauthenticated.into_response()
    }
}

/// Counts every routed request by route and status; closes connections while draining.
async fn count(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| req.uri().path().to_string(), |m| m.as_str().to_string());
    let mut resp = next.run(req).await;
    state
        .service
        .metrics()
        .count(Transport::Rest, &route, resp.status().as_str());
    // While draining, every answer closes its connection, so that no client is left
    // holding a keep-alive connection the shutdown will cut under its next request.
    if !state.service.is_ready() {
        resp.headers_mut()
            .insert(header::CONNECTION, HeaderValue::from_static("close"));
    }
    resp
}

async fn not_found(State(state): State<AppState>, req: Request) -> Problem {
    state
        .service
        .metrics()
        .count(Transport::Rest, "unmatched", StatusCode::NOT_FOUND.as_str());
    Problem::routing(
        StatusCode::NOT_FOUND,
        format!("no route for {}", req.uri().path()),
    )
}

async fn method_not_allowed(req: Request) -> Problem {
    Problem::routing(
        StatusCode::METHOD_NOT_ALLOWED,
        format!("{} is not allowed on {}", req.method(), req.uri().path()),
    )
}

/// Decodes a JSON body: 415 for another media type, 413 over the limit, 400 for bad syntax,
/// 422 naming the field for well-formed JSON of the wrong shape.
fn decode<T: DeserializeOwned>(
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
    limit: usize,
) -> Result<T, Error> {
    let content_type = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    let essence = content_type
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if essence != "application/json" && !essence.ends_with("+json") {
        return Err(Error::UnsupportedMediaType(format!(
            "expected application/json, got {}",
            if content_type.is_empty() {
                "no content type"
            } else {
                content_type
            }
        )));
    }
    let bytes = match body {
        Ok(b) => b,
        Err(r) if r.status() == StatusCode::PAYLOAD_TOO_LARGE => {
            return Err(Error::PayloadTooLarge { limit });
        }
        Err(r) => return Err(Error::Malformed(r.body_text())),
    };
    let mut de = serde_json::Deserializer::from_slice(&bytes);
    let value: T = match serde_path_to_error::deserialize(&mut de) {
        Ok(v) => v,
        Err(e) => {
            let inner = e.inner();
            // serde stops at the first mismatch; a body that is not even well-formed JSON
            // further on (truncated, nested past the recursion limit) is still a 400.
            let well_formed = serde_json::from_slice::<serde::de::IgnoredAny>(&bytes).is_ok();
            if inner.is_data() && well_formed {
                return Err(Error::Invalid(ValidationError::single(
                    field_path(&e.path().to_string(), &inner.to_string()),
                    inner.to_string(),
                )));
            }
            return Err(Error::Malformed(
                match serde_json::from_slice::<serde::de::IgnoredAny>(&bytes) {
                    Err(syntax) => syntax.to_string(),
                    Ok(_) => inner.to_string(),
                },
            ));
        }
    };
    de.end().map_err(|e| Error::Malformed(e.to_string()))?;
    Ok(value)
}

/// The field a serde data error is about. A missing field is reported at its parent
/// object, so its name (in backticks in the message) is appended.
fn field_path(path: &str, message: &str) -> String {
    let named = message
        .strip_prefix("missing field `")
        .and_then(|rest| rest.split('`').next());
    let parent = if path == "." { "" } else { path };
    match named {
        Some(name) if parent.is_empty() => name.to_string(),
        Some(name) => format!("{parent}.{name}"),
        None if parent.is_empty() => "body".to_string(),
        None => parent.to_string(),
    }
}

async fn plan(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<PlanResponse>, Error> {
    let arrived = Instant::now();
    let req: PlanRequest = decode(&headers, body, state.max_body_bytes)?;
    let deadline = state.service.deadline(arrived, None);
    let resp = state.service.plan(Transport::Rest, req, deadline).await?;
    Ok(Json(resp))
}

async fn plan_fleet(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<FleetPlanResponse>, Error> {
    let arrived = Instant::now();
    let req: FleetPlanRequest = decode(&headers, body, state.max_body_bytes)?;
    let deadline = state.service.deadline(arrived, None);
    let resp = state
        .service
        .plan_fleet(Transport::Rest, req, deadline)
        .await?;
    Ok(Json(resp))
}

async fn plan_geo_fleet(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<GeoFleetPlanResponse>, Error> {
    let arrived = Instant::now();
    let req: GeoFleetPlanRequest = decode(&headers, body, state.max_body_bytes)?;
    let deadline = state.service.deadline(arrived, None);
    let resp = state
        .service
        .plan_geo_fleet(Transport::Rest, req, deadline)
        .await?;
    Ok(Json(resp))
}

async fn predict(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<PredictResponse>, Error> {
    let arrived = Instant::now();
    let req: PredictRequest = decode(&headers, body, state.max_body_bytes)?;
    let deadline = state.service.deadline(arrived, None);
    Ok(Json(state.service.predict(req, deadline).await?))
}

/// The query of `POST /v1/geo/plan`.
#[derive(Debug, serde::Deserialize)]
struct GeoPlanQuery {
    /// Answer with just this document of the answer.
    format: Option<OutputMsg>,
}

/// The GeoJSON media type (RFC 7946 §12).
const GEO_JSON: &str = "application/geo+json";

async fn plan_geo(
    State(state): State<AppState>,
    headers: HeaderMap,
    query: Result<Query<GeoPlanQuery>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, Error> {
    let arrived = Instant::now();
    let format = query
        .map_err(|_| {
            Error::Invalid(ValidationError::single(
                "format",
                "must be `qgc_plan`, `geojson` or `f3548_volumes`",
            ))
        })?
        .0
        .format;
    let mut req: GeoPlanRequest = decode(&headers, body, state.max_body_bytes)?;
    if let Some(f) = format
        && !req.outputs.contains(&f)
    {
        req.outputs.push(f);
    }
    let deadline = state.service.deadline(arrived, None);
    let resp = state
        .service
        .plan_geo(Transport::Rest, req, deadline)
        .await?;
    let no_path = |r: &GeoPlanResponse| {
        Error::NoPath(
            r.local
                .reason
                .clone()
                .unwrap_or_else(|| "the answer is infeasible".into()),
        )
    };
    match format {
        None => Ok(Json(resp).into_response()),
        Some(OutputMsg::QgcPlan) => match resp.qgc_plan {
            Some(doc) => Ok(Json(doc).into_response()),
            None => Err(no_path(&resp)),
        },
        Some(OutputMsg::Geojson) => match (&resp.geojson, resp.path.is_empty()) {
            (Some(fc), false) => Ok((
                [(header::CONTENT_TYPE, HeaderValue::from_static(GEO_JSON))],
                fc.to_string(),
            )
                .into_response()),
            _ => Err(no_path(&resp)),
        },
        Some(OutputMsg::F3548Volumes) if !resp.path.is_empty() => {
            Ok(Json(resp.f3548_volumes).into_response())
        }
        Some(OutputMsg::F3548Volumes) => Err(no_path(&resp)),
    }
}

async fn predict_geo(
    State(state): State<AppState>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Json<GeoPredictResponse>, Error> {
    let arrived = Instant::now();
    let req: GeoPredictRequest = decode(&headers, body, state.max_body_bytes)?;
    let deadline = state.service.deadline(arrived, None);
    Ok(Json(state.service.predict_geo(req, deadline).await?))
}

async fn healthz() -> Json<serde_json::Value> {
    Json(serde_json::json!({"status": "ok"}))
}

async fn readyz(State(state): State<AppState>) -> Response {
    if state.service.is_ready() {
        Json(serde_json::json!({"status": "ready"})).into_response()
    } else {
        (
            StatusCode::SERVICE_UNAVAILABLE,
            Json(serde_json::json!({"status": "draining"})),
        )
            .into_response()
    }
}

async fn metrics(State(state): State<AppState>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            "application/openmetrics-text; version=1.0.0; charset=utf-8",
        )],
        state.service.metrics().render(),
    )
        .into_response()
}

async fn openapi() -> Response {
    ([(header::CONTENT_TYPE, "application/yaml")], OPENAPI_YAML).into_response()
}
