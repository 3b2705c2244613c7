//! Conversions between the protobuf messages and the core's messages, in both directions.
//! Messages are destructured without `..`, so a new proto field does not compile until it
//! is handled here.
//!
//! Requests from the wire are checked for what protobuf can carry but JSON cannot (unknown
//! enum numbers, a missing `uav`); every other check is the core's validator's.

mod client;
mod parts;
mod server;

pub use client::{
    fleet_request_out, fleet_response_in, plan_request_out, plan_response_in, predict_request_out,
    predict_response_in, separation_in,
};
pub use parts::ResponseError;
pub(super) use parts::{
    Violations, bad, motion_in, motion_out, planner_in, planner_out, point_in, point_out,
    source_in, source_out, tracking_in, tracking_out,
};
pub use server::{
    fleet_request_in, fleet_response_out, plan_request_in, plan_response_out, predict_request_in,
    predict_response_out, separation_out,
};
