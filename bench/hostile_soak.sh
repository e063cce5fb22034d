#!/usr/bin/env bash
# The hostile-client soak of issue 21: for MINUTES minutes, at once, clients that
# never read their answers, cancel mid-frame, flood maximum-size frames and churn
# sessions (build/bench/posestream_hostile_clients, one identity: mallory), and 4
# well-behaved sessions at 60 frames/s (`posestream load`, one identity each).
#   bench/hostile_soak.sh DATASET [MODEL_FILE] [MINUTES]
# Without MODEL_FILE a model is trained on DATASET's Walking_3 (as README says).
# Bars: the well-behaved sessions keep every answer, their p99 is under 50 ms,
# the server's peak RSS stays under the bound its limits give, it does not crash
# and it drains with exit 0. Prints the figures and the refusals by reason from
# /metrics; exits 1 when a bar fails. The directory is kept (its path is printed).
# Knobs (environment): SOAK_QUOTA (frames/s per identity, 75), SOAK_MAX_SESSIONS
# (16), SOAK_PER_IDENTITY (8), SOAK_HOSTILE (extra flags for the hostile tool),
# SOAK_HOSTILE_NICE (0), SOAK_SERVER_FLAGS (extra server flags), SOAK_BASELINE=1 (no hostile clients), SOAK_SERVER_PREFIX (e.g. a sanitizer's environment),
# SOAK_SERVER_BUILD (the build directory of the server alone, e.g. build-tsan, the clients staying at full speed),
# SOAK_LOADS_FIRST (seconds the well-behaved sessions start before the hostile clients).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="${1:?usage: bench/hostile_soak.sh DATASET [MODEL_FILE] [MINUTES]}"
model="${2:-}"
minutes="${3:-10}"
quota="${SOAK_QUOTA:-75}"
max_sessions="${SOAK_MAX_SESSIONS:-16}"
per_identity="${SOAK_PER_IDENTITY:-8}"
max_message=$((8 << 20)); max_frame=$((4 << 20))  # the server's defaults
work="$(mktemp -d /tmp/hostile_soak.XXXXXX)"
echo "hostile_soak: working in $work"
mkdir -p "$work/models" "$work/tokens"

if [ -z "$model" ]; then
  "$build/client/posestream" train --ground_truth "$dataset/S1/Mocap_Data/Walking_3.csv" \
    --dataset "$dataset" --cameras C1,C2,C3 --out "$work/models/walking.model" >"$work/train.log" 2>&1
else
  cp "$model" "$work/models/walking.model"
fi

# Tokens: one identity per well-behaved session (a quota is per identity, and one
# at 60 frames/s fits under it), one for every hostile behaviour.
: >"$work/tokens/all"
token() { printf '%s-%s' "$1" "$(head -c 12 /dev/urandom | od -An -tx1 | tr -d ' \n')"; }
for i in 0 1 2 3; do
  t=$(token steady$i); echo "steady-$i $t" >>"$work/tokens/all"; echo "$t" >"$work/tokens/steady-$i.token"
done
t=$(token mallory); echo "mallory $t" >>"$work/tokens/all"
for kind in non_reader canceller flooder churner; do echo "$t" >"$work/tokens/$kind.token"; done

metrics_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
${SOAK_SERVER_PREFIX:-} "${SOAK_SERVER_BUILD:-$build}/server/posestream-server" --model_dir "$work/models" --address 127.0.0.1:0 \
  --metrics_port "$metrics_port" --auth_token_file "$work/tokens/all" \
  --max_sessions "$max_sessions" --max_sessions_per_identity "$per_identity" \
  --max_frames_per_second_per_identity "$quota" --shutdown_grace 5s ${SOAK_SERVER_FLAGS:-} >"$work/server.log" 2>&1 &
pid=$!
trap 'kill $(jobs -p) 2>/dev/null || true' EXIT
. "$here/bench/server_port.sh"
port=$(server_port "$work/server.log" 600) || exit 1
rss() { awk '/VmRSS/ {printf "%.1f", $2 / 1024}' "/proc/$pid/status"; }
idle=$(rss)
( while kill -0 "$pid" 2>/dev/null; do echo "$(date +%s) $(rss)"; sleep 1; done ) >"$work/rss.txt" 2>/dev/null &

