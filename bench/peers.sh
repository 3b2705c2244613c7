#!/usr/bin/env bash
# The peer benchmark (BENCHMARKS.md §3): the same seeded static cases through veer (in
# process), the exact visibility graph and OMPL 2.0 (RRT*, BIT*, AORRTC + simplification,
# 5/20/100 ms, exact segment validity checker), straight and bent global paths, and the
# moving-obstacle battery where only veer applies. Not part of CI: it installs OMPL's
# Python package in its own virtual environment under target/ and takes ~15 minutes.
#
#   bash bench/peers.sh            # 100 cases per path shape
#   CASES=240 bash bench/peers.sh
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/peers-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet 'ompl==2.0.1'
fi
cargo bench --bench peers -- --cases "${CASES:-100}" --moving "${MOVING:-300}" \
    --out target/peers/cases.jsonl
"$venv/bin/python" bench/peers_ompl.py target/peers/cases.jsonl
