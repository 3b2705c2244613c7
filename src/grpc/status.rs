//! Errors as gRPC statuses (the gRPC half of the error table, DESIGN §6.2): each error
//! kind mapped once, field violations as `google.rpc.BadRequest` details.

use tonic::{Code, Status};
use tonic_types::{ErrorDetails, StatusExt};

use crate::error::Error;

/// The gRPC code of each error (the gRPC half of the error table).
#[must_use]
pub fn code(error: &Error) -> Code {
    match error {
        Error::Malformed(_) | Error::UnsupportedMediaType(_) | Error::Invalid(_) => {
            Code::InvalidArgument
        }
        // tonic itself answers an oversize message with OUT_OF_RANGE; keep one answer.
        Error::PayloadTooLarge { .. } => Code::OutOfRange,
        Error::Unauthenticated => Code::Unauthenticated,
        Error::Overloaded => Code::ResourceExhausted,
        Error::ShuttingDown => Code::Unavailable,
        Error::DeadlineExceeded => Code::DeadlineExceeded,
        Error::Cancelled => Code::Cancelled,
        Error::NoPath(_) => Code::FailedPrecondition,
        Error::Internal(_) => Code::Internal,
    }
}

/// The status of an error; an invalid request carries `google.rpc.BadRequest` field
/// violations.
#[must_use]
pub fn status(error: &Error) -> Status {
    let code = code(error);
    match error {
        Error::Invalid(v) => {
            let violations: Vec<tonic_types::FieldViolation> = v
                .violations
                .iter()
                .map(|f| tonic_types::FieldViolation::new(f.field.clone(), f.message.clone()))
                .collect();
            Status::with_error_details(
                code,
                error.to_string(),
                ErrorDetails::with_bad_request(violations),
            )
        }
        Error::Internal(detail) => {
            tracing::error!(%detail, "internal error");
            Status::new(code, error.to_string())
        }
        _ => Status::new(code, error.to_string()),
    }
}
