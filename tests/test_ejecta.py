"""The landmine's ejecta measurement (pysph_f.landmine) on synthetic frames
whose surface is known: a flat lattice and one with a raised dome."""
from __future__ import annotations

import numpy as np

from pysph_f.landmine import Ejecta, at_times, sand_surface

DX = 0.01


def _lattice(raise_by: float = 0.0, dome_radius: float = 0.0, quarter: bool = True) -> dict:
    lo = 0.0 if quarter else -0.1
    k = np.arange(lo + DX / 2, 0.1, DX)
    kz = np.arange(-0.06 + DX / 2, 0.0, DX)
    x, y, z = (a.ravel() for a in np.meshgrid(k, k, kz, indexing="ij"))
    z = z + np.where(np.hypot(x, y) < dome_radius, raise_by, 0.0)
    n = len(x)
    return {"x": np.stack([x, y, z], axis=1), "h": np.full(n, 1.5 * DX), "m": np.full(n, 2100 * DX ** 3),
            "rho": np.full(n, 2100.0), "mat": np.ones(n, dtype=np.int32), "wall": np.zeros(n, dtype=np.int32)}


def test_flat_surface_is_at_the_lattice_top():
    s = sand_surface(_lattice(), DX, r_max=0.08)
    inner = s.r < 0.06
    # the kernel volume fraction is 0.5 about at the face of the top row (z = 0)
    assert np.all(np.abs(s.z_fraction[inner]) < DX / 4), s.z_fraction
    assert np.allclose(s.z_particle[inner], -DX / 2)


def test_dome_height_and_width():
    flat = sand_surface(_lattice(), DX, r_max=0.08)
    dome = sand_surface(_lattice(raise_by=0.02, dome_radius=0.03), DX, r_max=0.08)
    rise = dome.z_fraction - flat.z_fraction
    assert abs(rise[0] - 0.02) < DX / 4                    # H
    assert abs((dome.z_particle - flat.z_particle)[0] - 0.02) < 1e-12
    edge = dome.r[np.nonzero(rise > DX / 4)[0][-1]]
    assert abs(edge - 0.03) <= DX                          # W/2 within one bin of the dome's edge
    assert np.all(np.abs(rise[dome.r > 0.05]) < DX / 4)    # no rise beyond it


def test_quarter_and_full_agree():
    q = sand_surface(_lattice(0.02, 0.03, quarter=True), DX, quarter=True, r_max=0.08)
    f = sand_surface(_lattice(0.02, 0.03, quarter=False), DX, quarter=False, r_max=0.08)
    assert np.allclose(q.z_fraction[:6], f.z_fraction[:6], atol=1e-9)


def test_times_are_interpolated_between_frames():
    ej = Ejecta(np.array([0.0, 1e-4, 2e-4]), np.array([0.0, 0.05, 0.1]), np.array([0.0, 0.1, 0.2]),
                np.array([0.0, 0.05, 0.1]))
    at = at_times(ej, [0.5e-4, 1.8e-4])
    assert np.allclose(at["height"], [0.025, 0.09]) and np.allclose(at["width"], [0.05, 0.18])
