//! Access control and transport security: bearer tokens on both transports (health and
//! metrics open or closed as configured), TLS on both listeners with a certificate made in
//! the test, and tokens that never reach the logs.

use std::sync::Arc;
use std::time::Duration;

use tokio_rustls::rustls;
use veer::grpc::{SERVICE_NAME, convert, pb};

use crate::common::{Binary, TestServer, config, get_status, http, scenario};
use crate::contracts::assert_matches_spec;

const TOKEN: &str = "t0ken-for-tests_7f3a";

fn with_token<T>(mut req: tonic::Request<T>, token: &str) -> tonic::Request<T> {
    req.metadata_mut()
        .insert("authorization", format!("Bearer {token}").parse().unwrap());
    req
}

/// A plan call carrying the test token is let in and planned.
async fn assert_plans_with_token(
    grpc: &mut pb::planner_client::PlannerClient<tonic::transport::Channel>,
    wire: pb::PlanRequest,
) {
    let ok = grpc
        .plan(with_token(tonic::Request::new(wire), TOKEN))
        .await
        .unwrap()
        .into_inner();
    assert_eq!(ok.status, pb::Status::Replanned as i32);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tokens_are_required_except_on_open_endpoints() {
    let mut c = config();
    c.api_tokens = vec![TOKEN.parse().unwrap(), "second-token".parse().unwrap()];
    c.auth_open_health = true;
    c.auth_open_metrics = false;
    let server = TestServer::start(c).await;
    let client = http();
    let body = serde_json::to_vec(&scenario("paper-5.1-small-static.json")).unwrap();
    let post = |auth: Option<(&'static str, String)>| {
        let mut r = client
            .post(server.url("/v1/plan"))
            .header("content-type", "application/json")
            .body(body.clone());
        if let Some((name, value)) = auth {
            r = r.header(name, value);
        }
        r.send()
    };

    // REST: no token, a wrong one, another scheme: 401 with a problem and a challenge.
    for auth in [
        None,
        Some(("authorization", "Bearer wrong".to_string())),
        Some(("authorization", format!("Basic {TOKEN}"))),
        Some(("x-api-key", format!("{TOKEN}x"))),
    ] {
        let r = post(auth.clone()).await.unwrap();
        assert_eq!(r.status(), 401, "{auth:?}");
        assert_eq!(
            r.headers()["www-authenticate"],
            "Bearer realm=\"veer\"",
            "{auth:?}"
        );
        let problem: serde_json::Value = r.json().await.unwrap();
        assert_eq!(problem["type"], "urn:veer:problem:unauthenticated");
        assert_matches_spec("/v1/plan", "post", 401, &problem);
        assert!(!problem.to_string().contains(TOKEN));
    }
    for auth in [
        ("authorization", format!("Bearer {TOKEN}")),
        ("authorization", "bearer second-token".to_string()),
        ("x-api-key", TOKEN.to_string()),
    ] {
        let r = post(Some(auth.clone())).await.unwrap();
        assert_eq!(r.status(), 200, "{auth:?}");
    }
    // Health is open; metrics and the API description are not.
    for (path, status) in [
        ("/healthz", 200),
        ("/readyz", 200),
        ("/metrics", 401),
        ("/openapi.yaml", 401),
    ] {
        let r = client.get(server.url(path)).send().await.unwrap();
        assert_eq!(r.status(), status, "{path}");
    }
    let r = client
        .get(server.url("/metrics"))
        .bearer_auth(TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);

    // gRPC: the same rules, as UNAUTHENTICATED.
    let wire = convert::plan_request_out(scenario("paper-5.1-small-static.json"));
    let mut grpc = server.grpc().await;
    let denied = grpc.plan(wire.clone()).await.unwrap_err();
    assert_eq!(denied.code(), tonic::Code::Unauthenticated);
    let denied = grpc
        .plan(with_token(tonic::Request::new(wire.clone()), "wrong"))
        .await
        .unwrap_err();
    assert_eq!(denied.code(), tonic::Code::Unauthenticated);
    assert_plans_with_token(&mut grpc, wire).await;
    let mut health = server.health().await;
    let h = health
        .check(tonic_health::pb::HealthCheckRequest {
            service: SERVICE_NAME.into(),
        })
        .await
        .unwrap();
    assert_eq!(h.into_inner().status, 1, "SERVING");
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn closed_health_needs_a_token_too() {
    let mut c = config();
    c.api_tokens = vec![TOKEN.parse().unwrap()];
    c.auth_open_health = false;
    c.auth_open_metrics = true;
    let server = TestServer::start(c).await;
    assert_eq!(get_status(&server.url("/readyz")).await, 401);
    assert_eq!(get_status(&server.url("/metrics")).await, 200);
    let mut health = server.health().await;
    let req = tonic_health::pb::HealthCheckRequest {
        service: String::new(),
    };
    let denied = health.check(req.clone()).await.unwrap_err();
    assert_eq!(denied.code(), tonic::Code::Unauthenticated);
    let ok = health
        .check(with_token(tonic::Request::new(req), TOKEN))
        .await
        .unwrap();
    assert_eq!(ok.into_inner().status, 1);
    server.shutdown().await;
}

/// A self-signed certificate for `localhost`, written to a fresh directory.
fn certificate() -> (tempdir::Dir, String) {
    let rcgen::CertifiedKey { cert, signing_key } =
        rcgen::generate_simple_self_signed(vec!["localhost".to_string()]).unwrap();
    let dir = tempdir::Dir::new("tls");
    std::fs::write(dir.path("cert.pem"), cert.pem()).unwrap();
    std::fs::write(dir.path("key.pem"), signing_key.serialize_pem()).unwrap();
    (dir, cert.pem())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tls_serves_both_transports() {
    let (dir, cert_pem) = certificate();
    let mut c = config();
    c.tls_cert = Some(dir.path("cert.pem"));
    c.tls_key = Some(dir.path("key.pem"));
    c.api_tokens = vec![TOKEN.parse().unwrap()];
    let server = TestServer::start(c).await;
    let running = server.running.as_ref().unwrap();
    let (http_addr, grpc_addr) = (running.http_addr, running.grpc_addr);

    // REST over TLS, trusting only the test's certificate.
    let mut roots = rustls::RootCertStore::empty();
    roots
        .add(rustls::pki_types::CertificateDer::from(rustls_pem_to_der(
            &cert_pem,
        )))
        .unwrap();
    let mut tls = rustls::ClientConfig::builder_with_provider(veer::tls::crypto_provider())
        .with_safe_default_protocol_versions()
        .unwrap()
        .with_root_certificates(roots)
        .with_no_client_auth();
    tls.alpn_protocols = vec![b"http/1.1".to_vec()];
    let connector = tokio_rustls::TlsConnector::from(Arc::new(tls));
    let plan = serde_json::to_string(&scenario("paper-5.1-small-static.json")).unwrap();
    let (status, body) = https(&connector, http_addr, "POST", "/v1/plan", Some(&plan)).await;
    assert_eq!(status, 200, "{body}");
    let body: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(body["status"], "replanned");
    let (status, _) = https(&connector, http_addr, "GET", "/healthz", None).await;
    assert_eq!(status, 200);
    // `veer healthcheck` (the container's probe) speaks TLS with the server's certificate,
    // and sends a token when the path needs one.
    let check = |path: &str, cert: bool, token: Option<&str>| {
        let mut cmd = crate::support::veer_command();
        cmd.args([
            "healthcheck",
            "--http-addr",
            &http_addr.to_string(),
            "--path",
            path,
        ]);
        if cert {
            cmd.arg("--tls-cert").arg(dir.path("cert.pem"));
        }
        if let Some(t) = token {
            cmd.env("VEER_API_TOKENS", t);
        }
        cmd.output().unwrap().status.code()
    };
    assert_eq!(check("/healthz", true, None), Some(0));
    assert_eq!(
        check("/healthz", false, None),
        Some(1),
        "plaintext to a TLS port"
    );
    assert_eq!(check("/metrics", true, None), Some(1), "metrics are closed");
    assert_eq!(check("/metrics", true, Some(TOKEN)), Some(0));
    let (other_dir, _) = certificate();
    let mut cmd = crate::support::veer_command();
    cmd.args([
        "healthcheck",
        "--http-addr",
        &http_addr.to_string(),
        "--tls-cert",
    ])
    .arg(other_dir.path("cert.pem"));
    assert_eq!(
        cmd.output().unwrap().status.code(),
        Some(1),
        "another certificate"
    );

    // Plaintext on the TLS port is not served.
    let plain = http()
        .get(format!("http://{http_addr}/healthz"))
        .timeout(Duration::from_secs(5))
        .send()
        .await;
    assert!(
        plain.is_err() || !plain.unwrap().status().is_success(),
        "plaintext answered on a TLS listener"
    );

    // gRPC over TLS (HTTP/2 by ALPN).
    let channel =
        tonic::transport::Endpoint::from_shared(format!("https://localhost:{}", grpc_addr.port()))
            .unwrap()
            .tls_config(
                tonic::transport::ClientTlsConfig::new()
                    .ca_certificate(tonic::transport::Certificate::from_pem(&cert_pem))
                    .domain_name("localhost"),
            )
            .unwrap()
            .connect()
            .await
            .unwrap();
    let mut grpc = pb::planner_client::PlannerClient::new(channel);
    let wire = convert::plan_request_out(scenario("paper-5.1-small-static.json"));
    assert_plans_with_token(&mut grpc, wire).await;
    server.shutdown().await;
}

/// One HTTP/1.1 request over a fresh TLS connection to `localhost`; the status and body.
async fn https(
    connector: &tokio_rustls::TlsConnector,
    addr: std::net::SocketAddr,
    method: &str,
    path: &str,
    body: Option<&str>,
) -> (u16, String) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let tcp = tokio::net::TcpStream::connect(addr).await.unwrap();
    let name = rustls::pki_types::ServerName::try_from("localhost").unwrap();
    let mut tls = connector.connect(name, tcp).await.expect("TLS handshake");
    let body = body.unwrap_or("");
    let head = format!(
        "{method} {path} HTTP/1.1\r\nhost: localhost\r\nauthorization: Bearer {TOKEN}\r\n\
         content-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n",
        body.len()
    );
    tls.write_all(head.as_bytes()).await.unwrap();
    tls.write_all(body.as_bytes()).await.unwrap();
    let mut answer = String::new();
    tls.read_to_string(&mut answer).await.unwrap();
    let status = answer
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let body = answer
        .split_once("\r\n\r\n")
        .map(|(_, b)| b.to_string())
        .unwrap_or_default();
    (status, body)
}

/// The DER bytes of a single-certificate PEM document.
fn rustls_pem_to_der(pem: &str) -> Vec<u8> {
    use rustls::pki_types::pem::PemObject;
    rustls::pki_types::CertificateDer::from_pem_slice(pem.as_bytes())
        .unwrap()
        .to_vec()
}

#[test]
fn a_bad_certificate_or_token_file_stops_the_start_with_a_clear_error() {
    let (dir, _) = certificate();
    std::fs::write(dir.path("garbage.pem"), "not a certificate").unwrap();
    std::fs::write(dir.path("empty-tokens"), "# nobody\n").unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    let start = |c: veer::config::ServeConfig| {
        rt.block_on(async {
            veer::serve::start(&c, std::future::pending())
                .await
                .map(|_| ())
                .unwrap_err()
                .to_string()
        })
    };
    let mut c = config();
    c.tls_cert = Some(dir.path("garbage.pem"));
    c.tls_key = Some(dir.path("key.pem"));
    assert!(start(c).contains("certificate"));
    let mut c = config();
    c.tls_cert = Some(dir.path("cert.pem"));
    c.tls_key = Some(dir.path("cert.pem"));
    assert!(start(c).contains("private key"));
    let mut c = config();
    c.api_tokens_file = Some(dir.path("empty-tokens"));
    assert!(start(c).contains("holds no token"));
}

#[test]
fn tokens_never_reach_the_logs() {
    let dir = tempdir::Dir::new("tokens");
    std::fs::write(dir.path("tokens"), "# ops\nfile-t0ken-9c1d\n").unwrap();
    let tokens_file = dir.path("tokens");
    let mut veer = Binary::spawn(&[
        ("VEER_API_TOKENS", TOKEN),
        ("VEER_API_TOKENS_FILE", tokens_file.to_str().unwrap()),
        ("RUST_LOG", "debug"),
    ]);
    let http_addr = veer.http_addr.clone();
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let client = http();
        let url = format!("http://{http_addr}/v1/plan");
        let body = serde_json::to_vec(&scenario("paper-5.1-small-static.json")).unwrap();
        for (token, status) in [(TOKEN, 200), ("file-t0ken-9c1d", 200), ("nope", 401)] {
            let r = client
                .post(&url)
                .header("content-type", "application/json")
                .bearer_auth(token)
                .body(body.clone())
                .send()
                .await
                .unwrap();
            assert_eq!(r.status(), status, "{token}");
        }
    });
    // The client's pooled connection lives with its runtime: closed first, the drain has
    // nothing left to wait for.
    drop(rt);
    veer.sigterm();
    veer.next("stopped");
    assert_eq!(veer.wait(), Some(0));
    let text = veer.raw.lock().unwrap().join("\n");
    assert!(text.contains("veer serve configuration"), "{text}");
    assert!(text.contains("Token(<redacted>)"), "{text}");
    for secret in [TOKEN, "file-t0ken-9c1d"] {
        assert!(!text.contains(secret), "a token was logged:\n{text}");
    }
}

/// A directory removed when dropped.
mod tempdir {
    use std::path::PathBuf;

    pub struct Dir(PathBuf);

    impl Dir {
        pub fn new(tag: &str) -> Self {
            static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
            let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let p = std::env::temp_dir().join(format!("veer-{tag}-{}-{n}", std::process::id()));
            std::fs::create_dir_all(&p).unwrap();
            Dir(p)
        }

        pub fn path(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
