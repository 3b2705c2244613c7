//! Planar geometry: simple polygons (convex or concave), polylines, and the exact
//! predicates and distances both are built on.
//!
//! [`Polygon`] is checked and split into triangles with parry (the article's §5 "segmented
//! by triangles"); `polyline` walks paths by arc length ([`polyline_length`], [`point_at_arc_length`]).

mod polygon;
pub(crate) mod polyline;
mod segment;
pub mod space_time;

pub use polygon::{Polygon, PolygonError};
pub use polyline::{point_at_arc_length, polyline_length};
pub use segment::{
    Aabb, orient, point_segment_distance, point_segment_distance2, segments_intersect,
};
