#!/usr/bin/env bash
# The service under load on loopback (BENCHMARKS.md §4): REST with wrk and with the repo's
# load client, gRPC with the load client, against the same plans made in-process on an
# executor of the same size. Prints one line per run, then the server's peak RSS.
#
#   bash bench/load.sh [SECONDS_PER_RUN]
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-10}
command -v wrk >/dev/null || apt-get install -y -q wrk >/dev/null
cargo build -q --release --bin veer --example load
http=127.0.0.1:18080
grpc=127.0.0.1:15051
body=$(mktemp)
python3 -c 'import json; print(json.dumps(json.load(open("scenarios/paper-5.1-small-static.json"))["request"]))' > "$body"
lua=$(mktemp --suffix .lua)
cat > "$lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = io.open("$body"); wrk.body = f:read("*a"); f:close()
LUA
# A queue as deep as the largest concurrency: every request is admitted, so these runs
# measure throughput and latency below the refusal point.
RUST_LOG=warn VEER_HTTP_ADDR=$http VEER_GRPC_ADDR=$grpc VEER_QUEUE=64 target/release/veer serve &
pid=$!
trap 'kill $pid 2>/dev/null; rm -f "$body" "$lua"' EXIT
wait_ready() { for _ in $(seq 50); do curl -sf "http://$http/readyz" >/dev/null && return; sleep 0.1; done; }
wait_ready
load() { target/release/examples/load --http-addr $http --grpc-addr $grpc \
    --request "$body" --requests 100000000 "$@"; }
for c in 1 8 64; do
    # The machine's own tail: a fixed CPU loop as long as a plan, no veer code at all.
    load --transport spin --concurrency $c --duration "$secs"
    load --transport in-process --queue 64 --concurrency $c --duration "$secs"
    load --transport rest --concurrency $c --duration "$secs"
    load --transport grpc --concurrency $c --duration "$secs"
    threads=$(( c < 2 ? c : 2 ))
    echo "wrk concurrency=$c: $(wrk -t$threads -c$c -d${secs}s --latency -s "$lua" "http://$http/v1/plan" \
        | grep -E 'Requests/sec|Non-2xx|50%|99%' | tr -s ' ' | tr '\n' ' ')"
done
# Health while every worker is busy: 64 plans in flight, probes at concurrency 1.
load --transport rest --concurrency 64 --duration "$((secs + 2))" >/dev/null &
busy=$!
sleep 1
load --transport readyz --concurrency 1 --duration "$secs"
load --transport grpc-health --concurrency 1 --duration "$secs"
wait $busy
echo "peak RSS (queue 64): $(grep VmHWM /proc/$pid/status)"
kill $pid; wait $pid || true

# Past saturation: the default queue (4 per worker), 64 clients that retry at once.
RUST_LOG=warn VEER_HTTP_ADDR=$http VEER_GRPC_ADDR=$grpc target/release/veer serve &
pid=$!
wait_ready
load --transport in-process --concurrency 64 --duration "$secs"
load --transport rest --concurrency 64 --duration "$secs"
load --transport grpc --concurrency 64 --duration "$secs"
# The same, with clients that wait 1 ms after a refusal instead of retrying at once.
load --transport rest --concurrency 64 --duration "$secs" --backoff-ms 1
load --transport grpc --concurrency 64 --duration "$secs" --backoff-ms 1
echo "peak RSS (default queue, overload): $(grep VmHWM /proc/$pid/status)"
