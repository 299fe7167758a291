#!/usr/bin/env bash
# Set up the environment(s) if needed, then run the tests (.ci/run runs exactly this).
#   run_tests.sh               the whole suite on ROS 2 Kilted, then the node tests and the bag
#                              compatibility test on ROS 2 Jazzy (its own .venv-jazzy)
#   run_tests.sh --quick       the tests that start no ROS 2 process (-m "not slow"), on Kilted
#   run_tests.sh PYTEST_ARGS   only those, on EPC_ROS_DISTRO (default kilted)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here/.."
on() {  # on DISTRO PYTEST_ARGS...: pytest in that distribution's environment
  local distro="$1"; shift
  # chained with &&: under `on ... || status=$?` set -e does not stop a failed set-up
  (
    export EPC_ROS_DISTRO="$distro" &&
    "$here/bootstrap.sh" &&
    source "$here/env.sh" &&
    echo "run_tests: ROS 2 $distro: pytest $*" >&2 &&
    python -m pytest -q "$@"
  )
}
if [ "${1:-}" = --quick ]; then
  shift
  on "${EPC_ROS_DISTRO:-kilted}" -m "not slow" "$@"
elif [ $# -gt 0 ]; then
  on "${EPC_ROS_DISTRO:-kilted}" "$@"
else  # both runs, whatever the first gives; fails if either does
  status=0
  on kilted --durations=20 || status=$?
  on jazzy --durations=10 test/nodes test/io/test_bag_distros.py || status=$?
  exit "$status"
fi
