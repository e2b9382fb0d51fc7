"""An ideal gas in gauge form (&material p_ambient): its equation of state against the
true ideal gas, its deck keys, and the gas at its ambient state in a run (no pressure, no
weight, asleep with the active set)."""
from __future__ import annotations

import numpy as np
import pytest

import pysph_f
from pysph_f import DeckError, _core
from pysph_f.landmine import AIR_DENSITY, AIR_GAMMA, AIR_PRESSURE, landmine_deck

P0, RHO0, GAMMA = AIR_PRESSURE, AIR_DENSITY, AIR_GAMMA


def _eos(rho, e):
    """Gauge pressure, sound speed and the count of non-positive absolute pressures, by the
    solver's own EOS dispatch."""
    rho, e = np.atleast_1d(np.asarray(rho, float)), np.atleast_1d(np.asarray(e, float))
    p, c, n_floor = _core.core_api.ambient_gas_values(rho, e, GAMMA, P0, RHO0)
    return p, c, int(n_floor)


def test_ambient_state_has_exactly_zero_gauge_pressure():
    p, c, n_floor = _eos([RHO0], [0.0])
    assert p[0] == 0.0                      # exactly: a uniform 1e-11 Pa would push every free surface
    assert c[0] == pytest.approx(np.sqrt(GAMMA * P0 / RHO0), rel=1e-14)
    assert n_floor == 0


def test_gauge_isentrope_is_the_ideal_gas_isentrope():
    """de = (p/rho^2) drho with the gauge p (what the energy equation integrates) must follow the
    true gas's isentrope p + p0 = p0 (rho/rho0)^gamma; a gauge EOS that subtracts p0 from the
    absolute (gamma - 1) rho e without booking the ambient's work as enthalpy leaves it."""
    for rho_end in (3.0 * RHO0, 0.3 * RHO0):
        steps = 4000
        rhos = np.linspace(RHO0, rho_end, steps + 1)
        e = 0.0

        def dedrho(r, ee):
            return _eos([r], [ee])[0][0] / r**2

        for a, b in zip(rhos[:-1], rhos[1:]):       # RK4 in rho
            hstep = b - a
            k1 = dedrho(a, e)
            k2 = dedrho(a + hstep / 2, e + hstep / 2 * k1)
            k3 = dedrho(a + hstep / 2, e + hstep / 2 * k2)
            k4 = dedrho(b, e + hstep * k3)
            e += hstep / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        p, c, _ = _eos([rho_end], [e])
        assert p[0] + P0 == pytest.approx(P0 * (rho_end / RHO0) ** GAMMA, rel=1e-9)
        # the sound speed is the isentrope's slope, sqrt(gamma (p + p0) / rho)
        assert c[0] ** 2 == pytest.approx(GAMMA * P0 * (rho_end / RHO0) ** GAMMA / rho_end, rel=1e-9)


def test_absolute_pressure_not_positive_is_counted():
    # e far below the ambient's: p + p0 < 0 (a gauge pressure below vacuum)
    p, c, n_floor = _eos([RHO0, RHO0], [0.0, -2.0 * P0 / ((GAMMA - 1.0) * RHO0)])
    assert p[1] + P0 < 0.0 and c[1] == 0.0 and n_floor == 1


def _air_deck(path: str, sand: bool = False, **material) -> pysph_f.Deck:
    """A block of air at its ambient state, 0.1 m x 0.03 m at 5 mm (2D); with sand, on 0.05 m of
    geostatic Drucker-Prager sand. material: keys of the air's &material (None: left out)."""
    gas = {"name": "air", "model": "ideal_gas", "gamma": GAMMA, "rho0": RHO0, "p_ambient": P0}
    gas.update(material)
    gas = {k: v for k, v in gas.items() if v is not None}
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": 2e-4, "gravity": 9.81, "threads": 1},
        "output": {"path": path, "interval": 1e-4, "progress": 0.0},
        "numerics": {"alpha": 1.0, "beta": 10.0},
        "material": [gas] + ([{"name": "sand", "model": "drucker_prager", "preset": "sand"}] if sand else []),
    })
    if sand:
        deck.add("region", lo=[0.0, -0.05], hi=[0.1, 0.0], material="sand", spacing=0.005, stress="geostatic",
                 surface=0.0)
    deck.add("region", lo=[0.0, 0.0], hi=[0.1, 0.03], material="air", spacing=0.005, p=0.0)
    return deck


