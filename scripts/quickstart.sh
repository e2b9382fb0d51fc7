#!/usr/bin/env bash
# First command of the README: install what is missing, build, and run the
# flagship case, the paper's 3D landmine, at its coarsest (12.5 mm, quarter
# container, Drucker-Prager sand; 11 s on 2 cores once built) with a progress bar.
# Writes landmine.h5 (+ .xmf for ParaView), landmine.png (ejecta height and width
# against the experiment, Table 3) and landmine_midplane.png here.
# The previous flagship, the 1D C4 slab (about 15 s): pass --slab.
set -euo pipefail
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/install.sh"
if [[ "${1:-}" == "--slab" ]]; then
  shift
  "$VENV/bin/pysph-f" run "$ROOT/cases/c4_slab_1d/deck.nml" --output c4_slab.h5 --plot "$@"
else
  "$VENV/bin/python" "$ROOT/cases/landmine_3d/run_landmine.py" --quickstart "$@"
fi
