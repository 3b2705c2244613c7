//! The planner service's handlers, health and reflection, served as an axum router.

use std::sync::Arc;
use std::time::{Duration, Instant};

use tonic::metadata::MetadataMap;
use tonic::{Code, Request, Response, Status};
use tonic_health::ServingStatus;
use tonic_health::server::HealthReporter;

use super::status::status;
use super::{convert, geo, pb};
use crate::auth::{AuthPolicy, Endpoint};
use crate::error::Error;
use crate::metrics::Transport;
use crate::service::Service;

/// Full name of the planner service, as health checks name it.
pub const SERVICE_NAME: &str = "veer.v1.Planner";

/// Parses a `grpc-timeout` header value (gRPC over HTTP/2: up to 8 digits and a unit).
#[must_use]
pub fn parse_grpc_timeout(value: &str) -> Option<Duration> {
    if value.len() < 2 || value.len() > 9 {
        return None;
    }
    let (digits, unit) = value.split_at(value.len() - 1);
    if !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let n: u64 = digits.parse().ok()?;
    Some(match unit {
        "H" => Duration::from_secs(n.checked_mul(3600)?),
        "M" => Duration::from_secs(n.checked_mul(60)?),
        "S" => Duration::from_secs(n),
        "m" => Duration::from_millis(n),
        "u" => Duration::from_micros(n),
        "n" => Duration::from_nanos(n),
        _ => return None,
    })
}

/// How much earlier than the client's deadline the service gives up: the client's clock
/// started before the request was sent, and tonic's client, like others, fails the call
/// itself (as CANCELLED) when its own timer fires first. Answering a little early lets the
/// client hear DEADLINE_EXCEEDED.
fn deadline_margin(timeout: Duration) -> Duration {
    (timeout / 20).min(Duration::from_millis(25))
}

fn client_timeout(metadata: &MetadataMap) -> Option<Duration> {
    metadata
        .get("grpc-timeout")
        .and_then(|v| v.to_str().ok())
        .and_then(parse_grpc_timeout)
        .map(|t| t.saturating_sub(deadline_margin(t)))
}

/// `veer.v1.Planner` over the shared [`Service`].
#[derive(Debug, Clone)]
pub struct PlannerService {
    service: Service,
}

impl PlannerService {
    /// Wraps the shared service.
    #[must_use]
    pub fn new(service: Service) -> Self {
        PlannerService { service }
    }

    fn count<T>(&self, method: &str, answer: &Result<T, Status>) {
        let code = match answer {
            Ok(_) => Code::Ok,
            Err(s) => s.code(),
        };
        self.service
            .metrics()
            .count(Transport::Grpc, method, &format!("{code:?}"));
    }
}

#[tonic::async_trait]
impl pb::planner_server::Planner for PlannerService {
    async fn plan(
        &self,
        request: Request<pb::PlanRequest>,
    ) -> Result<Response<pb::PlanResponse>, Status> {
        let arrived = Instant::now();
        let deadline = self
            .service
            .deadline(arrived, client_timeout(request.metadata()));
        let answer = match convert::plan_request_in(request.into_inner()) {
            Ok(req) => self
                .service
                .plan(Transport::Grpc, req, deadline)
                .await
                .map(|r| Response::new(convert::plan_response_out(r)))
                .map_err(|e| status(&e)),
            Err(v) => Err(status(&Error::Invalid(v))),
        };
        self.count("/veer.v1.Planner/Plan", &answer);
        answer
    }

    async fn plan_fleet(
        &self,
        request: Request<pb::FleetPlanRequest>,
    ) -> Result<Response<pb::FleetPlanResponse>, Status> {
        let arrived = Instant::now();
        let deadline = self
            .service
            .deadline(arrived, client_timeout(request.metadata()));
        let answer = match convert::fleet_request_in(request.into_inner()) {
            Ok(req) => self
                .service
                .plan_fleet(Transport::Grpc, req, deadline)
                .await
                .map(|r| Response::new(convert::fleet_response_out(r)))
                .map_err(|e| status(&e)),
            Err(v) => Err(status(&Error::Invalid(v))),
        };
        self.count("/veer.v1.Planner/PlanFleet", &answer);
        answer
    }

    async fn predict(
        &self,
        request: Request<pb::PredictRequest>,
    ) -> Result<Response<pb::PredictResponse>, Status> {
        let arrived = Instant::now();
        let deadline = self
            .service
            .deadline(arrived, client_timeout(request.metadata()));
        let answer = match convert::predict_request_in(request.into_inner()) {
            Ok(req) => self
                .service
                .predict(req, deadline)
                .await
                .map(|r| Response::new(convert::predict_response_out(r)))
                .map_err(|e| status(&e)),
            Err(v) => Err(status(&Error::Invalid(v))),
        };
        self.count("/veer.v1.Planner/Predict", &answer);
        answer
    }

