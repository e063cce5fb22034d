# Sourced by the benchmark scripts: starts posestream-server on a free port with
# one model and sets $work (a scratch directory removed at exit), $pid and $port.
#   . bench/local_server.sh MODEL_FILE
work="$(mktemp -d)"
mkdir -p "$work/models"
cp "$1" "$work/models/walking.model"
# shellcheck disable=SC2086  # extra flags, word-split on purpose
"$build/server/posestream-server" --model_dir "$work/models" --address 127.0.0.1:0 ${POSESTREAM_SERVER_FLAGS:-} \
  >"$work/server.log" 2>&1 &
pid=$!
trap 'kill -TERM $pid 2>/dev/null || true; rm -rf "$work"' EXIT
. "$here/bench/server_port.sh"
port=$(server_port "$work/server.log") || exit 1
