"""Symmetry planes by mirror images (&region wall = 'symmetry', sph_symmetry): a half
domain with its plane reproduces the whole, symmetric domain particle for particle, for a
gas blast and for sand collapsing under gravity; the deck refuses planes it cannot mirror."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f import Deck


def _blast(half: bool, t_end: float = 1e-4) -> Deck:
    """2D ideal gas at rest, 1 bar, with a 10-bar square in the middle (x in -2..2 cm):
    the blast is symmetric about x = 0."""
    dx = 0.002
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "threads": 1},
        "output": {"path": "blast.h5", "interval": t_end / 2, "progress": 0},
        "numerics": {"alpha": 1.0, "beta": 2.0, "h_max": 4 * dx},
        # the outer edges expand into vacuum: a density floor keeps their step finite
        "material": [{"name": "gas", "model": "ideal_gas", "gamma": 1.4, "rho0": 1.0, "rho_min": 0.05}],
    })
    if not half:
        deck.add("region", lo=[-0.06, 0.0], hi=[-0.02, 0.08], material="gas", spacing=dx, rho=1.0, p=1e5)
    lo_c = 0.0 if half else -0.02
    deck.add("region", lo=[lo_c, 0.03], hi=[0.02, 0.05], material="gas", spacing=dx, rho=1.0, p=1e6)
    deck.add("region", lo=[lo_c, 0.0], hi=[0.02, 0.03], material="gas", spacing=dx, rho=1.0, p=1e5)
    deck.add("region", lo=[lo_c, 0.05], hi=[0.02, 0.08], material="gas", spacing=dx, rho=1.0, p=1e5)
    deck.add("region", lo=[0.02, 0.0], hi=[0.06, 0.08], material="gas", spacing=dx, rho=1.0, p=1e5)
    if half:
        deck.add("region", lo=[-0.03, 0.2], hi=[0.0, 0.3], material="gas", spacing=dx, wall="symmetry",
                 wall_normal=[1.0, 0.0])
    return deck


def _state(res, k: int = -1):
    fr = res.frame(k)
    real = fr["wall"] == 0 if "wall" in fr else np.ones(len(fr["m"]), bool)
    return {key: fr[key][real] for key in ("x", "v", "rho", "e")}


def _twins(full: dict, half: dict, dx: float, x_start_full: np.ndarray, x_start_half: np.ndarray):
    """For each half particle, the full particle that started at the same point."""
    key = lambda x: [tuple(np.round(p / (dx / 4)).astype(int)) for p in x]   # noqa: E731
    where = {k: i for i, k in enumerate(key(x_start_full))}
    return np.array([where[k] for k in key(x_start_half)])


def test_half_blast_equals_the_whole(workdir):
    full = pysph_f.run(_blast(False), output="full.h5", progress=False)
    half = pysph_f.run(_blast(True), output="half.h5", progress=False)
    f0, h0 = _state(full, 0), _state(half, 0)
    twin = _twins(f0, h0, 0.002, f0["x"], h0["x"])
    f1, h1 = _state(full), _state(half)
    assert np.abs(f1["v"]).max() > 50.0                 # the blast did move the gas
    np.testing.assert_allclose(h1["x"], f1["x"][twin], rtol=0, atol=1e-9)
    np.testing.assert_allclose(h1["v"], f1["v"][twin], rtol=0, atol=1e-6 * np.abs(f1["v"]).max())
    np.testing.assert_allclose(h1["rho"], f1["rho"][twin], rtol=1e-9)
    # the half's energy is half the whole's
    for k in ("kinetic", "internal"):
        assert half.diagnostics[k][-1] == pytest.approx(0.5 * full.diagnostics[k][-1], rel=1e-9)


def _sand_column(half: bool, model: str, t_end: float = 0.05) -> Deck:
    """A 2D sand column 0.08 m wide, 0.04 m high on a no-slip floor, released: it spreads
    symmetrically about x = 0."""
    dx = 0.004
    w = 3 * dx
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "gravity": 9.81, "threads": 1},
        "output": {"path": "col.h5", "interval": t_end / 2, "progress": 0},
        "numerics": {"alpha": 0.1, "beta": 1.0, "kgc": True},
        "material": [{"name": "sand", "model": model, "preset": "sand"}],
    })
    x0 = 0.0 if half else -0.04
    deck.add("region", lo=[x0, 0.0], hi=[0.04, 0.04], material="sand", spacing=dx, stress="geostatic")
    xf = -0.04 if half else -0.16
    deck.add("region", lo=[xf, -w], hi=[0.16, 0.0], material="sand", spacing=dx, wall="no_slip")
    if half:
        deck.add("region", lo=[-0.04, 0.2], hi=[0.0, 0.3], material="sand", spacing=dx, wall="symmetry",
                 wall_normal=[1.0, 0.0])
    return deck


@pytest.mark.parametrize("model", ["drucker_prager", "hypoplastic"])
def test_half_sand_column_equals_the_whole(model, workdir):
    full = pysph_f.run(_sand_column(False, model), output="full.h5", progress=False)
    half = pysph_f.run(_sand_column(True, model), output="half.h5", progress=False)
    f0, h0 = _state(full, 0), _state(half, 0)
    twin = _twins(f0, h0, 0.004, f0["x"], h0["x"])
    f1, h1 = _state(full), _state(half)
    assert np.abs(f1["v"]).max() > 0.05                 # it did collapse
    np.testing.assert_allclose(h1["x"], f1["x"][twin], rtol=0, atol=1e-9)
    ff, hf = full.frame(-1), half.frame(-1)
    sf, sh = ff["sigma"][ff["wall"] == 0][twin], hf["sigma"][hf["wall"] == 0]
    np.testing.assert_allclose(sh, sf, rtol=0, atol=1e-7 * np.abs(sf).max())
    assert half.diagnostics["wall_crossed"].max() == 0


def test_symmetry_plane_refusals(workdir):
    deck = _blast(True)
    deck.add("region", lo=[0.1, 0.2], hi=[0.12, 0.3], material="gas", spacing=0.002, wall="symmetry",
             wall_normal=[1.0, 0.0])
    with pytest.raises(pysph_f.RunError, match="a second symmetry plane on axis 1 at 0.1"):
        pysph_f.run(deck, output="bad.h5", progress=False)
    deck = _blast(True)
    deck.add("region", lo=[0.0, 0.2], hi=[0.02, 0.3], material="gas", spacing=0.002, wall="symmetry",
             wall_normal=[-1.0, 0.0])
    with pytest.raises(pysph_f.RunError, match="symmetry' with a negative normal"):
        pysph_f.run(deck, output="bad.h5", progress=False)
    deck = _blast(True)
    deck.set("region", "wall_normal", [1.0, 1.0], index=4)
    with pytest.raises(pysph_f.DeckError, match="axis-aligned"):
        deck.check()


def test_too_small_a_pool_stops_with_a_message(workdir):
    deck = _blast(True)
    deck.set("region", "hi", [0.0, 0.204], index=4)       # two slots for a whole plane
    with pytest.raises(pysph_f.RunError, match="images are needed this step but the symmetry regions hold"):
        pysph_f.run(deck, output="small.h5", progress=False)
