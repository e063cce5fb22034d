#!/usr/bin/env bash
# Three posestream-server replicas behind nginx on 127.0.0.1, as the Kubernetes
# deployment runs them (deploy/k8s): consistent hashing on x-session-id, a shared
# snapshot store (--snapshot_shared, periodic snapshots), graceful drain.
#   deploy/loopback_fleet.sh DATASET MODEL_FILE
# Runs `posestream load` with 12 sessions and one `posestream replay` through nginx,
# checks that every session stayed on one replica, drains (SIGTERM) the replica that
# holds the replay mid-run, then kills (SIGKILL) another one, and checks that their
# sessions continue on the survivor with no frame lost (the killed replica's from
# their periodic snapshots) and that the replay's poses equal an undisturbed run's.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
dataset="$1"; model="$2"
cli="$build/client/posestream"
frames=400; rate=10; sessions=12
work="$(mktemp -d)"
mkdir -p "$work/models" "$work/snapshots" "$work/nginx"
cp "$model" "$work/models/walking.model"
trap 'kill $(jobs -p) 2>/dev/null || true; [ -f "$work/nginx/nginx.pid" ] && kill "$(cat "$work/nginx/nginx.pid")" 2>/dev/null; [ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
base=$((20000 + RANDOM % 20000))
proxy=$base

declare -a pids
for k in 1 2 3; do
  "$build/server/posestream-server" --model_dir "$work/models" --address "127.0.0.1:$((base + k))" \
    --snapshot_dir "$work/snapshots" --snapshot_shared --snapshot_every_frames 30 \
    --shutdown_grace 3s --metrics_port "$((base + 10 + k))" >"$work/replica$k.log" 2>&1 &
  pids[$k]=$!
done
for k in 1 2 3; do
  for _ in $(seq 1 100); do grep -q "listening on port" "$work/replica$k.log" && break; sleep 0.1; done
done

# The shipped nginx configuration, with the pods replaced by the loopback replicas.
sed -e "s#^pid .*#pid $work/nginx/nginx.pid;#" \
    -e "s#client_body_temp_path .*#client_body_temp_path $work/nginx/body;#" \
    -e "s#listen 50060 http2;#listen 127.0.0.1:$proxy http2;#" \
    -e "s#server posestream-\([0-9]\)\.posestream\.default\.svc\.cluster\.local:50051#server 127.0.0.1:PORT\1#" \
    "$here/deploy/nginx/posestream.conf" >"$work/nginx/nginx.conf"
for k in 0 1 2; do sed -i "s#PORT$k#$((base + 1 + k))#" "$work/nginx/nginx.conf"; done
nginx -p "$work/nginx" -c "$work/nginx/nginx.conf" -g 'daemon on;' 2>"$work/nginx/error.log" ||
  { cat "$work/nginx/error.log"; fail "nginx did not start"; }
sleep 0.5
metric() { curl -s "http://127.0.0.1:$1/metrics" | awk -v m="$2" '$1 == m {print $2}'; }

echo "topology: client -> nginx 127.0.0.1:$proxy (hash \$http_x_session_id consistent) -> replicas 127.0.0.1:$((base + 1))-$((base + 3)), snapshots in one shared directory"
"$cli" replay --server "127.0.0.1:$proxy" --dataset "$dataset" --camera C1 --model walking \
  --frames "0:$((frames - 1))" --rate "$rate" --out "$work/replay" >"$work/replay.log" 2>&1 &
replay=$!
"$cli" load --server "127.0.0.1:$proxy" --dataset "$dataset" --camera C1 --model walking \
  --sessions "$sessions" --frames "$frames" --rate "$rate" --json "$work/load.json" >"$work/load.log" 2>&1 &
load=$!
sleep 15

# Before the drain: which replica streamed each session.
for k in 1 2 3; do cp "$work/replica$k.log" "$work/before$k.log"; done
python3 - "$work" <<'PY' || fail "a session was served by more than one replica"
import re, sys, collections
where = collections.defaultdict(set)
for k in (1, 2, 3):
    for line in open(f"{sys.argv[1]}/before{k}.log"):
        m = re.search(r"stream opened on session (\S+)", line)
        if m:
            where[m.group(1)].add(k)
per = collections.Counter(next(iter(v)) for v in where.values() if len(v) == 1)
print(f"before the drain: {len(where)} sessions; per replica {dict(sorted(per.items()))}; "
      f"on more than one replica: {sum(len(v) > 1 for v in where.values())}")
sys.exit(0 if all(len(v) == 1 for v in where.values()) and len(where) == 13 else 1)
PY
for k in 1 2 3; do echo "   replica $k: posestream_active_sessions $(metric $((base + 10 + k)) posestream_active_sessions)"; done
victim=$(grep -l "stream opened on session replay-" "$work"/before?.log | head -1 | sed 's/.*before\([0-9]\)\.log/\1/')
[ -n "$victim" ] || fail "the replay's replica was not found"
held=$(grep -c "stream opened on session" "$work/before$victim.log")
echo "draining replica $victim (SIGTERM), which streams the replay and $((held - 1)) load sessions"
kill -TERM "${pids[$victim]}"
wait "${pids[$victim]}" || true
sleep 8
# A crash: SIGKILL a survivor that does not stream the replay now. Its sessions
# come back from their last periodic snapshot (at most 30 frames old).
crashed=""
for k in 1 2 3; do
  [ "$k" = "$victim" ] && continue
  if ! grep -q "stream opened on session replay-" "$work/replica$k.log"; then crashed=$k; fi
done
if [ -n "$crashed" ]; then
  held=$(grep -c "stream opened on session load-" "$work/replica$crashed.log" || true)
  echo "killing replica $crashed (SIGKILL), which has streamed $held load sessions"
  kill -9 "${pids[$crashed]}"
fi
wait "$load" || true
wait "$replay" || true

handovers=0  # every restore of a session by another replica, in all logs
for k in 1 2 3; do
  n=$(grep -c "restored at frame" "$work/replica$k.log" || true)
  handovers=$((handovers + n))
done
python3 - "$work/load.json" "$sessions" "$frames" "$handovers" <<'PY' || fail "frames were lost"
import json, sys
m = json.load(open(sys.argv[1]))
want = int(sys.argv[2]) * int(sys.argv[3])
print(f"load: {m['frames_total']} of {want} frames answered, {m['frames_failed']} failed, "
      f"{m['reconnects']} reconnects, errors {m['errors_by_code']}; hand-overs: {sys.argv[4]}")
sys.exit(0 if m["frames_total"] == want and m["frames_failed"] == 0 else 1)
PY
tail -1 "$work/replay.log"
# The undisturbed run: the same tracker in-process (track and replay agree byte for byte).
"$cli" track --dataset "$dataset" --camera C1 --model "$model" --max_frames "$frames" \
  --out "$work/undisturbed" >/dev/null 2>&1
if cmp -s "$work/replay/poses.csv" "$work/undisturbed/poses.csv"; then
  echo "replay across the hand-over: poses.csv identical to the undisturbed run's"
else
  fail "the replay's poses differ from the undisturbed run's"
fi
echo "loopback fleet check passed"
