//! The geographic front end (DESIGN §9): requests in WGS84 degrees and RFC 3339 times,
//! converted once into the local frame, planned by the same core, converted back. The
//! local API is untouched by it.

pub(crate) mod accuracy;
pub(crate) mod altitude;
mod answer_out;
mod context;
mod convert;
pub mod f3548;
pub mod fleet;
pub mod frame;
pub(crate) mod geojson_in;
pub(crate) mod geojson_out;
mod intents_in;
pub mod model;
mod obstacles_in;
mod projector;
pub(crate) mod qgc_in;
pub(crate) mod qgc_out;
mod request_in;
pub(crate) mod time;
mod volumes_out;
pub mod wpl;

pub use convert::{local_plan_request, plan, predict};
pub use volumes_out::{
    DEFAULT_LATERAL_ERROR_M, DEFAULT_TIME_ERROR_S, DEFAULT_VERTICAL_ERROR_M, PathVolume, area,
    path_volumes,
};
