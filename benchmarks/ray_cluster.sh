#!/usr/bin/env bash
# A two-node Ray cluster on this machine, a 16-game match on it and the same match on
# the process backend; writes RESULT (default runs/ray_cluster.md; the recorded one is
# benchmarks/results/ray_cluster.md): each game's node, the records compared. Run from
# the project folder with the ray extra:
#     uv sync --extra ray && uv run bash benchmarks/ray_cluster.sh [RESULT]
# Each node runs under one `ray start --block` process, so the cluster ends with the
# two pids this script started (not `ray stop`, which would end every Ray of the user).
set -euo pipefail
RESULT=${1:-runs/ray_cluster.md}
mkdir -p "$(dirname "$RESULT")"
PORT=${PORT:-6390}
OUT=$(mktemp -d /tmp/ray-cluster.XXXXXX)
ENGINE="exec:python $PWD/examples/straight_engine.py"
ray start --head --port "$PORT" --num-cpus 1 --include-dashboard=false --disable-usage-stats \
    --temp-dir "$OUT/head" --block > "$OUT/head.log" 2>&1 &
HEAD=$!
NODE=
trap 'kill $NODE $HEAD 2>/dev/null; wait' EXIT
until ray status --address "127.0.0.1:$PORT" > /dev/null 2>&1; do sleep 1; done
ray start --address "127.0.0.1:$PORT" --num-cpus 1 --disable-usage-stats \
    --temp-dir "$OUT/node" --block > "$OUT/node.log" 2>&1 &
NODE=$!
until [ "$(ray status --address "127.0.0.1:$PORT" | grep -c ' node_')" = 2 ]; do sleep 1; done
ray status --address "127.0.0.1:$PORT" | sed -n '/^Active:/,/^Pending:/p'
t0=$SECONDS
pool-arena match random "$ENGINE" --games 16 --seed 5 --backend ray --ray-address "127.0.0.1:$PORT" \
    --workers 2 --out "$OUT/ray" --no-progress > "$OUT/ray.txt"
RAY_S=$((SECONDS - t0))
HEAD_ID=$(python -c "import ray; ray.init(address='127.0.0.1:$PORT', logging_level='error'); \
print(next(n['NodeID'] for n in ray.nodes() if n['Alive'] and n['Resources'].get('node:__internal_head__')))")
kill $NODE $HEAD; wait; trap - EXIT
t0=$SECONDS
pool-arena match random "$ENGINE" --games 16 --seed 5 --workers 2 --out "$OUT/process" --no-progress > "$OUT/process.txt"
PROCESS_S=$((SECONDS - t0))
python - "$OUT" "$HEAD_ID" "$RAY_S" "$PROCESS_S" > "$RESULT" <<'PY'
import json, os, sys
out, head, ray_s, process_s = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
load = lambda p: {r["meta"]["game"]: r for r in map(json.loads, open(p))}
ray, proc = load(f"{out}/ray/games.jsonl"), load(f"{out}/process/games.jsonl")
def strip(r):
    r = json.loads(json.dumps(r)); r["meta"].pop("timing")
    for s in r["shots"]: s.pop("decision_time")
    return r
print("# A 16-game match on a two-node Ray cluster, and on the process backend\n")
print(f"Command: `uv run bash benchmarks/ray_cluster.sh` (the shared 2-core machine; load average after: "
      f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}). Wall time: Ray {ray_s} s, process backend {process_s} s.\n")
print("| game | node (Ray) | shots | winner | end | equal to the process backend's record (but for timings) |")
print("|---|---|---|---|---|---|")
for i in sorted(ray):
    node = ray[i]["meta"]["timing"]["node"]
    print(f"| {i} | {'head' if node == head else 'second'} (`{node[:8]}`) | {len(ray[i]['shots'])} | "
          f"{ray[i]['winner']} | {ray[i]['end']} | {'yes' if strip(ray[i]) == strip(proc[i]) else 'NO'} |")
n = sum(ray[i]["meta"]["timing"]["node"] == head for i in ray)
print(f"\nGames per node: head {n}, second {len(ray) - n}; {len(ray)} records, all equal: "
      f"{all(strip(ray[i]) == strip(proc[i]) for i in ray)}; shots {sum(len(r['shots']) for r in ray.values())}.")
PY
cat benchmarks/results/ray_cluster.md
