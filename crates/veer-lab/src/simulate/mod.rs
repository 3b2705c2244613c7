//! `veer simulate`: a closed-loop run against the obstacles' true motion (DESIGN §10). The
//! truth moves, sensors sample it into tracks, the same core plans every replan period from
//! the vehicle's current position, and the vehicle flies the answer (or, when it is
//! `infeasible`, its escape) until the next one. The run is judged by the true clearance.

pub mod figures;
mod fly;
mod output;
mod report;
pub mod scenario;
pub mod truth;

pub use fly::{run, run_with};
pub use output::write;
pub use report::{Replan, Run, Summary};
