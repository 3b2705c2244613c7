//! Local planning (DESIGN §4–§5): decision, avoidance operator, improved GA, splice, and
//! the pipeline that runs them.
//!
//! [`input`] is what a plan is asked, [`planner`] the pipeline, [`window`] one conflict
//! window's search, [`report`] what a plan answers.
pub mod cost;
pub mod decision;
pub mod field;
pub mod ga;
pub mod input;
pub mod operator;
pub mod planner;
pub mod report;
pub mod splice;
pub mod timing;
mod window;
