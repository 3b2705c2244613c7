//! Local planning (DESIGN §4–§5): decision, avoidance operator, improved GA, splice, and
//! the pipeline that runs them.
//!
//! `input` is what a plan is asked, `planner` the pipeline, `window` one conflict
//! window's search, `report` what a plan answers.
pub(crate) mod answer;
pub(crate) mod continuity;
pub(crate) mod cost;
pub(crate) mod decision;
pub(crate) mod escape;
pub(crate) mod field;
pub(crate) mod ga;
pub(crate) mod input;
pub mod operator;
pub(crate) mod planner;
pub(crate) mod previous;
pub(crate) mod report;
pub(crate) mod splice;
pub(crate) mod timing;
pub(crate) mod visibility;
mod window;

pub use cost::UNSAFE_OFFSET;
