//! The command line: `veer serve` (the default), `veer plan FILE|-` (or `veer plan --qgc
//! MISSION -o OUT`), `veer reproduce --out DIR` and `veer healthcheck`.

use std::net::SocketAddr;
use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::config::ServeConfig;
use veer_core::engine;
use veer_core::geo::model::OutputMsg;
use veer_core::validate::Limits;
use veer_lab::scenario::{AnyPlanRequest, read_any_request};

/// veer: UAV local obstacle-avoidance planning.
#[derive(Debug, Parser)]
#[command(name = "veer", version, about)]
pub struct Cli {
    /// What to do (default: `serve`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// What `veer` can be asked to do.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve REST on :8080 and gRPC on :50051 until SIGTERM or ctrl-c.
    Serve(Box<ServeConfig>),
    /// Plan one request (a PlanRequest, a geographic one in degrees, or a scenario file with
    /// a `request` field) and print the PlanResponse (or geographic answer) JSON; or plan a
    /// ground station's mission (`--qgc`) and write it back replanned (`-o`, `--geojson`).
    Plan(PlanArgs),
    /// Fly a simulation scenario (`scenarios/sim-*.json`) in closed loop against the
    /// obstacles' true motion; write `summary.json`, `log.jsonl`, `replay.json` and figures into `--out`.
    Simulate {
        /// The simulation scenario file.
        scenario: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "simulation")]
        out: PathBuf,
        /// Send no `previous_plan`: every replan starts afresh.
        #[arg(long)]
        without_previous_plan: bool,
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

