"""The 3D landmine (the paper's Sec. 5) at its coarsest: the 12.5 mm quarter with the
Drucker-Prager sand, to 0.18 ms (about a minute and a half on 2 cores; 9480 real particles,
about 210 steps). The case's own figures (both models, resolutions, quarter and full) are in the
README."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f.landmine import HYPO_P_MAX, TABLE3_TIMES, at_times, ejecta, landmine_deck

from case_scripts import load_case_script

DX = 0.0125


@pytest.fixture(scope="module")
def quarter_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("landmine") / "landmine_dp_q.h5"
    deck = landmine_deck("drucker_prager", DX, output=str(out), quarter=True, threads=2)
    regions = deck.regions()
    # sand beside the charge, the charge, the cover and the bed (quarter): 9472 sand particles in all
    assert [r["particles"] for r in regions[:4]] == [624, 8, 632, 8216]
    return pysph_f.run(deck, threads=2, progress=False)


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("landmine") / "landmine_dp_full.h5"
    deck = landmine_deck("drucker_prager", DX, output=str(out), quarter=False, threads=2)
    return pysph_f.run(deck, threads=2, progress=False)


@pytest.fixture(scope="module")
def active_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("landmine") / "landmine_dp_active.h5"
    deck = landmine_deck("drucker_prager", DX, output=str(out), quarter=True, threads=2, active_set=True)
    return pysph_f.run(deck, threads=2, progress=False)


@pytest.fixture(scope="module")
def late_run(tmp_path_factory):
    """Past Table 3 to 0.84 ms, the time of the paper's last pictures (about a minute on 2 cores)."""
    out = tmp_path_factory.mktemp("landmine") / "landmine_dp_late.h5"
    deck = landmine_deck("drucker_prager", DX, output=str(out), quarter=True, threads=2, active_set=True,
                         t_end=0.84e-3, frames=42)
    return pysph_f.run(deck, threads=2, progress=False)


def test_active_set_changes_nothing_it_should_not(quarter_run, active_run):
    """The active set (issue 6): the sand the blast has not reached is not computed.
    Ejecta height and width at the four Table 3 times, and the kinetic, internal and
    released energies at every diagnostics row, agree with the run that computes
    everything within 1e-6 (the issue asks for 0.5 %; measured: to 1e-8, so a sleeper that
    should have woken would show); the sleeping sand is a large part of
    the particle-steps, and what wakes never sleeps again."""
    a, b = (at_times(ejecta(r, DX, quarter=True), TABLE3_TIMES) for r in (quarter_run, active_run))
    for key in ("height", "width"):
        np.testing.assert_allclose(b[key], a[key], rtol=1e-6, err_msg=key)
    da, db = quarter_run.diagnostics, active_run.diagnostics
    assert len(da["t"]) == len(db["t"])
    for key in ("kinetic", "internal", "chemical"):
        np.testing.assert_allclose(db[key], da[key], rtol=1e-6, atol=1e-6 * da[key].max(), err_msg=key)
    asleep = db["asleep"]
    assert np.all(np.diff(asleep) <= 0)                       # woken for good
    # the sleeping part of the particle-steps, every particle held counting (measured 0.44)
    assert asleep.sum() / (active_run.n * len(asleep)) > 0.3
    assert asleep[-1] < asleep[0]                             # and the blast wakes some of it
    assert (da["asleep"] == 0).all()                          # (the other run computes everything)
    # the frames show who slept: the charge never, and the sleepers are those the diagnostics count
    last = active_run.frame(-1)
    assert "wake" in last and "wake" not in quarter_run.frame(-1)
    assert (last["wake"][(last["mat"] == 2) & (last["wall"] == 0)] == 2).all()
    assert (last["wake"] == 0).sum() == asleep[-1]
    assert db["wall_crossed"].max() == 0


def test_active_set_frozen_sleepers_keep_their_own_pressure(active_run):
    """The EOS and the soil updates leave the frozen sleepers (and the symmetry images)
    alone and keep the p they computed before (ps%frozen). Each particle's p in every
    frame must still be the one of its own stress, to the bit: p = -tr(sigma)/3 for the
    sand (no lock-up here), images and dummies included, through the reorderings of
    every step (a p left behind when the arrays follow the cells, as when p was not
    moved with them, fails this)."""
    checked = 0
    for k in range(len(active_run.times)):
        fr = active_run.frame(k)
        sand = fr["mat"] == 1
        s = fr["sigma"][sand]
        np.testing.assert_array_equal(fr["p"][sand], -(s[:, 0] + s[:, 1] + s[:, 2]) / 3.0, err_msg=f"frame {k}")
        checked += int((fr["wake"][sand] == 0).sum()) if "wake" in fr else 0
    assert checked > 0          # the sleepers were among them


