//! The core's error type. Transports map it once to HTTP status codes and gRPC codes.

use crate::planning::planner::Interrupt;
use crate::validate::ValidationError;

/// Why a request produced no answer. (An infeasible plan is an answer, not an error.)
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Error {
    /// The request is well-formed but a field is invalid.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// The request's deadline passed while planning.
    #[error("deadline exceeded while planning")]
    DeadlineExceeded,
    /// The caller went away.
    #[error("request cancelled")]
    Cancelled,
}

impl From<Interrupt> for Error {
    fn from(i: Interrupt) -> Self {
        match i {
            Interrupt::DeadlineExceeded => Error::DeadlineExceeded,
            Interrupt::Cancelled => Error::Cancelled,
        }
    }
}
