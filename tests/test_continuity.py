"""The modified continuity equation (eq. 11-13) at a 1000:1 density interface.

A field at rest cannot tell the forms apart (v_ij = 0 makes both vanish), so
impose a uniform expansion v = eps x, whose exact density rate is -rho div v =
-dim eps rho, and compare beside the interface."""
import numpy as np
import pytest

from pysph_f import _core

api = _core.core_api
EPS = 0.3
ALL_PAIRS = np.ones((2, 2), dtype=np.int32)
NO_PHASE = np.zeros(2, dtype=np.int32)       # no soil-gas pair rules


def interface_lattice(dim, dx=0.01, cells=12):
    k = (np.arange(-cells // 2, cells // 2) + 0.5) * dx
    grids = np.meshgrid(*([k] * dim), indexing="ij")
    x = np.stack([g.ravel() for g in grids], axis=1)
    heavy = x[:, 0] < 0
    rho = np.where(heavy, 1000.0, 1.0)
    return x, rho, rho * dx**dim, np.full(len(x), 1.5 * dx), np.where(heavy, 1, 2).astype(np.int32), dx


def rate_ratio(dim, mode):
    x, rho, m, h, mat, dx = interface_lattice(dim)
    drho, log_k, status = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, mat, mode, 10.0, ALL_PAIRS, 2, NO_PHASE)
    assert status == 0
    ratio = drho / (-dim * EPS * rho)
    # columns next to the interface, away from the lattice's outer faces
    inner = np.all(np.abs(x[:, 1:]) < 2 * dx, axis=1) if dim > 1 else np.ones(len(x), bool)
    light = inner & np.isclose(x[:, 0], 0.5 * dx)
    heavy = inner & np.isclose(x[:, 0], -0.5 * dx)
    return ratio, light, heavy, log_k


@pytest.mark.parametrize("dim", [1, 3])
def test_modified_form_is_far_closer_at_the_interface(dim):
    std, light, heavy, _ = rate_ratio(dim, 0)
    mod, _, _, log_k = rate_ratio(dim, 1)
    err_std_light = np.max(np.abs(std[light] - 1))
    err_mod_light = np.max(np.abs(mod[light] - 1))
    err_std_heavy = np.max(np.abs(std[heavy] - 1))
    err_mod_heavy = np.max(np.abs(mod[heavy] - 1))
    print(f"dim {dim}: light particle rate / exact: standard {np.mean(std[light]):.1f}, modified "
          f"{np.mean(mod[light]):.1f}; heavy: standard {np.mean(std[heavy]):.3f}, modified {np.mean(mod[heavy]):.3f}")
    assert err_std_light > 100          # the standard form is off by a factor of several hundred
    assert err_mod_light < err_std_light / 5
    assert err_mod_heavy < err_std_heavy / 3
    assert np.isclose(np.max(log_k), np.log(1000.0))


def test_forms_agree_where_density_is_uniform_and_auto_keeps_single_materials_standard():
    x, rho, m, h, mat, dx = interface_lattice(1)
    far = np.abs(x[:, 0]) > 3 * dx
    std, _, _ = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, mat, 0, 10.0, ALL_PAIRS, 1, NO_PHASE)
    mod, log_k, _ = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, mat, 1, 10.0, ALL_PAIRS, 1, NO_PHASE)
    assert np.array_equal(std[far], mod[far]) and np.all(log_k[far] == 0)
    # auto: an interface of one material, or of a low density ratio, stays standard
    same = np.ones_like(mat)
    auto, log_k, _ = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, same, 2, 10.0, ALL_PAIRS, 1, NO_PHASE)
    assert np.array_equal(auto, std) and np.all(log_k == 0)
    mild = np.where(x[:, 0] < 0, 5.0, 1.0)
    auto, log_k, _ = api.continuity_rates(x.T, (EPS * x).T, mild, h, mild * dx, mat, 2, 10.0, ALL_PAIRS, 1, NO_PHASE)
    assert np.all(log_k == 0)


def test_auto_applies_only_to_the_pairs_named():
    """modified_pairs: a particle at an interface of a pair not named keeps the
    standard form; the pair named gets the modified one (and the deck checks names)."""
    x, rho, m, h, mat, dx = interface_lattice(1)
    light = np.isclose(x[:, 0], 0.5 * dx)
    three = np.where(x[:, 0] < 0, 1, 2).astype(np.int32)
    only_13 = np.zeros((3, 3), dtype=np.int32)
    only_13[0, 2] = only_13[2, 0] = 1
    _, log_k, st = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, three, 2, 10.0, only_13, 1, np.zeros(3, np.int32))
    assert st == 0 and np.all(log_k == 0)           # the 1-2 interface is not a named pair
    only_12 = np.zeros((3, 3), dtype=np.int32)
    only_12[0, 1] = only_12[1, 0] = 1
    _, log_k, _ = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, three, 2, 10.0, only_12, 1, np.zeros(3, np.int32))
    assert np.all(log_k[light] > 0)


def test_modified_pairs_names_are_checked(workdir):
    import pysph_f
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 1, "t_end": 1e-3},
        "numerics": {"modified_pairs": ["gas c4"]},
        "material": [{"name": "gas", "model": "ideal_gas", "gamma": 1.4}, {"name": "air", "model": "ideal_gas",
                                                                           "gamma": 1.4}],
    })
    deck.add("region", lo=[0.0], hi=[1.0], material="gas", spacing=0.1, rho=1.0, p=1.0)
    with pytest.raises(pysph_f.DeckError, match="modified_pairs"):
        deck.check()
    deck.set("numerics", "modified_pairs", ["gas air"])
    assert deck.check() == 10


@pytest.mark.parametrize("dim", [1, 3])
def test_a_soil_leaves_its_gas_neighbours_out_of_its_mass_equation_and_its_k(dim):
    """The soil-gas pair rules (phase 1 a soil, 2 a gas in gauge form): a soil particle
    beside air has the density rate and ln k_i of the soil alone, as if the air were not
    there; the air beside it still sees the interface's ratio."""
    x, rho, m, h, mat, dx = interface_lattice(dim)
    rho = np.where(mat == 1, 1700.0, 1.225)
    m = rho * dx**dim
    soil = mat == 1
    beside = soil & np.isclose(x[:, 0], -0.5 * dx)
    gas_beside = ~soil & np.isclose(x[:, 0], 0.5 * dx)
    phase = np.array([1, 2], dtype=np.int32)
    drho, log_k, st = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, mat, 1, 10.0, ALL_PAIRS, 1, phase)
    assert st == 0
    alone, log_k_alone, _ = api.continuity_rates(x[soil].T, (EPS * x[soil]).T, rho[soil], h[soil], m[soil],
                                                 mat[soil], 1, 10.0, ALL_PAIRS, 1, phase)
    assert np.allclose(drho[soil], alone, rtol=1e-12, atol=0.0)
    assert np.all(log_k[soil] == 0.0) and np.all(log_k_alone == 0.0)
    assert np.allclose(log_k[gas_beside], np.log(1700.0 / 1.225))
    # without the rules the soil's k_i is the interface's ratio, and its rate takes the air in
    drho_plain, log_k_plain, _ = api.continuity_rates(x.T, (EPS * x).T, rho, h, m, mat, 1, 10.0, ALL_PAIRS, 1,
                                                      NO_PHASE)
    assert np.allclose(log_k_plain[beside], np.log(1700.0 / 1.225))
    assert not np.allclose(drho_plain[beside], drho[beside], rtol=1e-6, atol=0.0)
