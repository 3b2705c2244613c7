//! A body over the limit answered with a 413 the client can read (DESIGN §6.1). A client
//! that sends its whole body before reading (no `Expect: 100-continue`: Python's `requests`
//! and `urllib`, many embedded HTTP stacks) gets a broken pipe or a reset, not the answer,
//! when the server closes the connection while the body is still arriving. So a body over
//! the limit is read and thrown away, up to [`DRAIN_FACTOR`] times the limit and within the
//! body timeout, before the 413 goes out and the connection closes.

use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::http::{HeaderValue, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use http_body_util::BodyExt;

use crate::error::Error;

/// How much more than the limit is drained: past it the client is cut off (the bound on what
/// a client can make the server read for nothing).
pub const DRAIN_FACTOR: usize = 4;

/// Answers a body over `limit` bytes with a readable 413; passes every other request on (a
/// chunked body read here, as the handler would have read it).
pub async fn readable(State(limit): State<usize>, req: Request, next: Next) -> Response {
    let headers = req.headers();
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    let chunked = headers.contains_key(header::TRANSFER_ENCODING);
    let expects = headers
        .get(header::EXPECT)
        .is_some_and(|v| v.as_bytes().eq_ignore_ascii_case(b"100-continue"));
    let cap = limit.saturating_mul(DRAIN_FACTOR);
    match declared {
        Some(n) if n > limit as u64 => {
            // A client that waits for 100 Continue has sent nothing and reads the 413 now.
            if !expects && n <= cap as u64 {
                drain(req.into_body(), cap).await;
            }
            too_large(limit)
        }
        Some(_) => next.run(req).await,
        None if !chunked => next.run(req).await,
        None => {
            let (parts, mut body) = req.into_parts();
            let mut buf: Vec<u8> = Vec::new();
            while let Some(frame) = body.frame().await {
                let Ok(frame) = frame else {
                    return Error::Malformed("the body could not be read".into()).into_response();
                };
                let Ok(data) = frame.into_data() else {
                    continue;
                };
                if buf.len() + data.len() > limit {
                    drain(body, cap.saturating_sub(buf.len() + data.len())).await;
                    return too_large(limit);
                }
                buf.extend_from_slice(&data);
            }
            next.run(Request::from_parts(parts, Body::from(Bytes::from(buf))))
                .await
        }
    }
}

/// Reads and discards up to `cap` bytes of `body` (a read error or the body timeout ends it).
async fn drain(mut body: Body, cap: usize) {
    let mut read = 0usize;
    while read <= cap {
        match body.frame().await {
            Some(Ok(frame)) => read += frame.data_ref().map_or(0, Bytes::len),
            Some(Err(_)) | None => return,
        }
    }
}

/// The 413, closing the connection: what is left of the body is not read.
fn too_large(limit: usize) -> Response {
    let mut resp = Error::PayloadTooLarge { limit }.into_response();
    resp.headers_mut()
        .insert(header::CONNECTION, HeaderValue::from_static("close"));
    resp
}
