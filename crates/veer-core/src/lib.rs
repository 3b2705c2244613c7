//! veer's domain (DESIGN.md): it predicts each obstacle's motion, decides which ones
//! threaten the global path, builds a detour with the avoidance operator and the minimum
//! search, refines it with an improved genetic algorithm, and splices it back into the path.
//!
//! Layout: [`math`] and [`geometry`] are the primitives; [`prediction`] and [`planning`] the
//! algorithms; [`model`] the request and answer messages and [`validate`] their checks;
//! [`engine`] the one entry point for a plan or a prediction, [`fleet`] for many UAVs at
//! once; [`geo`] the same in WGS84 degrees and the ground station's formats (QGroundControl
//! `.plan`, Mission Planner `.waypoints`, GeoJSON).
//!
//! Nothing here knows of HTTP, gRPC, threads or logs: the service crate wraps it.

// Nothing that came from a request is unwrapped: failures are typed errors (`Error`).
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod engine;
pub mod error;
pub mod fleet;
pub mod geo;
pub mod geometry;
pub mod math;
pub mod model;
pub mod planning;
pub mod prediction;
pub mod validate;

pub use error::Error;
