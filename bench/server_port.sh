# Sourced by the benchmark scripts.
#   port=$(server_port LOG [TRIES])
# Waits for posestream-server's "listening on port N" line in LOG (TRIES checks
# 0.1 s apart, 100 by default) and prints N; otherwise prints LOG to stderr
# and fails.
server_port() {
  local log="$1" tries="${2:-100}" port=""
  for _ in $(seq 1 "$tries"); do
    port=$(sed -n 's/.*listening on port \([0-9]*\).*/\1/p' "$log")
    [ -n "$port" ] && { echo "$port"; return 0; }
    sleep 0.1
  done
  echo "server did not start" >&2
  cat "$log" >&2
  return 1
}
