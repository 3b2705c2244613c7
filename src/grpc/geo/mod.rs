//! Conversions of the geographic front end's messages (DESIGN §9) between protobuf and the
//! core's JSON messages, in both directions, in the manner of [`super::convert`]: every
//! message destructured without `..`.

mod client;
mod f3548;
mod parts;
mod server;

pub use client::{
    fleet_request_out, fleet_response_in, plan_request_out, plan_response_in, predict_request_out,
    predict_response_in,
};
pub use server::{
    fleet_request_in, fleet_response_out, plan_request_in, plan_response_out, predict_request_in,
    predict_response_out,
};
