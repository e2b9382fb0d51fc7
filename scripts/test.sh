#!/usr/bin/env bash
# Second command of the README: install what is missing, build, run the test suite.
# Extra arguments go to pytest (e.g. -m validation for the long validation runs).
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/install.sh"
cd "$ROOT"
exec "$PY" -m pytest "$@"
