#!/usr/bin/env python3
"""Does the products' top layer stay under the sand cover? Per frame, the products
particle that starts nearest the axis in the charge's top layer: its height, vertical
speed, density, pressure and smoothing length, its distance to the three nearest sand
particles (in dx and as q = r/h_ij; the cubic spline's repulsion falls off below
q = 2/3) and how many sand particles are still above it in its column.

    python cases/landmine_3d/inspect_cover.py work/RUN.h5 --dx 6.25
"""
from __future__ import annotations

import argparse

import numpy as np

from pysph_f.results import Results

SAND, PRODUCTS = 1, 2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("h5")
    ap.add_argument("--dx", type=float, required=True, help="spacing in mm")
    args = ap.parse_args()
    dx = args.dx * 1e-3
    res = Results(args.h5)
    f0 = res.frame(0)
    products = np.where((f0["mat"] == PRODUCTS) & (f0["wall"] == 0))[0]
    x0 = f0["x"]
    top = products[np.isclose(x0[products, 2], x0[products, 2].max())]
    i = top[np.argmin(np.hypot(x0[top, 0], x0[top, 1]))]
    print(f"{args.h5}: products particle {i} from ({', '.join(f'{c * 1e3:.1f}' for c in x0[i])}) mm")
    for k in range(res.nframes):
        fr = res.frame(k)
        xi = fr["x"][i]
        sand = (fr["mat"] == SAND) & (fr["wall"] == 0)
        dist = np.linalg.norm(fr["x"][sand] - xi, axis=1)
        near = np.argsort(dist)[:3]
        q = dist[near] / (0.5 * (fr["h"][sand][near] + fr["h"][i]))
        column = sand & (np.hypot(fr["x"][:, 0] - xi[0], fr["x"][:, 1] - xi[1]) < 0.5 * dx) & (fr["x"][:, 2] > xi[2])
        print(f"  t = {fr['t'] * 1e6:6.1f} us: z {xi[2] * 1e3:7.1f} mm, vz {fr['v'][i, 2]:6.0f} m/s, "
              f"rho {fr['rho'][i]:6.0f}, p {fr['p'][i]:.2e} Pa, h {fr['h'][i] / dx:.2f} dx; nearest sand "
              f"{' '.join(f'{r:.2f}' for r in dist[near] / dx)} dx (q {' '.join(f'{v:.2f}' for v in q)}); "
              f"sand above in its column {int(column.sum())}")


if __name__ == "__main__":
    main()
