//! The veer service (DESIGN.md): the planning core of `veer-core` behind REST and gRPC,
//! on a bounded pool, with the command line.
//!
//! Layout: [`executor`] is the bounded planner pool and the one place where requests meet
//! it, [`service`] the endpoint functions both transports share, [`rest`] and [`grpc`] the
//! thin transports, [`viewer`] the web page, [`serve`] the wiring and shutdown, [`config`]
//! the settings, [`auth`] and [`tls`] access control and transport security, `metrics` the
//! Prometheus registry, [`client`] a balancing and retrying gRPC client, [`cli`] the
//! command line. [`Error`] is what a request can fail with, mapped once per transport.

// Nothing that came from a request is unwrapped: failures are typed errors (`Error`).
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod auth;
pub mod cli;
pub mod client;
pub mod config;
pub mod error;
pub mod executor;
pub mod grpc;
pub(crate) mod healthcheck;
pub(crate) mod metrics;
pub mod rest;
pub mod serve;
pub mod service;
pub mod tls;
pub mod viewer;

pub use error::Error;
