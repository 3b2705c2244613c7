//! The gRPC transport (tonic): `veer.v1.Planner`, the standard health service and server
//! reflection. Handlers convert protobuf to the core's messages, call [`Service`](crate::service::Service), convert
//! back; errors become status codes here, once.
//!
//! The services are served as an axum router by `axum::serve`, not by tonic's own server:
//! tonic's server answers an expired `grpc-timeout` itself with CANCELLED, while DESIGN §6.2
//! wants DEADLINE_EXCEEDED, which the handler gives by bounding the plan with the
//! client's deadline (a little before it, see `deadline_margin`).

pub mod codec;
pub mod convert;
pub mod geo;
pub mod pb;
mod server;
mod status;

pub use server::{PlannerService, SERVICE_NAME, parse_grpc_timeout, router, set_health};
pub use status::{code, status};
