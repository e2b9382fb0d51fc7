"""The sand collapse's acceptance (issue 4): the settled column is geostatic, the
collapse comes to rest (kinetic energy below 1e-4 of its peak, held for 0.05 s:
&run rest_fraction, rest_time), no particle crosses a wall, no NaN. The full
runs at the paper's 2 mm are behind the validation marker (hours on 2 cores);
the default suite runs both columns at 8 mm (in ad-hoc runs of the Drucker-Prager
deck at 10 and 12.5 mm it had not come to rest by 1.6 s). The hypoplastic slopes
creep for longer: at 8 mm that column passes under the threshold only at about
2 s, which is why the case's t_end is 3 s. Under it both piles still creep
(README, "Not yet right"): the test asserts the issue's figure, not stillness."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f.sand import (Collapse, _deposit_toe, collapse_measures, creep_between, kinetic_energy_ratio,
                          mobilised_friction, sand_collapse_deck, surface_reach)

from case_scripts import load_case_script


def _case_runner():
    """The case script (cases/sand_collapse/run_sand_collapse.py), imported by path."""
    return load_case_script("sand_collapse", "run_sand_collapse")


def test_deposit_toe_leaves_out_grains_past_a_gap():
    """The deposit's toe: the farthest low particle reached from x = 0 without a
    gap wider than 3 dx (the kernel's support); a grain past a wider gap is left
    out, one past a narrower gap is not."""
    dx = 0.01
    x = np.array([0.001, 0.012, 0.025, 0.034, 0.065])     # the last one 3.1 dx past its neighbour
    low = np.ones(len(x), bool)
    assert _deposit_toe(x, low, dx) == 0.034
    assert _deposit_toe(np.append(x, 0.045), np.ones(6, bool), dx) == 0.065
    high = low.copy()
    high[3] = False                                       # the last grain of the deposit is not on the floor
    assert _deposit_toe(x, high, dx) == 0.025


def test_surface_reach_stops_at_the_first_thin_bin():
    """The reach of the sand thicker than a height walks out from x = 0 and stops at
    the first bin below it (or empty): a thicker heap beyond a thin stretch does
    not count. Bins of 1 cm, the column's edge at 0.2 m."""
    x = np.arange(-0.345, 0.35, 0.01)
    z = np.clip(0.1 - 0.25 * np.maximum(np.abs(x) - 0.1, 0.0), 0.0, None)   # 0.1 m flat top, slopes of 1:4
    z[np.abs(x) > 0.3] = np.nan                                             # nothing past 0.3 m
    z[(x > 0.25) & (x < 0.26)] = 0.001                                       # a thin spot on the right
    c = Collapse(0.0, 0.0, 0.0, 0.1, x, z)
    left, right = surface_reach(c, 0.05)
    assert left == pytest.approx(0.3 - 0.2)      # z >= 0.05 out to |x| = 0.3
    assert right == pytest.approx(0.25 - 0.2)    # stopped by the thin spot, not the thicker sand past it
    left, _ = surface_reach(c, 0.06)
    assert left == pytest.approx(0.26 - 0.2)     # z >= 0.06 out to |x| = 0.26
    assert surface_reach(c, 0.2) == (-0.2, -0.2)                                    # nothing that thick


def test_mobilised_friction_of_rotated_and_isotropic_stresses():
    """Principal in-plane stresses -3 and -1 (sigma1/sigma3 = 3, so sin phi = 1/2) give
    30 deg in any orientation in x-z, whatever the out-of-plane yy and the shears that
    leave the plane; an isotropic stress 0; a circle centred in tension NaN."""
    def rotated(theta: float, yy: float) -> list[float]:
        c, s = np.cos(theta), np.sin(theta)
        m = np.array([[c, -s], [s, c]]) @ np.diag([-3.0, -1.0]) @ np.array([[c, s], [-s, c]])
        return [m[0, 0], yy, m[1, 1], 0.7, -0.4, m[0, 1]]          # xx yy zz xy yz zx
    sig = np.array([rotated(0.0, -2.0), rotated(0.6, -5.0), rotated(2.1, 0.0),
                    [-2.0, -2.0, -2.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.5, 0.0, 0.0, 0.2]])
    phi = mobilised_friction(sig)
    assert phi[:3] == pytest.approx([30.0, 30.0, 30.0], abs=1e-9)
    assert phi[3] == 0.0 and np.isnan(phi[4])
    with pytest.raises(ValueError, match="xx yy zz xy yz zx"):
        mobilised_friction(np.zeros((3, 3)))


def test_creep_matches_grains_by_id_and_reads_the_band_only():
    """Two frames 0.5 s apart, the second's grains in another order: the grains
    with |x| >= 0.1 m move 1 mm away from x = 0 and 0.5 mm down, those of the
    middle stay, a wall dummy moves 1 m (and must be left out)."""
    x = np.array([[-0.15, 0.05], [-0.05, 0.08], [0.0, 0.09], [0.12, 0.06], [0.2, 0.01], [0.3, -0.004]])
    ids = np.arange(6)
    wall = np.array([0, 0, 0, 0, 0, 1])
    moved = x.copy()
    slope = np.abs(x[:, 0]) >= 0.1
    moved[slope, 0] += np.sign(x[slope, 0]) * 1e-3
    moved[slope, 1] -= 0.5e-3
    moved[5] += 1.0
    order = np.array([4, 2, 5, 0, 3, 1])
    first = {"t": 2.0, "id": ids, "x": x, "wall": wall, "m": np.ones(6)}
    second = {"t": 2.5, "id": ids[order], "x": moved[order], "wall": wall[order], "m": np.ones(6)}
    c = creep_between(first, second)
    assert c.band_grains == 3                              # the three sand grains past 0.1 m, not the dummy
    assert c.outward_speed == pytest.approx(2e-3)          # 1 mm in 0.5 s, away from the middle on both sides
    assert c.down_speed == pytest.approx(1e-3)
    assert c.mean_speed == pytest.approx(3 * np.hypot(1e-3, 0.5e-3) / 5 / 0.5)   # over the five sand grains
    assert creep_between(first, second, band=(0.0, 0.1)).outward_speed == 0.0     # the middle stays
    with pytest.raises(ValueError, match="later"):
        creep_between(second, first)


@pytest.mark.parametrize("model, igs_r", [("drucker_prager", None), ("hypoplastic", None), ("hypoplastic", 1e-4)],
                         ids=["drucker_prager", "hypoplastic", "hypoplastic_igs"])
def test_column_comes_to_rest_coarse(model, igs_r, tmp_path):
    """At 8 mm (650 grains, 2 threads, one to two minutes each) the case's deck
    stops at rest before its t_end: the kinetic energy has stayed below 1e-4 of
    its peak for 0.05 s (Drucker-Prager from about 0.6 s, hypoplastic about 2 s, with
    the intergranular strain, whose slopes do not ratchet, at 0.45 s: asserted before
    1 s). Symmetric run-out, no crossing, no NaN, energy booked."""
    mod, _ = _case_runner()
    deck = sand_collapse_deck(model, 0.008, output=str(tmp_path / "coarse.h5"), t_end=mod.T_END,
                              frames=int(round(mod.T_END / 0.05)), threads=2, rest_fraction=mod.REST_FRACTION,
                              rest_time=mod.REST_TIME)
    if igs_r is not None:
        deck.set("material", "igs_r", igs_r)
    res = pysph_f.run(deck, progress=False)
    d = res.diagnostics
    assert 0 < res.attrs["rest_since"] and d["t"][-1] < mod.T_END
    if igs_r is not None:
        assert res.attrs["rest_since"] < 1.0
    assert kinetic_energy_ratio(res) < mod.REST_FRACTION
    assert d["wall_crossed"].max() == 0
    assert np.abs(d["energy_error"]).max() < 1e-3
    fr = res.frame(-1)
    assert all(np.isfinite(fr[k]).all() for k in ("x", "v", "sigma"))
    c = collapse_measures(res, -1)
    assert c.runout_left > 0.1 and c.runout_left == pytest.approx(c.runout_right, rel=1e-6)
    # frictional sand: the middle of the pile keeps its height (8 mm: 0.100 m Drucker-Prager,
    # 0.096 hypoplastic) and the toe stops within the study's run-outs (0.12-0.31 m at 8-2 mm),
    # where a frictionless column would spread to the floor's ends, 0.5 m beyond its edges
    assert c.central_height > 0.09
    assert c.runout_left < 0.35


@pytest.mark.validation
@pytest.mark.parametrize("model, igs_r", [("drucker_prager", None), ("hypoplastic", None), ("hypoplastic", 1e-4)],
                         ids=["drucker_prager", "hypoplastic", "hypoplastic_igs"])
def test_collapse_acceptance_at_the_papers_resolution(model, igs_r):
    """dx = 2 mm (10,000 grains), run by the case script into its results/:
    settled sigma_zz within 5 % of rho g depth and sigma_xx/sigma_zz within 10 %
    of K0 below the top two rows; at rest before the case's t_end; no crossing, no NaN.
    hypoplastic_igs: the hypoplastic sand with the intergranular strain (R = 1e-4,
    beyond the paper), whose slopes do not ratchet."""
    mod, case = _case_runner()
    work, out = case / "work", case / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    row = mod.run_one(model, 2, 2, work, out, igs_r=igs_r)
    assert row["settled_sigma_zz_row_error"] < 0.05 and row["settled_k0_row_error"] < 0.10, row
    assert row["wall_crossed"] == 0 and not row["nan"]
    assert row["rest_since_s"] >= 0 and row["ke_end_over_peak"] < mod.REST_FRACTION, row
