//! What a request to the service can fail with: the core's errors and what only a transport
//! can fail at. Every transport maps it exactly once: `rest::problem` to an
//! HTTP status, `grpc::status` to a gRPC code, each with an exhaustive `match`.

use veer_core::validate::ValidationError;

/// Why a request produced no answer. (An infeasible plan is an answer, not an error.)
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Error {
    /// The body is not a well-formed message (bad JSON syntax, truncated protobuf).
    #[error("malformed request: {0}")]
    Malformed(String),
    /// The body is not in a format this endpoint reads.
    #[error("unsupported media type: {0}")]
    UnsupportedMediaType(String),
    /// The body is larger than the configured limit.
    #[error("request body larger than {limit} bytes")]
    PayloadTooLarge {
        /// The limit, bytes.
        limit: usize,
    },
    /// The request is well-formed but a field is invalid.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// Access control is on and the request carries no valid token.
    #[error("a valid API token is required (Authorization: Bearer <token>)")]
    Unauthenticated,
    /// Every worker is busy and the queue is full.
    #[error("overloaded: every planner worker is busy and the queue is full")]
    Overloaded,
    /// The service is draining before shutdown.
    #[error("shutting down: not accepting new work")]
    ShuttingDown,
    /// The request's deadline passed before planning finished.
    #[error("deadline exceeded while planning")]
    DeadlineExceeded,
    /// The caller went away.
    #[error("request cancelled")]
    Cancelled,
    /// A document of the path was asked for, but the answer has no path (it is
    /// `infeasible`: the reason says why).
    #[error("no path to write: {0}")]
    NoPath(String),
    /// A bug: a worker panicked. The detail is logged, never sent to the client.
    #[error("internal error")]
    Internal(String),
}

impl From<veer_core::Error> for Error {
    fn from(e: veer_core::Error) -> Self {
        match e {
            veer_core::Error::Invalid(v) => Error::Invalid(v),
            veer_core::Error::DeadlineExceeded => Error::DeadlineExceeded,
            veer_core::Error::Cancelled => Error::Cancelled,
        }
    }
}