    async fn plan_geo(
        &self,
        request: Request<pb::GeoPlanRequest>,
    ) -> Result<Response<pb::GeoPlanResponse>, Status> {
        let arrived = Instant::now();
        let deadline = self
            .service
            .deadline(arrived, client_timeout(request.metadata()));
        let answer = match geo::plan_request_in(request.into_inner()) {
            Ok(req) => self
                .service
                .plan_geo(Transport::Grpc, req, deadline)
                .await
                .map(|r| Response::new(geo::plan_response_out(r)))
                .map_err(|e| status(&e)),
            Err(v) => Err(status(&Error::Invalid(v))),
        };
        self.count("/veer.v1.Planner/PlanGeo", &answer);
        answer
    }

    async fn plan_geo_fleet(
        &self,
        request: Request<pb::GeoFleetPlanRequest>,
    ) -> Result<Response<pb::GeoFleetPlanResponse>, Status> {
        let arrived = Instant::now();
        let deadline = self
            .service
            .deadline(arrived, client_timeout(request.metadata()));
        let answer = match geo::fleet_request_in(request.into_inner()) {
            Ok(req) => self
                .service
                .plan_geo_fleet(Transport::Grpc, req, deadline)
                .await
                .map(|r| Response::new(geo::fleet_response_out(r)))
                .map_err(|e| status(&e)),
            Err(v) => Err(status(&Error::Invalid(v))),
        };
        self.count("/veer.v1.Planner/PlanGeoFleet", &answer);
        answer
    }

    async fn predict_geo(
        &self,
        request: Request<pb::GeoPredictRequest>,
    ) -> Result<Response<pb::GeoPredictResponse>, Status> {
        let arrived = Instant::now();
        let deadline = self
            .service
            .deadline(arrived, client_timeout(request.metadata()));
        let answer = match geo::predict_request_in(request.into_inner()) {
            Ok(req) => self
                .service
                .predict_geo(req, deadline)
                .await
                .map(|r| Response::new(geo::predict_response_out(r)))
                .map_err(|e| status(&e)),
            Err(v) => Err(status(&Error::Invalid(v))),
        };
        self.count("/veer.v1.Planner/PredictGeo", &answer);
        answer
    }
}

/// Sets the health of the planner service: NOT_SERVING once draining, so that clients and
/// balancers stop sending plans. The server as a whole (`""`, what a liveness probe asks)
/// stays SERVING while the process runs.
pub async fn set_health(reporter: &HealthReporter, serving: bool) {
    let status = if serving {
        ServingStatus::Serving
    } else {
        ServingStatus::NotServing
    };
    reporter
        .set_service_status("", ServingStatus::Serving)
        .await;
    reporter.set_service_status(SERVICE_NAME, status).await;
}

/// The gRPC services as one axum router: planner, health, reflection (v1 and v1alpha).
pub fn router(
    service: Service,
    health: tonic_health::pb::health_server::HealthServer<
        impl tonic_health::pb::health_server::Health,
    >,
    max_message_bytes: usize,
    auth: AuthPolicy,
) -> Result<axum::Router, tonic_reflection::server::Error> {
    let planner = pb::planner_server::PlannerServer::new(PlannerService::new(service))
        .max_decoding_message_size(max_message_bytes);
    let reflection_v1 = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(pb::FILE_DESCRIPTOR_SET)
        .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
        .build_v1()?;
    let reflection_v1alpha = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(pb::FILE_DESCRIPTOR_SET)
        .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
        .build_v1alpha()?;
    let routes = tonic::service::Routes::new(planner)
        .add_service(health)
        .add_service(reflection_v1)
        .add_service(reflection_v1alpha)
        .prepare();
    let auth = Arc::new(auth);
    Ok(routes
        .into_axum_router()
        .layer(axum::middleware::from_fn(move |req, next| {
            authorize(auth.clone(), req, next)
        })))
}

/// Refuses a call without a valid token with UNAUTHENTICATED, unless it is an open health
/// check.
async fn authorize(
    auth: Arc<AuthPolicy>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    let endpoint = if req.uri().path().starts_with("/grpc.health.v1.Health/") {
        Endpoint::Health
    } else {
        Endpoint::Api
    };
    if auth.allows(endpoint, req.headers()) {
        next.run(req).await
    } else {
        status(&Error::Unauthenticated).into_http()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grpc_timeout_values_parse() {
        assert_eq!(parse_grpc_timeout("100m"), Some(Duration::from_millis(100)));
        assert_eq!(parse_grpc_timeout("2S"), Some(Duration::from_secs(2)));
        assert_eq!(parse_grpc_timeout("1H"), Some(Duration::from_secs(3600)));
        assert_eq!(parse_grpc_timeout("5u"), Some(Duration::from_micros(5)));
        assert_eq!(
            parse_grpc_timeout("99999999n"),
            Some(Duration::from_nanos(99_999_999))
        );
        for bad in ["", "m", "100", "123456789S", "-1S", "1.5S", "10x"] {
            assert_eq!(parse_grpc_timeout(bad), None, "{bad:?}");
        }
        assert_eq!(
            deadline_margin(Duration::from_millis(100)),
            Duration::from_millis(5)
        );
        assert_eq!(
            deadline_margin(Duration::from_secs(10)),
            Duration::from_millis(25)
        );
    }
}
