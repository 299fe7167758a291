# Sourced by the suite scripts: start nodes in the background, stop exactly those on exit.
# shellcheck shell=bash
_epc_pids=()
params="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/epc_params.yaml"

# start NAME ARGS...: run a node (epc-NAME) with the shared params file, remember its pid.
start() {
  local name="$1"; shift
  "epc-$name" --ros-args --params-file "$params" "$@" &
  _epc_pids+=("$!")
}

# stop_all: SIGINT every node started here (by pid), wait for them to finish.
stop_all() {
  local p
  for p in "${_epc_pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${_epc_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  _epc_pids=()
}
trap stop_all EXIT
trap 'exit 130' INT TERM
