//! Local planning (DESIGN §4–§5): decision, avoidance operator, improved GA, splice, and
//! the pipeline that runs them. What the rest of the crate may use is re-exported here;
//! the files behind it are private.
//!
//! The files form a chain: `input` is what a plan is asked, `timing` the wind triangle,
//! `field` the obstacles prepared for one request (`knots` when each is sampled),
//! `decision` where a path conflicts, `operator`, `cost` and `ga` one window's search under
//! `window`, `splice` the working path, `previous` and `continuity` the previous plan,
//! `escape` the move of an `infeasible` answer, `planner` the pipeline, `report` and
//! `answer` what it answers.
mod answer;
mod continuity;
mod cost;
mod decision;
mod escape;
mod field;
mod ga;
mod input;
mod knots;
mod operator;
mod path_risk;
mod planner;
mod previous;
mod report;
mod risk;
mod rule;
mod spacing;
mod splice;
#[cfg(test)]
mod testing;
mod timing;
mod visibility;
mod window;

pub use answer::{
    Continuity, ContinuityCause, ContinuityKind, Escape, ObstacleReport, PlanOutput, Status,
    TimedWaypoint, WindowReport,
};
pub use cost::UNSAFE_OFFSET;
pub use ga::{Encoding, GaParams, GenerationStat, StopReason};
pub use input::{
    BEST_EFFORT_SHARE, Control, DEFAULT_COMMIT_HORIZON_S, DEFAULT_MAX_TURN_DEG,
    DEFAULT_SWITCH_MARGIN, DEFAULT_TIME_BUDGET_MS, DEFAULT_WAYPOINTS, Interrupt,
    MAX_COMMIT_HORIZON_S, OnDeadline, PlanInput, PlannerParams,
};
pub use operator::{SearchResult, minimize_1d, minimize_point, parabola_vertex};
pub use path_risk::{ObstacleRisk, PathRisk};
pub use planner::{assess, plan};
pub use rule::{
    DEFAULT_HARD_HORIZON_S, DEFAULT_HOLD_AFTER_ARRIVAL_S, DEFAULT_MAX_RISK, MAX_HARD_HORIZON_S,
    RISK_WEIGHT_S, SafetyRule,
};
pub use spacing::{DEFAULT_MIN_WAYPOINT_SPACING_M, MAX_WAYPOINT_SPACING_M};
pub use splice::Source;
pub use timing::Flight;
