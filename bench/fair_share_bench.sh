#!/usr/bin/env bash
# One identity that asks for more than the cores can give beside one that asks
# for little: `hog` streams HOG_SESSIONS (6) sessions at --rate max, `steady`
# one session at 60 frames/s, both on Walking_1 C1, against a server with
# tokens, once per value of --over_share_nice given (default: 19, then 0).
#   bench/fair_share_bench.sh DATASET MODEL_FILE [FRAMES] [NICE...]
# NICE "-" passes no --over_share_nice (for a server from before the flag, with
# POSESTREAM_BUILD_DIR). Prints, per run, the steady session's answers and
# latency, and the server's posestream_frames_over_share_total.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="${1:?usage: bench/fair_share_bench.sh DATASET MODEL_FILE [FRAMES] [NICE...]}"
model="${2:?model file}"
frames="${3:-1200}"
shift 3 2>/dev/null || shift $#
nices=("$@")
[ ${#nices[@]} -gt 0 ] || nices=(19 0)
hog_sessions="${HOG_SESSIONS:-6}"
cli="$build/client/posestream"
. "$here/bench/server_port.sh"

for nice in "${nices[@]}"; do
  work="$(mktemp -d)"
  mkdir -p "$work/models"
  cp "$model" "$work/models/walking.model"
  echo "hog hog-$(head -c 12 /dev/urandom | od -An -tx1 | tr -d ' \n')" >"$work/tokens"
  echo "steady steady-$(head -c 12 /dev/urandom | od -An -tx1 | tr -d ' \n')" >>"$work/tokens"
  awk '$1 == "hog" {print $2}' "$work/tokens" >"$work/hog.token"
  awk '$1 == "steady" {print $2}' "$work/tokens" >"$work/steady.token"
  metrics_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$build/server/posestream-server" --model_dir "$work/models" --address 127.0.0.1:0 \
    --auth_token_file "$work/tokens" --metrics_port "$metrics_port" \
    $([ "$nice" = - ] || echo --over_share_nice "$nice") \
    --max_sessions_per_identity "$((hog_sessions + 1))" >"$work/server.log" 2>&1 &
  pid=$!
  port=$(server_port "$work/server.log") || exit 1
  # The hog runs until the steady session is done (3x its frames is plenty).
  "$cli" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
    --sessions "$hog_sessions" --frames "$((frames * 3))" --rate max --auth_token_file "$work/hog.token" \
    --json "$work/hog.json" >"$work/hog.log" 2>&1 &
  hog=$!
  sleep 3
  "$cli" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
    --sessions 1 --frames "$frames" --rate 60 --auth_token_file "$work/steady.token" \
    --json "$work/steady.json" >"$work/steady.log" 2>&1 || true
  over=$(curl -s "http://127.0.0.1:$metrics_port/metrics" | sed -n 's/^posestream_frames_over_share_total //p')
  kill "$hog" 2>/dev/null || true
  wait "$hog" 2>/dev/null || true
  kill -TERM "$pid"; wait "$pid" || true
  python3 - "$work" "$nice" "${over:-?}" <<'PY'
import json, sys
work, nice, over = sys.argv[1:4]
s = json.load(open(f"{work}/steady.json"))
print(f"--over_share_nice {nice}: steady {s['frames_total'] - s['frames_failed']} of {s['frames_total']} answered, "
      f"{s['frames_per_second']:.1f} frames/s, latency p50 {s['latency_ms']['p50']:.1f} "
      f"p99 {s['latency_ms']['p99']:.1f} max {s['latency_ms']['max']:.1f} ms; over-share frames {over}")
PY
  rm -rf "$work"
done
