#!/usr/bin/env bash
# Every answer of a veer binary, to compare two builds (a refactor must leave them equal):
#   bash bench/answers.sh BIN OUT
#   diff -r OUT_BEFORE OUT_AFTER
# It plans the bundled scenarios and 54 generated requests with `veer plan`, the local and
# fleet requests over REST against `BIN serve` on loopback, and flies every `sim-*`
# scenario with `veer simulate`. Answers are written as sorted JSON without the fields
# that measure time (`elapsed_ms`, `plan_ms_*`).
set -euo pipefail
BIN=$(realpath "$1"); OUT=$2
REPO=$(cd "$(dirname "$0")/.." && pwd)
REQ=$(mktemp -d); trap 'rm -rf "$REQ"; [ -n "${SERVER:-}" ] && kill "$SERVER" 2>/dev/null || true' EXIT
python3 "$REPO/bench/answers_requests.py" "$REQ"
rm -rf "$OUT"; mkdir -p "$OUT/plan" "$OUT/sim" "$OUT/rest"
strip() {
    python3 -c 'import json, sys
def s(o):
    if isinstance(o, dict):
        return {k: s(v) for k, v in o.items() if k != "elapsed_ms" and not k.startswith("plan_ms_")}
    return [s(v) for v in o] if isinstance(o, list) else o
t = sys.stdin.read()
try:
    print(json.dumps(s(json.loads(t)), sort_keys=True, indent=1))
except ValueError:
    print(t)'
}
for f in "$REPO"/scenarios/*.json "$REQ"/local-*.json "$REQ"/geo-*.json; do
    b=$(basename "$f" .json)
    case $b in sim-*) continue ;; esac
    "$BIN" plan "$f" 2>&1 | strip > "$OUT/plan/$b.json" || true
done
for f in "$REPO"/scenarios/sim-*.json; do
    b=$(basename "$f" .json)
    "$BIN" simulate "$f" --out "$REQ/run-$b" > /dev/null 2>&1
    strip < "$REQ/run-$b/summary.json" > "$OUT/sim/$b.json"
done
PORT=${VEER_ANSWERS_PORT:-18099}
"$BIN" serve --http-addr "127.0.0.1:$PORT" --grpc-addr "127.0.0.1:$((PORT + 1))" > /dev/null 2>&1 &
SERVER=$!
for _ in $(seq 100); do curl -sf "localhost:$PORT/healthz" > /dev/null && break; sleep 0.1; done
post() { curl -s -X POST "localhost:$PORT$1" -H 'content-type: application/json' --data-binary "@$2" | strip; }
for f in "$REQ"/fleet-*.json; do post /v1/fleet/plan "$f" > "$OUT/rest/$(basename "$f")"; done
for f in "$REQ"/local-*.json; do post /v1/plan "$f" > "$OUT/rest/$(basename "$f")"; done
python3 - "$REQ" > "$REQ/geofleet.json" <<'PY'
import json, sys
a, b = (json.load(open(f"{sys.argv[1]}/geo-0{i}.json")) for i in (0, 1))
print(json.dumps({"uavs": [{"id": n, "global_path": r["global_path"], "uav": r["uav"]}
                           for n, r in (("a", a), ("b", b))],
                  "obstacles": a["obstacles"], "planner": {"seed": 5}}))
PY
post /v1/geo/fleet/plan "$REQ/geofleet.json" > "$OUT/rest/geofleet.json"
echo "answers of $BIN in $OUT: $(find "$OUT" -name '*.json' | wc -l) files"
