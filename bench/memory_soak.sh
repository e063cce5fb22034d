#!/usr/bin/env bash
# The server's resident memory over a long run: SESSIONS sessions at RATE frames/s
# each for MINUTES minutes (the video repeats), RSS sampled every 10 s.
#   bench/memory_soak.sh DATASET MODEL_FILE [SESSIONS] [RATE] [MINUTES]
# Prints "seconds rss_MB" lines, then the first, peak and last samples.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"; model="$2"; sessions="${3:-8}"; rate="${4:-15}"; minutes="${5:-10}"
. "$here/bench/local_server.sh" "$model"
frames=$(python3 -c "print(int($rate * 60 * $minutes))")
"$build/client/posestream" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
  --sessions "$sessions" --frames "$frames" --rate "$rate" --json "$work/load.json" >"$work/load.log" 2>&1 &
load=$!
start=$(date +%s)
while kill -0 $load 2>/dev/null; do
  echo "$(( $(date +%s) - start )) $(awk '/VmRSS/ {printf "%.0f", $2 / 1024}' /proc/$pid/status)"
  sleep 10
done | tee "$work/rss.txt"
wait $load || true
tail -1 "$work/load.log"
awk 'NR == 2 {first = $2} {if ($2 > peak) peak = $2; last = $2} END {print "rss_MB first (10 s):", first, "peak:", peak, "last:", last}' "$work/rss.txt"
