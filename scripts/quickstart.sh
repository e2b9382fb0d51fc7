#!/usr/bin/env bash
# First command of the README: install what is missing, build, and run the
# flagship case at a small default resolution (for now the 1D C4 slab),
# with a progress bar; writes c4_slab.h5 (+ .xmf for ParaView) and c4_slab.png here.
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/install.sh"
"$VENV/bin/pysph-f" run "$ROOT/cases/c4_slab_1d/deck.nml" --output c4_slab.h5 --plot "$@"
