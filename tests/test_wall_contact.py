"""The wall contact (&numerics wall_contact, sph_walls.walls_contact).

The dummies repel material through its stress. Hypoplastic grains whose stress
has gone to the floor carry none, so at the toe of a collapse they crept into
the floor and fell through it (32 crossings in the 2 mm collapse before the
contact existed). The contact puts a particle whose centre has reached the
first dummy layer back there with an inelastic, Coulomb-frictional impulse.
"""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f import _core
from pysph_f.deck import Deck

TAN30 = np.tan(np.radians(30.0))


def impulse(normal, v, mu, vw=None):
    v = np.array(v, dtype=float)
    normal = np.asarray(normal, dtype=float)
    vw = np.zeros_like(v) if vw is None else np.asarray(vw, dtype=float)
    _core.core_api.wall_contact_impulse(normal, vw, mu, v)
    return v


@pytest.mark.parametrize("normal, v, mu, vw, expected", [
    # into a floor, frictionless: the normal part goes, the sliding stays
    ([0, 0, 1], [0.7, -0.2, -3.0], 0.0, None, [0.7, -0.2, 0.0]),
    # with friction: sliding cut by mu |v_n| along its own direction
    ([0, 1], [1.0, -2.0], 0.3, None, [0.4, 0.0]),
    # friction that exceeds the sliding stops it, and never reverses it
    ([0, 1], [0.5, -2.0], 0.3, None, [0.0, 0.0]),
    # leaving the wall: untouched
    ([0, 1], [1.0, 0.5], 0.3, None, [1.0, 0.5]),
    # a side wall (normal -x) moving at -1 m/s into the particle at rest: it takes the wall's normal speed
    ([-1, 0], [0.0, 0.0], 0.0, [-1.0, 0.0], [-1.0, 0.0]),
    # a particle faster than a receding wall keeps its speed (relative velocity leaves the wall)
    ([0, 1], [0.0, 2.0], 0.5, [0.0, 1.0], [0.0, 2.0]),
])
def test_contact_impulse(normal, v, mu, vw, expected):
    np.testing.assert_allclose(impulse(normal, v, mu, vw), expected, atol=1e-15)


def test_contact_impulse_is_coulomb_for_any_direction():
    """Oblique normal and sliding: the normal velocity relative to the wall goes
    to 0 and the tangential one keeps its direction, shortened by mu |v_n|."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        vw = rng.normal(size=3)
        v = vw + rng.normal(size=3)
        vn = (v - vw) @ n
        mu = rng.uniform(0, 1)
        out = impulse(n, v, mu, vw)
        if vn >= 0:
            np.testing.assert_array_equal(out, v)
            continue
        t_in = (v - vw) - vn * n
        t_out = out - vw
        assert abs(t_out @ n) < 1e-12
        expected = max(0.0, np.linalg.norm(t_in) - mu * abs(vn))
        assert np.linalg.norm(t_out) == pytest.approx(expected, abs=1e-12)
        if expected > 0:
            np.testing.assert_allclose(t_out / np.linalg.norm(t_out), t_in / np.linalg.norm(t_in), atol=1e-12)


def sliding_layer(tmp_path, contact: str, t_end: float = 0.1):
    """Two rows of stress-free hypoplastic sand sliding at 0.5 m/s on a no-slip
    floor: the state of the toe of a collapse."""
    dx = 0.002
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "gravity": 9.81, "threads": 1},
        "output": {"path": str(tmp_path / f"{contact}.h5"), "interval": t_end / 5, "progress": 0.0},
        "numerics": {"alpha": 0.1, "beta": 1.0, "wall_contact": contact},
        "material": {"name": "sand", "model": "hypoplastic", "preset": "sand"}})
    deck.add("region", lo=[-0.02, 0.0], hi=[0.02, 2 * dx], material="sand", spacing=dx, v=[0.5, 0.0])
    deck.add("region", lo=[-0.1, -3 * dx], hi=[0.1, 0.0], material="sand", spacing=dx, wall="no_slip")
    return pysph_f.run(deck, progress=False)


def test_stress_free_sand_falls_through_the_dummies_alone_and_not_with_the_contact(tmp_path):
    bare = sliding_layer(tmp_path, "none").diagnostics
    slip = sliding_layer(tmp_path, "frictionless").diagnostics
    rough = sliding_layer(tmp_path, "friction").diagnostics
    # the failure the contact mends (measured: 20 of 40 grains through the floor by 0.1 s)
    assert bare["wall_crossed"].max() >= 5
    assert bare["wall_contacts"].max() == 0 and bare["contact_work"][-1] == 0
    for d in (slip, rough):
        assert d["wall_crossed"].max() == 0
        # nothing ends a step deeper than the first dummy layer's centres (half a spacing)
        assert d["wall_depth"].max() <= 0.5 + 1e-9
        assert d["wall_contacts"].sum() > 100
    # friction takes more of the sliding energy than the frictionless contact
    # (measured contact work: -9.4e-4 J against -3.3e-4 J, of the layer's 0.042 J)
    assert rough["contact_work"][-1] < slip["contact_work"][-1] < 0
    # the energy the contact takes is booked: the balance holds with it and not without it
    # (measured: 8.8e-5 with it, 1.9e-2 without)
    assert np.abs(rough["energy_error"]).max() < 1e-3
    scale = np.maximum(np.abs(rough["total"][0]), rough["kinetic"] + rough["internal"])
    unbooked = (rough["total"] + rough["contact_work"] - rough["total"][0]) / scale
    assert np.abs(unbooked).max() > 10 * np.abs(rough["energy_error"]).max()


def test_the_active_set_keeps_watching_sleepers_inside_a_wall(tmp_path):
    """The walls' watch leaves out the frozen sleepers only where one look finds them all
    clear of every wall (sph_walls.walls_clear_of). A bed at rest whose lowest row sits a
    fraction of a spacing inside the floor sleeps from the first step on; the deepest
    penetration of the diagnostics must stay that fraction in every step (a watch that skipped
    the sleepers would report 0 from their second step asleep), with nothing flagged as crossed."""
    dx = 0.004
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": 2.0e-4, "gravity": 0.0, "threads": 1, "dt": 1.0e-5},
        "output": {"path": str(tmp_path / "bed.h5"), "interval": 1.0e-4, "progress": 0.0},
        "numerics": {"alpha": 0.1, "beta": 1.0, "wall_contact": "friction", "active_set": True},
        "material": {"name": "sand", "model": "drucker_prager", "preset": "sand"}})
    # the floor's box reaches 0.7 spacings into the bed's (cut = T: the bed takes that part of it)
    deck.add("region", lo=[-0.04, -3 * dx], hi=[0.04, 0.0], material="sand", spacing=dx, wall="no_slip")
    deck.add("region", lo=[-0.02, -0.7 * dx], hi=[0.02, 4 * dx], material="sand", spacing=dx, cut=True)
    res = pysph_f.run(deck, progress=False)
    d = res.diagnostics
    frame = res.frame(-1)
    bed = frame["wall"] == 0
    inside = -frame["x"][bed, 1].min() / dx           # the lowest row's depth in the floor, in spacings
    assert 0.1 < inside < 0.5
    assert len(d["wall_depth"]) >= 10
    # every particle of the bed asleep from the first step on (and the floor's dummies with it)
    assert np.all(d["asleep"] == d["asleep"][0]) and d["asleep"][0] >= bed.sum()
    # (the first row is recorded before the first watch)
    np.testing.assert_allclose(d["wall_depth"][1:], inside, rtol=1e-9)
    assert d["wall_crossed"].max() == 0 and d["wall_contacts"].max() == 0
