#!/usr/bin/env bash
# veer's Kalman filter and UKF against FilterPy's on the same inputs (BENCHMARKS.md §2).
# Makes its own virtual environment under target/, builds the two example programs,
# and prints a markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/bench-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q filterpy==2.0.0 numpy scipy
cargo build -q --release --example paper_ukf --example cv_kalman
"$venv/bin/python" bench/compare_filters.py "$PWD"
