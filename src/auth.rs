//! Access control shared by both transports: bearer tokens (DESIGN §7 `--api-tokens-file`,
//! `VEER_API_TOKENS`), compared in constant time, and which endpoints stay open.
//!
//! Tokens are kept only as SHA-256 digests, so the configuration can be logged and a
//! comparison takes the same time whatever the presented token shares with a real one.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use axum::http::HeaderMap;
use axum::http::header::AUTHORIZATION;
use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

/// The header that carries a bare API key, for clients that cannot send `Authorization`.
pub const API_KEY_HEADER: &str = "x-api-key";

/// One secret token from the configuration. Its `Debug` never shows the value.
#[derive(Clone, PartialEq, Eq)]
pub struct Token(String);

impl FromStr for Token {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        if s.is_empty() {
            return Err("an API token must not be empty".into());
        }
        if !s.bytes().all(|b| b.is_ascii_graphic()) {
            return Err("an API token must be printable ASCII without spaces".into());
        }
        Ok(Token(s.to_owned()))
    }
}

impl Token {
    /// The token itself, for a client that must send it (`veer healthcheck`).
    #[must_use]
    pub fn into_secret(self) -> String {
        self.0
    }
}

impl fmt::Debug for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Token(<redacted>)")
    }
}

/// Which requests need a token.
#[derive(Clone, Default)]
pub struct AuthPolicy {
    digests: Vec<[u8; 32]>,
    /// `/healthz`, `/readyz` and `grpc.health.v1.Health` answer without a token.
    pub open_health: bool,
    /// `/metrics` answers without a token.
    pub open_metrics: bool,
}

/// What a request is for, as far as access control cares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// Liveness, readiness, gRPC health.
    Health,
    /// Prometheus metrics.
    Metrics,
    /// Everything else: planning, prediction, the API description, reflection.
    Api,
}

/// Reading the token file failed.
#[derive(Debug, thiserror::Error)]
pub enum TokenFileError {
    /// The file cannot be read.
    #[error("cannot read the API token file {path}: {source}")]
    Read {
        /// The path.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A line is not a token.
    #[error("API token file {path}, line {line}: {message}")]
    Line {
        /// The path.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong (never the token itself).
        message: String,
    },
}

/// Reads one token per line; blank lines and lines starting with `#` are skipped.
pub fn read_token_file(path: &Path) -> Result<Vec<Token>, TokenFileError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| TokenFileError::Read {
        path: shown.clone(),
        source,
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(i, l)| {
            l.parse().map_err(|message| TokenFileError::Line {
                path: shown.clone(),
                line: i + 1,
                message,
            })
        })
        .collect()
}

/// The tokens of a token list and, if given, of a token file, in that order.
pub fn gather_tokens(listed: &[Token], file: Option<&Path>) -> Result<Vec<Token>, TokenFileError> {
    let mut tokens = listed.to_vec();
    if let Some(path) = file {
        tokens.extend(read_token_file(path)?);
    }
    Ok(tokens)
}

impl AuthPolicy {
    /// A policy over these tokens; no tokens means every request is let in.
    #[must_use]
    pub fn new(tokens: &[Token], open_health: bool, open_metrics: bool) -> Self {
        AuthPolicy {
            digests: tokens.iter().map(|t| digest(&t.0)).collect(),
            open_health,
            open_metrics,
        }
    }

    /// Whether any token is configured (otherwise the service is open).
    #[must_use]
    pub fn enabled(&self) -> bool {
        !self.digests.is_empty()
    }

    /// Whether a request for `endpoint` carrying these headers may proceed.
    #[must_use]
    pub fn allows(&self, endpoint: Endpoint, headers: &HeaderMap) -> bool {
        if !self.enabled() {
            return true;
        }
        match endpoint {
            Endpoint::Health if self.open_health => return true,
            Endpoint::Metrics if self.open_metrics => return true,
            _ => {}
        }
        credential(headers).is_some_and(|c| self.accepts(c))
    }

