//! A gRPC client for fleet managers that balances plans over several veer replicas and
//! retries what a replica refused or lost, with the policy the README gives every client:
//! UNAVAILABLE, RESOURCE_EXHAUSTED and a cut or refused connection are retried with
//! exponential backoff. A plan is idempotent for a given `planner.seed`, so a retry is safe;
//! [`BalancedPlanner::plan`] sets a seed when the request has none, so that every try asks
//! the same question.

use std::time::Duration;

use rand::RngExt;
use tonic::transport::{Channel, Endpoint};
use tonic::{Code, Status};

use crate::grpc::convert::{self, ResponseError};
use crate::grpc::pb::planner_client::PlannerClient;
use veer_core::model::{PlanRequest, PlanResponse, PlannerMsg};

/// When to give up and how long to wait between tries.
#[derive(Debug, Clone, Copy)]
pub struct RetryPolicy {
    /// Tries in all, the first included.
    pub max_tries: u32,
    /// The first wait; each next one doubles.
    pub first_backoff: Duration,
    /// The longest wait.
    pub max_backoff: Duration,
    /// Each try's deadline (sent as `grpc-timeout`).
    pub timeout: Duration,
}

impl Default for RetryPolicy {
    /// 30 tries, 50 ms doubling to 1 s, 10 s per try.
    fn default() -> Self {
        RetryPolicy {
            max_tries: 30,
            first_backoff: Duration::from_millis(50),
            max_backoff: Duration::from_secs(1),
            timeout: Duration::from_secs(10),
        }
    }
}

impl RetryPolicy {
    /// The wait after try `k` (0 first), ±25 % jitter so that clients do not retry in step.
    #[must_use]
    pub fn backoff(&self, k: u32) -> Duration {
        let base = self
            .first_backoff
            .saturating_mul(1 << k.min(16))
            .min(self.max_backoff);
        base.mul_f64(rand::rng().random_range(0.75..1.25))
    }
}

/// Whether a failed call may succeed on another try (or another replica).
#[must_use]
pub fn retryable(status: &Status) -> bool {
    matches!(
        status.code(),
        // Refused (draining, or the connection was refused or cut), overloaded, or the
        // transport broke under the call.
        Code::Unavailable | Code::ResourceExhausted | Code::Unknown | Code::Cancelled
    )
}

/// Why a plan did not come back.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// A refusal that no retry changes (INVALID_ARGUMENT, UNAUTHENTICATED, …), or the last
    /// retryable one when the tries ran out.
    #[error("veer refused the plan: {0}")]
    Refused(Box<Status>),
    /// An answer that does not decode.
    #[error("a malformed answer: {0:?}")]
    Malformed(ResponseError),
    /// No endpoint given, or one that is not a URI.
    #[error("bad endpoint: {0}")]
    Endpoint(String),
}

/// What one plan took: the answer and how many retries it needed.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The answer.
    pub response: PlanResponse,
    /// Tries after the first.
    pub retries: u32,
}

/// Plans over a set of replicas: one HTTP/2 connection to each, calls spread by tonic's
/// balanced channel (power of two choices over the ready connections; a lost replica's
/// connection is dropped from the choice until it reconnects).
#[derive(Debug, Clone)]
pub struct BalancedPlanner {
    client: PlannerClient<Channel>,
    policy: RetryPolicy,
}

impl BalancedPlanner {
    /// Balances over `endpoints` (`http://host:50051`, …); connects lazily.
    ///
    /// # Errors
    /// [`ClientError::Endpoint`] for an empty list or a bad URI.
    pub fn new(endpoints: &[String], policy: RetryPolicy) -> Result<Self, ClientError> {
        if endpoints.is_empty() {
            return Err(ClientError::Endpoint("no endpoint".into()));
        }
        let list = endpoints
            .iter()
            .map(|e| {
                Endpoint::from_shared(e.clone())
                    .map(|ep| ep.connect_timeout(Duration::from_secs(1)))
                    .map_err(|err| ClientError::Endpoint(format!("{e}: {err}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(BalancedPlanner {
            client: PlannerClient::new(Channel::balance_list(list.into_iter())),
            policy,
        })
    }

    /// Plans `req`, retrying per the policy; a request without a seed gets one first.
    ///
    /// # Errors
    /// [`ClientError::Refused`] for a refusal no retry changes or when the tries run out.
    pub async fn plan(&self, mut req: PlanRequest) -> Result<Planned, ClientError> {
        let planner = req.planner.unwrap_or_default();
        if planner.seed.is_none() {
            req.planner = Some(PlannerMsg {
                seed: Some(rand::rng().random()),
                ..planner
            });
        }
        let wire = convert::plan_request_out(req);
        let mut retries = 0;
        loop {
            let mut call = tonic::Request::new(wire.clone());
            call.set_timeout(self.policy.timeout);
            match self.client.clone().plan(call).await {
                Ok(answer) => {
                    let response = convert::plan_response_in(answer.into_inner())
                        .map_err(ClientError::Malformed)?;
                    return Ok(Planned { response, retries });
                }
                Err(s) if retryable(&s) && retries + 1 < self.policy.max_tries => {
                    tokio::time::sleep(self.policy.backoff(retries)).await;
                    retries += 1;
                }
                Err(s) => return Err(ClientError::Refused(Box::new(s))),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_backoff_doubles_to_its_bound_with_a_quarter_of_jitter() {
        let p = RetryPolicy::default();
        for k in 0..20 {
            let want = (50.0 * 2f64.powi(k.min(16) as i32)).min(1000.0);
            let got = p.backoff(k).as_secs_f64() * 1e3;
            assert!(
                (0.75 * want..1.25 * want).contains(&got),
                "try {k}: {got} ms"
            );
        }
    }

    #[test]
    fn what_a_replica_refused_or_lost_is_retried_and_nothing_else() {
        for code in [Code::Unavailable, Code::ResourceExhausted] {
            assert!(retryable(&Status::new(code, "")));
        }
        for code in [
            Code::InvalidArgument,
            Code::Unauthenticated,
            Code::DeadlineExceeded,
        ] {
            assert!(!retryable(&Status::new(code, "")));
        }
        assert!(BalancedPlanner::new(&[], RetryPolicy::default()).is_err());
    }
}
