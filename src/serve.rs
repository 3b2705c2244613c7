//! `veer serve`: binds both listeners, runs REST and gRPC over one [`Service`], and shuts
//! down gracefully.
//!
//! Shutdown (SIGTERM, ctrl-c, or the future a test passes in) goes: readiness false and gRPC
//! health NOT_SERVING, new plans refused with 503 / UNAVAILABLE while the listeners stay
//! open, every admitted request answered (at most the drain timeout), then both servers
//! close their connections and [`Running::wait`] returns.

use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::Request;
use axum::serve::ListenerExt;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;
use tokio::task::JoinHandle;
use tokio_util::sync::CancellationToken;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use tracing::Level;

use crate::config::ServeConfig;
use crate::executor::Executor;
use crate::grpc;
use crate::metrics::Metrics;
use crate::rest::{self, RestOptions};
use crate::service::Service;
use crate::tls::{self, TlsListener};

/// How long closing connections may take once every request has been answered.
const CLOSE_TIMEOUT: Duration = Duration::from_secs(5);

/// A started server.
#[derive(Debug)]
pub struct Running {
    /// Where REST listens.
    pub http_addr: SocketAddr,
    /// Where gRPC listens.
    pub grpc_addr: SocketAddr,
    /// The shared service (for its executor's counters).
    pub service: Service,
    task: JoinHandle<std::io::Result<()>>,
}

impl Running {
    /// Waits until the server has shut down.
    pub async fn wait(self) -> std::io::Result<()> {
        self.task.await.map_err(std::io::Error::other)?
    }
}

