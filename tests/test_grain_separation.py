"""&numerics grain_separation: soil that has lost contact with the continuum
carries no stress.

Grains thrown off the 4 mm Drucker-Prager collapse kept the stress of their
landing, which nothing could relax (they had no neighbours to strain against),
and bounced on the floor's dummies, keeping the pile from coming to rest. The rule: a soil particle whose real neighbours of its material weigh,
as sum_j V_j W_ij, less than grain_separation times its own V_i W_ii is
stress-free (a hypoplastic one at its floor) while that lasts."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f.deck import Deck

DX = 0.004


def _grains(tmp_path, separation: float, model: str = "drucker_prager", count: int = 1, drop: float = 0.01,
            t_end: float = 0.3, rows: int = 1, stress: str = "none", spacing: float = DX) -> pysph_f.Results:
    """`count` x `rows` grains of Table 2 sand, `drop` above a no-slip floor, under gravity."""
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": t_end, "gravity": 9.81, "threads": 1},
        "output": {"path": str(tmp_path / f"{model}_{separation:g}_{count}x{rows}.h5"), "interval": t_end / 10,
                   "progress": 0.0},
        "numerics": {"alpha": 0.1, "beta": 1.0, "grain_separation": separation},
        "material": {"name": "sand", "model": model, "preset": "sand"}})
    deck.add("region", lo=[0.0, drop], hi=[count * spacing, drop + rows * spacing], material="sand", spacing=spacing,
             stress=stress)
    deck.add("region", lo=[-0.05, -3 * DX], hi=[0.05, 0.0], material="sand", spacing=DX, wall="no_slip")
    return pysph_f.run(deck, progress=False)


def test_a_lone_grain_keeps_a_stress_and_hovers_without_the_rule(tmp_path):
    """The failure: a Drucker-Prager grain dropped 1 cm keeps the stress of its
    landing and hovers on the dummies, more than two spacings above the floor."""
    res = _grains(tmp_path, 0.0)
    fr = res.frame(-1)
    grain = fr["wall"] == 0
    assert abs(fr["p"][grain][0]) > 1e3
    assert fr["x"][grain, 1][0] > 2 * DX
    assert res.diagnostics["separated"].max() == 0


def test_a_lone_grain_is_stress_free_and_lands(tmp_path):
    """With the rule the grain is separated at every step, its stress is exactly
    zero in every frame, and it comes down to rest on the floor: held by the
    wall contact with its centre half a spacing above the face (a loose grain of
    size dx), without crossing it."""
    res = _grains(tmp_path, 1.0, t_end=0.5)      # it sinks through the dummies' viscosity: down by 0.4 s
    d = res.diagnostics
    assert (d["separated"][1:] == 1).all()
    for k in range(1, res.nframes):
        fr = res.frame(k)
        assert (fr["sigma"][fr["wall"] == 0] == 0).all()
    fr = res.frame(-1)
    grain = fr["wall"] == 0
    assert fr["x"][grain, 1][0] == pytest.approx(0.5 * DX, abs=1e-12)
    assert d["wall_contacts"].sum() > 0 and d["wall_crossed"].max() == 0
    assert d["kinetic"][-1] < 1e-6 * d["kinetic"].max()


def test_a_lone_hypoplastic_grain_sits_at_its_floor(tmp_path):
    """A hypoplastic grain takes its isotropic floor (p_min = 1 Pa), not zero,
    so that it can re-stiffen; the wall contact holds it on the floor."""
    res = _grains(tmp_path, 1.0, model="hypoplastic", t_end=0.5)
    fr = res.frame(-1)
    grain = fr["wall"] == 0
    np.testing.assert_allclose(fr["sigma"][grain][0], [-1, -1, -1, 0, 0, 0])
    assert fr["x"][grain, 1][0] == pytest.approx(0.5 * DX, abs=1e-12)
    assert res.diagnostics["wall_crossed"].max() == 0
    assert res.diagnostics["wall_contacts"].sum() > 0


@pytest.mark.parametrize("separation, expected", [(1.0, 2), (0.5, 0)])
def test_the_threshold_counts_neighbours(separation, expected, tmp_path):
    """Two grains one spacing apart (in 2D at h = 1.5 dx the other weighs 0.83 of
    a grain's own kernel weight): separated at 1, not at 0.5."""
    d = _grains(tmp_path, separation, count=2, t_end=1e-3).diagnostics
    assert d["separated"][1] == expected


def test_bulk_sand_is_never_separated_and_runs_bitwise_as_without(tmp_path):
    """A 10 x 5 block of geostatic sand on the floor: no particle (corners
    included) is separated, and the run is bitwise the run without the rule."""
    runs = [_grains(tmp_path, s, count=10, rows=5, drop=0.0, t_end=0.02, stress="geostatic") for s in (0.0, 1.0)]
    assert runs[1].diagnostics["separated"].max() == 0
    for column in ("kinetic", "internal", "potential", "total"):
        assert np.array_equal(runs[0].diagnostics[column], runs[1].diagnostics[column]), column
    a, b = runs[0].frame(-1), runs[1].frame(-1)
    assert np.array_equal(a["sigma"], b["sigma"]) and np.array_equal(a["x"], b["x"])


@pytest.mark.parametrize("value", [-1.0, 11.0])
def test_deck_refuses_a_bad_threshold(value, tmp_path):
    with pytest.raises(pysph_f.DeckError, match="grain_separation"):
        _grains(tmp_path, value, t_end=1e-3)
