//! The command line: `veer serve` (the default), `veer plan FILE|-`, `veer reproduce --out
//! DIR` and `veer healthcheck`.

use std::net::SocketAddr;
use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::config::ServeConfig;
use crate::engine;
use crate::scenario::{AnyPlanRequest, read_any_request};
use crate::validate::Limits;

/// veer: UAV local obstacle-avoidance planning.
#[derive(Debug, Parser)]
#[command(name = "veer", version, about)]
pub struct Cli {
    /// What to do (default: `serve`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve REST on :8080 and gRPC on :50051 until SIGTERM or ctrl-c.
    Serve(Box<ServeConfig>),
    /// Plan one request (a PlanRequest, a geographic one in degrees, or a scenario file with
    /// a `request` field) and print the PlanResponse (or geographic answer) JSON.
    Plan {
        /// Request file, or `-` for standard input.
        file: String,
        /// Pretty-print the JSON.
        #[arg(long)]
        pretty: bool,
    },
    /// Regenerate the article's figures (SVG) and a summary table of the scenarios.
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Directory holding the scenario files.
        #[arg(long, default_value = "scenarios")]
        scenarios: PathBuf,
    },
    /// Exit 0 if the local service answers `GET PATH` with 200 (for container health checks).
    Healthcheck {
        /// The service's REST listen address (an unspecified IP probes loopback).
        #[arg(long, env = "VEER_HTTP_ADDR", default_value = "0.0.0.0:8080")]
        http_addr: SocketAddr,
        /// Path to probe.
        #[arg(long, default_value = "/healthz")]
        path: String,
        /// The server's TLS certificate: probe over TLS, trusting only it.
        #[arg(long, env = "VEER_TLS_CERT")]
        tls_cert: Option<std::path::PathBuf>,
        /// The server's API tokens (the first is sent).
        #[arg(
            long,
            env = "VEER_API_TOKENS",
            value_delimiter = ',',
            hide_env_values = true
        )]
        api_tokens: Vec<crate::auth::Token>,
        /// The server's API token file (its first token is sent).
        #[arg(long, env = "VEER_API_TOKENS_FILE")]
        api_tokens_file: Option<std::path::PathBuf>,
    },
}

/// `veer` with no subcommand: `serve`'s settings from the `VEER_*` variables alone.
#[derive(Debug, Parser)]
#[command(name = "veer")]
struct ServeFromEnvironment {
    #[command(flatten)]
    config: ServeConfig,
}

impl Cli {
    /// The subcommand to run: the one given, else `serve` configured from the environment.
    /// A bad `VEER_*` value then gets clap's error and exit code 2, as `veer serve` does.
    #[must_use]
    pub fn command_or_serve(self) -> Command {
        self.command.unwrap_or_else(|| {
            let serve = ServeFromEnvironment::parse_from(["veer"]);
            Command::Serve(Box::new(serve.config))
        })
    }
}

/// Runs a subcommand; returns the process exit code.
pub fn run(command: Command) -> i32 {
    match command {
        Command::Serve(config) => crate::serve::run_blocking(&config),
        Command::Healthcheck {
            http_addr,
            path,
            tls_cert,
            api_tokens,
            api_tokens_file,
        } => {
            // The probe sends what it can; the server itself reports a bad token file.
            let token = crate::auth::gather_tokens(&api_tokens, api_tokens_file.as_deref())
                .unwrap_or(api_tokens)
                .into_iter()
                .next();
            let probe = crate::healthcheck::Probe {
                tls_cert,
                token: token.map(crate::auth::Token::into_secret),
            };
            crate::healthcheck::run(http_addr, &path, &probe)
        }
        Command::Plan { file, pretty } => {
            let req = match read_any_request(&file) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("veer: {e}");
                    return 2;
                }
            };
            let limits = Limits::default();
            let json = match req {
                AnyPlanRequest::Local(req) => engine::plan(&req, &limits, engine::Control::none())
                    .map(|resp| encode(&resp, pretty)),
                AnyPlanRequest::Geo(req) => {
                    crate::geo::plan(&req, &limits, engine::Control::none())
                        .map(|resp| encode(&resp, pretty))
                }
            };
            match json {
                Ok(Ok(s)) => {
                    println!("{s}");
                    0
                }
                Ok(Err(e)) => {
                    eprintln!("veer: encoding the response: {e}");
                    1
                }
                Err(e) => {
                    eprintln!("veer: {e}");
                    2
                }
            }
        }
        Command::Reproduce { out, scenarios } => match crate::reproduce::run(&out, &scenarios) {
            Ok(()) => {
                println!("wrote figures and summary.md to {}", out.display());
                0
            }
            Err(e) => {
                eprintln!("veer: {e}");
                1
            }
        },
    }
}

fn encode<T: serde::Serialize>(value: &T, pretty: bool) -> Result<String, serde_json::Error> {
    if pretty {
        serde_json::to_string_pretty(value)
    } else {
        serde_json::to_string(value)
    }
}
