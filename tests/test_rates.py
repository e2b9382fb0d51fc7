"""Rate equations of the ideal gas, one property at a time (pairs, lattices, clouds)."""
import numpy as np
import pytest

from pysph_f import _core

api = _core.core_api
GAMMA = 1.4


def rates(x, v, rho, e, h, m, alpha=1.0, beta=2.0, threads=2, kgc=False, standard=False, mat=None, held=False,
          own=False):
    mat = np.ones(len(rho), np.int32) if mat is None else np.asarray(mat, np.int32)
    drho, dv, de, dh, p, status = api.gas_rates(x.T, v.T, rho, e, h, m, GAMMA, alpha, beta, 0.1, int(kgc), threads,
                                                int(standard), mat, int(held), int(own))
    assert status == 0
    return drho, dv.T, de, dh, p


def cloud(dim, n, seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1, size=(n, dim))
    v = rng.normal(0, 1.0, size=(n, dim))
    rho = rng.uniform(0.5, 2.0, n)
    e = rng.uniform(0.5, 3.0, n)
    h = n ** (-1.0 / dim) * rng.uniform(1.2, 2.5, n)
    m = rng.uniform(0.5, 1.5, n) / n
    return x, v, rho, e, h, m


def test_pair_forces_are_equal_and_opposite():
    x = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.1]])
    v = np.array([[0.5, 0.0, -1.0], [-0.2, 0.3, 0.0]])    # approaching: viscosity acts
    rho = np.array([1.0, 0.2])
    e = np.array([2.0, 0.5])
    h = np.array([0.25, 0.4])
    m = np.array([1.0, 0.3])
    drho, dv, de, dh, p = rates(x, v, rho, e, h, m)
    assert np.linalg.norm(dv[0]) > 0
    np.testing.assert_allclose(m[0] * dv[0], -m[1] * dv[1], rtol=1e-14, atol=1e-14)
    # the force is central (along x_ij)
    xij = x[0] - x[1]
    assert np.linalg.norm(np.cross(dv[0], xij)) < 1e-12 * np.linalg.norm(dv[0]) * np.linalg.norm(xij)


def test_standard_momentum_form_pair_force():
    """momentum_form = 'standard': the pair term m_j (p_i/rho_i^2 + p_j/rho_j^2) grad W,
    against the paper's m_j (p_i + p_j)/(rho_i rho_j) grad W, at rest (no viscosity)."""
    x = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])
    v = np.zeros((2, 3))
    rho = np.array([1.0, 0.1])
    e = np.array([2.0, 5.0])
    h = np.array([0.25, 0.25])
    m = np.array([1.0, 0.3])
    p = (GAMMA - 1.0) * rho * e
    w, dwdr = api.kernel_values(3, [0.3], 0.25)
    for standard, coeff in ((False, (p[0] + p[1]) / (rho[0] * rho[1])),
                            (True, p[0] / rho[0] ** 2 + p[1] / rho[1] ** 2)):
        dv = rates(x, v, rho, e, h, m, standard=standard)[1]
        # grad_i W_ij = x_ij / r dW/dr with x_ij = x_0 - x_1 = -0.3 e_x
        np.testing.assert_allclose(dv[0, 0], -m[1] * coeff * dwdr[0] * (-1.0), rtol=1e-13)
        np.testing.assert_allclose(m[0] * dv[0], -m[1] * dv[1], rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("standard", [False, True])
def test_own_stress_energy_takes_only_the_particles_own_pressure(standard):
    """energy_form = 'own_stress': a separating pair (no viscosity) gives particle i
    de_i = m_j p_i/(rho_i rho_j) v_ij . grad W (standard form: p_i/rho_i^2), whatever p_j; eq. 8c
    gives it half of (p_i + p_j)'s. At a 1000:1 pressure ratio eq. 8c hands the light, low-pressure
    particle a rate some 500 times its own p dV; the momentum is the same in both."""
    x = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])
    v = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])     # separating: Pi = 0
    rho = np.array([0.01, 10.0])
    h = np.full(2, 0.25)
    m = np.array([0.001, 1.0])
    dwdr = api.kernel_values(3, [0.3], 0.25)[1][0]
    vij_gradw = (v[0, 0] - v[1, 0]) * dwdr * (-1.0)          # grad_i W = x_ij/r dW/dr, x_ij = -0.3 e_x
    rr = (1.0 / rho[0] ** 2) if standard else 1.0 / (rho[0] * rho[1])
    rr_j = (1.0 / rho[1] ** 2) if standard else 1.0 / (rho[0] * rho[1])
    for e1 in (1.0, 1000.0):
        e = np.array([1.0, e1])
        p = (GAMMA - 1.0) * rho * e
        own = rates(x, v, rho, e, h, m, standard=standard, own=True)
        paper = rates(x, v, rho, e, h, m, standard=standard, own=False)
        np.testing.assert_allclose(own[2][0], m[1] * p[0] * rr * vij_gradw, rtol=1e-13)
        np.testing.assert_allclose(paper[2][0], 0.5 * m[1] * (p[0] * rr + p[1] * rr_j) * vij_gradw, rtol=1e-13)
        np.testing.assert_array_equal(own[1], paper[1])
    if not standard:
        assert abs(paper[2][0]) > 400 * abs(own[2][0])      # at e1 = 1000


