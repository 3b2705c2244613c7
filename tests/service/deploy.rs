//! What can be checked of the container and Kubernetes files without a Docker engine: they
//! name the binary, ports, health command and probe paths the code really has.

use serde::Deserialize;
use serde_json::Value;
use veer::config::ServeConfig;

fn read(path: &str) -> String {
    std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn yaml_documents(path: &str) -> Vec<Value> {
    serde_yaml_ng::Deserializer::from_str(&read(path))
        .map(|d| Value::deserialize(d).unwrap())
        .collect()
}

/// Dockerfile instructions as (keyword, rest of line), continuation lines joined.
fn instructions() -> Vec<(String, String)> {
    let text = read("Dockerfile").replace("\\\n", " ");
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (k, rest) = l.split_once(' ').unwrap_or((l, ""));
            (
                k.to_uppercase(),
                rest.split_whitespace().collect::<Vec<_>>().join(" "),
            )
        })
        .collect()
}

fn all(keyword: &str) -> Vec<String> {
    instructions()
        .into_iter()
        .filter(|(k, _)| k == keyword)
        .map(|(_, v)| v)
        .collect()
}

#[test]
fn the_dockerfile_matches_the_code() {
    let defaults = ServeConfig::default();
    let ports = format!(
        "{} {}",
        defaults.http_addr.port(),
        defaults.grpc_addr.port()
    );
    assert_eq!(all("EXPOSE"), [ports]);

    let from = all("FROM");
    assert_eq!(from.len(), 2, "multi-stage: {from:?}");
    assert!(
        from[0].starts_with("rust:1.") && from[0].contains("AS builder"),
        "{from:?}"
    );
    let pinned = from[0].split(['-', ' ']).next().unwrap();
    assert_eq!(
        pinned.matches('.').count(),
        2,
        "builder pinned to a patch release: {pinned}"
    );
    assert!(from[1].contains("slim"), "{from:?}");

    let run = all("RUN").join(" ; ");
    assert!(
        run.contains("cargo build --release --locked --bin veer"),
        "{run}"
    );
    let user = all("USER");
    assert_eq!(user.len(), 1);
    assert_ne!(user[0], "root");
    assert_ne!(user[0], "0");

    let health = all("HEALTHCHECK");
    assert_eq!(health.len(), 1);
    assert!(
        health[0].contains(r#"CMD ["veer", "healthcheck", "--path", "/healthz"]"#),
        "{health:?}"
    );
    assert!(veer::rest::ROUTES.contains(&("GET", "/healthz")));
    assert_eq!(all("ENTRYPOINT"), [r#"["veer"]"#]);
    assert_eq!(all("CMD"), [r#"["serve"]"#]);
    // The binary the Dockerfile builds is the one cargo builds here.
    assert!(env!("CARGO_BIN_EXE_veer").ends_with("/veer"));

    let env = all("ENV").join(" ");
    assert!(
        env.contains(&format!("VEER_HTTP_ADDR={}", defaults.http_addr)),
        "{env}"
    );
    assert!(
        env.contains(&format!("VEER_GRPC_ADDR={}", defaults.grpc_addr)),
        "{env}"
    );
    let ignore = read(".dockerignore");
    assert!(ignore.lines().any(|l| l.trim() == "target/"));
}

#[test]
fn the_healthcheck_command_works() {
    let rt = tokio::runtime::Runtime::new().unwrap();
    let server = rt.block_on(crate::common::TestServer::start(crate::common::config()));
    let addr = server.running.as_ref().unwrap().http_addr.to_string();
    let ok = crate::support::veer_command()
        .args(["healthcheck", "--http-addr", &addr])
        .status()
        .unwrap();
    assert!(ok.success());
    let missing = crate::support::veer_command()
        .args(["healthcheck", "--http-addr", &addr, "--path", "/nowhere"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("404"));
    rt.block_on(server.shutdown());
    let closed = crate::support::veer_command()
        .args(["healthcheck", "--http-addr", &addr])
        .output()
        .unwrap();
    assert_eq!(closed.status.code(), Some(1));
}

#[test]
fn the_kubernetes_manifests_match_the_code() {
    let defaults = ServeConfig::default();
    let docs: Vec<Value> = ["deployment.yaml", "service.yaml", "autoscaling.yaml"]
        .iter()
        .flat_map(|f| yaml_documents(&format!("deploy/kubernetes/{f}")))
        .collect();
    let kind = |k: &str| -> Vec<&Value> { docs.iter().filter(|d| d["kind"] == k).collect() };

    let deployment = kind("Deployment");
    assert_eq!(deployment.len(), 1);
    let pod = &deployment[0]["spec"]["template"]["spec"];
    let container = &pod["containers"][0];
    let ports: Vec<(String, u64)> = container["ports"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["containerPort"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        ports,
        [
            ("http".to_string(), u64::from(defaults.http_addr.port())),
            ("grpc".to_string(), u64::from(defaults.grpc_addr.port()))
        ]
    );
    let readiness = &container["readinessProbe"]["httpGet"]["path"];
    assert!(veer::rest::ROUTES.contains(&("GET", readiness.as_str().unwrap())));
    assert_eq!(readiness, "/readyz");
    assert_eq!(
        container["livenessProbe"]["grpc"]["port"].as_u64(),
        Some(u64::from(defaults.grpc_addr.port()))
    );
    // The autoscaler's utilisation is against the request; the pool is sized by the limit.
    assert!(container["resources"]["requests"]["cpu"].is_string());
    assert_eq!(
        container["resources"]["requests"]["cpu"],
        container["resources"]["limits"]["cpu"]
    );
    assert!(container["resources"]["limits"]["memory"].is_string());

    // The grace period covers the preStop sleep, the drain and closing connections.
    let env = container["env"].as_array().unwrap();
    let drain_ms: u64 = env
        .iter()
        .find(|e| e["name"] == "VEER_DRAIN_TIMEOUT_MS")
        .map(|e| e["value"].as_str().unwrap().parse().unwrap())
        .unwrap_or(defaults.drain_timeout_ms);
    let pre_stop = container["lifecycle"]["preStop"]["sleep"]["seconds"]
        .as_u64()
        .unwrap_or(0);
    let grace = pod["terminationGracePeriodSeconds"].as_u64().unwrap();
    assert!(
        grace >= pre_stop + drain_ms.div_ceil(1000) + 5,
        "grace {grace}s"
    );

    let services = kind("Service");
    assert_eq!(services.len(), 2);
    let headless = services
        .iter()
        .find(|s| s["spec"]["clusterIP"] == "None")
        .expect("headless");
    assert_eq!(
        headless["spec"]["ports"][0]["port"].as_u64(),
        Some(u64::from(defaults.grpc_addr.port()))
    );
    let rest = services
        .iter()
        .find(|s| s["spec"]["clusterIP"] != "None")
        .expect("REST service");
    assert_eq!(rest["spec"]["ports"][0]["targetPort"], "http");

    let hpa = kind("HorizontalPodAutoscaler");
    assert_eq!(hpa[0]["spec"]["metrics"][0]["resource"]["name"], "cpu");
    assert!(hpa[0]["spec"]["minReplicas"].as_u64() >= Some(2));
    assert!(
        hpa[0]["spec"]["behavior"]["scaleDown"]["stabilizationWindowSeconds"].as_u64()
            > hpa[0]["spec"]["behavior"]["scaleUp"]["stabilizationWindowSeconds"].as_u64()
    );
    assert_eq!(
        hpa[0]["spec"]["scaleTargetRef"]["name"],
        deployment[0]["metadata"]["name"]
    );
    assert_eq!(kind("PodDisruptionBudget").len(), 1);
}