@pytest.mark.parametrize("material, message", [
    ({"p_ambient": -1.0}, "p_ambient = .* is out of range"),
    ({"rho0": None}, "p_ambient = .* needs the ambient density"),
])
def test_deck_refuses_a_bad_ambient_gas(material, message, workdir):
    deck = _air_deck(str(workdir / "bad.h5"), **material)
    with pytest.raises(DeckError, match=message):
        deck.check()


def test_deck_refuses_p_ambient_on_a_soil(workdir):
    deck = landmine_deck("drucker_prager", 0.0125, output=str(workdir / "x.h5"))
    deck.set("material", "p_ambient", P0, index=0)
    with pytest.raises(DeckError, match="p_ambient: does not apply to model 'drucker_prager'"):
        deck.check()


def test_air_at_its_ambient_state_stays_at_rest_under_gravity(workdir):
    """A free block of air at rest: its gauge pressure is 0 (so its free edges do not expand) and
    gravity does not act on it (the ambient's pressure gradient carries its weight): every
    velocity stays exactly 0 and so does the energy. Plain gravity would move it at g t."""
    res = pysph_f.run(_air_deck(str(workdir / "air.h5")), progress=False)
    last = res.frame(-1)
    assert res.times[-1] == pytest.approx(2e-4)
    assert np.all(last["v"] == 0.0)
    assert np.all(last["p"] == 0.0)
    assert np.all(last["rho"] == RHO0)
    assert np.all(res.diagnostics["potential"] == 0.0)     # no weight, no potential energy
    assert np.all(res.diagnostics["energy_error"] == 0.0)


def test_ambient_air_sleeps_with_the_active_set(workdir):
    """Sand under a layer of air at its ambient state, with the active set: nothing moves, so
    every real particle (sand and air) falls asleep at the first step."""
    deck = _air_deck(str(workdir / "layered.h5"), sand=True)
    deck.set("numerics", "active_set", True)
    res = pysph_f.run(deck, progress=False)
    assert res.n == 20 * 10 + 20 * 6           # no walls: every particle is real
    assert res.diagnostics["asleep"][1] == res.n


def test_landmine_deck_with_air(workdir):
    deck = landmine_deck("drucker_prager", 0.0125, output=str(workdir / "air.h5"), air=0.1)
    gas = [m for m in deck.groups("material") if m["name"] == "air"]
    assert gas and gas[0]["p_ambient"] == P0 and gas[0]["rho0"] == RHO0
    without = landmine_deck("drucker_prager", 0.0125, output=str(workdir / "none.h5"))
    # the column: 0.1 m of air over the quarter's sand, on its lattice (a quarter of pi R^2 0.1 / dx^3,
    # less the cells the cylinder cuts), and a symmetry pool deeper by the column
    assert 3500 < deck.check() - without.check() < 6500
    with pytest.raises(ValueError, match="air = 0.01: expected 0"):
        landmine_deck("drucker_prager", 0.0125, air=0.01)


def test_landmine_under_air_keeps_its_dome(workdir):
    """The coarse landmine quarter under 100 mm of air against the same scene without it. With
    the sand's kinematics from its grains alone and the air's density rate in the volume form
    (sph_rates's phase), the step stays the blast's; without them the air beside the rising sand
    was compressed 21 times, parcels flew at 12 km/s, the run took 11,078 steps against 207 and the
    dome was lost (W the whole container, docs/landmine.md)."""
    from pysph_f.landmine import at_times, ejecta
    runs = {}
    for air in (0.0, 0.1):
        deck = landmine_deck("drucker_prager", 0.0125, output=str(workdir / f"air{air:g}.h5"), air=air,
                             active_set=True, sort_every=10, threads=2)
        deck.set("run", "max_steps", 1000)     # a broken interface would take 11,078
        res = pysph_f.run(deck, progress=False)
        assert res.times[-1] == pytest.approx(0.18e-3), "the run stopped at max_steps short of 0.18 ms"
        runs[air] = (res, at_times(ejecta(res, 0.0125)))
    (bare, bare_at), (aired, aired_at) = runs[0.0], runs[0.1]
    assert int(aired.attrs["steps"]) < 2 * int(bare.attrs["steps"])      # 402 against 207
    d = aired.diagnostics
    assert np.max(np.abs(d["energy_error"])) < 0.02
    assert d["wall_crossed"].max() == 0 and d["density_floored"].max() == 0
    assert np.all(np.isfinite(aired.frame(-1)["v"]))
    h, w = np.array(aired_at["height"]), np.array(aired_at["width"])
    assert np.all(np.diff(h[1:]) > 0) and np.all(np.diff(w[1:]) > 0)     # the dome rises and widens
    # the air moves the dome by up to 18 % in height and 2.5 % in width at 12.5 mm (13.8/74.5/110.7/146.9
    # and 100.2/175.1/196.6/211.9 mm against 13.2/70.8/109.3/179.2 and 99.7/176.0/198.0/217.2)
    assert np.all(np.abs(h[1:] / np.array(bare_at["height"])[1:] - 1) < 0.25)
    assert np.all(np.abs(w / np.array(bare_at["width"]) - 1) < 0.06)


