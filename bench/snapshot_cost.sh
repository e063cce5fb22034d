#!/usr/bin/env bash
# What a session snapshot costs with each store: one posestream-server with
# --snapshot_every_frames 1 (a snapshot after every frame, so that one replay gives
# hundreds) and one `posestream replay` at RATE frames/s (20: the cores are not all
# busy tracking, so the writer thread's time is the store's), once with a
# snapshot directory and once with a redis-server on loopback. Reads the server's
# posestream_snapshot_seconds: "capture" is what the frame's answer waits for (the
# session's state copied and handed to the writer thread), "write" the writer
# thread's encoding and writing of one snapshot. A pending snapshot that a newer one
# replaces is never written, so there are fewer writes than captures.
#   bench/snapshot_cost.sh DATASET MODEL_FILE [FRAMES] [RATE] [SNAPSHOT_DIR]
# SNAPSHOT_DIR: where the directory store writes (default: a temp dir; give a
# network file system's mount to measure that).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"; model="$2"; frames="${3:-300}"; rate="${4:-20}"
work="$(mktemp -d)"
snapdir="${5:-$work/snapshots}"
mkdir -p "$work/models"
cp "$model" "$work/models/walking.model"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
base=$((20000 + RANDOM % 20000))

cat >"$work/costs.py" <<'PY'
import re, sys
buckets, sums, counts, written = {}, {}, {}, 0.0
for line in open(sys.argv[1]):
    m = re.match(r'posestream_snapshot_seconds_bucket\{(.*)\} (\S+)', line)
    if m:
        labels = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        buckets.setdefault(labels["phase"], []).append((float(labels["le"]), float(m.group(2))))
    m = re.match(r'posestream_snapshot_seconds_(sum|count)\{phase="(\w+)"\} (\S+)', line)
    if m:
        (sums if m.group(1) == "sum" else counts)[m.group(2)] = float(m.group(3))
    m = re.match(r'posestream_snapshot_written_bytes_total (\S+)', line)
    if m:
        written = float(m.group(1))
def quantile(phase, q):
    b = sorted(buckets[phase])
    return next(le for le, c in b if c >= q * b[-1][1])
store, frames = sys.argv[2], int(sys.argv[3])
cap, wr = sums["capture"] / counts["capture"], sums["write"] / counts["write"]
print(f"{store:<10} {counts['capture']:>8.0f} {1e6 * cap:>10.1f} {1e6 * quantile('capture', 0.5):>10.0f} "
      f"{1e6 * quantile('capture', 0.9):>10.0f} "
      f"{counts['write']:>7.0f} {written / counts['write'] / 1e6:>8.2f} {1e3 * wr:>9.2f} "
      f"{1e3 * quantile('write', 0.5):>9.2f} {1e6 * cap / 30:>10.2f} {1e6 * wr / 30:>10.0f}")
PY

run() {  # run NAME STORE_FLAGS...
  local name="$1"; shift
  local port=$((base + 1)) mport=$((base + 2))
  base=$((base + 10))
  "$build/server/posestream-server" --model_dir "$work/models" --address "127.0.0.1:$port" \
    --metrics_port "$mport" --snapshot_every_frames 1 "$@" >"$work/$name.log" 2>&1 &
  local pid=$!
  for _ in $(seq 1 100); do grep -q "listening on port" "$work/$name.log" && break; sleep 0.1; done
  "$build/client/posestream" replay --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 \
    --model walking --frames "0:$((frames - 1))" --rate "$rate" --out "$work/replay-$name" >/dev/null 2>&1
  sleep 1  # the last writes
  curl -s "http://127.0.0.1:$mport/metrics" >"$work/$name.metrics"
  kill "$pid"; wait "$pid" || true
  python3 "$work/costs.py" "$work/$name.metrics" "$name" "$frames"
}

printf '%-10s %8s %10s %10s %10s %7s %8s %9s %9s %10s %10s\n' store captures capture_us cap_p50_us cap_p90_us \
  writes MB_each write_ms write_p50 frame_us@30 writer_us@30
run directory --snapshot_dir "$snapdir"
if command -v redis-server >/dev/null; then
  redis_port=$((base + 5))
  mkdir -p "$work/redis"
  redis-server --port "$redis_port" --bind 127.0.0.1 --save '' --appendonly no \
    --dir "$work/redis" --logfile "$work/redis/redis.log" --daemonize no &
  for _ in $(seq 1 50); do [ "$(redis-cli -p "$redis_port" ping 2>/dev/null)" = PONG ] && break; sleep 0.1; done
  run redis --snapshot_store "redis://127.0.0.1:$redis_port/0"
else
  echo "redis: redis-server is not installed (scripts/setup installs it)"
fi
echo "(p50 columns are histogram bucket bounds; @30: per frame at --snapshot_every_frames 30)"