@pytest.mark.parametrize("q", [0.1, 0.4, 0.9, 1.5])
def test_interface_repel_holds_the_gradient_between_materials(q):
    """interface_repel: a pair of different materials closer than q = 2/3 takes the
    kernel gradient's peak magnitude (at q = 2/3); beyond it, or within one material, the
    cubic spline's. Equal and opposite either way."""
    h = 0.25
    x = np.array([[0.0, 0.0, 0.0], [q * h, 0.0, 0.0]])
    v = np.zeros((2, 3))
    rho, e, m = np.array([1.0, 0.5]), np.array([2.0, 5.0]), np.array([1.0, 0.3])
    p = (GAMMA - 1.0) * rho * e
    coeff = (p[0] + p[1]) / (rho[0] * rho[1])
    spline = api.kernel_values(3, [q * h], h)[1][0]
    peak = api.kernel_values(3, [2.0 / 3.0 * h], h)[1][0]
    for mat, held, dwdr in (([1, 2], True, peak if q < 2 / 3 else spline), ([1, 1], True, spline),
                            ([1, 2], False, spline)):
        dv = rates(x, v, rho, e, np.full(2, h), m, mat=mat, held=held)[1]
        np.testing.assert_allclose(dv[0, 0], m[1] * coeff * dwdr, rtol=1e-13)
        np.testing.assert_allclose(m[0] * dv[0], -m[1] * dv[1], rtol=1e-14, atol=1e-14)
    assert abs(peak) > abs(api.kernel_values(3, [0.1 * h], h)[1][0])      # what the hold is for


def test_interface_repel_conserves_momentum_and_energy():
    x, v, rho, e, h, m = cloud(3, 600, 5)
    mat = np.where(x[:, 2] > 0.5, 2, 1)
    drho, dv, de, dh, p = rates(x, v, rho, e, h, m, mat=mat, held=True)
    plain = rates(x, v, rho, e, h, m, mat=mat, held=False)[1]
    assert np.abs(dv - plain).max() > 1e-3 * np.abs(plain).max()         # it acts
    force = m[:, None] * dv
    assert np.max(np.abs(force.sum(axis=0))) < 1e-13 * np.abs(force).sum()
    power = np.sum(m[:, None] * v * dv) + np.sum(m * de)
    assert abs(power) < 1e-13 * (np.sum(np.abs(m[:, None] * v * dv)) + np.sum(np.abs(m * de)))


@pytest.mark.parametrize("own", [False, True])
@pytest.mark.parametrize("standard", [False, True])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_momentum_and_energy_conserved_to_round_off(dim, standard, own):
    """sum m dv = 0 and d/dt sum m (v^2/2 + e) = 0 for any particle set (no walls, no gravity),
    in both momentum forms and both energy forms."""
    x, v, rho, e, h, m = cloud(dim, 600, dim)
    drho, dv, de, dh, p = rates(x, v, rho, e, h, m, standard=standard, own=own)
    force = m[:, None] * dv
    assert np.max(np.abs(force.sum(axis=0))) < 1e-13 * np.abs(force).sum()
    power = np.sum(m[:, None] * v * dv) + np.sum(m * de)
    scale = np.sum(np.abs(m[:, None] * v * dv)) + np.sum(np.abs(m * de))
    assert abs(power) < 1e-13 * scale


