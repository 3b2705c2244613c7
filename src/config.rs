//! `veer serve`'s configuration: every setting is a flag and a `VEER_*` environment variable
//! (DESIGN §7), validated once here and printed once at start.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::Duration;

use clap::{ArgAction, Args, ValueEnum};

use crate::auth::{self, AuthPolicy, Token};
use crate::executor::PoolSize;
use veer_core::validate::Limits;

/// Log line format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line.
    Json,
}

/// Default REST listen address.
pub const DEFAULT_HTTP_ADDR: SocketAddr = SocketAddr::new(IpAddr::V4(Ipv4Addr::UNSPECIFIED), 8080);
/// Default gRPC listen address.
pub const DEFAULT_GRPC_ADDR: SocketAddr = SocketAddr::new(IpAddr::V4(Ipv4Addr::UNSPECIFIED), 50051);
/// Default REST body and gRPC message limit, bytes.
pub const DEFAULT_MAX_BODY_BYTES: usize = 4 * 1024 * 1024;
/// Default upper bound on any request, ms.
pub const DEFAULT_REQUEST_TIMEOUT_MS: u64 = 30_000;
/// Default shutdown drain, ms.
pub const DEFAULT_DRAIN_TIMEOUT_MS: u64 = 25_000;
/// Default plan/predict requests read and decoded at once.
pub const DEFAULT_MAX_IN_FLIGHT: usize = 64;

/// Settings of `veer serve`. Every default is a constant shared by clap's attributes and
/// [`Default`], so the defaults never depend on the environment.
#[derive(Debug, Clone, Args)]
pub struct ServeConfig {
    /// REST listen address.
    #[arg(long, env = "VEER_HTTP_ADDR", default_value_t = DEFAULT_HTTP_ADDR)]
    pub http_addr: SocketAddr,
    /// gRPC listen address.
    #[arg(long, env = "VEER_GRPC_ADDR", default_value_t = DEFAULT_GRPC_ADDR)]
    pub grpc_addr: SocketAddr,
    /// Planner worker threads (default: one per core).
    #[arg(long, env = "VEER_WORKERS")]
    pub workers: Option<usize>,
    /// Requests that may wait for a worker before refusals start (default: 4 per worker).
    #[arg(long, env = "VEER_QUEUE")]
    pub queue: Option<usize>,
    /// REST body and gRPC message size limit, bytes.
    #[arg(long, env = "VEER_MAX_BODY_BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    pub max_body_bytes: usize,
    /// Upper bound on any request, ms (a gRPC client's `grpc-timeout` may shorten it).
    #[arg(long, env = "VEER_REQUEST_TIMEOUT_MS", default_value_t = DEFAULT_REQUEST_TIMEOUT_MS)]
    pub request_timeout_ms: u64,
    /// How long a shutdown waits for in-flight requests before closing anyway, ms.
    #[arg(long, env = "VEER_DRAIN_TIMEOUT_MS", default_value_t = DEFAULT_DRAIN_TIMEOUT_MS)]
    pub drain_timeout_ms: u64,
    /// Log format.
    #[arg(long, env = "VEER_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// Origins allowed by CORS, comma-separated, or `*`; unset = CORS off.
    #[arg(long, env = "VEER_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,
    /// Obstacles per request.
    #[arg(long, env = "VEER_MAX_OBSTACLES", default_value_t = Limits::default().max_obstacles)]
    pub max_obstacles: usize,
    /// Vertices per polygon.
    #[arg(long, env = "VEER_MAX_VERTICES", default_value_t = Limits::default().max_vertices)]
    pub max_vertices: usize,
    /// Observations per track.
    #[arg(long, env = "VEER_MAX_TRACK", default_value_t = Limits::default().max_track)]
    pub max_track: usize,
    /// Global path waypoints.
    #[arg(long, env = "VEER_MAX_PATH", default_value_t = Limits::default().max_path)]
    pub max_path: usize,
    /// GA generations per window.
    #[arg(long, env = "VEER_MAX_GENERATIONS", default_value_t = Limits::default().max_generations)]
    pub max_generations: u32,
    /// GA population.
    #[arg(long, env = "VEER_MAX_POPULATION", default_value_t = Limits::default().max_population)]
    pub max_population: u32,
    /// Largest `planner.time_budget_ms` accepted.
    #[arg(long, env = "VEER_MAX_TIME_BUDGET_MS", default_value_t = Limits::default().max_time_budget_ms)]
    pub max_time_budget_ms: u64,
    /// UAVs per fleet request.
    #[arg(long, env = "VEER_MAX_FLEET", default_value_t = Limits::default().max_fleet)]
    pub max_fleet: usize,
    /// Plan and predict requests read and decoded at once, over both transports; more wait
    /// unread in their connections. Bounds memory: at most this many bodies of
    /// `--max-body-bytes` are held at a time.
    #[arg(long, env = "VEER_MAX_IN_FLIGHT", default_value_t = DEFAULT_MAX_IN_FLIGHT)]
    pub max_in_flight: usize,
    /// File of API tokens, one per line (`#` comments); with `--api-tokens`, either is
    /// accepted. Neither set = no authentication.
    #[arg(long, env = "VEER_API_TOKENS_FILE")]
    pub api_tokens_file: Option<PathBuf>,
    /// API tokens, comma-separated (prefer the environment variable: flags show in `ps`).
    #[arg(
        long,
        env = "VEER_API_TOKENS",
        value_delimiter = ',',
        hide_env_values = true
    )]
    pub api_tokens: Vec<Token>,
    /// Whether `/healthz`, `/readyz` and gRPC health answer without a token.
    #[arg(long, env = "VEER_AUTH_OPEN_HEALTH", default_value_t = true, action = ArgAction::Set)]
    pub auth_open_health: bool,
    /// Whether `GET /` serves the web viewer (DESIGN §6.4); its API calls still need a
    /// token when access control is on.
    #[arg(long, env = "VEER_VIEWER", default_value_t = true, action = ArgAction::Set)]
    pub viewer: bool,
    /// A tile server's URL template (`https://host/{z}/{x}/{y}.png`, OpenStreetMap's
    /// scheme) for the viewer to draw geographic plans on; unset = no map. The viewer's
    /// Content-Security-Policy then allows images from that origin, nothing else.
    #[arg(long, env = "VEER_VIEWER_TILES")]
    pub viewer_tiles: Option<crate::viewer::TileLayer>,
    /// Whether `/metrics` answers without a token.
    #[arg(long, env = "VEER_AUTH_OPEN_METRICS", default_value_t = false, action = ArgAction::Set)]
    pub auth_open_metrics: bool,
    /// TLS certificate chain (PEM) for both listeners; with `--tls-key`. Unset = plaintext.
    #[arg(long, env = "VEER_TLS_CERT", requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// TLS private key (PEM: PKCS#8, PKCS#1 or SEC1).
    #[arg(long, env = "VEER_TLS_KEY", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
}

