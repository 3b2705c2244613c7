//! veer plans how a UAV gets around new obstacles (DESIGN.md): it predicts each obstacle's
//! motion, decides which ones threaten the global path, builds a detour with the avoidance
//! operator and the minimum search, refines it with an improved genetic algorithm, and
//! splices it back into the path.
//!
//! Layout: [`geometry`] and [`math`] are the primitives; [`prediction`] and [`planning`] are
//! the domain; [`model`] and [`validate`] are the request/response messages and their
//! checks; [`engine`] is the one entry point every front end calls.
//!
//! The service: [`executor`] is the bounded planner pool, [`service`] the endpoint functions
//! both transports share, [`rest`] and [`grpc`] the thin transports, [`serve`] the wiring
//! and shutdown, [`client`] a balancing and retrying gRPC client, [`config`] the settings, [`auth`] and [`tls`] access control and transport security, `metrics` the Prometheus registry.

// Nothing that came from a request is unwrapped: failures are typed errors (`Error`).
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod auth;
pub mod cli;
pub mod client;
pub mod config;
pub mod engine;
pub mod error;
pub mod executor;
pub mod fleet;
pub mod geo;
pub mod geometry;
pub mod grpc;
pub(crate) mod healthcheck;
pub mod math;
pub(crate) mod metrics;
pub mod model;
pub mod planning;
pub mod prediction;
pub(crate) mod reproduce;
pub mod rest;
pub mod scenario;
pub mod serve;
pub mod service;
pub mod simulate;
pub mod tls;
pub mod validate;
pub mod viewer;

pub use error::Error;
