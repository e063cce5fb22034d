#!/usr/bin/env bash
# p99 latency and accuracy against the number of 60 frames/s sessions, with and without
# the latency budget. For each count N, N - 1 sessions stream with `posestream load`
# and one more with `posestream replay`, whose answers are scored against the ground
# truth; all at 60 frames/s, on a fresh server per budget.
#   bench/budget_bench.sh DATASET MODEL_FILE [FRAMES] [BUDGET_MS] [COUNTS]
# Prints one line per run: budget, sessions, answers, failed, p99 and max latency (ms,
# over every session's answers), the scored session's joint error (mm) and mean
# particles, and the server's shed counters. Writes bench_budget.csv in the work dir
# it names at the end (for scripts/budget_picture.py).
# Environment: POSESTREAM_BENCH_BUDGETS (the budgets to run, "0 BUDGET_MS" by
# default; "16" runs the budgeted server alone), POSESTREAM_BENCH_OUT (the work dir).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"
model="$2"
frames="${3:-300}"
budget_ms="${4:-16}"
counts="${5:-1 2 4 8 12 16}"
out="${POSESTREAM_BENCH_OUT:-$(mktemp -d)}"
mkdir -p "$out"
cli="$build/client/posestream"
echo "budget_ms,sessions,answers,failed,p99_ms,max_ms,joint_error_mm,particles,frames_shed" > "$out/bench_budget.csv"
for budget in ${POSESTREAM_BENCH_BUDGETS:-0 $budget_ms}; do
  (
    mport=$((20000 + RANDOM % 20000))
    # Every session is created at once: room for all of them to wait.
    export POSESTREAM_SERVER_FLAGS="--frame_budget_ms $budget --metrics_port $mport --max_pending_creates 32"
    . "$here/bench/local_server.sh" "$model"
    for n in $counts; do
      run="$out/b${budget}_n$n"
      mkdir -p "$run"
      if [ "$n" -gt 1 ]; then
        "$cli" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
          --sessions $((n - 1)) --frames "$frames" --rate 60 --json "$run/load.json" \
          --latency_csv "$run/latency.csv" >/dev/null 2>&1 &
        loader=$!
      fi
      "$cli" replay --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
        --frames "0:$((frames - 1))" --rate 60 --init auto --out "$run/replay" >/dev/null 2>&1 || true
      if [ "$n" -gt 1 ]; then wait "$loader" || true; fi
      shed=$(curl -s "127.0.0.1:$mport/metrics" | awk '/^posestream_frames_shed_total/ {print $2}')
      /usr/bin/python3 - "$run" "$budget" "$n" "${shed:-0}" "$out/bench_budget.csv" <<'PY'
import csv, json, os, statistics, sys
run, budget, n, shed, table = sys.argv[1:6]
lat, failed = [], 0
rows = list(csv.DictReader(open(os.path.join(run, "replay", "per_frame.csv"))))
for r in rows:
    lat.append(float(r["latency_ms"]))
    failed += r["error_code"] not in ("", "0")
je = [float(r["joint_error_mm"]) for r in rows if r["joint_error_mm"]]
parts = [int(r["particles_used"]) for r in rows if r["particles_used"]]
if os.path.exists(os.path.join(run, "latency.csv")):
    lat += [float(r["latency_ms"]) for r in csv.DictReader(open(os.path.join(run, "latency.csv")))]
    failed += json.load(open(os.path.join(run, "load.json")))["frames_failed"]
lat.sort()
p99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))]
line = [budget, n, len(lat), failed, f"{p99:.1f}", f"{lat[-1]:.1f}",
        f"{statistics.mean(je):.1f}" if je else "", f"{statistics.mean(parts):.0f}" if parts else "", shed]
print("budget {:>3} ms  sessions {:>2}  answers {:>5}  failed {:>3}  p99 {:>7} ms  max {:>7} ms  joint error {:>6} mm  particles {:>4}  shed {}".format(*line))
with open(table, "a") as f:
    f.write(",".join(str(x) for x in line) + "\n")
PY
    done
  )
done
echo "table: $out/bench_budget.csv"
