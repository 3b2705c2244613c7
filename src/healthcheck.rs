//! `veer healthcheck`: one HTTP GET against the local REST listener, for container health
//! checks (slim images have no curl). Exit 0 on a 200 answer, 1 otherwise.
//!
//! A plain HTTP/1.1 request over `std::net` is all this needs; an HTTP client crate would
//! add a TLS stack and a runtime to the binary for one status line.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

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

/// GETs `path` from `addr`; `Ok(status)` if an HTTP answer came back.
pub fn get_status(addr: impl ToSocketAddrs, path: &str) -> std::io::Result<u16> {
    let addr = addr
        .to_socket_addrs()?
        .next()
        .ok_or_else(|| std::io::Error::other("no address"))?;
    let mut stream = TcpStream::connect_timeout(&addr, TIMEOUT)?;
    stream.set_read_timeout(Some(TIMEOUT))?;
    stream.set_write_timeout(Some(TIMEOUT))?;
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )?;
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

/// Runs the check; returns the exit code.
#[must_use]
pub fn run(listen: SocketAddr, path: &str) -> i32 {
    let addr = probe_addr(listen);
    match get_status(addr, path) {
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
