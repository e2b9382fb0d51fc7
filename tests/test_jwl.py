"""JWL products, the C4 preset, the CJ state and the programmed burn."""
import numpy as np
import pytest

import pysph_f
from pysph_f import _core
from pysph_f.cases import c4_slab_deck, detonation_front, front_rise, slab_summary
from pysph_f.jwl import C4, cj_state, hugoniot_pressure

api = _core.core_api


def fortran_jwl(rho, e, eos=C4):
    rho = np.ascontiguousarray(rho, float)
    e = np.ascontiguousarray(np.broadcast_to(e, rho.shape), float)
    return api.jwl_values(rho, e, eos.rho0, eos.A, eos.B, eos.R1, eos.R2, eos.w)


def test_pressure_matches_the_formula():
    rho = C4.rho0 * np.array([0.001, 0.3, 1.0, 1.352, 1.4])
    e = np.array([0.0, 1e6, C4.E0, 7.9e6, 2 * C4.E0])
    p, _ = fortran_jwl(rho, e)
    np.testing.assert_allclose(p, C4.pressure(rho, e), rtol=1e-13)


def test_sound_speed_matches_finite_differences_over_the_whole_range():
    """c^2 = dp/drho|_e + p/rho^2 dp/de|_rho against central differences, eta 0.001..1.4, e 0..2 E0."""
    eta = np.geomspace(1e-3, 1.4, 60)
    e = np.linspace(0.0, 2 * C4.E0, 25)
    E, H = np.meshgrid(e, eta)
    rho = (H * C4.rho0).ravel()
    ee = E.ravel()
    p, c2 = fortran_jwl(rho, ee)
    dr = 1e-6 * rho
    de = 1e-6 * C4.E0
    dpdr = (C4.pressure(rho + dr, ee) - C4.pressure(rho - dr, ee)) / (2 * dr)
    dpde = (C4.pressure(rho, ee + de) - C4.pressure(rho, ee - de)) / (2 * de)
    fd = dpdr + p / rho**2 * dpde
    scale = np.maximum(np.abs(fd), 1e-3 * np.abs(fd).max())
    assert np.max(np.abs(c2 - fd) / scale) < 1e-5
    # where the states are physical (burnt, e >= E0/2) c^2 is positive
    assert np.all(c2[ee >= 0.5 * C4.E0] > 0)


def test_cj_state_of_table_1():
    """PHYSICS.md: p_CJ = 28.0 GPa, rho_CJ = 2165 kg/m3 (eta 1.352), D = 8195 m/s."""
    cj = cj_state()
    assert cj.p == pytest.approx(28.0e9, rel=2e-3)
    assert cj.rho == pytest.approx(2165.0, rel=1e-3)
    assert cj.D == pytest.approx(8195.0, rel=2e-4)
    # it is on the Hugoniot and on the Rayleigh line, and D is the least speed there
    assert hugoniot_pressure(C4, cj.rho) == pytest.approx(cj.p, rel=1e-12)
    assert cj.p == pytest.approx(C4.rho0 * cj.D * cj.u, rel=1e-9)
    rho = np.linspace(1700, 3000, 500)
    speeds = np.sqrt(hugoniot_pressure(C4, rho) / (C4.rho0**2 * (1 / C4.rho0 - 1 / rho)))
    assert speeds.min() >= cj.D * (1 - 1e-9)


def test_isentrope_constant_labels_the_isentropes():
    """JWL.isentrope_constant C(rho, e): along e = isentrope_energy(C, rho), d(rho0 e)/dV = -p (V =
    rho0/rho), by central differences over the range a run visits; C grows with e at fixed rho; the
    Hugoniot's constant-volume point (rho0, E0) lies above the CJ state's isentrope (the Hugoniot's
    least entropy), 1.25 times its C for Table 1."""
    cj = cj_state(C4)
    c_cj = C4.isentrope_constant(cj.rho, cj.e)
    for rho in C4.rho0 * np.array([0.002, 0.05, 0.4, 1.0, 1.35]):
        for e in (0.5e6, 3.0e6, 8.0e6):
            C = C4.isentrope_constant(rho, e)
            assert C4.isentrope_energy(C, rho) == pytest.approx(e, rel=1e-12)
            V, dV = C4.rho0 / rho, 1e-4 * C4.rho0 / rho
            dE = C4.rho0 * (C4.isentrope_energy(C, C4.rho0 / (V + dV)) - C4.isentrope_energy(C, C4.rho0 / (V - dV)))
            assert -dE / (2 * dV) == pytest.approx(C4.pressure(rho, e), rel=1e-6)
            assert C4.isentrope_constant(rho, 1.01 * e) > C
    assert C4.isentrope_constant(C4.rho0, C4.E0) / c_cj == pytest.approx(1.25, abs=0.005)


