//! Prometheus metrics (text format at `GET /metrics`). One registry per running service, so
//! tests that start several servers do not share counters.

use std::fmt::Write;

use prometheus_client::encoding::{EncodeLabelSet, EncodeLabelValue, LabelValueEncoder};
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::registry::Registry;

use crate::executor::ExecutorMetrics;

/// Which listener a request came in on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Transport {
    /// REST: HTTP with JSON bodies.
    Rest,
    /// gRPC: HTTP/2 with protobuf bodies.
    Grpc,
}

impl EncodeLabelValue for Transport {
    fn encode(&self, encoder: &mut LabelValueEncoder<'_>) -> Result<(), std::fmt::Error> {
        encoder.write_str(match self {
            Transport::Rest => "rest",
            Transport::Grpc => "grpc",
        })
    }
}

/// Labels of `veer_requests_total`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
pub struct RequestLabels {
    /// `rest` or `grpc`.
    pub transport: Transport,
    /// The matched route (`/v1/plan`) or gRPC method (`/veer.v1.Planner/Plan`).
    pub route: String,
    /// HTTP status code or gRPC code name.
    pub status: String,
}

/// Labels of the latency histograms.
#[derive(Debug, Clone, PartialEq, Eq, Hash, EncodeLabelSet)]
pub struct TransportLabels {
    /// `rest` or `grpc`.
    pub transport: Transport,
}

/// Every metric the service exports.
#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    /// Requests by transport, route and status.
    pub requests: Family<RequestLabels, Counter>,
    /// Wall-clock time of a plan request, from admission to answer, seconds.
    pub plan_seconds: Family<TransportLabels, Histogram>,
    /// GA generations run, summed over windows.
    pub generations: Counter,
    /// Plans answered, by no label (the status is in `requests`).
    pub plans: Counter,
    /// Pool gauges and refusals, shared with the executor.
    pub executor: ExecutorMetrics,
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

impl Metrics {
    /// A fresh registry with every metric registered.
    #[must_use]
    pub fn new() -> Self {
        let mut registry = Registry::with_prefix("veer");
        let requests = Family::<RequestLabels, Counter>::default();
        registry.register(
            "requests",
            "Requests by transport, route and status",
            requests.clone(),
        );
        // 0.5 ms … about 33 s.
        let plan_seconds = Family::<TransportLabels, Histogram>::new_with_constructor(
            (|| Histogram::new(exponential_buckets(0.0005, 2.0, 17))) as fn() -> Histogram,
        );
        registry.register(
            "plan_duration_seconds",
            "Time from admission to answer of plan requests",
            plan_seconds.clone(),
        );
        let generations = Counter::default();
        registry.register(
            "ga_generations",
            "GA generations run, summed over conflict windows",
            generations.clone(),
        );
        let plans = Counter::default();
        registry.register("plans", "Plans answered", plans.clone());
        let executor = ExecutorMetrics::default();
        registry.register(
            "workers_busy",
            "Planner workers running a job",
            executor.busy.clone(),
        );
        registry.register(
            "queue_depth",
            "Admitted requests waiting for a planner worker",
            executor.queued.clone(),
        );
        registry.register(
            "rejected_overloaded",
            "Requests refused because every worker was busy and the queue was full",
            executor.rejected_overloaded.clone(),
        );
        registry.register(
            "rejected_shutting_down",
            "Requests refused because the service was draining",
            executor.rejected_shutting_down.clone(),
        );
        registry.register(
            "worker_panics",
            "Planner jobs that panicked",
            executor.panics.clone(),
        );
        Metrics {
            registry,
            requests,
            plan_seconds,
            generations,
            plans,
            executor,
        }
    }

    /// Counts one request.
    pub fn count(&self, transport: Transport, route: &str, status: &str) {
        self.requests
            .get_or_create(&RequestLabels {
                transport,
                route: route.to_string(),
                status: status.to_string(),
            })
            .inc();
    }

    /// The Prometheus text exposition.
    #[must_use]
    pub fn render(&self) -> String {
        let mut out = String::new();
        // Writing into a String cannot fail.
        let _ = prometheus_client::encoding::text::encode(&mut out, &self.registry);
        out
    }
}
