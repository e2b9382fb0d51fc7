"""Regression: short runs against the stored references in tests/reference/,
under the per-quantity tolerance table tests/reference/tolerances.json."""
import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

import pysph_f

REF = Path(__file__).resolve().parent / "reference"
TOL = json.loads((REF / "tolerances.json").read_text())


def close(a, b, rule):
    if rule.get("exact"):
        return np.array_equal(a, b)
    return np.all(np.abs(a - b) <= rule["atol"] + rule["rtol"] * np.abs(b))


CASES = ["sod1d_small", "c4_slab_small", "collapse_drucker_prager_small", "collapse_hypoplastic_small",
         "blast3d_small"]


def rules(name: str, table: str) -> dict:
    """The tolerance rules of one table ('frames', 'diagnostics') for a case: the common ones
    and the case's own additions."""
    return {**TOL[table], **TOL.get("cases", {}).get(name, {}).get(table, {})}


def test_every_reference_is_tested():
    """regenerate.py, the tolerance table and this test name the same cases, each with its deck."""
    source = (REF / "regenerate.py").read_text()
    assert all(f'"{name}"' in source for name in CASES)
    assert set(TOL.get("cases", {})) <= set(CASES)
    assert all((REF / f"{name}.nml").is_file() and (REF / f"{name}.h5").is_file() for name in CASES)


@pytest.mark.parametrize("name", CASES)
def test_against_reference(name, workdir):
    """The gas (Sod), the explosive (the slab), both soils with walls and gravity (the
    collapse) and the 3D blast in sand (JWL beside soil, modified continuity, KGC), each a
    short run, against its stored output."""
    shutil.copy(REF / f"{name}.nml", workdir)
    proc = pysph_f.run_sphf(f"{name}.nml", threads=2, cwd=workdir)
    assert proc.returncode == 0, proc.stderr
    with h5py.File(workdir / f"{name}.h5") as new, h5py.File(REF / f"{name}.h5") as ref:
        assert sorted(new["frames"]) == sorted(ref["frames"])
        for frame in ref["frames"]:
            for attr, rule in TOL["frame_attrs"].items():
                assert close(new["frames"][frame].attrs[attr], ref["frames"][frame].attrs[attr], rule), \
                    f"frame {frame} attribute {attr}"
            for field, rule in rules(name, "frames").items():
                a, b = new["frames"][frame][field][()], ref["frames"][frame][field][()]
                assert a.shape == b.shape and close(a, b, rule), \
                    f"frame {frame} field {field}: max difference {np.max(np.abs(a - b)):.3g}"
        for column, rule in rules(name, "diagnostics").items():
            a, b = new["diagnostics"][column][()], ref["diagnostics"][column][()]
            assert a.shape == b.shape and close(a, b, rule), f"diagnostics {column}"