def test_c4_preset_and_overrides(workdir):
    text = """&run dim = 1, t_end = 1e-6 /
&material name = 'C4', model = 'jwl', d = 8000 /
&region lo = 0, hi = 0.01, material = 'C4', spacing = 1e-4 /
&detonation points = 0.0 /
"""
    (workdir / "c4.nml").write_text(text)
    assert pysph_f.Deck.load(workdir / "c4.nml").check() == 100
    bad = text.replace("d = 8000", "d = -1")
    (workdir / "bad.nml").write_text(bad)
    proc = pysph_f.run_sphf(workdir / "bad.nml")
    assert proc.returncode == 2 and "&material #1 (C4): d" in proc.stderr
    for change, words in [("points = 0.0", "points = 0.5"), ("&detonation points = 0.0 /\n", "")]:
        (workdir / "bad.nml").write_text(text.replace(change, words))
        proc = pysph_f.run_sphf(workdir / "bad.nml")
        assert proc.returncode == 2 and "&detonation" in proc.stderr, proc.stderr
    (workdir / "bad.nml").write_text(text.replace("model = 'jwl'", "model = 'jwl', preset = 'TNT'"))
    proc = pysph_f.run_sphf(workdir / "bad.nml")
    assert proc.returncode == 2 and "preset" in proc.stderr


@pytest.fixture(scope="module")
def slab(tmp_path_factory):
    """The paper's slab at its own resolution (2000 particles, KGC and beta burn on): about 10 s."""
    work = tmp_path_factory.mktemp("slab")
    return pysph_f.run(c4_slab_deck(2000, output=str(work / "slab.h5"), frames=12), progress=False)


def test_slab_peak_pressure_near_cj(slab):
    """Measured: 27.0 GPa at 2000 particles, 3.7 % under p_CJ, approaching it from
    below as the resolution grows (0.7 % at 8000). The issue's 3 % at 2000 particles
    is asserted, and not yet met, in the validation test below; this bound still
    catches a missing KGC (14 % low) or the runaway front spike (+50 %)."""
    peak = slab.diagnostics["max_pressure"].max()
    assert peak == pytest.approx(cj_state().p, rel=0.05)


def test_beta_burn_lights_compressed_explosive_early(slab, workdir):
    """With the beta burn some particles light by compression before their
    programmed time (t0 + |x0|/D); without it none do."""
    def early(res):
        x0 = res.frame(0)["x"][:, 0]
        counts = []
        for k in range(1, res.nframes):
            fr = res.frame(k)
            counts.append(np.count_nonzero((fr["lit"] == 1) & (np.abs(x0) / C4.D > fr["t"])))
        return np.array(counts)
    assert np.all(early(slab) > 0)
    plain = pysph_f.run(c4_slab_deck(500, output="plain.h5", beta_burn=False), progress=False)
    assert np.all(early(plain) == 0)


def test_slab_front_moves_at_d_and_energy_balances(slab):
    f = detonation_front(slab)
    late = f["t"] > 4e-6
    speed = np.polyfit(f["t"][late], f["x"][late], 1)[0]
    assert speed == pytest.approx(C4.D, rel=0.01)
    d = slab.diagnostics
    released = d["chemical"][-1]
    last = slab.frame(-1)
    assert released == pytest.approx(np.sum(last["m"][last["lit"] == 1]) * C4.E0, rel=1e-12)
    # the issue asks for 1 %; the leapfrog's error at this step is 1.8e-5 (the test below)
    assert np.max(np.abs(d["kinetic"] + d["internal"] - d["chemical"])) < 1e-4 * released
    assert np.all(d["pressure_floor"] == 0) and np.all(d["sound_floor"] == 0)
    assert np.all(d["kgc_fallback"] == 0)
    for k in range(slab.nframes):
        fr = slab.frame(k)
        assert np.all(np.isfinite(fr["p"])) and np.all(fr["rho"] > 0)
        assert np.all(fr["p"][fr["lit"] == 0] == 0)        # unlit explosive carries no pressure


