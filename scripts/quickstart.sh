#!/usr/bin/env bash
# First command of the README: install what is missing, build, and run the
# flagship case at a small default resolution (for now the 3D Sod shock tube),
# with a progress bar; writes sod_3d.h5 (+ .xmf for ParaView) and sod_3d.png here.
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/install.sh"
"$VENV/bin/pysph-f" run "$ROOT/cases/sod/deck_3d.nml" --output sod_3d.h5 --plot "$@"
