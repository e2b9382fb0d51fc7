"""The Sod shock tube against its exact Riemann solution, in 1D and as a 3D tube."""
import numpy as np
import pytest

import pysph_f
from pysph_f.cases import observed_orders, sod_deck, sod_l1_errors
from pysph_f.riemann import SOD_LEFT, SOD_RIGHT, exact_riemann, star_state

# L1 errors measured at these resolutions, with about 25 % headroom: a scheme with
# a wrong sign, a lost factor or a missing term misses them by far more.
LIMITS_1D = {1 / 200: {"rho": 0.018, "v": 0.065, "p": 0.023},
             1 / 400: {"rho": 0.013, "v": 0.034, "p": 0.016},
             1 / 800: {"rho": 0.0102, "v": 0.019, "p": 0.012}}
LIMITS_3D = {0.02: {"rho": 0.020, "v": 0.055, "p": 0.027}}


def test_exact_solver_star_state():
    """Toro's Table 4.2, test 1: p* = 0.30313, u* = 0.92745."""
    p, u = star_state(SOD_LEFT, SOD_RIGHT, 1.4)
    assert abs(p - 0.30313) < 1e-5 and abs(u - 0.92745) < 1e-5
    s = exact_riemann(np.array([-0.3, 0.1, 0.3, 0.4]), 0.2, SOD_LEFT, SOD_RIGHT)
    np.testing.assert_allclose(s["rho"], [1.0, 0.42632, 0.26557, 0.125], atol=1e-5)


def run_sod(dim, dx, workdir, threads=2, changes=None):
    deck = sod_deck(dim, dx, output=str(workdir / f"sod{dim}_{dx:.5f}_{threads}.h5"), threads=threads)
    for (group, key), value in (changes or {}).items():
        deck.set(group, key, value)
    return pysph_f.run(deck, progress=False)


@pytest.fixture(scope="module")
def sod_1d(tmp_path_factory):
    work = tmp_path_factory.mktemp("sod1d")
    return {dx: run_sod(1, dx, work) for dx in LIMITS_1D}


@pytest.mark.parametrize("dx", list(LIMITS_1D))
def test_sod_1d_l1_errors(sod_1d, dx):
    err = sod_l1_errors(sod_1d[dx])
    for name, limit in LIMITS_1D[dx].items():
        assert err[name] < limit, f"L1({name}) = {err[name]:.4g} at dx = {dx}"


def test_sod_1d_converges(sod_1d):
    dxs = sorted(sod_1d, reverse=True)
    for name in ("rho", "v", "p"):
        e = np.array([sod_l1_errors(sod_1d[dx])[name] for dx in dxs])
        assert np.all(np.diff(e) < 0), f"L1({name}) does not fall with dx: {e}"
    ev = np.array([sod_l1_errors(sod_1d[dx])["v"] for dx in dxs])
    assert np.all(observed_orders(dxs, ev) > 0.6)


def test_sod_1d_conserves_energy_and_momentum(sod_1d):
    for res in sod_1d.values():
        d = res.diagnostics
        assert np.max(np.abs(d["energy_error"])) < 1e-4
        scale = np.sum(res.frame(-1)["m"]) * 1.0
        assert np.max(np.abs(d["momentum_x"])) < 1e-13 * scale
        assert res.times[-1] == pytest.approx(0.2, abs=1e-14)


def test_sod_3d_tube(workdir):
    res = run_sod(3, 0.02, workdir)
    err = sod_l1_errors(res)
    for name, limit in LIMITS_3D[0.02].items():
        assert err[name] < limit, f"L1({name}) = {err[name]:.4g}"
    fr = res.frame(-1)
    # the flow stays one-dimensional: the 2:1 lattice mismatch at the contact
    # stirs transverse velocities of about 0.1 % of the axial ones
    assert np.max(np.abs(fr["v"][:, 1:])) < 1e-2 * np.max(np.abs(fr["v"][:, 0]))
    d = res.diagnostics
    assert np.max(np.abs(d["energy_error"])) < 2e-4
    mom = np.abs(np.stack([d["momentum_x"], d["momentum_y"], d["momentum_z"]]))
    assert np.max(mom) < 1e-13 * np.sum(fr["m"])


@pytest.mark.parametrize("dim, dx, t_end", [(1, 1 / 400, 0.2), (3, 0.02, 0.06)])
def test_results_bitwise_identical_on_1_and_2_threads(dim, dx, t_end, workdir):
    one = run_sod(dim, dx, workdir, threads=1, changes={("run", "t_end"): t_end})
    two = run_sod(dim, dx, workdir, threads=2, changes={("run", "t_end"): t_end})
    assert int(one.attrs["threads"]) == 1 and int(two.attrs["threads"]) == 2
    for k in range(one.nframes):
        a, b = one.frame(k), two.frame(k)
        for name in ("x", "v", "rho", "p", "e", "h"):
            assert np.array_equal(a[name], b[name]), f"{name} differs in frame {k}"
    for name in ("t", "dt", "kinetic", "internal", "total"):
        assert np.array_equal(one.diagnostics[name], two.diagnostics[name])


def test_kgc_removes_the_plateau_bias(workdir):
    """Left of the contact the uncorrected scheme sits 2-3 % high in 1D, at every
    resolution (the cubic spline's 1.2 % lattice moment error at h = 1.5 dx); with
    KGC the plateau meets the exact star state."""
    from pysph_f.cases import sod_plateau
    plain = sod_plateau(run_sod(1, 1 / 1600, workdir))
    corrected = sod_plateau(run_sod(1, 1 / 1600, workdir, changes={("numerics", "kgc"): True}))
    assert plain["rho"] / plain["rho_exact"] - 1 > 0.015
    assert abs(corrected["rho"] / corrected["rho_exact"] - 1) < 0.005
    assert abs(corrected["p"] / corrected["p_exact"] - 1) < 0.005
