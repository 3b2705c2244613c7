//! The service's shared endpoint functions. REST and gRPC handlers decode their wire format
//! into the core's messages and call these; neither re-implements an endpoint.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use crate::error::Error;
use crate::executor::Executor;
use crate::metrics::{Metrics, Transport, TransportLabels};
use veer_core::engine;
use veer_core::fleet;
use veer_core::geo::{
    self,
    model::{
        GeoFleetPlanRequest, GeoFleetPlanResponse, GeoPlanRequest, GeoPlanResponse,
        GeoPredictRequest, GeoPredictResponse,
    },
};
use veer_core::model::{
    FleetPlanRequest, FleetPlanResponse, PlanRequest, PlanResponse, PredictRequest, PredictResponse,
};
use veer_core::validate::Limits;

/// State shared by both transports.
#[derive(Debug, Clone)]
pub struct Service {
    executor: Executor,
    limits: Limits,
    metrics: Arc<Metrics>,
    request_timeout: Duration,
    faults: Arc<Faults>,
}

/// Fault injection for tests of the failure paths. Reachable only in-process (a test that
/// holds the [`Service`]): no request field, flag or variable turns it on.
#[derive(Debug, Default)]
pub struct Faults {
    armed: AtomicBool,
    panic_seed: AtomicU64,
}

impl Faults {
    /// From now on, a plan whose `planner.seed` is `seed` panics on its worker; `None`
    /// disarms.
    pub fn panic_on_seed(&self, seed: Option<u64>) {
        self.panic_seed.store(seed.unwrap_or(0), Ordering::SeqCst);
        self.armed.store(seed.is_some(), Ordering::SeqCst);
    }

    #[expect(
        clippy::panic,
        reason = "the injected fault is a panic: it exercises the pool's panic handling"
    )]
    fn check(&self, req: &PlanRequest) {
        let seed = req.planner.as_ref().and_then(|p| p.seed);
        if self.armed.load(Ordering::Relaxed)
            && seed == Some(self.panic_seed.load(Ordering::Relaxed))
        {
            panic!("injected fault: plan with seed {seed:?}");
        }
    }
}

impl Service {
    /// Wires the parts together.
    #[must_use]
    pub fn new(
        executor: Executor,
        limits: Limits,
        metrics: Arc<Metrics>,
        request_timeout: Duration,
    ) -> Self {
        Service {
            executor,
            limits,
            metrics,
            request_timeout,
            faults: Arc::default(),
        }
    }

    /// The fault injector (tests only; see [`Faults`]).
    #[must_use]
    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// The pool.
    #[must_use]
    pub fn executor(&self) -> &Executor {
        &self.executor
    }

    /// The metrics registry.
    #[must_use]
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// The configured upper bound on any request.
    #[must_use]
    pub fn request_timeout(&self) -> Duration {
        self.request_timeout
    }

    /// Ready to take work: not draining.
    #[must_use]
    pub fn is_ready(&self) -> bool {
        !self.executor.is_closed()
    }

    /// The deadline of a request that arrived at `arrived`: the client's timeout if it gave
    /// one, never later than the configured request timeout.
    #[must_use]
    pub fn deadline(&self, arrived: Instant, client_timeout: Option<Duration>) -> Instant {
        let timeout = client_timeout.map_or(self.request_timeout, |t| t.min(self.request_timeout));
        arrived + timeout
    }

    /// Plans on the pool (validation included, so that a large request never runs on the
    /// async runtime).
    pub async fn plan(
        &self,
        transport: Transport,
        req: PlanRequest,
        deadline: Instant,
    ) -> Result<PlanResponse, Error> {
        let started = Instant::now();
        let limits = self.limits;
        let faults = self.faults.clone();
        let answer = self
            .executor
            .run(Some(deadline), move |control| {
                faults.check(&req);
                engine::plan(&req, &limits, control).map_err(Error::from)
            })
            .await;
        if let Ok(resp) = &answer {
            self.record_plan(transport, started, resp);
        }
        answer
    }

    /// Plans a fleet on the pool (DESIGN §5.7) under the request's one admission and
    /// deadline: its UAVs' plans alone are shared among the pool's workers.
    pub async fn plan_fleet(
        &self,
        transport: Transport,
        req: FleetPlanRequest,
        deadline: Instant,
    ) -> Result<FleetPlanResponse, Error> {
        let started = Instant::now();
        let limits = self.limits;
        let answer = self
            .executor
            .run(Some(deadline), move |control| {
                fleet::plan(&req, &limits, control).map_err(Error::from)
            })
            .await;
        if let Ok(resp) = &answer {
            for u in &resp.uavs {
                self.record_plan(transport, started, &u.plan);
            }
        }
        answer
    }

    /// Plans a geographic fleet on the pool, as [`Service::plan_fleet`] does.
    pub async fn plan_geo_fleet(
        &self,
        transport: Transport,
        req: GeoFleetPlanRequest,
        deadline: Instant,
    ) -> Result<GeoFleetPlanResponse, Error> {
        let started = Instant::now();
        let limits = self.limits;
        let answer = self
            .executor
            .run(Some(deadline), move |control| {
                geo::fleet::plan(&req, &limits, control).map_err(Error::from)
            })
            .await;
        if let Ok(resp) = &answer {
            for u in &resp.uavs {
                self.record_plan(transport, started, &u.plan.local);
            }
        }
        answer
    }

    /// Plans a geographic request on the pool: its conversion runs on the worker too.
    pub async fn plan_geo(
        &self,
        transport: Transport,
        req: GeoPlanRequest,
        deadline: Instant,
    ) -> Result<GeoPlanResponse, Error> {
        let started = Instant::now();
        let limits = self.limits;
        let answer = self
            .executor
            .run(Some(deadline), move |control| {
                geo::plan(&req, &limits, control).map_err(Error::from)
            })
            .await;
        if let Ok(resp) = &answer {
            self.record_plan(transport, started, &resp.local);
        }
        answer
    }

    fn record_plan(&self, transport: Transport, started: Instant, resp: &PlanResponse) {
        self.metrics
            .plan_seconds
            .get_or_create(&TransportLabels { transport })
            .observe(started.elapsed().as_secs_f64());
        self.metrics.plans.inc();
        let generations: u64 = resp.windows.iter().map(|w| u64::from(w.generations)).sum();
        self.metrics.generations.inc_by(generations);
    }

    /// Predicts on the pool.
    pub async fn predict(
        &self,
        req: PredictRequest,
        deadline: Instant,
    ) -> Result<PredictResponse, Error> {
        let limits = self.limits;
        self.executor
            .run(Some(deadline), move |control| {
                engine::predict(&req, &limits, control).map_err(Error::from)
            })
            .await
    }

    /// Predicts for a geographic request on the pool.
    pub async fn predict_geo(
        &self,
        req: GeoPredictRequest,
        deadline: Instant,
    ) -> Result<GeoPredictResponse, Error> {
        let limits = self.limits;
        self.executor
            .run(Some(deadline), move |control| {
                geo::predict(&req, &limits, control).map_err(Error::from)
            })
            .await
    }
}