def test_soil_gas_pairs_take_the_symmetric_form_in_either_momentum_form(workdir):
    """Air at a gauge pressure of 1 kPa over sand, one step from rest. A soil-gas pair takes the
    symmetric pressure term 2 p_g/(rho_i rho_j) whatever the deck's momentum_form: the standard
    form's p_g/rho_g^2 weighted by the sand's mass would accelerate the air beside the sand (and
    the sand under it) some 1700 times too hard. In the uniform air the two forms are the same
    numbers, so every particle's first velocity must agree between them to round-off."""
    first = {}
    for form in ("paper", "standard"):
        deck = _air_deck(str(workdir / f"{form}.h5"), sand=True)
        deck.set("numerics", "momentum_form", form)
        deck.set("numerics", "alpha", 0.0)      # the first step's viscosity is 0 either way
        deck.set("run", "t_end", 1e-6)
        deck.set("output", "interval", 1e-6)
        deck.set("region", "p", 1000.0, index=1)     # the air
        res = pysph_f.run(deck, progress=False)
        first[form] = res.frame(-1)
    air = first["paper"]["mat"] == 1
    v_paper, v_standard = first["paper"]["v"], first["standard"]["v"]
    scale = np.max(np.abs(v_paper[air]))
    assert scale > 0.0                          # the air's free edges and the sand take the load
    assert np.max(np.abs(v_standard - v_paper)) < 1e-9 * scale


def test_soil_gas_rules_leave_a_walls_dummies_alone():
    """The KGC matrices of sand under air beside a wall of sand-material dummies (2D). A real
    sand particle beside the air has the matrix of the sand without the air (the soil leaves its
    gas neighbours out); a dummy beside the air keeps the matrix it has without the rules (a pair
    with a dummy on either end is exempt), which the air does change."""
    dx = 0.01
    k = (np.arange(-8, 8) + 0.5) * dx
    x = np.stack([g.ravel() for g in np.meshgrid(k, k, indexing="ij")], axis=1)
    wall = (x[:, 0] < -0.045).astype(np.int32)               # three columns of dummies on the left
    air = (x[:, 1] > 0) & (wall == 0)
    mat = np.where(air, 2, 1).astype(np.int32)                # the dummies are sand, as the container's
    rho = np.where(air, RHO0, 1700.0)
    m, h = rho * dx**2, np.full(len(x), 1.5 * dx)
    rules, none = np.array([1, 2], np.int32), np.zeros(2, np.int32)

    def kgc(sel, phase):
        lmat, st = _core.core_api.kgc_matrices(x[sel].T, rho[sel], h[sel], m[sel], mat[sel], wall[sel],
                                               phase, 1)
        assert st == 0
        return lmat.transpose(2, 0, 1)

    everyone = np.ones(len(x), bool)
    with_rules, without_rules, no_air = kgc(everyone, rules), kgc(everyone, none), kgc(~air, rules)
    beside = np.isclose(x[:, 1], -0.5 * dx)
    sand = beside & (wall == 0) & (np.abs(x[:, 0]) < 0.02)
    dummy = beside & np.isclose(x[:, 0], -0.055)               # the wall's inner column
    assert sand.sum() == 4 and dummy.sum() == 1
    assert np.allclose(with_rules[sand], no_air[sand[~air]], rtol=1e-12, atol=0.0)
    assert not np.allclose(without_rules[sand], with_rules[sand], rtol=1e-6, atol=0.0)
    assert np.array_equal(with_rules[dummy], without_rules[dummy])
    assert not np.allclose(with_rules[dummy], no_air[dummy[~air]], rtol=1e-6, atol=0.0)