def test_slab_peak_is_converged_in_the_time_step(slab, workdir):
    """The 3.7 % deficit at 2000 particles is the spacing's, not the step's: at half the
    Courant number (0.1) the peak is the same within 0.1 % (measured 0.02 %), and the
    energy balance's error, the leapfrog's, falls by about the square of the step's ratio
    (measured 1.8e-5 to 4.1e-6: a first-order scheme would halve it only)."""
    half = c4_slab_deck(2000, output="slab_half_step.h5", frames=12)
    half.set("run", "cfl", 0.1)
    res = pysph_f.run(half, progress=False)
    assert int(res.attrs["steps"]) > 1.9 * int(slab.attrs["steps"])
    assert res.diagnostics["max_pressure"].max() == pytest.approx(slab.diagnostics["max_pressure"].max(), rel=1e-3)
    ratio = slab_summary(slab)["energy_error"] / slab_summary(res)["energy_error"]
    assert 3.0 < ratio < 6.0, ratio


def test_without_kgc_the_front_settles_14_percent_low(workdir):
    """The cubic spline's lattice moment is 1.2 % off at h = 1.5 dx in 1D; the CJ
    point is a tangency, so that small error moves the front state far down the
    Hugoniot. This pins the mechanism: if it stops holding, the case notes are stale."""
    res = pysph_f.run(c4_slab_deck(1000, output="nokgc.h5", kgc=False, beta_burn=False), progress=False)
    assert 0.80 * cj_state().p < res.diagnostics["max_pressure"].max() < 0.92 * cj_state().p


def test_front_rise_runs_from_the_peak_to_the_foot():
    """A triangular front on the right half (peak 0.8 at x = 0.3, linear to 0 at
    x = 0.52) and a higher pressure on the left half, which it must ignore: 10 % of
    the peak is passed at x = 0.498, so the first grid point below it is 0.50."""
    x = np.linspace(-1.0, 1.0, 201)
    p = np.where(x <= 0.3, 0.5 + x, np.clip(0.8 * (0.52 - x) / 0.22, 0.0, None))
    p[x < 0] = 5.0
    assert p[x > 0].max() == pytest.approx(0.8)
    assert front_rise(x, p) == pytest.approx(0.50 - 0.3)
    assert front_rise(x[::-1], p[::-1]) == pytest.approx(0.50 - 0.3)      # order does not matter
    with pytest.raises(ValueError, match="falls below"):
        front_rise(x, np.where(x > 0, 1.0, 0.0))


@pytest.mark.validation
@pytest.mark.parametrize("particles", [250, 500, 1000, 2000, 4000, 8000])
@pytest.mark.parametrize("ramp", [0.0, 2.0])
def test_slab_resolution_study(particles, ramp, workdir):
    """The issue's acceptance. Not met yet at 2000 particles (3.7 % under p_CJ)."""
    res = pysph_f.run(c4_slab_deck(particles, output="slab.h5", ramp=ramp, frames=12), progress=False)
    s = slab_summary(res)
    assert s["finite"] and s["min_rho"] > 0 and s["pressure_floor"] == 0 and s["sound_floor"] == 0
    assert s["energy_error"] < 0.01
    if particles >= 2000:
        assert s["peak"] == pytest.approx(cj_state().p, rel=0.03)
        assert s["speed"] == pytest.approx(C4.D, rel=0.01)


@pytest.mark.parametrize("shape", ["plane", "points"])
def test_lighting_follows_the_initiation_geometry(shape, workdir):
    """Each particle lights when t0 + (distance to the plane, or to the nearest
    point)/D has passed, and not before (no beta burn here)."""
    t0 = 2e-7
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": 1.5e-6},
        "output": {"path": "init.h5", "interval": 5e-7, "progress": 0},
        "numerics": {"alpha": 1.0, "beta": 10.0},
        "material": {"name": "C4", "model": "jwl"},
        "region": [{"lo": [0.0, 0.0], "hi": [0.012, 0.006], "material": "C4", "spacing": 5e-4}],
    })
    if shape == "plane":
        deck.add("detonation", shape="plane", points=[0.0, 0.0], normal=[1.0, 0.0], time=t0)
        dist = lambda x: np.abs(x[:, 0])                                          # noqa: E731
    else:
        pts = np.array([[0.003, 0.003], [0.011, 0.001]])
        deck.add("detonation", shape="point", points=pts.ravel().tolist(), time=t0)
        dist = lambda x: np.min(np.linalg.norm(x[:, None, :] - pts[None], axis=2), axis=1)  # noqa: E731
    res = pysph_f.run(deck, progress=False)
    t_light = t0 + dist(res.frame(0)["x"]) / C4.D
    for k in range(res.nframes):
        fr = res.frame(k)
        np.testing.assert_array_equal(fr["lit"] == 1, t_light <= fr["t"])
    assert res.diagnostics["chemical"][-1] == pytest.approx(np.sum(fr["m"][fr["lit"] == 1]) * C4.E0, rel=1e-12)
