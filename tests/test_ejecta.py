"""The landmine's ejecta measurement (pysph_f.landmine) on synthetic frames
whose surface is known: a flat lattice and one with a raised dome."""
from __future__ import annotations

import numpy as np

from pysph_f.landmine import Ejecta, at_times, outer_radius, sand_surface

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


def test_outer_radius_leaves_out_a_swell_below_its_threshold():
    # a dome 20 mm high to r = 30 mm, then a swell falling linearly from 3 mm to 0 at r = 80 mm
    r = (np.arange(12) + 0.5) * DX
    rise = np.where(r < 0.03, 0.02, np.clip(0.003 * (0.08 - r) / 0.05, 0.0, None))
    # threshold dx/4 = 2.5 mm: inside the swell, where it falls to 2.5 mm (r = 38.3 mm)
    assert abs(outer_radius(r, rise, DX / 4, DX) - (0.08 - 0.05 * 2.5 / 3)) < 1e-12
    # 5 mm: the dome's edge, between the last dome bin (25 mm) and the first swell bin (35 mm)
    f = (0.02 - 0.005) / (0.02 - rise[3])
    assert abs(outer_radius(r, rise, 0.005, DX) - (0.025 + f * DX)) < 1e-12
    assert outer_radius(r, rise, 0.03, DX) == 0.0
    # the last bin above the threshold has no finite bin beyond it: r* is that bin's centre
    no_sand_beyond = np.full(len(r), 0.01)
    no_sand_beyond[-1] = np.nan
    assert outer_radius(r, no_sand_beyond, 0.005, DX) == r[-2]