def test_cost_counters_count_what_was_computed(quarter_run, active_run, full_run):
    """The counters behind the cost per computed particle-step (issue 6). The whole container
    has no images and no parked pool: its scene is every particle, and every particle-step is
    computed. The quarter holds images and a pool besides its scene, and computes exactly its
    scene every step; with the active set it computes its scene less what sleeps (the first
    step computes all: the sand falls asleep after its neighbours are found)."""
    fa = full_run.attrs
    assert int(fa["scene_particles"]) == full_run.n
    assert fa["computed_particle_steps"] == fa["particle_steps"]
    qa, aa = quarter_run.attrs, active_run.attrs
    scene = int(qa["scene_particles"])
    assert int(aa["scene_particles"]) == scene
    # the scene: real particles and dummies (with the container's dummies continued across the
    # planes), not the mirror images nor the parked slots of their pools (walls -k parked, +k placed)
    wall = quarter_run.frame(-1)["wall"]
    regions = landmine_deck("drucker_prager", DX, quarter=True).groups("region")
    pools = [k + 1 for k, r in enumerate(regions) if r.get("wall") == "symmetry"]   # a region's wall code is its index
    assert len(pools) == 2
    assert scene == np.count_nonzero((wall >= 0) & ~np.isin(wall, pools))
    assert scene < 0.6 * quarter_run.n
    assert qa["computed_particle_steps"] == qa["steps"] * scene
    asleep = active_run.diagnostics["asleep"][:-1]            # one row a step, before the step's update
    assert len(asleep) == int(aa["steps"])
    awake = float((scene - asleep).sum())
    assert awake <= aa["computed_particle_steps"] <= awake + scene
    for a in (fa, qa, aa):
        # a cubic-spline support of h = 1.5 dx holds about 113 particles in a full lattice
        assert 30 < a["pair_steps"] / a["computed_particle_steps"] < 300


def test_coarse_quarter_equals_full_container(quarter_run, full_run):
    """The quarter by its symmetry planes (mirror images) and the whole container: ejecta
    height and width within 2 % at 0.10, 0.14 and 0.18 ms (measured: the same to 0.1 mm),
    the same number of steps, four times the quarter's released energy."""
    q, f = (at_times(ejecta(r, DX, quarter=r is quarter_run), TABLE3_TIMES) for r in (quarter_run, full_run))
    for key in ("height", "width"):
        np.testing.assert_allclose(q[key][1:], f[key][1:], rtol=0.02, err_msg=key)
    dq, df = quarter_run.diagnostics, full_run.diagnostics
    assert len(dq["t"]) == len(df["t"])
    assert 4 * dq["chemical"][-1] == pytest.approx(df["chemical"][-1], rel=1e-9)
    assert 4 * dq["kinetic"][-1] == pytest.approx(df["kinetic"][-1], rel=0.02)


def _assert_ran_clean(res, t_end: float) -> None:
    """To t_end with every field of the last frame finite, no particle through the
    container and the energy balance within 2 %."""
    d = res.diagnostics
    assert res.times[-1] == pytest.approx(t_end)
    fr = res.frame(-1)
    assert all(np.isfinite(fr[k]).all() for k in ("x", "v", "rho", "p", "e", "h", "sigma"))
    assert d["wall_crossed"].max() == 0
    assert np.abs(d["energy_error"]).max() < 0.02


def test_coarse_quarter_runs_clean(quarter_run):
    _assert_ran_clean(quarter_run, 0.18e-3)
    d = quarter_run.diagnostics
    # the container is fixed and the symmetry planes are mirror images (no wall): the work
    # booked for the walls stays a small part of the released energy (16 to 38 % with the
    # planes as dummies at rest)
    assert abs(d["wall_work"][-1]) < 0.02 * d["chemical"][-1]
    assert d["lit"].max() == 8                           # the whole (quarter) charge burnt


#: the recorded 12.5 mm quarter (results/table3.md, drucker_prager_12.5mm_quarter_top_active_sort10_aligned:
#: the active set and the sort interval move it by round-off only), H and W at 0.10, 0.14, 0.18 ms, m
RECORDED_12P5MM = {"height": (0.0708, 0.1093, 0.1792), "width": (0.1760, 0.1980, 0.2172)}