/// A setting that cannot work.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid configuration: {0}")]
pub struct ConfigError(String);

impl Default for ServeConfig {
    /// The defaults of every setting, as `veer serve` with no flags and no `VEER_*`
    /// variables; nothing here reads the environment.
    fn default() -> Self {
        let limits = Limits::default();
        ServeConfig {
            http_addr: DEFAULT_HTTP_ADDR,
            grpc_addr: DEFAULT_GRPC_ADDR,
            workers: None,
            queue: None,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            request_timeout_ms: DEFAULT_REQUEST_TIMEOUT_MS,
            drain_timeout_ms: DEFAULT_DRAIN_TIMEOUT_MS,
            log_format: LogFormat::Text,
            cors_origins: Vec::new(),
            max_obstacles: limits.max_obstacles,
            max_vertices: limits.max_vertices,
            max_track: limits.max_track,
            max_path: limits.max_path,
            max_generations: limits.max_generations,
            max_population: limits.max_population,
            max_time_budget_ms: limits.max_time_budget_ms,
            max_fleet: limits.max_fleet,
            max_in_flight: DEFAULT_MAX_IN_FLIGHT,
            api_tokens_file: None,
            api_tokens: Vec::new(),
            auth_open_health: true,
            viewer: true,
            viewer_tiles: None,
            auth_open_metrics: false,
            tls_cert: None,
            tls_key: None,
        }
    }
}

