#!/usr/bin/env bash
# One LSS decision on the local executor and on a two-node Ray cluster started on this machine
# (ray start --head plus a worker node, joined through RAY_ADDRESS alone); prints both winners and
# whether they are the same. Any extra arguments go to both `quadrupedgpt lss` runs.
#
#   scripts/ray_cluster_check.sh --terrain flat --control-steps 60 --edge-rounds 0
#
# Needs Ray (pip install 'quadrupedgpt[ray]'). The two raylets run with --block in their own process
# groups and are ended by group at the end (ray stop would end every Ray process on the machine).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
RAY=${RAY:-$(dirname "$PY")/ray}
PORT=${RAY_PORT:-6390}
OUT=${OUT:-out/ray_check}
mkdir -p "$OUT"
TMP=$(mktemp -d /tmp/qgray.XXXX)
export RAY_USAGE_STATS_ENABLED=0
setsid "$RAY" start --head --port="$PORT" --num-cpus=1 --include-dashboard=false --disable-usage-stats \
  --temp-dir="$TMP" --block > "$OUT/head.log" 2>&1 &
HEAD=$!
cleanup() { kill -TERM -- -"$WORKER" -"$HEAD" 2>/dev/null || true; sleep 3; kill -KILL -- -"$WORKER" -"$HEAD" 2>/dev/null || true; }
WORKER=$HEAD
trap cleanup EXIT
for _ in $(seq 60); do (echo > /dev/tcp/127.0.0.1/"$PORT") 2>/dev/null && break; sleep 1; done
setsid "$RAY" start --address=127.0.0.1:"$PORT" --num-cpus=1 --disable-usage-stats --block > "$OUT/worker.log" 2>&1 &
WORKER=$!
"$PY" - "$PORT" <<'PYEOF'
import sys, time, ray
ray.init(address=f"127.0.0.1:{sys.argv[1]}", log_to_driver=False)
for _ in range(120):
    if sum(n["Alive"] for n in ray.nodes()) >= 2:
        break
    time.sleep(0.5)
print("cluster:", sum(n["Alive"] for n in ray.nodes()), "nodes,", ray.cluster_resources().get("CPU"), "CPUs")
PYEOF
/usr/bin/time -f "local: %e s" "$PY" -m quadrupedgpt.cli lss --executor local --workers 2 --json "$OUT/local.json" "$@" > "$OUT/local.txt"
RAY_ADDRESS=127.0.0.1:$PORT /usr/bin/time -f "ray cluster: %e s" "$PY" -m quadrupedgpt.cli lss --lss-executor ray \
  --json "$OUT/ray.json" "$@" > "$OUT/ray.txt"
"$PY" - "$OUT" <<'PYEOF'
import json, sys
a, b = (json.load(open(f"{sys.argv[1]}/{n}.json")) for n in ("local", "ray"))
print("local winner:", json.dumps(a["winner"]), a["metrics"])
print("ray   winner:", json.dumps(b["winner"]), b["metrics"])
same = a["winner"] == b["winner"] and a["metrics"] == b["metrics"] and a["top"] == b["top"]
print("same decision (winner, metrics, ranking):", same)
sys.exit(0 if same else 1)
PYEOF
