"""What a dummy stands for beside a particle of another material or an expanding
gas, free-slip walls as mirrors, and the density floor: the pieces the landmine
needed (its products expand a hundredfold beside sand dummies)."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f import Deck, DeckError


def _gas_box(wall_material: str, kind: str, dx: float = 0.01, t_end: float = 2e-3) -> Deck:
    """Gas at rest (rho 1, 1 bar) in a closed 2D box of dummies of wall_material."""
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "threads": 1},
        "output": {"path": "box.h5", "interval": t_end / 4, "progress": 0},
        "numerics": {"alpha": 1.0, "beta": 2.0},
        "material": [{"name": "gas", "model": "ideal_gas", "gamma": 1.4},
                     {"name": "sand", "model": "drucker_prager", "preset": "sand"}],
    })
    w, side = 3 * dx, 0.1
    deck.add("region", lo=[0, 0], hi=[side, side], material="gas", spacing=dx, rho=1.0, p=1e5)
    for lo, hi, normal in (([-w, -w], [side + w, 0], [0, 1]), ([-w, side], [side + w, side + w], [0, -1]),
                           ([-w, 0], [0, side], [1, 0]), ([side, 0], [side + w, side], [-1, 0])):
        extra = {"rho": 1.0, "e": 0.0} if wall_material == "gas" else {}
        deck.add("region", lo=lo, hi=hi, material=wall_material, spacing=dx, wall=kind, wall_normal=normal, **extra)
    return deck


@pytest.mark.parametrize("kind", ["no_slip", "free_slip"])
@pytest.mark.parametrize("wall_material", ["gas", "sand"])
def test_gas_at_rest_stays_at_rest_beside_walls_of_any_material(wall_material, kind, workdir):
    """A dummy of sand (2100 kg/m3) beside gas (1 kg/m3) stands for its cell of gas, not for
    its own mass at the gas's density (2100 times too much: that run blew up at step 2)."""
    res = pysph_f.run(_gas_box(wall_material, kind), progress=False)
    fr = res.frame(-1)
    gas = fr["wall"] == 0
    assert np.abs(fr["v"][gas]).max() < 1e-3          # sound speed 374 m/s: at rest
    assert np.abs(fr["rho"][gas] - 1.0).max() < 1e-6
    assert res.diagnostics["wall_crossed"].max() == 0


def test_free_slip_wall_does_no_work_on_gas_leaving_it(workdir):
    """A gas blob at 1 bar released over a free-slip floor spreads along it and rises off it:
    the floor is a symmetry plane and does no work. A dummy at rest (half the mirror's normal
    velocity) booked 4.8 % of the kinetic energy as the floor's work; the mirror 0.4 %."""
    dx = 0.005
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": 1e-4, "threads": 1},
        "output": {"path": "blob.h5", "interval": 2.5e-5, "progress": 0},
        "numerics": {"alpha": 1.0, "beta": 2.0},
        "material": [{"name": "gas", "model": "ideal_gas", "gamma": 1.4}],
    })
    deck.add("region", lo=[0, 0], hi=[0.05, 0.05], material="gas", spacing=dx, rho=1.0, p=1e5)
    deck.add("region", lo=[-0.1, -3 * dx], hi=[0.15, 0], material="gas", spacing=dx, rho=1.0, e=0.0,
             wall="free_slip", wall_normal=[0, 1])
    d = pysph_f.run(deck, progress=False).diagnostics
    assert d["kinetic"][-1] > 100.0                     # it did move (206 J)
    assert abs(d["wall_work"][-1]) < 0.01 * d["kinetic"][-1]
    assert np.abs(d["energy_error"]).max() < 1e-3
    assert d["wall_crossed"].max() == 0


def _expansion_deck(rho_min: float | None) -> Deck:
    """A 1D slab of gas at 1 bar expanding into vacuum on both sides."""
    deck = Deck.from_dict({
        "run": {"dim": 1, "t_end": 2e-4, "threads": 1},
        "output": {"path": "expand.h5", "interval": 5e-5, "progress": 0},
        "material": [{"name": "gas", "model": "ideal_gas", "gamma": 1.4, "rho0": 1.0}],
    })
    if rho_min is not None:
        deck.set("material", "rho_min", rho_min)
    deck.add("region", lo=[0.0], hi=[0.1], material="gas", spacing=0.001, rho=1.0, p=1e5)
    return deck


def test_density_floor_holds_and_is_counted(workdir):
    free = pysph_f.run(_expansion_deck(None), output="free.h5", progress=False)
    floored = pysph_f.run(_expansion_deck(0.3), output="floored.h5", progress=False)
    rho_free, rho_floor = free.frame(-1)["rho"], floored.frame(-1)["rho"]
    assert rho_free.min() < 0.3                          # the front expands below the floor ...
    assert rho_floor.min() >= 0.3                        # ... and the floor holds it
    d = floored.diagnostics
    assert d["density_floored"].max() > 0 and free.diagnostics["density_floored"].max() == 0
    assert np.abs(d["energy_error"]).max() < 1e-3        # the floor moves no energy
    # far from the front the two runs agree (the steps differ, so not to round-off)
    core = np.abs(free.frame(-1)["x"][:, 0] - 0.05) < 0.01
    np.testing.assert_allclose(rho_floor[core], rho_free[core], rtol=1e-3)


@pytest.mark.parametrize("value, words", [(1.0, ["rho_min", "out of range", "< rho0"]),
                                          (-0.1, ["rho_min", "out of range"]),
                                          (float("nan"), ["rho_min", "finite"])])
def test_density_floor_out_of_range_is_refused(value, words):
    deck = _expansion_deck(value)
    with pytest.raises(DeckError) as err:
        deck.check()
    for w in words:
        assert w in str(err.value), str(err.value)


def test_region_below_its_density_floor_is_refused():
    deck = _expansion_deck(0.5)
    deck.set("region", "rho", 0.4)
    with pytest.raises(DeckError, match=r"&region #1: rho = 0.4 is at or below the density floor rho_min = 0.5"):
        deck.check()
