"""The hypoplastic sand's intergranular strain (Niemunis and Herle 1997; beyond the
paper, &material igs_r > 0): point by point against the paper's law it extends, then
in the solver (deck checks, restart, threads)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import pysph_f
from case_scripts import load_case_script
from pysph_f import soil
from pysph_f.sand import sand_collapse_deck

LAW = soil.Hypoplastic()
IGS = soil.Hypoplastic(igs_r=1e-4)
P0 = 100e3
RNG_SEED = 20261218


def _slope_point():
    """cases/sand_collapse/cyclic_point.py's slope-like state and its cycles."""
    mod, _ = load_case_script("sand_collapse", "cyclic_point")
    sigma0 = np.array([mod.K0 * mod.SIGMA_ZZ, mod.K0 * mod.SIGMA_ZZ, mod.SIGMA_ZZ, 0.0, 0.0,
                       mod.SHEAR * abs(mod.SIGMA_ZZ)])
    return mod, sigma0


def _p(s):
    return -(s[..., 0] + s[..., 1] + s[..., 2]) / 3


def test_small_strain_cycles_no_longer_ratchet():
    """Shear cycles of 1e-5 with zero mean: the paper's law loses a fifth of its mean
    stress in 100 cycles, the law with the intergranular strain (R = 1e-4) keeps it
    and its shear stress within 0.5 %. Ratcheting is what keeps the hypoplastic pile
    creeping (docs/validation_sand_collapse.md)."""
    mod, sigma0 = _slope_point()
    law = soil.drive(LAW, sigma0, mod.cycles(1e-5)).sigma
    igs = soil.drive(IGS, sigma0, mod.cycles(1e-5)).sigma
    assert _p(law)[-1] < 0.85 * _p(law)[0]
    assert abs(_p(igs)[-1] / _p(igs)[0] - 1) < 5e-3
    assert abs(igs[-1, 5] / sigma0[5] - 1) < 5e-3


def test_cycles_larger_than_r_still_ratchet_less():
    """At 1e-4, the size R itself, the memory is used up each cycle: the point still
    ratchets, but less than the paper's law (which loses nine tenths of its mean stress)."""
    mod, sigma0 = _slope_point()
    law = soil.drive(LAW, sigma0, mod.cycles(1e-4)).sigma
    igs = soil.drive(IGS, sigma0, mod.cycles(1e-4)).sigma
    assert _p(law)[-1] < 0.2 * _p(law)[0]
    assert _p(igs)[-1] > 0.9 * _p(igs)[0]


def test_a_reversal_is_m_r_times_stiffer_than_the_law():
    """After a monotonic pure shear (no spin; the intergranular strain grows parallel
    to the strain rate), the first step of the reversed shear has exactly the rate
    m_R L:epsdot, L:epsdot the part of the law odd in epsdot: (r(+D) - r(-D))/2."""
    e = 1e-5
    steps = 200                                   # 2e-3 of strain: 20 R, the memory is full
    forward = np.zeros((steps, 3, 3))
    forward[:, 0, 2] = forward[:, 2, 0] = e
    sigma0 = np.array([-0.5 * P0, -0.5 * P0, -P0, 0.0, 0.0, 0.0])
    s = soil.drive(IGS, sigma0, forward).sigma[-1]
    back = -forward[:1]
    rev = soil.drive(IGS, sigma0, np.concatenate([forward, back]))   # the same path, then one reversed step
    assert np.array_equal(rev.sigma[steps], s)
    d_igs = rev.sigma[-1] - rev.sigma[-2]
    plus = soil.stress_rate(LAW, s[None], forward[:1])[0]
    minus = soil.stress_rate(LAW, s[None], back)[0]
    linear = 0.5 * (minus - plus)                 # L:(-D)
    assert np.allclose(d_igs, IGS.igs_m_r * linear, rtol=1e-9, atol=1e-12 * P0)
    # and the law alone, reversed, is much softer in shear: L:(-D) + N |D|
    assert abs(minus[4]) < 0.5 * abs(d_igs[4])


