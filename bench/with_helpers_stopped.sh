#!/usr/bin/env bash
# Runs a benchmark with the other terminal sessions' low-priority work stopped:
# every process of an autogroup at nice 19 (how helpers lower themselves here,
# docs/STATUS.md) gets SIGSTOP, re-checked twice a second so that new ones are
# caught too, and SIGCONT when the command ends.
#   bench/with_helpers_stopped.sh COMMAND [ARGS...]
# Lowering a helper's autogroup is not enough for latency figures: with a helper
# compiling at autogroup nice 19, the 4 x 60 baseline's p99 was 74 ms; with it
# stopped, 34 ms (docs/RELIABILITY.md, session 12). Do not scan with a shell
# loop: forking a grep per process every fraction of a second cost more than
# the helper did.
set -uo pipefail
python3 - <<'PY' &
import os, signal, sys, time
stopped = set()
def resume(*_):
    for pid in stopped:
        try:
            os.kill(pid, signal.SIGCONT)
        except OSError:
            pass
    sys.exit(0)
signal.signal(signal.SIGTERM, resume)
while True:
    for name in os.listdir("/proc"):
        if not name.isdigit() or int(name) in stopped:
            continue
        try:
            with open(f"/proc/{name}/autogroup") as f:
                if "nice 19" in f.read():
                    os.kill(int(name), signal.SIGSTOP)
                    stopped.add(int(name))
        except OSError:
            pass
    time.sleep(0.5)
PY
stopper=$!
trap 'kill -TERM $stopper 2>/dev/null; wait $stopper 2>/dev/null' EXIT
sleep 0.3
"$@"
