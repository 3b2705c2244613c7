//! The service end to end: real servers on ephemeral loopback ports, real clients (reqwest
//! for REST, the generated tonic client for gRPC).
#[path = "../support/mod.rs"]
mod support;

mod answers;
mod common;
mod contracts;
mod deploy;
mod failover;
mod faults;
mod fleet;
mod grpc;
mod hostile;
mod lifecycle;
mod process;
mod rest;
mod schemathesis;
mod security;
mod utm;
mod viewer;