def test_a_monotonic_path_ends_on_the_law_it_extends():
    """Triaxial compression to 20 %: once the memory is full the response is the
    paper's law, so the peak friction angle (30.0 deg, test_soil_point) is the law's
    within 0.1 deg and the stress at the end within 1 %."""
    law = soil.triaxial(LAW, P0, 0.2, 4000)
    igs = soil.triaxial(IGS, P0, 0.2, 4000)
    phi = [soil.friction_angle(-p.sigma[:, 2], -p.sigma[:, 0]).max() for p in (law, igs)]
    assert phi[1] == pytest.approx(phi[0], abs=0.1)
    assert np.allclose(igs.sigma[-1], law.sigma[-1], rtol=0.01, atol=1e-3 * P0)
    # at the start it is stiffer: the first 1e-4 of axial strain takes more deviator
    k = int(round(1e-4 / 0.2 * 4000))
    q = lambda p: p.sigma[k, 0] - p.sigma[k, 2]   # noqa: E731
    assert q(igs) > 1.5 * q(law)


def test_rigid_rotation_rotates_the_stress_with_the_intergranular_strain():
    path, exact = soil.rigid_rotation(IGS, soil.isotropic(P0) + [0, 0, -0.5 * P0, 0.1 * P0, 0, 0],
                                      math.pi / 2, 2000, axis=(1.0, 2.0, 3.0))
    assert np.abs(path.sigma - exact).max() / P0 < 1e-3


def test_intergranular_strain_rates_rotate_and_stay_within_r():
    """The intergranular strain's own rate: under a rigid spin it rotates (the
    Jaumann terms alone); on a monotonic path its size grows to R and stops."""
    rng = np.random.default_rng(RNG_SEED)
    n = 200
    sigma = np.hstack([-P0 * (1 + rng.random((n, 3))), 0.05 * P0 * rng.standard_normal((n, 3))])
    delta = 1e-4 * rng.standard_normal((n, 6)) / 3
    spin = rng.standard_normal((n, 3, 3))
    spin = spin - spin.transpose(0, 2, 1)
    _, dd = soil.igs_stress_rate(IGS, sigma, delta, spin)
    assert np.allclose(dd, soil.jaumann_terms(delta, spin), rtol=1e-12, atol=1e-20)
    d = np.zeros(6)
    g = np.zeros((1, 3, 3))
    g[0, 2, 2] = -1e-6
    for _ in range(2000):
        _, dd = soil.igs_stress_rate(IGS, soil.isotropic(P0)[None], d[None], g)
        d = d + dd[0]
    size = math.sqrt(np.sum(d**2 * [1, 1, 1, 2, 2, 2]))
    assert 0.9 * IGS.igs_r < size <= IGS.igs_r * (1 + 1e-9)


def test_wave_speed_bounds_every_plane_wave_with_any_memory():
    """rho c^2 >= m.(dsigma/dt n) for grad v = +-m n^T, random unit m, n, random states
    and random intergranular strains (|delta| <= R): the bound with its factor on
    c1..c3 (sph_hypoplastic's hypo_igs_wave_factor, 7.2 with the defaults) holds.
    A reversal attains m_R = 5 of it, so the worst wave is more than half the bound."""
    rng = np.random.default_rng(RNG_SEED)
    n = 20000
    sigma = np.hstack([-P0 * (0.2 + rng.random((n, 3))), 0.1 * P0 * rng.standard_normal((n, 3))])
    delta = rng.standard_normal((n, 6))
    delta *= (IGS.igs_r * rng.random(n) / np.sqrt(np.sum(delta**2 * [1, 1, 1, 2, 2, 2], axis=1)))[:, None]
    mm = rng.standard_normal((n, 3))
    mm /= np.linalg.norm(mm, axis=1)[:, None]
    nn = rng.standard_normal((n, 3))
    nn /= np.linalg.norm(nn, axis=1)[:, None]
    L = mm[:, :, None] * nn[:, None, :]
    c = soil.wave_speed(IGS, sigma)
    assert (c > soil.wave_speed(LAW, sigma)).all()
    worst = 0.0
    for sign in (1.0, -1.0):
        r, _ = soil.igs_stress_rate(IGS, sigma, delta, sign * L)
        stiff = sign * np.einsum("ia,iab,ib->i", mm, soil.to_matrix(r), nn)
        worst = max(worst, (stiff / (IGS.rho0 * c**2)).max())
    assert 0.5 < worst <= 1.0


