//! One conflict window planned (DESIGN §5): P and Q on the working path, the avoidance
//! operator's seeds, the GA, the polish by the minimum search; and when the detour shows
//! that P and Q sat too close to the obstacles, the same window again with P and Q moved
//! out, up to [`WIDENINGS`] attempts.

mod attempt;
mod parts;
mod widen;

pub(super) use parts::{TimedPath, WindowOutcome, WindowPlanner};
