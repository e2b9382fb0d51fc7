"""Soil in the solver: stress-carrying particles, dummy walls, gravity and the
geostatic start, tested on small scenes that a broken piece would fail."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f.results import Results
from pysph_f.sand import (G, RHO_SAND, collapse_measures, kinetic_energy_ratio, sand_collapse_deck,
                          settled_stress)

MODELS = ("drucker_prager", "hypoplastic")
#: the hard cases also run the hypoplastic sand with the intergranular strain (beyond the paper)
HARD = [("drucker_prager", 0.0), ("hypoplastic", 0.0), ("hypoplastic", 1e-4)]
HARD_IDS = ["drucker_prager", "hypoplastic", "hypoplastic_igs"]


def _with_igs(deck: pysph_f.Deck, igs_r: float) -> pysph_f.Deck:
    """The deck's sand with the intergranular strain of size igs_r (0: as it is)."""
    if igs_r > 0:
        deck.set("material", "igs_r", igs_r)
    return deck


def _box_deck(model: str, dx: float = 0.01, width: float = 0.1, height: float = 0.1, t_end: float = 0.1,
              free_slip: bool = False, output: str = "box.h5", extra: int = 2) -> pysph_f.Deck:
    """Sand at rest in a closed box (floor and two side walls) under gravity."""
    w = 3 * dx
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "gravity": G, "threads": 1},
        "output": {"path": output, "interval": t_end / 4, "progress": 0.0},
        "numerics": {"alpha": 1.0, "beta": 0.0},
        "material": {"name": "sand", "model": model, "preset": "sand"},
    })
    deck.add("region", lo=[0.0, 0.0], hi=[width, height], material="sand", spacing=dx, stress="geostatic")
    kind = "free_slip" if free_slip else "no_slip"
    deck.add("region", lo=[-w, -w], hi=[width + w, 0.0], material="sand", spacing=dx, wall=kind,
             wall_normal=[0.0, 1.0])
    deck.add("region", lo=[-w, 0.0], hi=[0.0, height + extra * dx], material="sand", spacing=dx, wall=kind,
             wall_normal=[1.0, 0.0])
    deck.add("region", lo=[width, 0.0], hi=[width + w, height + extra * dx], material="sand", spacing=dx, wall=kind,
             wall_normal=[-1.0, 0.0])
    return deck


@pytest.mark.parametrize("model", MODELS)
def test_sand_at_rest_in_a_box_stays_at_rest(model, workdir):
    """Geostatic sand in a box: it must not move (free fall would reach 1 m/s
    and 5 cm in 0.1 s), keep its stress, and never enter a wall."""
    res = pysph_f.run(_box_deck(model), progress=False)
    fr = res.frame(-1)
    sand = fr["wall"] == 0
    vmax = np.abs(fr["v"][sand]).max()
    assert vmax < 0.01 * G * 0.1, vmax
    moved = np.abs(fr["x"][sand] - res.frame(0)["x"][sand]).max()
    assert moved < 0.1 * 0.01, moved
    d = res.diagnostics
    assert d["wall_crossed"].max() == 0
    # the stress at the bottom row still carries the column's weight
    z = fr["x"][sand, 1]
    bottom = z < z.min() + 1e-9
    szz = fr["sigma"][sand][bottom, 2].mean()
    depth = 0.1 - z[bottom].mean()
    assert -szz == pytest.approx(RHO_SAND * G * depth, rel=0.05)
    assert np.isfinite(fr["sigma"]).all()


@pytest.mark.parametrize("model", MODELS)
def test_settled_confined_column_is_geostatic(model, workdir):
    """Issue 4 acceptance, coarse: sigma_zz within 5% of rho g depth and
    sigma_xx/sigma_zz within 10% of K0 (row means below the top two rows)."""
    deck = sand_collapse_deck(model, 0.005, t_end=0.004, settle_time=0.02, remove_plates=False, threads=1)
    res = pysph_f.run(deck, progress=False)
    st = settled_stress(res, t=0.0)
    assert st["t"] == pytest.approx(0.0, abs=1e-12)
    assert st["sigma_zz_row_error"] < 0.05, st
    assert st["k0_row_error"] < 0.10, st
    assert res.diagnostics["wall_crossed"].max() == 0


