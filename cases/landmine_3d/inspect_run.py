#!/usr/bin/env python3
"""Per-frame state of a landmine run: the largest sand pressure, the smallest sand
density and how many sand parcels are below rho0/10, the fastest sand on the axis
(r < 2 dx), the mirror images and parked pool slots; what set the steps (dt_by), the
largest substep count; and, with --solid, the dome height by the solid content
sum_j m_j W / rho0 >= 0.5 beside the README's volume fraction.

    python cases/landmine_3d/inspect_run.py work/RUN.h5 --dx 12.5 [--solid] [--full]
"""
from __future__ import annotations

import argparse

import numpy as np

from pysph_f.landmine import at_times, ejecta
from pysph_f.results import Results

RHO0_SAND = 2100.0


class _SolidContent:
    """The run seen with every sand parcel at its reference volume m/rho0."""

    def __init__(self, res: Results):
        self.res, self.nframes, self.times = res, res.nframes, res.times

    def frame(self, k: int) -> dict:
        fr = dict(self.res.frame(k))
        fr["rho"] = np.where(fr["mat"] == 1, RHO0_SAND, fr["rho"])
        return fr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("h5")
    ap.add_argument("--dx", type=float, required=True, help="spacing in mm")
    ap.add_argument("--full", action="store_true", help="a whole-container run (default: quarter)")
    ap.add_argument("--solid", action="store_true", help="also the height by the solid content")
    args = ap.parse_args()
    dx = args.dx * 1e-3
    res = Results(args.h5)
    d = res.diagnostics
    by = d["dt_by"].astype(int) if "dt_by" in d else None
    print(f"{args.h5}: {res.n} particles, {len(d['t'])} steps")
    if by is not None:
        names = {1: "waves", 2: "stress rate", 3: "density rate", 4: "front", 5: "fixed", 6: "frame/end"}
        print("  steps set by: " + ", ".join(f"{names.get(k, k)} {int((by == k).sum())}" for k in np.unique(by) if k))
    if "max_substeps" in d:
        print(f"  largest substep count {int(d['max_substeps'].max())}, most particles substepped "
              f"{int(d['substepped'].max())}")
    for k in range(res.nframes):
        fr = res.frame(k)
        sand = (fr["mat"] == 1) & (fr["wall"] == 0)
        p = -fr["sigma"][sand][:, :3].mean(axis=1)
        rho = fr["rho"][sand]
        axis = sand & (np.hypot(fr["x"][:, 0], fr["x"][:, 1]) < 2 * dx)
        speed = np.linalg.norm(fr["v"][axis], axis=1).max() if axis.any() else 0.0
        print(f"  t = {fr['t'] * 1e3:.3f} ms: max sand p {p.max():.3e} Pa, min sand rho {rho.min():.1f} "
              f"({int((rho < RHO0_SAND / 10).sum())} below rho0/10), axis speed {speed:.0f} m/s, "
              f"images {int((fr['wall'] > 0).sum())} (with walls), parked {int((fr['wall'] < 0).sum())}")
    if args.solid:
        for label, run in (("volume fraction", res), ("solid content", _SolidContent(res))):
            at = at_times(ejecta(run, dx, quarter=not args.full))
            print(f"  H by {label}: " + ", ".join(f"{h * 1e3:.1f}" for h in at["height"]) + " mm at "
                  + ", ".join(f"{t * 1e3:.2f}" for t in at["t"]) + " ms")


if __name__ == "__main__":
    main()
