#!/usr/bin/env bash
# Three posestream-server replicas behind nginx on 127.0.0.1, as the Kubernetes
# deployment runs them (deploy/k8s): consistent hashing on x-session-id, a shared
# snapshot store (--snapshot_shared, periodic snapshots), graceful drain.
#   deploy/loopback_fleet.sh [--store dir|redis] DATASET MODEL_FILE
# --store dir (the default): one snapshot directory all replicas share;
# --store redis: a redis-server on loopback (--snapshot_store redis://...).
# Runs `posestream load` with 12 sessions and one `posestream replay` through nginx,
# checks that every session stayed on one replica, drains (SIGTERM) the replica that
# holds the replay mid-run, then kills (SIGKILL) another one, and checks that their
# sessions continue on the survivor with no frame lost (the killed replica's from
# their periodic snapshots) and that the replay's poses equal an undisturbed run's.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${POSESTREAM_BUILD_DIR:-$here/build}"
store=dir
if [ "${1:-}" = "--store" ]; then store="${2:-}"; shift 2 || true; fi
case "$store" in
  dir|redis) ;;
  *) echo "usage: deploy/loopback_fleet.sh [--store dir|redis] DATASET MODEL_FILE" >&2; exit 2 ;;
esac
[ $# -eq 2 ] || { echo "usage: deploy/loopback_fleet.sh [--store dir|redis] DATASET MODEL_FILE" >&2; exit 2; }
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

if [ "$store" = redis ]; then
  command -v redis-server >/dev/null || fail "redis-server is not installed (scripts/setup installs it)"
  redis_port=$((base + 20))
  mkdir -p "$work/redis"
  # Hot, expiring state: no persistence, as deploy/k8s/redis.yaml runs it.
  redis-server --port "$redis_port" --bind 127.0.0.1 --save '' --appendonly no \
    --dir "$work/redis" --logfile "$work/redis/redis.log" --daemonize no &
  for _ in $(seq 1 50); do [ "$(redis-cli -p "$redis_port" ping 2>/dev/null)" = PONG ] && break; sleep 0.1; done
  [ "$(redis-cli -p "$redis_port" ping 2>/dev/null)" = PONG ] || fail "redis-server did not start"
  store_flags=(--snapshot_store "redis://127.0.0.1:$redis_port/0")
  store_name="Redis at 127.0.0.1:$redis_port"
else
  store_flags=(--snapshot_dir "$work/snapshots")
  store_name="one shared directory"
fi

# All 13 sessions are created at once, and the ring may put 9 or more of them on
# one replica (the load's ids carry its pid): the default --max_pending_creates 8
# would refuse one, and posestream load does not retry a refused creation.
declare -a pids
for k in 1 2 3; do
  "$build/server/posestream-server" --model_dir "$work/models" --address "127.0.0.1:$((base + k))" \
    "${store_flags[@]}" --snapshot_shared --snapshot_every_frames 30 --max_pending_creates 16 \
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
# What periodic snapshots cost, from the replicas' posestream_snapshot_seconds:
# the frame's hand-over to the writer (capture) and the store's write.
cat >"$work/snapshot_costs.py" <<'PY'
import re, sys
buckets, sums, counts, errors = {}, {}, {}, 0.0
for line in sys.stdin:
    m = re.match(r"posestream_snapshot_seconds_bucket\{(.*)\} (\S+)", line)
    if m:
        labels = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        key = (labels["phase"], float(labels["le"]))
        buckets[key] = buckets.get(key, 0.0) + float(m.group(2))
    m = re.match(r'posestream_snapshot_seconds_(sum|count)\{phase="(\w+)"\} (\S+)', line)
    if m:
        table = sums if m.group(1) == "sum" else counts
        table[m.group(2)] = table.get(m.group(2), 0.0) + float(m.group(3))
    m = re.match(r"posestream_snapshot_store_errors_total\{\S*\} (\S+)", line)
    if m:
        errors += float(m.group(1))
def mean(p):
    return sums.get(p, 0.0) / counts[p] if counts.get(p) else float("nan")
def p50(p):  # a bucket's upper bound
    b = sorted((le, c) for (phase, le), c in buckets.items() if phase == p)
    return next((le for le, c in b if b and c >= 0.5 * b[-1][1]), float("nan"))
print(f"{sys.argv[1]}: {counts.get('write', 0):.0f} written, {1e3 * mean('write'):.1f} ms each "
      f"(p50 <= {1e3 * p50('write'):g} ms; writer thread); capture {1e6 * mean('capture'):.0f} us each "
      f"(p50 <= {1e6 * p50('capture'):g} us; frame path); store errors {errors:.0f}")
PY
snapshot_costs() {
  local label="$1"; shift
  for p in "$@"; do curl -s "http://127.0.0.1:$p/metrics"; done | python3 "$work/snapshot_costs.py" "$label"
}

echo "topology: client -> nginx 127.0.0.1:$proxy (hash \$http_x_session_id consistent) -> replicas 127.0.0.1:$((base + 1))-$((base + 3)), snapshots in $store_name"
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
snapshot_costs "snapshots before the drain ($store)" $((base + 11)) $((base + 12)) $((base + 13))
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

for k in 1 2 3; do
  [ "$k" = "$victim" ] || [ "$k" = "$crashed" ] || snapshot_costs "snapshots on the survivor, replica $k ($store)" $((base + 10 + k))
done
if [ "$store" = redis ]; then
  echo "keys left in Redis after the clients closed their sessions: $(redis-cli -p "$redis_port" dbsize)"
fi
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
