#!/usr/bin/env bash
# The server's CPU per frame: `posestream load` at full speed against a fresh server,
# and the server's user + system time (/proc/PID/stat) over the load.
#   bench/server_cpu_per_frame.sh DATASET MODEL_FILE [SESSIONS] [FRAMES]
# Prints the frames/s in all, the server's CPU ms per frame and its minor page faults
# per frame. POSESTREAM_BUILD_DIR picks another build (for an A/B).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"
model="$2"
sessions="${3:-1}"
frames="${4:-600}"
. "$here/bench/local_server.sh" "$model"
ticks() { awk '{print $14 + $15, $10}' "/proc/$pid/stat"; }
read -r cpu0 faults0 < <(ticks)
"$build/client/posestream" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
  --sessions "$sessions" --frames "$frames" --rate max --json "$work/load.json" >/dev/null
read -r cpu1 faults1 < <(ticks)
/usr/bin/python3 - "$work/load.json" "$sessions" "$frames" "$cpu0" "$cpu1" "$faults0" "$faults1" \
  "$(getconf CLK_TCK)" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
sessions, frames = int(sys.argv[2]), int(sys.argv[3])
cpu0, cpu1, f0, f1, tck = map(float, sys.argv[4:9])
n = sessions * frames
print(f"sessions {sessions}: {m['frames_per_second']:.1f} frames/s, server CPU "
      f"{1000 * (cpu1 - cpu0) / tck / n:.2f} ms a frame, {(f1 - f0) / n:.1f} minor faults a frame")
PY
