# syntax=docker/dockerfile:1
# veer: build with `docker build -t veer:0.1.0 .`, run with
# `docker run --rm -p 8080:8080 -p 50051:50051 veer:0.1.0`.

# --- build: a pinned Rust toolchain; protoc comes vendored with the build, so nothing else.
FROM rust:1.95.0-slim-bookworm AS builder
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin veer \
    && install -m 0755 target/release/veer /usr/local/bin/veer

# --- run: a slim image with the binary and a non-root user, nothing more.
FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin veer
COPY --from=builder /usr/local/bin/veer /usr/local/bin/veer
USER 10001
ENV VEER_HTTP_ADDR=0.0.0.0:8080 \
    VEER_GRPC_ADDR=0.0.0.0:50051 \
    VEER_LOG_FORMAT=json
EXPOSE 8080 50051
# Slim images have no curl: the binary probes its own REST listener.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD ["veer", "healthcheck", "--path", "/healthz"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["veer"]
CMD ["serve"]