    /// Compares against every configured token without stopping at a match.
    fn accepts(&self, presented: &str) -> bool {
        let d = digest(presented);
        let mut ok = subtle::Choice::from(0);
        for known in &self.digests {
            ok |= known.ct_eq(&d);
        }
        ok.into()
    }
}

impl fmt::Debug for AuthPolicy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("AuthPolicy")
            .field("tokens", &self.digests.len())
            .field("open_health", &self.open_health)
            .field("open_metrics", &self.open_metrics)
            .finish()
    }
}

fn digest(s: &str) -> [u8; 32] {
    Sha256::digest(s.as_bytes()).into()
}

/// The presented token: `Authorization: Bearer <t>` or `x-api-key: <t>`.
fn credential(headers: &HeaderMap) -> Option<&str> {
    if let Some(v) = headers.get(AUTHORIZATION).and_then(|v| v.to_str().ok()) {
        let (scheme, token) = v.trim().split_once(' ')?;
        return scheme
            .eq_ignore_ascii_case("bearer")
            .then_some(token.trim());
    }
    headers
        .get(API_KEY_HEADER)
        .and_then(|v| v.to_str().ok())
        .map(str::trim)
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn headers(name: &'static str, value: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(name, HeaderValue::from_str(value).unwrap());
        h
    }

    #[test]
    fn tokens_gate_the_api_and_optionally_health_and_metrics() {
        let tokens: Vec<Token> = vec!["alpha".parse().unwrap(), "beta-2".parse().unwrap()];
        let p = AuthPolicy::new(&tokens, true, false);
        let none = HeaderMap::new();
        assert!(!p.allows(Endpoint::Api, &none));
        assert!(p.allows(Endpoint::Health, &none));
        assert!(!p.allows(Endpoint::Metrics, &none));
        assert!(p.allows(Endpoint::Api, &headers("authorization", "Bearer beta-2")));
        assert!(p.allows(Endpoint::Api, &headers("authorization", "bearer alpha")));
        assert!(p.allows(Endpoint::Metrics, &headers("x-api-key", "alpha")));
        for wrong in [
            "Bearer alph",
            "Bearer alphaa",
            "Basic alpha",
            "alpha",
            "Bearer ",
        ] {
            assert!(
                !p.allows(Endpoint::Api, &headers("authorization", wrong)),
                "{wrong}"
            );
        }
        assert!(!p.allows(Endpoint::Api, &headers("x-api-key", "gamma")));
        let closed = AuthPolicy::new(&tokens, false, true);
        assert!(!closed.allows(Endpoint::Health, &none));
        assert!(closed.allows(Endpoint::Metrics, &none));
        let open = AuthPolicy::new(&[], false, false);
        assert!(open.allows(Endpoint::Api, &none));
    }

    #[test]
    fn debug_output_never_shows_a_token() {
        let t: Token = "s3cret-value".parse().unwrap();
        let p = AuthPolicy::new(std::slice::from_ref(&t), true, false);
        for shown in [format!("{t:?}"), format!("{p:?}")] {
            assert!(!shown.contains("s3cret"), "{shown}");
        }
        assert!("".parse::<Token>().is_err());
        assert!("two words".parse::<Token>().is_err());
    }

    #[test]
    fn token_file_skips_comments_and_names_bad_lines() {
        let dir = std::env::temp_dir().join(format!("veer-auth-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tokens");
        std::fs::write(&path, "# ops\n\n  one  \ntwo\n").unwrap();
        assert_eq!(
            read_token_file(&path).unwrap(),
            vec!["one".parse().unwrap(), "two".parse::<Token>().unwrap()]
        );
        std::fs::write(&path, "one\nbad token\n").unwrap();
        let e = read_token_file(&path).unwrap_err().to_string();
        assert!(e.contains("line 2") && !e.contains("bad token"), "{e}");
        assert!(read_token_file(&dir.join("missing")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
