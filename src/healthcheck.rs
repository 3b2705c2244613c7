//! `veer healthcheck`: one HTTP GET against the local REST listener, for container health
//! checks (slim images have no curl). Exit 0 on a 200 answer, 1 otherwise.
//!
//! A plain HTTP/1.1 request over `std::net` is all this needs; an HTTP client crate would
//! add a runtime to the binary for one status line. With the server's TLS certificate
//! configured (`VEER_TLS_CERT`) it speaks TLS, trusting exactly that certificate; with API
//! tokens configured it sends the first one, for when health is not open.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use tokio_rustls::rustls;
use tokio_rustls::rustls::client::danger::{
    HandshakeSignatureValid, ServerCertVerified, ServerCertVerifier,
};
use tokio_rustls::rustls::pki_types::pem::PemObject;
use tokio_rustls::rustls::pki_types::{CertificateDer, ServerName, UnixTime};

/// How long the check may take in all.
const TIMEOUT: Duration = Duration::from_secs(3);

/// The address to probe for a listen address: an unspecified IP (0.0.0.0, ::) means this
/// host, so probe loopback on the same port.
#[must_use]
pub fn probe_addr(listen: SocketAddr) -> SocketAddr {
    let mut addr = listen;
    if addr.ip().is_unspecified() {
        addr.set_ip(if addr.is_ipv4() {
            std::net::Ipv4Addr::LOCALHOST.into()
        } else {
            std::net::Ipv6Addr::LOCALHOST.into()
        });
    }
    addr
}

/// How to reach the listener.
#[derive(Debug, Default)]
pub struct Probe {
    /// The server's certificate (PEM; its first certificate is pinned): speak TLS.
    pub tls_cert: Option<std::path::PathBuf>,
    /// A bearer token to send.
    pub token: Option<String>,
}

/// GETs `path` from `addr` as `probe` says; `Ok(status)` if an HTTP answer came back.
pub fn get_status_with(
    addr: impl ToSocketAddrs,
    path: &str,
    probe: &Probe,
) -> std::io::Result<u16> {
    let addr = addr
        .to_socket_addrs()?
        .next()
        .ok_or_else(|| std::io::Error::other("no address"))?;
    let stream = TcpStream::connect_timeout(&addr, TIMEOUT)?;
    stream.set_read_timeout(Some(TIMEOUT))?;
    stream.set_write_timeout(Some(TIMEOUT))?;
    let auth = probe
        .token
        .as_ref()
        .map(|t| format!("Authorization: Bearer {t}\r\n"))
        .unwrap_or_default();
    let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\n{auth}Connection: close\r\n\r\n");
    match &probe.tls_cert {
        None => exchange(stream, &request),
        Some(cert) => {
            let config = pinned_client(cert)?;
            let name = ServerName::try_from("localhost").map_err(std::io::Error::other)?;
            let conn =
                rustls::ClientConnection::new(config, name).map_err(std::io::Error::other)?;
            exchange(rustls::StreamOwned::new(conn, stream), &request)
        }
    }
}

fn exchange(mut stream: impl Read + Write, request: &str) -> std::io::Result<u16> {
    stream.write_all(request.as_bytes())?;
    let mut head = [0u8; 64];
    let mut n = 0;
    // The status line is the first 12 bytes ("HTTP/1.1 200"); read until we have them.
    while n < 12 {
        let read = stream.read(&mut head[n..])?;
        if read == 0 {
            break;
        }
        n += read;
    }
    let line = String::from_utf8_lossy(&head[..n]);
    line.split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| std::io::Error::other(format!("not an HTTP answer: {line:?}")))
}

/// A TLS client that trusts exactly the server's own certificate: the probe runs beside
/// the server, so pinning works whether the certificate is self-signed or CA-issued.
fn pinned_client(cert: &Path) -> std::io::Result<Arc<rustls::ClientConfig>> {
    let pinned = CertificateDer::pem_file_iter(cert)
        .map_err(std::io::Error::other)?
        .next()
        .ok_or_else(|| std::io::Error::other("no certificate in the TLS certificate file"))?
        .map_err(std::io::Error::other)?;
    let provider = crate::tls::crypto_provider();
    let verifier = Arc::new(Pinned {
        cert: pinned,
        provider: provider.clone(),
    });
    let config = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(std::io::Error::other)?
        .dangerous()
        .with_custom_certificate_verifier(verifier)
        .with_no_client_auth();
    Ok(Arc::new(config))
}

/// Accepts the one pinned certificate; handshake signatures are still checked.
#[derive(Debug)]
struct Pinned {
    cert: CertificateDer<'static>,
    provider: Arc<rustls::crypto::CryptoProvider>,
}

impl ServerCertVerifier for Pinned {
    fn verify_server_cert(
        &self,
        end_entity: &CertificateDer<'_>,
        _intermediates: &[CertificateDer<'_>],
        _server_name: &ServerName<'_>,
        _ocsp: &[u8],
        _now: UnixTime,
    ) -> Result<ServerCertVerified, rustls::Error> {
        if end_entity.as_ref() == self.cert.as_ref() {
            Ok(ServerCertVerified::assertion())
        } else {
            Err(rustls::Error::General(
                "the server's certificate is not the configured one".into(),
            ))
        }
    }

    fn verify_tls12_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &rustls::DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        rustls::crypto::verify_tls12_signature(
            message,
            cert,
            dss,
            &self.provider.signature_verification_algorithms,
        )
    }

    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &rustls::DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        rustls::crypto::verify_tls13_signature(
            message,
            cert,
            dss,
            &self.provider.signature_verification_algorithms,
        )
    }

    fn supported_verify_schemes(&self) -> Vec<rustls::SignatureScheme> {
        self.provider
            .signature_verification_algorithms
            .supported_schemes()
    }
}

/// Runs the check; returns the exit code.
#[must_use]
pub fn run(listen: SocketAddr, path: &str, probe: &Probe) -> i32 {
    let addr = probe_addr(listen);
    match get_status_with(addr, path, probe) {
        Ok(200) => 0,
        Ok(status) => {
            eprintln!("veer healthcheck: {addr}{path} answered {status}");
            1
        }
        Err(e) => {
            eprintln!("veer healthcheck: {addr}{path}: {e}");
            1
        }
    }
}
