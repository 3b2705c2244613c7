//! veer's lab: what runs the planner rather than serves it. [`simulate`] flies a scenario in
//! closed loop against the obstacles' true motion, [`encounters`] draws random ones,
//! `reproduce` regenerates the article's figures, [`scenario`] reads scenario files.

#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod encounters;
mod reproduce;
pub mod scenario;
pub mod simulate;

pub use reproduce::run as reproduce;