impl ServeConfig {
    /// Checks values clap cannot.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.workers == Some(0) {
            return Err(ConfigError("--workers must be at least 1".into()));
        }
        if self.max_body_bytes < 1024 {
            return Err(ConfigError("--max-body-bytes must be at least 1024".into()));
        }
        if self.max_in_flight == 0 {
            return Err(ConfigError("--max-in-flight must be at least 1".into()));
        }
        if self.request_timeout_ms == 0 {
            return Err(ConfigError("--request-timeout-ms must be positive".into()));
        }
        if self.http_addr == self.grpc_addr && self.http_addr.port() != 0 {
            return Err(ConfigError(
                "--http-addr and --grpc-addr must differ".into(),
            ));
        }
        Ok(())
    }

    /// Worker and queue sizes, with the per-core defaults filled in.
    #[must_use]
    pub fn pool_size(&self) -> PoolSize {
        let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        let workers = self.workers.unwrap_or(cores).max(1);
        PoolSize {
            workers,
            queue: self.queue.unwrap_or(4 * workers),
        }
    }

    /// Request limits.
    #[must_use]
    pub fn limits(&self) -> Limits {
        Limits {
            max_obstacles: self.max_obstacles,
            max_vertices: self.max_vertices,
            max_track: self.max_track,
            max_path: self.max_path,
            max_generations: self.max_generations,
            max_population: self.max_population,
            max_time_budget_ms: self.max_time_budget_ms,
            max_fleet: self.max_fleet,
            ..Limits::default()
        }
    }

    /// The access-control policy: the tokens of `--api-tokens` and of `--api-tokens-file`.
    pub fn auth_policy(&self) -> Result<AuthPolicy, ConfigError> {
        let tokens = auth::gather_tokens(&self.api_tokens, self.api_tokens_file.as_deref())
            .map_err(|e| ConfigError(e.to_string()))?;
        if let Some(path) = &self.api_tokens_file
            && tokens.len() == self.api_tokens.len()
        {
            // An empty file would silently open the service to everyone.
            return Err(ConfigError(format!(
                "the API token file {} holds no token",
                path.display()
            )));
        }
        Ok(AuthPolicy::new(
            &tokens,
            self.auth_open_health,
            self.auth_open_metrics,
        ))
    }

    /// Request timeout.
    #[must_use]
    pub fn request_timeout(&self) -> Duration {
        Duration::from_millis(self.request_timeout_ms)
    }

    /// Drain timeout.
    #[must_use]
    pub fn drain_timeout(&self) -> Duration {
        Duration::from_millis(self.drain_timeout_ms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_load_and_are_valid() {
        let c = ServeConfig::default();
        assert_eq!(c.validate(), Ok(()));
        assert_eq!(c.http_addr.port(), 8080);
        assert_eq!(c.grpc_addr.port(), 50051);
        assert_eq!(c.limits(), Limits::default());
        let pool = c.pool_size();
        assert!(pool.workers >= 1);
        assert_eq!(pool.queue, 4 * pool.workers);
        assert!(c.cors_origins.is_empty());
    }

    #[derive(clap::Parser)]
    struct W {
        #[command(flatten)]
        c: ServeConfig,
    }

    /// clap's view of the defaults, with every `VEER_*` variable ignored.
    fn clap_defaults() -> ServeConfig {
        use clap::{CommandFactory, FromArgMatches};
        let matches = W::command()
            .mut_args(|a| a.env(None))
            .try_get_matches_from(["veer"])
            .unwrap();
        W::from_arg_matches(&matches).unwrap().c
    }

    #[test]
    fn default_matches_clap_defaults() {
        // Token's Debug hides secrets, so compare the whole configuration's Debug form.
        assert_eq!(
            format!("{:?}", ServeConfig::default()),
            format!("{:?}", clap_defaults())
        );
    }

    #[test]
    fn flags_override_and_bad_values_are_refused() {
        let w = <W as clap::Parser>::try_parse_from([
            "veer",
            "--workers",
            "3",
            "--queue",
            "0",
            "--cors-origins",
            "https://a.example,https://b.example",
            "--log-format",
            "json",
        ])
        .unwrap();
        assert_eq!(
            w.c.pool_size(),
            PoolSize {
                workers: 3,
                queue: 0
            }
        );
        assert_eq!(w.c.cors_origins.len(), 2);
        assert_eq!(w.c.log_format, LogFormat::Json);
        let w = <W as clap::Parser>::try_parse_from(["veer", "--workers", "0"]).unwrap();
        assert!(w.c.validate().is_err());
        assert!(<W as clap::Parser>::try_parse_from(["veer", "--http-addr", "nowhere"]).is_err());
    }
}