/// Binds both listeners, starts the workers and serves until `shutdown` resolves.
pub async fn start(
    config: &ServeConfig,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<Running> {
    config.validate().map_err(std::io::Error::other)?;
    let metrics = Arc::new(Metrics::new());
    let executor = Executor::start(config.pool_size(), metrics.executor.clone())?;
    let service = Service::new(
        executor.clone(),
        config.limits(),
        metrics,
        config.request_timeout(),
    );

    let (health_reporter, health_service) = tonic_health::server::health_reporter();
    grpc::set_health(&health_reporter, true).await;
    let auth = config.auth_policy().map_err(std::io::Error::other)?;
    let auth_enabled = auth.enabled();
    let tls = match (&config.tls_cert, &config.tls_key) {
        (Some(cert), Some(key)) => {
            Some(tls::server_config(cert, key).map_err(std::io::Error::other)?)
        }
        _ => None,
    };
    let grpc_app = grpc::router(
        service.clone(),
        health_service,
        config.max_body_bytes,
        auth.clone(),
    )
    .map_err(std::io::Error::other)?;
    let rest_app = rest::router(
        service.clone(),
        &RestOptions {
            max_body_bytes: config.max_body_bytes,
            cors_origins: config.cors_origins.clone(),
            auth,
            viewer: config.viewer,
            viewer_tiles: config.viewer_tiles.clone(),
        },
    );

    let http = TcpListener::bind(config.http_addr).await?;
    let grpc_listener = TcpListener::bind(config.grpc_addr).await?;
    let http_addr = http.local_addr()?;
    let grpc_addr = grpc_listener.local_addr()?;
    tracing::info!(
        %http_addr,
        %grpc_addr,
        pool = ?config.pool_size(),
        tls = tls.is_some(),
        auth = auth_enabled,
        "listening"
    );

    let close = CancellationToken::new();
    let in_flight = Arc::new(Semaphore::new(config.max_in_flight));
    let http_task = spawn_server(
        http,
        tls.clone(),
        with_request_ids(bound_in_flight(rest_app, in_flight.clone()), "rest"),
        &close,
    );
    let grpc_task = spawn_server(
        grpc_listener,
        tls,
        with_request_ids(bound_in_flight(grpc_app, in_flight), "grpc"),
        &close,
    );

    let drain_timeout = config.drain_timeout();
    let stopping = service.clone();
    let task = tokio::spawn(async move {
        shutdown.await;
        tracing::info!("shutdown requested: draining");
        executor.close();
        grpc::set_health(&health_reporter, false).await;
        if tokio::time::timeout(drain_timeout, executor.drained())
            .await
            .is_err()
        {
            tracing::warn!(
                left = executor.admitted(),
                "drain timeout passed with requests still running"
            );
        }
        close.cancel();
        for (name, task) in [("rest", http_task), ("grpc", grpc_task)] {
            match tokio::time::timeout(CLOSE_TIMEOUT, task).await {
                Ok(Ok(Ok(()))) => {}
                Ok(Ok(Err(e))) => tracing::warn!(server = name, error = %e, "server error"),
                Ok(Err(e)) => tracing::warn!(server = name, error = %e, "server task failed"),
                Err(_) => tracing::warn!(server = name, "connections still open; closing anyway"),
            }
        }
        // What a test (or an operator) compares with what its clients received.
        tracing::info!(plans_answered = stopping.metrics().plans.get(), "stopped");
        Ok(())
    });
    Ok(Running {
        http_addr,
        grpc_addr,
        service,
        task,
    })
}

/// Bounds how many plan and predict requests (REST `/v1/…`, gRPC `/veer.v1.…`) are read
/// and decoded at once, both transports together, so that memory stays bounded however many
/// clients send large bodies: the rest wait, unread, in their connections. Health, metrics
/// and reflection are never held back.
fn bound_in_flight(app: Router, permits: Arc<Semaphore>) -> Router {
    app.layer(axum::middleware::from_fn(
        move |req: Request, next: axum::middleware::Next| {
            let permits = permits.clone();
            async move {
                let path = req.uri().path();
                let _permit = if path.starts_with("/v1/") || path.starts_with("/veer.v1.") {
                    // The semaphore is never closed.
                    permits.acquire_owned().await.ok()
                } else {
                    None
                };
                next.run(req).await
            }
        },
    ))
}

/// Serves `app` on `listener`, over TLS when `tls` is set, until `close` is cancelled.
fn spawn_server(
    listener: TcpListener,
    tls: Option<Arc<tokio_rustls::rustls::ServerConfig>>,
    app: Router,
    close: &CancellationToken,
) -> JoinHandle<std::io::Result<()>> {
    let closed = close.clone().cancelled_owned();
    match tls {
        Some(config) => {
            let server =
                axum::serve(TlsListener::new(listener, config), app).with_graceful_shutdown(closed);
            tokio::spawn(async move { server.await })
        }
        None => {
            // Small responses must not wait for Nagle's algorithm.
            let listener = listener.tap_io(|tcp| {
                let _ = tcp.set_nodelay(true);
            });
            let server = axum::serve(listener, app).with_graceful_shutdown(closed);
            tokio::spawn(async move { server.await })
        }
    }
}

/// Gives every request an `x-request-id` (the client's, or a new UUID), logs it with the
/// request's span and returns it in the response. Both listeners get it.
fn with_request_ids(app: Router, transport: &'static str) -> Router {
    app.layer(PropagateRequestIdLayer::x_request_id())
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(move |req: &Request| {
                    let id = req
                        .headers()
                        .get("x-request-id")
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("-");
                    tracing::info_span!(
                        "request",
                        transport,
                        method = %req.method(),
                        uri = %req.uri(),
                        request_id = %id
                    )
                })
                .on_response(DefaultOnResponse::new().level(Level::INFO)),
        )
        .layer(SetRequestIdLayer::x_request_id(MakeRequestUuid))
}

/// Resolves on SIGTERM or ctrl-c.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        if let Err(e) = tokio::signal::ctrl_c().await {
            tracing::warn!(error = %e, "cannot listen for ctrl-c");
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(e) => {
                tracing::warn!(error = %e, "cannot listen for SIGTERM");
                std::future::pending::<()>().await;
            }
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {}
        () = term => {}
    }
}

/// Initialises logging: `RUST_LOG` filters (default `info`), text or JSON lines on stderr.
pub fn init_logging(format: crate::config::LogFormat) {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_writer(std::io::stderr);
    let result = match format {
        crate::config::LogFormat::Text => builder.try_init(),
        crate::config::LogFormat::Json => builder.json().try_init(),
    };
    // Already initialised (tests start several servers): keep the first.
    drop(result);
}

/// Runs `veer serve` to completion on a fresh runtime; returns the exit code.
pub fn run_blocking(config: &ServeConfig) -> i32 {
    init_logging(config.log_format);
    tracing::info!(?config, "veer serve configuration");
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("veer-io")
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            tracing::error!(error = %e, "cannot start the async runtime");
            return 1;
        }
    };
    runtime.block_on(async {
        let running = match start(config, shutdown_signal()).await {
            Ok(r) => r,
            Err(e) => {
                tracing::error!(error = %e, "cannot start");
                return 1;
            }
        };
        match running.wait().await {
            Ok(()) => 0,
            Err(e) => {
                tracing::error!(error = %e, "server failed");
                1
            }
        }
    })
}
