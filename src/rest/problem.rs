//! RFC 9457 `application/problem+json` answers, and the one mapping of [`Error`] to an HTTP
//! status (DESIGN §6.1).

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::error::Error;

/// The problem+json media type.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// "Client closed request": never seen by the client, only by logs and metrics.
const CLIENT_CLOSED_REQUEST: u16 = 499;

/// One entry of a problem's `errors` list.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FieldError {
    /// Path of the offending field, e.g. `obstacles[2].polygon`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

/// An RFC 9457 problem document.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// A URI naming the kind of problem.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// Short summary of the kind.
    pub title: &'static str,
    /// The HTTP status.
    pub status: u16,
    /// What happened to this request.
    pub detail: String,
    /// Offending fields (empty unless the request was invalid).
    pub errors: Vec<FieldError>,
}

/// The HTTP status of each error (the REST half of the error table).
#[must_use]
pub fn status(error: &Error) -> StatusCode {
    match error {
        Error::Malformed(_) => StatusCode::BAD_REQUEST,
        Error::UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
        Error::PayloadTooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
        Error::Invalid(_) => StatusCode::UNPROCESSABLE_ENTITY,
        Error::Unauthenticated => StatusCode::UNAUTHORIZED,
        Error::Overloaded => StatusCode::TOO_MANY_REQUESTS,
        Error::ShuttingDown => StatusCode::SERVICE_UNAVAILABLE,
        Error::DeadlineExceeded => StatusCode::GATEWAY_TIMEOUT,
        Error::Cancelled => {
            StatusCode::from_u16(CLIENT_CLOSED_REQUEST).unwrap_or(StatusCode::BAD_REQUEST)
        }
        Error::NoPath(_) => StatusCode::CONFLICT,
        Error::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
    }
}

impl Problem {
    /// The problem document of an error. Internal details are not included.
    #[must_use]
    pub fn of(error: &Error) -> Self {
        let (kind, title) = match error {
            Error::Malformed(_) => ("urn:veer:problem:malformed", "Malformed request"),
            Error::UnsupportedMediaType(_) => (
                "urn:veer:problem:unsupported-media-type",
                "Unsupported media type",
            ),
            Error::PayloadTooLarge { .. } => ("urn:veer:problem:too-large", "Request too large"),
            Error::Invalid(_) => ("urn:veer:problem:invalid", "Invalid request"),
            Error::Unauthenticated => ("urn:veer:problem:unauthenticated", "Unauthenticated"),
            Error::Overloaded => ("urn:veer:problem:overloaded", "Overloaded"),
            Error::ShuttingDown => ("urn:veer:problem:shutting-down", "Shutting down"),
            Error::DeadlineExceeded => ("urn:veer:problem:deadline", "Deadline exceeded"),
            Error::Cancelled => ("urn:veer:problem:cancelled", "Request cancelled"),
            Error::NoPath(_) => ("urn:veer:problem:no-path", "No path to write"),
            Error::Internal(_) => ("urn:veer:problem:internal", "Internal error"),
        };
        let errors = match error {
            Error::Invalid(v) => v
                .violations
                .iter()
                .map(|f| FieldError {
                    field: f.field.clone(),
                    message: f.message.clone(),
                })
                .collect(),
            _ => Vec::new(),
        };
        Problem {
            kind,
            title,
            status: status(error).as_u16(),
            detail: error.to_string(),
            errors,
        }
    }

    /// A problem that is not one of [`Error`]'s (unknown route, wrong method).
    #[must_use]
    pub fn routing(status: StatusCode, detail: String) -> Self {
        let (kind, title) = if status == StatusCode::METHOD_NOT_ALLOWED {
            ("urn:veer:problem:method-not-allowed", "Method not allowed")
        } else {
            ("urn:veer:problem:not-found", "Not found")
        };
        Problem {
            kind,
            title,
            status: status.as_u16(),
            detail,
            errors: Vec::new(),
        }
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let retry = matches!(
            status,
            StatusCode::TOO_MANY_REQUESTS | StatusCode::SERVICE_UNAVAILABLE
        );
        let body = serde_json::to_vec(&self).unwrap_or_default();
        let mut resp = (status, body).into_response();
        resp.headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if retry {
            resp.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
        }
        // RFC 9110 §15.5.2: a 401 names the scheme it wants.
        if status == StatusCode::UNAUTHORIZED {
            resp.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"veer\""),
            );
        }
        resp
    }
}

impl IntoResponse for Error {
    fn into_response(self) -> Response {
        if let Error::Internal(detail) = &self {
            tracing::error!(%detail, "internal error");
        }
        Problem::of(&self).into_response()
    }
}
