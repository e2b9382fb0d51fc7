#!/usr/bin/env python3
"""Regenerate the regression references. Deliberate: run it only when a change
of results is intended, and say why in the commit.

    python tests/reference/regenerate.py
"""
import shutil
import subprocess
import tempfile
from pathlib import Path

import pysph_f

HERE = Path(__file__).resolve().parent
CASES = ["sod1d_small", "c4_slab_small", "collapse_drucker_prager_small", "collapse_hypoplastic_small",
         "blast3d_small"]

for name in CASES:
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(HERE / f"{name}.nml", tmp)
        proc = subprocess.run([pysph_f.sphf_path(), "--quiet", "--threads", "1", f"{name}.nml"], cwd=tmp)
        if proc.returncode != 0:
            raise SystemExit(f"{name}: sphf failed with status {proc.returncode}")
        shutil.copy(Path(tmp) / f"{name}.h5", HERE / f"{name}.h5")
    print(f"wrote {HERE / f'{name}.h5'}")
