#!/usr/bin/env bash
# End-to-end: posestream-server and `posestream load` on this machine, at 1, 2, 4 and 8
# sessions, as fast as the server answers and at 60 frames/s per session.
#   bench/e2e_bench.sh DATASET MODEL_FILE [FRAMES]
# Prints one line per run (frames/s, latency percentiles, failures, server RSS).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"
model="$2"
frames="${3:-300}"
. "$here/bench/local_server.sh" "$model"
printf '%-8s %-5s %8s %8s %8s %8s %8s %8s %10s\n' sessions rate frames failed fps p50_ms p99_ms max_ms rss_MB
for rate in max 60; do
  for n in 1 2 4 8; do
    "$build/client/posestream" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
      --sessions "$n" --frames "$frames" --rate "$rate" --json "$work/load.json" >/dev/null 2>&1 || true
    rss=$(awk '/VmRSS/ {printf "%.0f", $2 / 1024}' "/proc/$pid/status")
    /usr/bin/python3 - "$work/load.json" "$n" "$rate" "$rss" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
l = m["latency_ms"]
print(f"{sys.argv[2]:<8} {sys.argv[3]:<5} {m['frames_total']:>8} {m['frames_failed']:>8} {m['frames_per_second']:>8.1f} "
      f"{l['p50']:>8.2f} {l['p99']:>8.2f} {l['max']:>8.2f} {sys.argv[4]:>10}")
PY
  done
done