/// `veer plan`'s arguments.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Request file, or `-` for standard input (with `--qgc`: optional, a geographic
    /// request giving the UAV, traffic and options for the mission).
    #[arg(required_unless_present = "qgc")]
    pub file: Option<String>,
    /// A QGroundControl `.plan` (or Mission Planner `QGC WPL 110` `.waypoints`) mission to
    /// plan: its items are the path, its geofence the fences.
    #[arg(long, value_name = "MISSION")]
    pub qgc: Option<PathBuf>,
    /// More obstacles: a GeoJSON FeatureCollection of areas, or a JSON list of geographic
    /// obstacles (tracked traffic).
    #[arg(long, value_name = "FILE")]
    pub obstacles: Option<PathBuf>,
    /// Write the replanned mission here (`.waypoints`: as QGC WPL 110 text, else `.plan`).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write the answer as a GeoJSON FeatureCollection here.
    #[arg(long, value_name = "FILE")]
    pub geojson: Option<PathBuf>,
    /// The UAV's airspeed, m/s, for `--qgc` without a request file (default: the
    /// mission's hover speed for a multirotor, else its cruise speed).
    #[arg(long)]
    pub speed: Option<f64>,
    /// The UAV's safety distance, metres, for `--qgc` without a request file.
    #[arg(long, default_value_t = 10.0)]
    pub safety_distance: f64,
    /// Pretty-print the JSON.
    #[arg(long)]
    pub pretty: bool,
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
        Command::Plan(args) => plan(&args),
        Command::Simulate {
            scenario,
            out,
            without_previous_plan,
        } => simulate(&scenario, &out, !without_previous_plan),
        Command::Reproduce { out, scenarios } => match veer_lab::reproduce(&out, &scenarios) {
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

/// `veer plan`: 0 planned, 1 an I/O failure, 2 bad input (naming the field), 3 a document
/// asked for but the answer is infeasible.
fn plan(args: &PlanArgs) -> i32 {
    let req = match plan_request(args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("veer: {e}");
            return 2;
        }
    };
    let limits = Limits::default();
    let documents = args.output.is_some() || args.geojson.is_some();
    let json = match req {
        AnyPlanRequest::Local(req) => engine::plan(&req, &limits, engine::Control::none())
            .map(|resp| encode(&resp, args.pretty)),
        AnyPlanRequest::Geo(req) => {
            match veer_core::geo::plan(&req, &limits, engine::Control::none()) {
                Ok(resp) if documents => return write_documents(args, &resp),
                other => other.map(|resp| encode(&resp, args.pretty)),
            }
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

/// The request `veer plan` was given: its file, with the mission, the obstacles and the
/// documents of the flags.
fn plan_request(args: &PlanArgs) -> Result<AnyPlanRequest, String> {
    let mut req = match (&args.file, &args.qgc) {
        (Some(file), _) => read_any_request(file)?,
        (None, Some(_)) => AnyPlanRequest::Geo(Box::new(
            serde_json::from_value(serde_json::json!({
                "obstacles": [],
                "uav": {"speed": 0.0, "safety_distance": args.safety_distance},
            }))
            .map_err(|e| e.to_string())?,
        )),
        (None, None) => return Err("give a request file or --qgc".into()),
    };
    let wants_geo = args.qgc.is_some()
        || args.obstacles.is_some()
        || args.output.is_some()
        || args.geojson.is_some();
    let AnyPlanRequest::Geo(geo) = &mut req else {
        if wants_geo {
            return Err(
                "--qgc, --obstacles, -o and --geojson need a geographic request \
                 (positions in latitude_deg and longitude_deg)"
                    .into(),
            );
        }
        return Ok(req);
    };
    if let Some(path) = &args.qgc {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
        let doc = if veer_core::geo::wpl::is_wpl(&text) {
            veer_core::geo::wpl::to_plan(&name, &text).map_err(|bad| {
                bad.into_iter()
                    .map(|(at, why)| format!("{at}: {why}"))
                    .collect::<Vec<_>>()
                    .join("; ")
            })?
        } else {
            serde_json::from_str(&text).map_err(|e| format!("{name}: not JSON: {e}"))?
        };
        if args.file.is_none() {
            geo.uav.speed = args
                .speed
                .or_else(|| mission_speed(&doc))
                .ok_or_else(|| format!("{name}: the mission has no speed; give --speed"))?;
        }
        geo.qgc_plan = Some(doc);
    }
    if let Some(path) = &args.obstacles {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{name}: not JSON: {e}"))?;
        if value.get("type").and_then(serde_json::Value::as_str) == Some("FeatureCollection") {
            let fc: geojson::FeatureCollection = serde_json::from_value(value)
                .map_err(|e| format!("{name}: not a FeatureCollection: {e}"))?;
            match &mut geo.obstacles_geojson {
                Some(have) => have.features.extend(fc.features),
                None => geo.obstacles_geojson = Some(fc),
            }
        } else {
            let list = value.get("obstacles").cloned().unwrap_or(value);
            let more: Vec<veer_core::geo::model::GeoObstacleMsg> = serde_json::from_value(list)
                .map_err(|e| {
                    format!("{name}: not a FeatureCollection nor a list of obstacles: {e}")
                })?;
            geo.obstacles.extend(more);
        }
    }
    for (wanted, output) in [
        (args.output.is_some(), OutputMsg::QgcPlan),
        (args.geojson.is_some(), OutputMsg::Geojson),
    ] {
        if wanted && !geo.outputs.contains(&output) {
            geo.outputs.push(output);
        }
    }
    Ok(req)
}

/// The speed a `.plan` plans with: QGroundControl's hover speed for multirotors
/// (MAV_TYPE 2, 3, 4, 13, 14, 15), its cruise speed for anything else.
fn mission_speed(doc: &serde_json::Value) -> Option<f64> {
    let mission = doc.get("mission")?;
    let multirotor = mission
        .get("vehicleType")
        .and_then(serde_json::Value::as_u64)
        .is_some_and(|t| matches!(t, 2 | 3 | 4 | 13 | 14 | 15));
    let key = if multirotor {
        "hoverSpeed"
    } else {
        "cruiseSpeed"
    };
    mission
        .get(key)
        .or_else(|| mission.get("cruiseSpeed"))
        .and_then(serde_json::Value::as_f64)
}

/// Writes the documents `-o` and `--geojson` ask for and prints a one-line summary.
fn write_documents(args: &PlanArgs, resp: &veer_core::geo::model::GeoPlanResponse) -> i32 {
    for w in resp.warnings.iter().chain(&resp.local.warnings) {
        eprintln!("veer: warning: {w}");
    }
    if resp.path.is_empty() {
        eprintln!(
            "veer: infeasible, nothing written: {}",
            resp.local.reason.as_deref().unwrap_or("no safe path")
        );
        return 3;
    }
    let mut written = Vec::new();
    let mut write = |path: &PathBuf, text: String| match std::fs::write(path, text) {
        Ok(()) => {
            written.push(path.display().to_string());
            true
        }
        Err(e) => {
            eprintln!("veer: {}: {e}", path.display());
            false
        }
    };
    if let (Some(path), Some(doc)) = (&args.output, &resp.qgc_plan) {
        let text = if path.extension().is_some_and(|e| e == "waypoints") {
            veer_core::geo::wpl::from_plan(doc)
        } else {
            serde_json::to_string_pretty(doc).unwrap_or_default()
        };
        if !write(path, text) {
            return 1;
        }
    }
    if let (Some(path), Some(fc)) = (&args.geojson, &resp.geojson) {
        let text = serde_json::to_string_pretty(fc).unwrap_or_default();
        if !write(path, text) {
            return 1;
        }
    }
    let status = serde_json::to_value(resp.local.status).unwrap_or_default();
    println!(
        "{}: {} waypoints, {} windows, {:.1} m (global path {:.1} m); wrote {}",
        status.as_str().unwrap_or("planned"),
        resp.path.len(),
        resp.local.windows.len(),
        resp.local.length,
        resp.local.global_length,
        written.join(", ")
    );
    0
}

/// `veer simulate`: 0 when the run ended without touching an obstacle, 1 on an I/O or
/// planning failure, 2 for a bad scenario, 4 when the vehicle collided.
fn simulate(scenario: &std::path::Path, out: &std::path::Path, previous_plan: bool) -> i32 {
    let name = scenario.display().to_string();
    let parsed = std::fs::read_to_string(scenario)
        .map_err(|e| format!("{name}: {e}"))
        .and_then(|text| {
            serde_json::from_str::<veer_lab::simulate::scenario::SimScenario>(&text)
                .map_err(|e| format!("{name}: {e}"))
        })
        .and_then(|s| s.check().map(|()| s).map_err(|e| format!("{name}: {e}")));
    let s = match parsed {
        Ok(s) => veer_lab::simulate::scenario::SimScenario {
            send_previous_plan: s.send_previous_plan && previous_plan,
            ..s
        },
        Err(e) => {
            eprintln!("veer: {e}");
            return 2;
        }
    };
    let written = veer_lab::simulate::run(&s).and_then(|run| {
        veer_lab::simulate::write(out, &name, &s, &run)?;
        Ok(run.summary)
    });
    match written {
        Ok(summary) => {
            println!(
                "{}: {} replans, {} escapes, min true clearance {:.2} m, {:.1} s inside the \
                 safety distance, {} side switches over {} encounters; wrote {}",
                if summary.collided {
                    "COLLIDED"
                } else if summary.arrived {
                    "arrived"
                } else {
                    "stopped"
                },
                summary.replans,
                summary.escapes_flown,
                summary.min_true_clearance_m,
                summary.time_inside_safety_s,
                summary.side_switches,
                summary.encounters,
                out.display()
            );
            if summary.collided { 4 } else { 0 }
        }
        Err(e) => {
            eprintln!("veer: {e}");
            1
        }
    }
}

fn encode<T: serde::Serialize>(value: &T, pretty: bool) -> Result<String, serde_json::Error> {
    if pretty {
        serde_json::to_string_pretty(value)
    } else {
        serde_json::to_string(value)
    }
}