@pytest.mark.parametrize("model, settle", [("drucker_prager", 0.03), ("hypoplastic", 0.1)])
def test_settle_brings_an_overloaded_column_to_geostatic(model, settle, workdir):
    """The test above starts from the geostatic state, which a solver that froze the stress
    would keep too. Here the column starts overloaded, its geostatic stress taken from a surface
    25 mm above its top (3 times rho g depth in the row below the top two): the settle must
    unload it to rho g depth (within 5 %, the acceptance's bound; vertical equilibrium holds
    whatever the model). Unloading sand does not return to K0, so K0 is not asserted here.
    The hypoplastic sand, soft where its stress is small, takes longer to settle."""
    deck = sand_collapse_deck(model, 0.005, t_end=0.004, settle_time=settle, remove_plates=False, threads=1)
    for k, region in enumerate(deck.groups("region")):
        if region.get("stress") == "geostatic":
            deck.set("region", "surface", 0.125, index=k)   # the column's top is at 0.1 m
    res = pysph_f.run(deck, progress=False)
    start = settled_stress(res, t=-settle)
    st = settled_stress(res, t=0.0)
    print(f"{model}: sigma_zz row error {start['sigma_zz_row_error']:.1%} at the start, "
          f"{st['sigma_zz_row_error']:.1%} after {settle:g} s of settling")
    assert start["sigma_zz_row_error"] > 1.0                # the start is far from it
    assert st["sigma_zz_row_error"] < 0.05, st
    assert res.diagnostics["wall_crossed"].max() == 0


def test_momentum_conserved_with_stress(workdir):
    """Two soil blocks of unequal size collide, no gravity, no walls: stress and
    viscous forces are pairwise antisymmetric, so momentum is conserved to round-off."""
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": 2e-3, "threads": 1, "max_steps": 60},
        "output": {"path": "blocks.h5", "interval": 1e-3, "progress": 0.0},
        "numerics": {"alpha": 1.0, "beta": 1.0},
        "material": {"name": "sand", "model": "drucker_prager", "preset": "sand"},
    })
    deck.add("region", lo=[0.0, 0.0], hi=[0.1, 0.05], material="sand", spacing=0.01, v=[2.0, 0.0], jitter=0.2)
    deck.add("region", lo=[0.1, 0.0], hi=[0.15, 0.05], material="sand", spacing=0.01, v=[-2.0, 0.5], jitter=0.2)
    res = pysph_f.run(deck, progress=False)
    d = res.diagnostics
    fr = res.frame(-1)
    assert np.abs(fr["sigma"]).max() > 1e3          # the collision did load the stress
    for name in ("momentum_x", "momentum_y"):        # in 2D the second column is the z component
        p = d[name]
        assert np.abs(p - p[0]).max() <= 1e-12 * np.abs(d["momentum_x"][0]), name



def _floor_deck(model: str, dx: float, t_end: float, lo, hi, floor_half: float, output: str, **region) -> pysph_f.Deck:
    w = 3 * dx
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "gravity": G, "threads": 1},
        "output": {"path": output, "interval": t_end / 8, "progress": 0.0},
        "numerics": {"alpha": 0.1, "beta": 1.0},
        "material": {"name": "sand", "model": model, "preset": "sand"},
    })
    deck.add("region", lo=lo, hi=hi, material="sand", spacing=dx, **region)
    deck.add("region", lo=[-floor_half - w, -w], hi=[floor_half + w, 0.0], material="sand", spacing=dx,
             wall="no_slip")
    return deck


def _bounded(res: Results) -> None:
    d = res.diagnostics
    fr = res.frame(-1)
    assert all(np.isfinite(fr[k]).all() for k in ("x", "v", "rho", "sigma"))
    assert d["wall_crossed"].max() == 0
    # total energy (kinetic + internal + potential - wall and damping work) stays within
    # 2% of the potential energy released: the run neither blew up nor lost energy silently
    released = d["potential"][0] - d["potential"].min()
    assert np.abs(d["total"] - d["total"][0]).max() <= 0.02 * max(released, 1e-12)


