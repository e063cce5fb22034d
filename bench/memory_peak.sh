#!/usr/bin/env bash
# The server's resident memory while N sessions run at once: idle, peak and after.
#   bench/memory_peak.sh DATASET MODEL_FILE [SESSIONS] [FRAMES] [RATE]
# RATE "max" keeps every session's look-ahead busy, the most a session holds.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"; model="$2"; sessions="${3:-8}"; frames="${4:-300}"; rate="${5:-max}"
. "$here/bench/local_server.sh" "$model"
rss() { awk '/VmRSS/ {printf "%.1f", $2 / 1024}' "/proc/$pid/status"; }
idle=$(rss)
( while kill -0 "$pid" 2>/dev/null; do rss; echo; sleep 0.5; done ) >"$work/rss.txt" &
sampler=$!
"$build/client/posestream" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
  --sessions "$sessions" --frames "$frames" --rate "$rate" --json "$work/load.json" >/dev/null 2>&1
sleep 2  # freed memory is returned to the system at most once a second
after=$(rss)
kill "$sampler" 2>/dev/null || true
peak=$(sort -n "$work/rss.txt" | tail -1)
/usr/bin/python3 - "$work/load.json" "$sessions" "$idle" "$peak" "$after" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
n, idle, peak, after = int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
print(f"sessions {n}: idle {idle:.1f} MB, peak {peak:.1f} MB ({(peak - idle) / n:.1f} MB per session), "
      f"after {after:.1f} MB; {m['frames_total']} frames, {m['frames_failed']} failed, {m['frames_per_second']:.1f} frames/s")
PY
