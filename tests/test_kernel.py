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