def jittered_lattice(dim, seed):
    """A jittered lattice of the unit cube with uniform density and scattered masses."""
    rng = np.random.default_rng(seed)
    side = {1: 40, 2: 20, 3: 14}[dim]
    dx = 1.0 / side
    k = (np.arange(side) + 0.5) * dx
    x = np.stack([g.ravel() for g in np.meshgrid(*([k] * dim), indexing="ij")], axis=1)
    x += rng.uniform(-0.3, 0.3, size=x.shape) * dx
    n = len(x)
    rho = np.full(n, 2.0)
    m = rho * dx**dim * rng.uniform(0.7, 1.3, n)
    h = np.full(n, 1.5 * dx)
    away = np.all((x > 4 * dx) & (x < 1 - 4 * dx), axis=1) if dim > 1 else np.ones(n, bool)
    return rng, x, rho, m, h, away


AXES = {1: [2], 2: [0, 2], 3: [0, 1, 2]}   # the 3D axes of each dim's coordinates (sph_tensor.axes_of_dim)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kgc_gradient_exact_for_linear_fields_on_a_disordered_set(dim):
    """With the kernel gradient correction, continuity on v = A x with uniform
    density gives exactly -rho tr(A) on a jittered lattice, wherever the
    correction applies (corners, where det M < 0.1, fall back: kept out here)."""
    rng, x, rho, m, h, away = jittered_lattice(dim, 7 + dim)
    n = len(x)
    a = rng.normal(size=(dim, dim))
    v = x @ a.T
    drho_kgc, *_ = rates(x, v, rho, np.ones(n), h, m, kgc=True)
    drho_std, *_ = rates(x, v, rho, np.ones(n), h, m, kgc=False)
    exact = -rho * np.trace(a)
    np.testing.assert_allclose(drho_kgc[away], exact[away], rtol=1e-10, atol=1e-10 * np.abs(exact).max())
    assert np.max(np.abs(drho_std[away] - exact[away])) > 1e-2 * np.abs(exact).max()   # uncorrected: not exact


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_velocity_gradient_exact_for_linear_fields_and_consistent_with_continuity(dim):
    """The first pass (kinematic_rates: KGC matrix, density rate and velocity
    gradient in one sweep, L_i applied after the sums): on v = A x the corrected
    velocity gradient is A on the 3D axes (zero elsewhere) wherever the correction
    applies, the uncorrected one is not, and with uniform density and V_j = m_j/rho
    the density rate is -rho tr(grad v) of the same pass, with and without KGC."""
    rng, x, rho, m, h, away = jittered_lattice(dim, 17 + dim)
    a = rng.normal(size=(dim, dim))
    v = x @ a.T
    exact = np.zeros((3, 3))
    exact[np.ix_(AXES[dim], AXES[dim])] = a
    out = {}
    for kgc in (1, 0):
        lgrad, drho, nfall, status = api.kinematic_fields(x.T, v.T, rho, h, m, kgc, 2)
        assert status == 0
        out[kgc] = lgrad.transpose(2, 0, 1), drho
        np.testing.assert_allclose(drho, -rho * np.trace(out[kgc][0], axis1=1, axis2=2), rtol=1e-12,
                                   atol=1e-12 * np.abs(drho).max())
    err_kgc = np.abs(out[1][0][away] - exact).max()
    err_std = np.abs(out[0][0][away] - exact).max()
    assert err_kgc < 1e-10 * np.abs(a).max()
    assert err_std > 1e-2 * np.abs(a).max()   # uncorrected: not exact


def test_velocity_gradient_on_the_same_threads_bitwise():
    """The pass gives the same bits on 1 and 2 threads."""
    rng, x, rho, m, h, _ = jittered_lattice(3, 5)
    v = rng.normal(size=x.shape)
    one = api.kinematic_fields(x.T, v.T, rho, h, m, 1, 1)
    two = api.kinematic_fields(x.T, v.T, rho, h, m, 1, 2)
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1]) and one[2] == two[2]


