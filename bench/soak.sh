#!/usr/bin/env bash
# Soak (not CI): one `veer serve` under 70 % of its measured capacity for a mixed load (small,
# large and moving-obstacle plans, invalid requests, slow gRPC plans past their deadline,
# REST clients that hang up) for an hour by default; samples RSS, open descriptors, threads
# and p99 latency every 5 s and prints each one's slope per hour. Writes
# target/soak/samples.csv and target/soak/soak.svg.
#
#   bash bench/soak.sh            # an hour
#   bash bench/soak.sh 600        # ten minutes
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --bin veer --example soak
exec target/release/examples/soak --duration-s "${1:-3600}" --out target/soak
