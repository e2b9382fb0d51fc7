"""The soil's lock-up (&material lockup_density, lockup_modulus): compacted grains
resist like the solid they are. Neither soil model of the paper has a volumetric
limit; the landmine's products compacted its sand to 2.5 times its density."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f.deck import DeckError

RHO_LOCK, K_LOCK = 2650.0, 37.0e9


def _block_deck(rho: float, lockup: bool = True, model: str = "drucker_prager") -> pysph_f.Deck:
    """A free 2D block of sand at density rho, no gravity, no walls."""
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": 2e-6, "threads": 1},
        "output": {"path": "block.h5", "interval": 1e-6, "progress": 0},
        "numerics": {"alpha": 1.0, "beta": 2.0},
        "material": {"name": "sand", "model": model, "preset": "sand"},
    })
    if lockup:
        deck.set("material", "lockup_density", RHO_LOCK)
        deck.set("material", "lockup_modulus", K_LOCK)
    deck.add("region", lo=[0.0, 0.0], hi=[0.05, 0.05], material="sand", spacing=0.0025, rho=rho)
    return deck


@pytest.mark.parametrize("model", ["drucker_prager", "hypoplastic"])
def test_compacted_sand_carries_the_lockup_pressure(model, workdir):
    rho = 2800.0
    res = pysph_f.run(_block_deck(rho, model=model), progress=False)
    f0 = res.frame(0)
    # the stress starts at zero (hypoplastic: its floor), so p is the lock-up's alone
    p_model = -f0["sigma"][:, :3].mean(axis=1)
    np.testing.assert_allclose(f0["p"] - p_model, K_LOCK * (rho / RHO_LOCK - 1.0), rtol=1e-12)
    # the block springs apart, and the energy stays booked: the lock-up's work comes
    # out of the internal energy (e starts at 0, so the total stays 0; its drift is
    # measured against the kinetic energy gained)
    d = res.diagnostics
    assert res.frame(-1)["rho"].min() < rho
    assert d["kinetic"][-1] > 0.0
    assert abs(d["total"][-1] - d["total"][0]) < 1e-3 * d["kinetic"][-1]


def test_sand_below_lockup_is_unchanged(workdir):
    """Below the lock-up density the option changes nothing, to the last bit."""
    a = pysph_f.run(_block_deck(2200.0, lockup=True), output="with.h5", progress=False).frame(-1)
    b = pysph_f.run(_block_deck(2200.0, lockup=False), output="without.h5", progress=False).frame(-1)
    for key in ("x", "v", "rho", "p", "sigma"):
        np.testing.assert_array_equal(a[key], b[key])


@pytest.mark.parametrize("setting, words", [
    ({"lockup_density": 2000.0, "lockup_modulus": K_LOCK}, ["lockup_density", "out of range", "above rho0"]),
    ({"lockup_density": RHO_LOCK}, ["lockup_modulus", "out of range", "> 0"]),
    ({"lockup_modulus": K_LOCK}, ["lockup_modulus", "no effect without lockup_density"]),
])
def test_lockup_out_of_range_is_refused(setting, words):
    deck = _block_deck(2100.0, lockup=False)
    for key, value in setting.items():
        deck.set("material", key, value)
    with pytest.raises(DeckError) as err:
        deck.check()
    for w in words:
        assert w in str(err.value), str(err.value)


def test_lockup_is_refused_for_a_gas():
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 1, "t_end": 1e-4},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4, "rho0": 1.0, "lockup_density": 2.0},
    })
    deck.add("region", lo=[0.0], hi=[0.1], material="gas", spacing=0.01, p=1e5)
    with pytest.raises(DeckError, match="lockup_density"):
        deck.check()
