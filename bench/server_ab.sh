#!/usr/bin/env bash
# Two servers in one sitting, alternating: another build's (OLD_BUILD, its own MODEL) and
# this one's, the latter also with extra server flags (EXTRA_FLAGS, e.g.
# "--http2_stream_window_kb 0"); 1 x max, 4 x 60 and 8 x 60 sessions of 300 frames.
#   bench/server_ab.sh DATASET OLD_BUILD OLD_MODEL MODEL [EXTRA_FLAGS] [ROUNDS]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dataset="$1" old_build="$2" old_model="$3" model="$4" extra="${5:-}" rounds="${6:-2}"
one() {  # LABEL BUILD MODEL FLAGS
  (
    label="$1" build="$2"
    export POSESTREAM_SERVER_FLAGS="$4"
    . "$here/bench/local_server.sh" "$3"
    for cfg in "1 max" "4 60" "8 60"; do
      read -r n rate <<< "$cfg"
      "$build/client/posestream" load --server "127.0.0.1:$port" --dataset "$dataset" --camera C1 \
        --model walking --sessions "$n" --frames 300 --rate "$rate" --json "$work/l.json" >/dev/null 2>&1 || true
      /usr/bin/python3 - "$work/l.json" "$label" "$n" "$rate" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]} {sys.argv[3]}x{sys.argv[4]}: {m['frames_per_second']:.1f} fps, "
      f"p99 {m['latency_ms']['p99']:.1f} ms, failed {m['frames_failed']}")
PY
    done
  )
}
for round in $(seq 1 "$rounds"); do
  one "round $round, old" "$old_build" "$old_model" ""
  one "round $round, this" "$here/build" "$model" ""
  if [ -n "$extra" ]; then one "round $round, this $extra" "$here/build" "$model" "$extra"; fi
done