@pytest.mark.parametrize("kwargs, field", [({"igs_r": -1e-4}, "igs_r"), ({"igs_r": 1e-4, "igs_m_t": 0.5}, "igs_m_t"),
                                           ({"igs_r": 1e-4, "igs_m_r": 1.5}, "igs_m_r"),
                                           ({"igs_r": 1e-4, "igs_chi": 0.0}, "igs_chi"),
                                           ({"igs_r": 1e-4, "igs_beta_r": -1.0}, "igs_beta_r")])
def test_parameter_errors_name_the_field(kwargs, field):
    with pytest.raises(soil.SoilError, match=field):
        soil.Hypoplastic(**kwargs)


def test_the_point_routines_without_its_state_refuse_it():
    with pytest.raises(soil.SoilError, match="igs_stress_rate"):
        soil.stress_rate(IGS, soil.isotropic(P0)[None], np.zeros((1, 3, 3)))
    with pytest.raises(soil.SoilError, match="igs_r = 0"):
        soil.advance(IGS, soil.isotropic(P0)[None], soil.isotropic(P0)[None], np.zeros((1, 3, 3)), 1e-6)


# ----------------------------------------------------------------------------- the solver

def _collapse(output: str, threads: int = 1) -> pysph_f.Deck:
    deck = sand_collapse_deck("hypoplastic", 0.01, output=output, t_end=0.03, settle_time=0.01, frames=6,
                              threads=threads)
    deck.set("material", "igs_r", 1e-4)
    return deck


@pytest.mark.parametrize("keys, message", [
    ({"model": "drucker_prager", "igs_r": 1e-4}, "igs_r"),
    ({"igs_m_r": 4.0}, "without igs_r"),
    ({"igs_r": 1e-4, "igs_m_r": 1.5}, "igs_m_r"),
    ({"igs_r": 0.5}, "igs_r"),
])
def test_the_deck_checks_its_keys(keys, message, tmp_path):
    deck = sand_collapse_deck("hypoplastic", 0.01, output=str(tmp_path / "x.h5"))
    for key, value in keys.items():
        deck.set("material", key, value)
    with pytest.raises(pysph_f.DeckError, match=message):
        deck.check()


def test_the_deck_refuses_stress_substeps_with_it(tmp_path):
    deck = _collapse(str(tmp_path / "x.h5"))
    assert deck.check() > 0
    deck.set("numerics", "stress_substeps", True)
    with pytest.raises(pysph_f.DeckError, match="stress_substeps"):
        deck.check()


def test_the_collapse_with_it_is_the_same_on_1_and_2_threads_and_restarts_bitwise(tmp_path, monkeypatch):
    """The 10 mm column through its settle phase and the first 30 ms after the plates
    go: 1 and 2 threads agree bitwise, and a run stopped and restarted from its
    checkpoint is the uninterrupted one (the intergranular strain is checkpointed).
    Its memory changed the run: the stresses differ from the paper's law's."""
    monkeypatch.chdir(tmp_path)
    runs = {}
    for threads in (1, 2):
        _collapse(f"t{threads}.h5", threads).save(f"t{threads}.nml")
        proc = pysph_f.run_sphf(f"t{threads}.nml")
        assert proc.returncode == 0, proc.stderr
        runs[threads] = pysph_f.Results(f"t{threads}.h5")
    last = runs[1].nframes - 1
    a, b = runs[1].frame(last), runs[2].frame(last)
    for key in ("x", "v", "rho", "sigma"):
        assert np.array_equal(a[key], b[key]), key
    law = sand_collapse_deck("hypoplastic", 0.01, output="law.h5", t_end=0.03, settle_time=0.01, frames=6,
                             threads=1)
    law.save("law.nml")
    assert pysph_f.run_sphf("law.nml").returncode == 0
    c = pysph_f.Results("law.h5").frame(last)
    assert not np.allclose(a["sigma"], c["sigma"], rtol=1e-3, atol=1e-3)
    # stopped after a third of the steps, then continued from the checkpoint
    deck = _collapse("stop.h5")
    steps = int(runs[1].attrs["steps"])
    deck.set("run", "max_steps", steps // 3)
    deck.save("stop.nml")
    proc = pysph_f.run_sphf("stop.nml")
    assert proc.returncode == 0, proc.stderr
    pysph_f.restart("stop.h5", progress=False, deck=_collapse("stop.h5"))
    d = pysph_f.Results("stop.h5").frame(last)
    for key in ("x", "v", "rho", "sigma"):
        assert np.array_equal(a[key], d[key]), key