def test_coarse_quarter_dome_rises_and_spreads(quarter_run):
    """The dome rises and spreads monotonically from 0.10 ms on (at 12.5 mm the 0.03 ms dome is
    below one particle), and H and W at 0.10-0.18 ms are the recorded run's within 3 % (a
    regression check of the whole chain, the measurement included; experiment at 0.18 ms: 115
    and 180 mm, the coarse dome is 56 % too high)."""
    ej = ejecta(quarter_run, DX, quarter=True)
    late = ej.t >= 0.10e-3 - 1e-9
    assert np.all(np.diff(ej.height[late]) > 0) and np.all(np.diff(ej.width[late]) > 0)
    table = at_times(ej, TABLE3_TIMES)
    assert np.all(np.diff(table["height"]) > 0) and np.all(np.diff(table["width"]) > 0)
    for key, recorded in RECORDED_12P5MM.items():
        np.testing.assert_allclose(table[key][1:], recorded, rtol=0.03, err_msg=key)


def test_aligned_sand_starts_geostatic_and_runs_clean(tmp_path):
    """The scene with the sand's layers aligned to the charge (landmine_deck(aligned=True)), the
    12.5 mm quarter with the active set: every layer starts from the geostatic stress of the one
    surface z = 0 (sigma_zz = -rho0 g depth, sigma_xx = K0 sigma_zz); the run is clean to 0.18 ms
    and its dome rises and spreads."""
    deck = landmine_deck("drucker_prager", DX, output=str(tmp_path / "aligned.h5"), quarter=True, threads=2,
                         active_set=True, aligned=True)
    res = pysph_f.run(deck, threads=2, progress=False)
    _assert_ran_clean(res, 0.18e-3)
    f0 = res.frame(0)
    sand = (f0["mat"] == 1) & (f0["wall"] == 0)
    z, s = f0["x"][sand, 2], f0["sigma"][sand]
    assert z.min() < -0.3 and (z < -0.047).any() and ((z > -0.047) & (z < -0.028)).any() and (z > -0.028).any()
    np.testing.assert_allclose(s[:, 2], 2100.0 * 9.81 * z, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(s[:, 0], 0.5 * s[:, 2], rtol=1e-9, atol=1e-6)
    ej = at_times(ejecta(res, DX, quarter=True), TABLE3_TIMES)
    assert np.all(np.diff(ej["height"]) > 0) and np.all(np.diff(ej["width"]) > 0)
    assert 0.05 < ej["height"][-1] < 0.3


def test_coarse_quarter_runs_clean_to_the_papers_last_picture(late_run):
    """A hard case for stability: to 0.84 ms (the paper's Figs. 10, 11 and 13 (f)) the
    products expand into the crater and out through the opened dome, and the dome's sand
    thins to its density floor with its h at the cap. The run reaches its end with every
    field finite and no particle through the container; the energies of the frames,
    summed particle by particle, still add up to the released chemical energy; the
    products keep giving up internal energy as they expand; and the highest sand (the
    spray) keeps rising. (Measured at 12.5 mm: energy error 1.4e-3; the products' internal
    energy from 61 to 23 kJ of 109 kJ released between 0.08 and 0.80 ms; the spray's top
    at about 900 m/s.)"""
    res = late_run
    _assert_ran_clean(res, 0.84e-3)
    released = res.diagnostics["chemical"][-1]
    ie_products, top = [], []
    for k in range(res.nframes):
        fr = res.frame(k)
        real = fr["wall"] == 0
        energy = (0.5 * fr["m"] * (fr["v"] ** 2).sum(axis=1) + fr["m"] * fr["e"])[real].sum()
        if fr["t"] >= 0.04e-3:     # the charge has burnt (8 us at D) and the sand taken its shock
            assert energy == pytest.approx(released, rel=0.02), fr["t"]
        products = real & (fr["mat"] == 2)
        ie_products.append((fr["m"] * fr["e"])[products].sum())
        top.append(fr["x"][real & (fr["mat"] == 1), 2].max())
    late = res.times >= 0.10e-3 - 1e-9
    assert np.all(np.diff(np.array(ie_products)[late]) < 0)
    assert np.all(np.diff(np.array(top)[late]) > 0)
    assert top[-1] - top[0] > 0.3                         # the spray is well above the dome of 0.18 ms


def _case_runner():
    """The case script's run_one (cases/landmine_3d/run_landmine.py), imported by path."""
    return load_case_script("landmine_3d", "run_landmine")


def test_the_dome_opens_at_the_first_frame_its_axis_loses_half_its_height():
    """results/late_time.md's 'open at' (run_landmine.rupture_ms): the first frame after
    the highest with no surface on the axis, or one below half the highest height."""
    mod, _ = _case_runner()
    t = [0.0, 0.1, 0.2, 0.3, 0.4]
    assert mod.rupture_ms(t, [0.0, 50.0, 100.0, 40.0, 30.0]) == 0.3
    assert mod.rupture_ms(t, [0.0, 50.0, 100.0, 60.0, float("nan")]) == 0.4
    assert mod.rupture_ms(t, [0.0, 50.0, 100.0, 120.0, 130.0]) is None
    assert mod.rupture_ms(t, [0.0, 50.0, 100.0, -150.0, 80.0]) == 0.3     # a crater on the axis


@pytest.mark.validation
def test_quarter_and_full_container_agree():
    """The issue's symmetry test at 12.5 mm, Drucker-Prager (about 6 minutes on 2 cores):
    the quarter with its free-slip symmetry planes and the whole container give the same
    ejecta height and width within 2 % at 0.10, 0.14 and 0.18 ms (at 0.03 ms the dome is
    under one dx high; reported, not asserted). Writes results/ for both runs."""
    mod, case = _case_runner()
    work, out = case / "work", case / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    rows = {q: mod.run_one("drucker_prager", 12.5, q, "top", 2, work, out) for q in (True, False)}
    for key in ("height_mm", "width_mm"):
        quarter, full = np.array(rows[True][key]), np.array(rows[False][key])
        np.testing.assert_allclose(quarter[1:], full[1:], rtol=0.02, err_msg=key)
    for row in rows.values():
        assert row["wall_crossed"] == 0 and not row["nan"]


@pytest.mark.validation
def test_hypoplastic_coarse_quarter():
    """The hypoplastic sand at 12.5 mm (quarter) runs clean to 0.18 ms with its stress
    integrated in substeps, and its dome rises and spreads like the Drucker-Prager one."""
    mod, case = _case_runner()
    work, out = case / "work", case / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    row = mod.run_one("hypoplastic", 12.5, True, "top", 2, work, out)
    assert row["wall_crossed"] == 0 and not row["nan"]
    assert row["max_energy_error"] < 0.02
    assert np.all(np.diff(row["height_mm"]) > 0) and np.all(np.diff(row["width_mm"]) > 0)
    assert 20.0 < row["height_mm"][-1] < 300.0


@pytest.mark.validation
@pytest.mark.parametrize("model", ["drucker_prager", "hypoplastic"])
def test_table3_acceptance_at_the_papers_resolution(model):
    """The issue's acceptance at dx = 4.17 mm (quarter, to 0.18 ms; hours on 2 cores: about
    an hour and a half for Drucker-Prager): the mean relative error over H and W at 0.10,
    0.14 and 0.18 ms at most 12 % (the paper's own: 10.4 % and 8.5 %) and no height off by
    more than 20 %; clean (no NaN, no wall crossing, energy within 2 %)."""
    mod, case = _case_runner()
    work, out = case / "work", case / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    row = mod.run_one(model, 4.17, True, "top", 2, work, out)
    assert row["wall_crossed"] == 0 and not row["nan"]
    assert row["max_energy_error"] < 0.02
    errors = mod.relative_errors(row, mod.table3()["experiment"])
    assert np.mean(errors) <= 0.12, errors
    assert max(errors[0::2]) <= 0.20, errors


def test_hypoplastic_stiffness_bound_changes_the_ejecta_little_and_the_steps_much(tmp_path):
    """&material p_max (HYPO_P_MAX, 100 MPa): the hypoplastic stiffness stops growing
    beside the charge, where the literal law's wave speed passes 30 km/s. At 12.5 mm
    to 0.10 ms (active set) the dome is the same within 3 % and the CFL step longer.
    (To 0.18 ms, measured with run_landmine.py: H within 2.4 %, W within 0.4 %,
    719 steps against 1136.)"""
    rows = {}
    for p_max in (0.0, HYPO_P_MAX):
        deck = landmine_deck("hypoplastic", DX, output=str(tmp_path / f"hypo_{p_max:g}.h5"), quarter=True,
                             threads=2, active_set=True, t_end=0.10e-3, frames=10, hypo_p_max=p_max)
        res = pysph_f.run(deck, threads=2, progress=False)
        ej = ejecta(res, DX, quarter=True)
        d = res.diagnostics
        assert d["wall_crossed"].max() == 0 and np.abs(d["energy_error"]).max() < 0.02
        rows[p_max] = (int(res.attrs["steps"]), ej.height[-1], ej.width[-1])
    (n_lit, h_lit, w_lit), (n_b, h_b, w_b) = rows[0.0], rows[HYPO_P_MAX]
    assert h_b == pytest.approx(h_lit, rel=0.03) and w_b == pytest.approx(w_lit, rel=0.03)
    assert h_lit > 0.05                      # a dome, not an empty comparison
    assert n_b < 0.8 * n_lit, (n_b, n_lit)


@pytest.mark.parametrize("model", ["drucker_prager", "hypoplastic"])
def test_a_longer_courant_step_changes_the_ejecta_little(model, tmp_path):
    """&run cfl = 0.3 against the default 0.2 (issue 6): our step C h/(c + |v| + 1.2 (alpha c +
    beta phi)) takes the viscosity's share into the denominator, so C = 0.2 is about 0.09 h/c at
    alpha = 1 against the paper's 0.2 h/c. At 12.5 mm (quarter, active set, to 0.18 ms) the
    longer step gives the same dome within 1 % at every Table 3 time (measured: 0.5 % at
    0.03 ms, 0.1-0.4 % after) in two thirds of the steps, and the energy balance stays within
    the case's 2 % (measured 3.1e-3 against 1.4e-3). An integrator that went unstable at the
    longer step, or whose result hung on the step, would miss it."""
    p_max = HYPO_P_MAX if model == "hypoplastic" else 0.0
    rows = {}
    for cfl in (0.2, 0.3):
        deck = landmine_deck(model, DX, output=str(tmp_path / f"{model}_{cfl:g}.h5"), quarter=True, threads=2,
                             active_set=True, sort_every=10, hypo_p_max=p_max, cfl=cfl)
        res = pysph_f.run(deck, threads=2, progress=False)
        d = res.diagnostics
        assert d["wall_crossed"].max() == 0 and np.abs(d["energy_error"]).max() < 0.02
        assert all(np.isfinite(res.frame(-1)[k]).all() for k in ("x", "v", "rho", "sigma"))
        rows[cfl] = (int(res.attrs["steps"]), at_times(ejecta(res, DX, quarter=True), TABLE3_TIMES))
    (n2, a), (n3, b) = rows[0.2], rows[0.3]
    for key in ("height", "width"):
        np.testing.assert_allclose(b[key], a[key], rtol=0.01, err_msg=key)
    assert a["height"][-1] > 0.1                       # a dome, not an empty comparison
    assert n3 < 0.75 * n2, (n3, n2)


def test_own_stress_energy_keeps_the_products_off_negative_entropy(tmp_path):
    """A charge three particles high (12.5 mm, charge_layers = 3; docs/landmine.md): its middle layer
    stays put while the outer two drive the sand away, and expands a thousandfold. With eq. 8c it takes
    half its dense neighbours' p dV work and its internal energy goes far below zero (measured -7.3 MJ/kg),
    below the products' CJ isentrope (isentrope constant C/C_CJ = -15.9 by 0.09 ms), an entropy no process
    takes away; with energy_form = 'own_stress' (each particle its own pressure's work) every products
    particle stays near that isentrope (measured 0.76) with e > 0 (1.06 MJ/kg). Both conserve the total
    energy (measured 1.0e-3 of the released)."""
    from pysph_f.jwl import C4, cj_state
    cj = cj_state(C4)
    c_cj = C4.isentrope_constant(cj.rho, cj.e)
    lowest, lowest_e = {}, {}
    for form in ("paper", "own_stress"):
        deck = landmine_deck("drucker_prager", DX, output=str(tmp_path / f"{form}.h5"), quarter=True, threads=2,
                             active_set=True, sort_every=10, t_end=0.09e-3, frames=9, charge_layers=3,
                             energy_form=form)
        res = pysph_f.run(deck, threads=2, progress=False)
        frames = [res.frame(k) for k in range(1, res.nframes)]
        prod = [(f["mat"] == 2) & (f["wall"] == 0) for f in frames]
        lowest[form] = min(C4.isentrope_constant(f["rho"][p], f["e"][p]).min() / c_cj for f, p in zip(frames, prod))
        lowest_e[form] = min(f["e"][p].min() for f, p in zip(frames, prod))
        d = res.diagnostics
        assert np.abs(d["energy_error"]).max() < 0.02, form
        assert d["wall_crossed"].max() == 0
    assert lowest["paper"] < 0.0 and lowest_e["paper"] < 0.0
    assert lowest["own_stress"] > 0.5 and lowest_e["own_stress"] > 0.0
