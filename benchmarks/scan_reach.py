#!/usr/bin/env python3
"""How far the neighbour scan reaches in a run's last frame: for each particle that gets a
row, the cells per axis its scan visits with the global reach grow (h_i + h_max) and with the
local reach of sph_neighbours (h_max replaced by the largest h of the cells near it,
cell_hnear), and the mean number of cells visited, (2k + 1)^3, each way.

A reconstruction in numpy of what the solver does, not a call of it: the cell side
max(2 h_min, h_max / 2) of neighbours_sort (the grid's growth for far-flung particles
ignored), grow = 1, and "gets a row" read as a real particle (wall = 0) with a nonzero
wake flag (runs with the active set) or any real particle (runs without). Not a test.

    python benchmarks/scan_reach.py cases/landmine_3d/work/RUN.h5 [RUN2.h5 ...]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pysph_f import Results


def box_max(a: np.ndarray, fill: float) -> np.ndarray:
    """Each cell's largest value over the 3^3 cells around it (fill beyond the grid)."""
    p = np.pad(a, 1, constant_values=fill)
    out = np.full(a.shape, fill)
    n0, n1, n2 = a.shape
    for i in range(3):
        for j in range(3):
            for k in range(3):
                out = np.maximum(out, p[i:i + n0, j:j + n1, k:k + n2])
    return out


def scan_reach(path: Path) -> dict:
    last = Results(path).frame(-1)
    x, h, wall, t = last["x"], last["h"], last["wall"], last["t"]
    wake = last.get("wake", np.ones(len(h), dtype=int))
    if x.shape[0] == 3 and x.shape[1] != 3:
        x = x.T
    live = wall >= 0
    hmin, hmax = h[live].min(), h[live].max()
    side = max(2.0 * hmin, 0.5 * hmax)
    lo = x[live].min(axis=0)
    ncell = ((x[live].max(axis=0) - lo) // side).astype(int) + 1
    cell = np.clip(((x - lo) // side).astype(int), 0, ncell - 1)
    cell_hmax = np.full(ncell, -1.0)
    np.maximum.at(cell_hmax, tuple(cell[live].T), h[live])
    levels = int(np.ceil(2.0 * hmax / side))
    near = [cell_hmax]
    for _ in range(levels):
        near.append(box_max(near[-1], -1.0))
    rows = live & (wall == 0) & (wake != 0)
    h_i, c_i = h[rows], cell[rows]
    k_global = np.ceil((h_i + hmax) / side).astype(int)
    k = k_global.copy()
    for _ in range(levels):
        h_near = np.full(len(k), hmax)
        for lev in range(1, levels + 1):
            sel = k == lev
            h_near[sel] = near[lev][tuple(c_i[sel].T)]
        k = np.minimum(k, np.ceil((h_i + h_near) / side).astype(int))
    return {"t_ms": t * 1e3, "h_max": hmax, "side": side, "rows": int(rows.sum()),
            "k_global": np.bincount(k_global), "k_local": np.bincount(k),
            "cells_global": float(np.mean((2 * k_global + 1) ** 3)), "cells_local": float(np.mean((2 * k + 1) ** 3))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", type=Path, nargs="+", help="runs' HDF5 outputs")
    args = ap.parse_args()
    for path in args.runs:
        r = scan_reach(path)
        share = lambda counts: ", ".join(f"k={k}: {c / r['rows']:.0%}" for k, c in enumerate(counts) if c)  # noqa: E731
        print(f"{path.name} at {r['t_ms']:.3f} ms: h_max {r['h_max']:.4f} m, cell side {r['side']:.4f} m, "
              f"{r['rows']} particles with rows")
        print(f"  global reach: {share(r['k_global'])}; mean cells visited {r['cells_global']:.0f}")
        print(f"  local reach:  {share(r['k_local'])}; mean cells visited {r['cells_local']:.0f}")


if __name__ == "__main__":
    main()
