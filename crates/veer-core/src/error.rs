//! Why the core gave no answer. The service wraps it in its own error, which adds what only
//! a transport can fail at (framing, access, load), and maps that once per transport.

use crate::planning::Interrupt;
use crate::validate::ValidationError;

/// Why planning or prediction produced no answer. (An infeasible plan is an answer.)
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Error {
    /// The request is well-formed but a field is invalid.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// The request's deadline passed before planning finished.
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
