"""Cubic-spline kernel (eq. 3): normalisation, derivative and lattice consistency."""
import numpy as np
import pytest

from pysph_f import _core

api = _core.core_api


def kernel(dim, r, h):
    return api.kernel_values(dim, np.ascontiguousarray(r, dtype=float), float(h))


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_integrates_to_one(dim):
    h = 0.37
    r = np.linspace(0.0, 2.0 * h, 200001)
    w, _ = kernel(dim, r, h)
    shell = {1: 2.0 * np.ones_like(r), 2: 2.0 * np.pi * r, 3: 4.0 * np.pi * r**2}[dim]
    integral = np.trapezoid(shell * w, r)
    assert abs(integral - 1.0) < 1e-8


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_derivative_matches_finite_difference_and_support(dim):
    h = 0.8
    r = np.linspace(0.01, 2.5 * h, 997)
    w, dw = kernel(dim, r, h)
    eps = 1e-6
    wp, _ = kernel(dim, r + eps, h)
    wm, _ = kernel(dim, r - eps, h)
    fd = (wp - wm) / (2 * eps)
    assert np.max(np.abs(fd - dw)) < 1e-6 * np.max(np.abs(dw))
    assert np.all(w[r >= 2 * h] == 0.0) and np.all(dw[r >= 2 * h] == 0.0)
    assert np.all(dw[r < 2 * h] <= 0.0)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("h_over_dx, tol_w, tol_m", [(1.5, 5e-3, 1.5e-2), (2.0, 1e-4, 1e-3)])
def test_lattice_sums(dim, h_over_dx, tol_w, tol_m):
    """sum V W = 1, sum V grad W = 0, sum V x_ji (x) grad_i W = I at an interior
    lattice point. At h = 1.5 dx the cubic spline misses by its lattice error
    (0.2-0.4 % and 0.7-1.2 %), which falls away at h = 2 dx."""
    dx = 1.0
    h = h_over_dx * dx
    k = np.arange(-5, 6) * dx
    grids = np.meshgrid(*([k] * dim), indexing="ij")
    xj = np.stack([g.ravel() for g in grids], axis=1)     # particle i at the origin
    r = np.linalg.norm(xj, axis=1)
    w, dw = kernel(dim, r, h)
    vol = dx**dim
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(r[:, None] > 0, -xj / r[:, None], 0.0)   # x_ij / r with x_ij = 0 - x_j
    gradw = unit * dw[:, None]
    assert abs(vol * w.sum() - 1.0) < tol_w
    assert np.max(np.abs(vol * gradw.sum(axis=0))) < 1e-12
    moment = vol * np.einsum("ja,jb->ab", xj, gradw)          # x_ji = x_j - x_i
    assert np.max(np.abs(moment - np.eye(dim))) < tol_m


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_numpy_kernel_matches_the_solver(dim):
    """pysph_f.kernel (post-processing) is the solver's kernel."""
    from pysph_f.kernel import kernel_w
    r = np.linspace(0.0, 2.5, 101)
    w, _ = kernel(dim, r, 0.7)
    np.testing.assert_allclose(kernel_w(dim, r, 0.7), w, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_row_kernel_is_the_pairwise_kernel_to_the_bit(dim):
    """The rate passes evaluate a neighbour row at once (kernel_gradient_factors, branch-free
    and vectorised); it must give the pairwise dW/dr / r exactly, and 0 at r = 0 and from 2h on."""
    rng = np.random.default_rng(7)
    m = 1001   # odd: the vector loop's remainder is exercised too
    h = rng.uniform(0.5e-3, 6e-3, m)
    r = h * rng.uniform(0.0, 2.2, m)
    r[:5] = 0.0
    r[5:10] = 2.0 * h[5:10]
    r[10:15] = h[10:15]          # q = 1, where the two pieces meet
    r_out, fac, fac_pair = api.kernel_gradient_row(dim, r * r, h)
    np.testing.assert_array_equal(r_out, np.sqrt(r * r))
    np.testing.assert_array_equal(fac, fac_pair)
    inside = (r_out > 0) & (r_out < 2 * h)
    assert np.all(fac[~inside] == 0.0) and np.all(fac[inside] < 0.0)
    assert inside.sum() > 800
    _, dw = kernel(dim, r_out[20:21], h[20])
    np.testing.assert_allclose(fac[20], dw[0] / r_out[20], rtol=1e-14)
