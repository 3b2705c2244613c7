//! Local planning (SPEC §4–§5): decision, avoidance operator, improved GA, splice.
pub mod cost;
pub mod decision;
pub mod field;
pub mod ga;
pub mod operator;
pub mod planner;
pub mod splice;
pub mod timing;
