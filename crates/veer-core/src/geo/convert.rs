//! Geographic requests to local ones and local answers back (DESIGN §9): one frame and one
//! epoch per request, the core run unchanged in between.

use super::model::{GeoPlanRequest, GeoPlanResponse, GeoPredictRequest, GeoPredictResponse};
use super::request_in::{plan_to_local, predict_to_local};
use crate::engine::{self, Control};
use crate::error::Error;
use crate::model::PlanRequest;
use crate::validate::{Limits, ValidationError};

/// Plans a geographic request: converts it, runs [`engine::plan`], converts the answer.
pub fn plan(
    req: &GeoPlanRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoPlanResponse, Error> {
    let (local, context) = plan_to_local(req, limits)?;
    let answer = engine::plan(&local, limits, control).map_err(|e| context.fields(e))?;
    context.plan_response(answer)
}

/// Predicts for a geographic request: converts it, runs [`engine::predict`], converts the
/// answer.
pub fn predict(
    req: &GeoPredictRequest,
    limits: &Limits,
    control: Control<'_>,
) -> Result<GeoPredictResponse, Error> {
    let (local, context) = predict_to_local(req, limits)?;
    let answer = engine::predict(&local, limits, control).map_err(|e| context.fields(e))?;
    Ok(context.predict_response(answer))
}

/// The local request a geographic one becomes (what [`plan`] hands the core).
pub fn local_plan_request(
    req: &GeoPlanRequest,
    limits: &Limits,
) -> Result<PlanRequest, ValidationError> {
    plan_to_local(req, limits).map(|(local, _)| local)
}
