#!/usr/bin/env bash
# Set up the environment if needed, then run the whole test suite. Extra args go to pytest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/bootstrap.sh"
source "$here/env.sh"
cd "$here/.."
exec python -m pytest -q "$@"
