"""The cubic-spline kernel (eq. 3) in numpy, for post-processing (interpolating
fields of a frame at arbitrary points). The solver's own is fortran/sph_kernel.f90;
tests/test_kernel.py checks the two agree."""
from __future__ import annotations

import numpy as np

_ALPHA = {1: lambda h: 1.0 / h, 2: lambda h: 15.0 / (7.0 * np.pi * h * h), 3: lambda h: 3.0 / (2.0 * np.pi * h ** 3)}


def kernel_w(dim: int, r, h):
    """W(r, h) with support 2h; r and h broadcast."""
    if dim not in _ALPHA:
        raise ValueError(f"dim = {dim}: expected 1, 2 or 3")
    r, h = np.asarray(r, float), np.asarray(h, float)
    q = r / h
    w = np.where(q < 1.0, 2.0 / 3.0 - q * q + 0.5 * q ** 3, np.where(q < 2.0, (2.0 - q) ** 3 / 6.0, 0.0))
    return _ALPHA[dim](h) * w