@pytest.mark.parametrize("dim", [1, 3])
def test_kgc_keeps_momentum_and_energy_conserved(dim):
    x, v, rho, e, h, m = cloud(dim, 500, 20 + dim)
    drho, dv, de, dh, p = rates(x, v, rho, e, h, m, kgc=True)
    force = m[:, None] * dv
    assert np.max(np.abs(force.sum(axis=0))) < 1e-13 * np.abs(force).sum()
    power = np.sum(m[:, None] * v * dv) + np.sum(m * de)
    assert abs(power) < 1e-13 * (np.sum(np.abs(m[:, None] * v * dv)) + np.sum(np.abs(m * de)))


def test_viscosity_dissipates():
    """Two cold particles colliding: kinetic energy falls, internal energy rises by as much."""
    x = np.array([[0.0], [0.1]])
    v = np.array([[1.0], [-1.0]])
    rho = np.ones(2)
    e = np.zeros(2)                     # p = 0: only the viscosity acts
    h = np.full(2, 0.1)
    m = np.ones(2)
    drho, dv, de, dh, p = rates(x, v, rho, e, h, m)
    kinetic_rate = np.sum(m[:, None] * v * dv)
    assert kinetic_rate < 0
    assert np.all(de > 0)
    assert abs(kinetic_rate + np.sum(m * de)) < 1e-14 * abs(kinetic_rate)
    # receding pair: no viscosity, no force at zero pressure
    drho, dv, de, dh, p = rates(x, -v, rho, e, h, m)
    assert np.all(dv == 0) and np.all(de == 0)


def test_continuity_and_smoothing_length_on_uniform_expansion():
    """v = eps x on a 3D lattice: drho_i/dt = -eps rho tr(M) exactly, M = sum_j V_j
    x_ji (x) grad_i W_ij the lattice moment (= I to the kernel's lattice error,
    1 % at h = 1.5 dx), and dh/dt = -(h / 3 rho) drho/dt."""
    dx, eps = 0.1, 0.7
    k = (np.arange(12) + 0.5) * dx
    x = np.stack([g.ravel() for g in np.meshgrid(k, k, k, indexing="ij")], axis=1)
    v = eps * x
    n = len(x)
    rho = np.full(n, 3.0)
    m = rho * dx**3
    h = np.full(n, 1.5 * dx)
    drho, dv, de, dh, p = rates(x, v, rho, np.ones(n), h, m)
    interior = np.all((x > 3.5 * dx) & (x < 8.5 * dx), axis=1)
    # the lattice moment of an interior particle, from the kernel alone
    offsets = np.stack([g.ravel() for g in np.meshgrid(*[np.arange(-3, 4) * dx] * 3, indexing="ij")], axis=1)
    r = np.linalg.norm(offsets, axis=1)
    _, dw = api.kernel_values(3, r, 1.5 * dx)
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = np.where(r[:, None] > 0, -offsets / r[:, None], 0.0) * dw[:, None]
    trace_m = dx**3 * np.einsum("ja,ja->", offsets, grad)
    np.testing.assert_allclose(drho[interior], -eps * rho[interior] * trace_m, rtol=1e-12)
    np.testing.assert_allclose(drho[interior], -3 * eps * rho[interior], rtol=1.5e-2)
    np.testing.assert_allclose(dh, -h / (3 * rho) * drho, rtol=1e-14)


def test_uniform_state_has_no_interior_force():
    dx = 0.1
    k = (np.arange(12) + 0.5) * dx
    x = np.stack([g.ravel() for g in np.meshgrid(k, k, k, indexing="ij")], axis=1)
    n = len(x)
    rho = np.ones(n)
    drho, dv, de, dh, p = rates(x, np.zeros_like(x), rho, np.full(n, 2.5), np.full(n, 1.5 * dx), rho * dx**3)
    interior = np.all((x > 3.5 * dx) & (x < 8.5 * dx), axis=1)
    assert np.max(np.abs(dv[interior])) < 1e-12
    assert np.all(drho == 0) and np.all(de == 0)