@pytest.mark.parametrize("model, igs_r", HARD, ids=HARD_IDS)
def test_hard_case_tall_column_collapses_to_rest(model, igs_r, workdir):
    """A column of aspect ratio 2 (0.05 m wide, 0.1 m high) released at once:
    it falls over and spreads symmetrically, with no NaN, no wall crossing, energy booked,
    and by 0.5 s it is at rest (kinetic energy below 1e-4 of its peak; measured 6.1e-5 for
    Drucker-Prager, 4.5e-6 with the intergranular strain). The paper's hypoplastic law creeps
    on its slopes (docs/validation_sand_collapse.md: its strength ratchets away under small
    strain cycles) and is only below 1e-3 (measured 1.5e-4)."""
    deck = _with_igs(sand_collapse_deck(model, 0.005, output="tall.h5", t_end=0.5, settle_time=0.02, width=0.05,
                                        height=0.1, threads=1), igs_r)
    res = pysph_f.run(deck, progress=False)
    _bounded(res)
    c = collapse_measures(res, -1, half_width=0.025)
    assert c.central_height < 0.09                      # the column did collapse
    assert c.runout_left > 0.02 and c.runout_right > 0.02
    # the scene is mirror-symmetric and so is the scheme: the sides agree to round-off
    assert c.runout_left == pytest.approx(c.runout_right, rel=1e-6)
    creeps = model == "hypoplastic" and igs_r == 0.0
    print(f"{model}, igs_r {igs_r:g}: kinetic energy / peak {kinetic_energy_ratio(res):.2e}, run-outs "
          f"{c.runout_left:.4f} / {c.runout_right:.4f} m, central height {c.central_height:.4f} m")
    assert kinetic_energy_ratio(res) < (1e-3 if creeps else 1e-4)


@pytest.mark.parametrize("igs_r", [0.0, 1e-4], ids=["law", "igs"])
def test_hard_case_hypoplastic_sand_thrown_and_landing(igs_r, workdir):
    """Stress-free hypoplastic sand thrown up at 1.5 m/s: in flight it sits at
    the isotropic floor (finite, no NaN); after landing it has stopped (under 0.1 m/s, from
    1.5; measured 0.03) and has re-stiffened: its lowest grains carry a vertical stress
    hundreds of times the 1 Pa floor, at least 0.3 of rho g times the block's 3 cm (measured
    0.36: the heap spreads to about a particle or two thick, and its lowest grains lie at
    its toes as well as under its middle). The same with the intergranular strain."""
    deck = _with_igs(_floor_deck("hypoplastic", 0.01, 0.8, lo=[-0.05, 0.05], hi=[0.05, 0.1], floor_half=0.3,
                                 output="thrown.h5", v=[0.0, 1.5]), igs_r)
    res = pysph_f.run(deck, progress=False)
    _bounded(res)
    d = res.diagnostics
    assert d["stress_floored"].max() > 0                # it did fly stress-free
    flight = res.frame(res.frame_at(0.1))
    assert np.abs(flight["sigma"][flight["wall"] == 0]).max() < 50.0
    fr = res.frame(-1)
    sand = fr["wall"] == 0
    z = fr["x"][sand, 1]
    assert z.min() < 0.01                               # landed
    assert np.abs(fr["v"][sand]).max() < 0.1            # and stopped
    bottom = z < z.min() + 0.005
    # the bottom row holds (most of) the weight above it: about rho g (height of the heap)
    weight = RHO_SAND * G * 0.03
    print(f"igs_r {igs_r:g}: largest speed {np.abs(fr['v'][sand]).max():.3f} m/s, lowest grains' "
          f"-sigma_zz {-fr['sigma'][sand][bottom, 2].mean():.0f} Pa = "
          f"{-fr['sigma'][sand][bottom, 2].mean() / weight:.2f} rho g 3 cm")
    assert -fr["sigma"][sand][bottom, 2].mean() > 0.3 * weight


@pytest.mark.parametrize("model, igs_r", HARD, ids=HARD_IDS)
def test_hard_case_fast_moving_wall(model, igs_r, workdir):
    """A plate driven at 3 m/s through a sand layer (faster than the hypoplastic
    wave speed near the surface): no particle enters the plate or the floor, no NaN,
    and the energy balance holds with the plate's work booked."""
    dx = 0.01
    deck = _with_igs(_floor_deck(model, dx, 0.05, lo=[-0.2, 0.0], hi=[0.2, 0.05], floor_half=0.3,
                                 output="plough.h5", stress="geostatic"), igs_r)
    deck.add("region", lo=[-0.2 - 3 * dx - 0.01, 0.01], hi=[-0.2 - 0.01, 0.1], material="sand", spacing=dx,
             wall="no_slip", wall_velocity=[3.0, 0.0])
    res = pysph_f.run(deck, progress=False)
    d = res.diagnostics
    fr = res.frame(-1)
    assert all(np.isfinite(fr[k]).all() for k in ("x", "v", "rho", "sigma"))
    assert d["wall_crossed"].max() == 0
    assert d["wall_work"][-1] > 0                       # the plate did work on the sand
    assert np.abs(d["total"] - d["total"][0]).max() <= 0.05 * d["wall_work"][-1]
