"""Determinism (issue 7): the same deck gives bitwise identical results on 1 and 2
threads for every case in cases/ (short versions of each: the Sod tube is covered in
test_sod.py; across restart in test_restart.py). Every field of every frame and every
diagnostics column except the wall time is compared with np.array_equal."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

import pysph_f
from pysph_f.cases import c4_slab_deck
from pysph_f.landmine import landmine_deck
from pysph_f.sand import sand_collapse_deck


def _decks(case: str, output: str) -> pysph_f.Deck:
    if case == "c4_slab":
        return c4_slab_deck(250, output=output, t_end=1.0e-5, frames=2)
    if case.startswith("sand_collapse"):
        model = case.split(":")[1]
        return sand_collapse_deck(model, 0.01, output=output, t_end=0.02, settle_time=0.01, frames=2)
    if case == "landmine_sort_every":
        # the arrays follow the cells every 7th step; in between the cells list them where they are
        return landmine_deck("drucker_prager", 0.0125, output=output, t_end=2.0e-5, frames=2, active_set=True,
                             sort_every=7)
    if case.startswith("landmine_active"):
        # the active set: the sand wakes as the blast reaches it (the order of waking is serial)
        return landmine_deck("drucker_prager", 0.0125, output=output, t_end=2.0e-5, frames=2, active_set=True)
    if case.startswith("landmine"):
        model = case.split(":")[1]
        return landmine_deck(model, 0.0125, output=output, t_end=1.0e-5, frames=2)
    raise ValueError(case)


def _differences(a: str, b: str) -> list[str]:
    out = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        assert list(fa["frames"]) == list(fb["frames"])
        for name in fa["frames"]:
            for field in fa["frames"][name]:
                if not np.array_equal(fa["frames"][name][field][()], fb["frames"][name][field][()]):
                    out.append(f"frame {name} {field}")
        for col in fa["diagnostics"]:
            if col != "wall_time" and not np.array_equal(fa["diagnostics"][col][()], fb["diagnostics"][col][()]):
                out.append(f"diagnostics {col}")
    return out


@pytest.mark.parametrize("case", ["c4_slab", "sand_collapse:drucker_prager", "sand_collapse:hypoplastic",
                                  "landmine:drucker_prager", "landmine:hypoplastic", "landmine_active",
                                  "landmine_sort_every"])
def test_bitwise_on_1_and_2_threads(case, workdir):
    for threads in (1, 2):
        pysph_f.run(_decks(case, f"t{threads}.h5"), threads=threads, progress=False)
    with h5py.File("t1.h5", "r") as f:
        assert len(f["diagnostics/step"]) > 5                     # it did run some steps
    assert _differences("t1.h5", "t2.h5") == []