# The hostile clients start first and stop after the well-behaved ones. With
# SOAK_LOADS_FIRST=SECONDS the well-behaved sessions start that long before
# them instead: under a sanitizer a creation takes seconds, and the hostile
# clients' creations would fill --max_pending_creates first.
hostile_seconds=$(python3 -c "print(round($minutes * 60 + 20))")
start_hostile() {
  if [ "${SOAK_BASELINE:-0}" = 1 ]; then  # the well-behaved load alone, to compare
    echo '{}' >"$work/hostile.json"; sleep "$hostile_seconds" &
  else nice -n "${SOAK_HOSTILE_NICE:-0}" "$build/bench/posestream_hostile_clients" --server "127.0.0.1:$port" \
    --dataset "$dataset" --model walking --token_dir "$work/tokens" --duration "${hostile_seconds}s" \
    --max_frame_bytes "$max_frame" --json "$work/hostile.json" ${SOAK_HOSTILE:-} >"$work/hostile.log" 2>&1 &
  fi
  hostile=$!
}
[ -n "${SOAK_LOADS_FIRST:-}" ] || { start_hostile; sleep 5; }
frames=$(python3 -c "print(round($minutes * 3600))")
loads=()
for i in 0 1 2 3; do
  "$build/client/posestream" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 --model walking \
    --sessions 1 --frames "$frames" --rate 60 --auth_token_file "$work/tokens/steady-$i.token" \
    --json "$work/steady-$i.json" --latency_csv "$work/steady-$i.csv" >"$work/steady-$i.log" 2>&1 &
  loads+=($!)
done
[ -z "${SOAK_LOADS_FIRST:-}" ] || { sleep "$SOAK_LOADS_FIRST"; start_hostile; }
for l in "${loads[@]}"; do wait "$l" || true; done
wait "$hostile" || echo "hostile_soak: the hostile clients exited $?" >&2
curl -s "http://127.0.0.1:$metrics_port/metrics" >"$work/metrics.txt" || true
alive=1; kill -0 "$pid" 2>/dev/null || alive=0
hwm=$(awk '/VmHWM/ {printf "%.1f", $2 / 1024}' "/proc/$pid/status" 2>/dev/null || echo 0)
kill -TERM "$pid" 2>/dev/null || true
server_exit=0; wait "$pid" || server_exit=$?

# The bound the server's limits give (docs/OPERATIONS.md, "Memory"): per
# session the documented steady-state ceiling (20 MB, docs/PERFORMANCE.md), and
# per stream its receive window (--http2_stream_window_kb, 1 MiB), the message
# being received and the frames it may hold (2 waiting and 1 being tracked),
# each up to --max_message_bytes, over the idle server; and the requests held
# outside a stream, each up to --max_message_bytes: the creations waiting or
# running (the server's default --max_pending_creates, 8) and per identity of
# the token file the 2 refused creations that wait out --quota_pause_ms.
window_mb=1
identities=$(wc -l <"$work/tokens/all")
held_requests=$((8 + identities * 2))
bound=$(python3 -c "print(round($idle + $max_sessions * (20 + $window_mb + 4 * $max_message / 2**20) + $held_requests * $max_message / 2**20))")
python3 - "$work" "$idle" "$hwm" "$bound" "$alive" "$server_exit" "$frames" <<'PY'
import csv, json, re, sys
work, idle, hwm, bound = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
alive, server_exit, frames = sys.argv[5] == "1", int(sys.argv[6]), int(sys.argv[7])
lat, answered, failed = [], 0, 0
for i in range(4):
    try:
        m = json.load(open(f"{work}/steady-{i}.json"))
    except (OSError, ValueError):
        failed += frames
        continue
    answered += m["frames_total"] - m["frames_failed"]
    failed += m["frames_failed"]
    with open(f"{work}/steady-{i}.csv") as f:
        lat += [float(r["latency_ms"]) for r in csv.DictReader(f)]
lat.sort()
p = lambda q: lat[min(len(lat) - 1, int(q * len(lat)))] if lat else float("nan")
peak = max([float(l.split()[1]) for l in open(f"{work}/rss.txt") if len(l.split()) == 2] + [hwm])
metrics = open(f"{work}/metrics.txt").read() if alive else ""
refusals = re.findall(r'^(posestream_(?:limit_refusals_total|frame_errors_total|unauthenticated_calls_total'
                      r'|streams_superseded_total)(?:\{[^}]*\})?) (\S+)$', metrics, re.M)
print(f"well-behaved: {answered} of {4 * frames} answers kept, {failed} failed; "
      f"latency p50 {p(.5):.1f} p99 {p(.99):.1f} max {lat[-1] if lat else float('nan'):.1f} ms")
print(f"server RSS: idle {idle:.1f} MB, peak {peak:.1f} MB (VmHWM {hwm:.1f}), bound {bound:.0f} MB")
print(f"server alive at the end: {alive}; exit after SIGTERM: {server_exit}")
for name, value in refusals:
    print(f"  {name} {float(value):.0f}")
print("hostile clients:", open(f"{work}/hostile.json").read() if alive else "(none)")
bars = {"every answer kept": failed == 0 and answered == 4 * frames, "p99 < 50 ms": p(.99) < 50,
        "peak RSS under the bound": peak < bound, "no crash, drained": alive and server_exit == 0}
for bar, ok in bars.items():
    print(f"{'PASS' if ok else 'FAIL'}: {bar}")
sys.exit(0 if all(bars.values()) else 1)
PY
