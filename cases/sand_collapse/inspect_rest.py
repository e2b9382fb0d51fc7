#!/usr/bin/env python3
"""Who carries a collapse's kinetic energy: for the last frames of a run, the
sand's kinetic energy over its peak (from t = 0), the share the few fastest
grains hold, and those grains (position, speed, mean stress, whether
grain_separation made them stress-free), then the energy by |x| band. What a
run that will not come to rest needs looked at first.

    python cases/sand_collapse/inspect_rest.py cases/sand_collapse/work/drucker_prager_4mm.h5 [--frames 3] [--top 4] [--window S] [--creep S]
"""
from __future__ import annotations

import argparse

import numpy as np

from pysph_f.results import Results
from pysph_f.sand import creep_history

BANDS = [(0.0, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.4), (0.4, np.inf)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="a collapse run's HDF5 output")
    ap.add_argument("--frames", type=int, default=3, help="how many of the last frames")
    ap.add_argument("--top", type=int, default=4, help="how many of the fastest grains to list")
    ap.add_argument("--window", type=float, default=0.0, metavar="S",
                    help="also the kinetic energy's least and largest over its peak in each window of S seconds "
                         "from t = 0 (the history a rest test sees)")
    ap.add_argument("--creep", type=float, default=0.0, metavar="S",
                    help="also how fast the grains past |x| = 0.1 m still move, from frame to frame S seconds "
                         "apart from t = S on, and the in-plane friction angle their stress "
                         "mobilises (pysph_f.sand.creep_history): a pile can hold its kinetic energy below "
                         "the rest threshold and still creep")
    args = ap.parse_args()
    res = Results(args.run)
    d = res.diagnostics
    after = d["t"] >= 0
    peak = float(d["kinetic"][after].max())
    print(f"{args.run}: kinetic energy peak {peak:.4g} J (per m) from t = 0; "
          f"at the end {d['kinetic'][-1] / peak:.2e} of it at t = {d['t'][-1]:.4f} s")
    if args.window > 0:
        t, ke = d["t"][after], d["kinetic"][after] / peak
        for lo in np.arange(0.0, t[-1], args.window):
            inside = (t >= lo) & (t < lo + args.window)
            if inside.any():
                print(f"  {lo:.2f}-{lo + args.window:.2f} s: {ke[inside].min():.1e} - {ke[inside].max():.1e}")
    if args.creep > 0:
        for w in creep_history(res, args.creep):
            c = w.creep
            print(f"  creep {c.t0:.2f}-{c.t1:.2f} s: outward {c.outward_speed * 1e3:+.3f} mm/s, "
                  f"down {c.down_speed * 1e3:+.3f} mm/s over {c.band_grains} grains past |x| = 0.1 m; "
                  f"mean speed of all grains {c.mean_speed * 1e3:.3f} mm/s; friction they mobilise at "
                  f"{c.t1:.2f} s (deg): median {w.friction_median:.1f}, 90th percentile {w.friction_p90:.1f}")
    for k in range(max(res.nframes - args.frames, 0), res.nframes):
        fr = res.frame(k)
        sand = fr["wall"] == 0
        ke = 0.5 * fr["m"] * (fr["v"] ** 2).sum(axis=1) * sand
        total = ke.sum()
        order = np.argsort(ke)[::-1][:args.top]
        share = ke[order].sum() / total if total > 0 else 0.0
        print(f"t = {fr['t']:.4f} s: sand kinetic energy {total / peak:.2e} of the peak; the {args.top} fastest "
              f"grains hold {share:.0%}")
        p = -(fr["sigma"][:, 0] + fr["sigma"][:, 1] + fr["sigma"][:, 2]) / 3
        for i in order:
            speed = float(np.linalg.norm(fr["v"][i]))
            print(f"    x = ({fr['x'][i, 0]:+.4f}, {fr['x'][i, 1]:.4f}) m  |v| = {speed * 1e3:.1f} mm/s  "
                  f"p = {p[i]:.4g} Pa" + ("  (stress-free)" if np.all(fr["sigma"][i] == 0) else ""))
        ax = np.abs(fr["x"][:, 0])
        bands = ", ".join(f"|x| {lo:g}-{hi:g}: {ke[sand & (ax >= lo) & (ax < hi)].sum() / total:.0%}"
                          for lo, hi in BANDS if total > 0)
        print(f"    by band: {bands}")
    if "separated" in d:
        print(f"separated (stress-free) grains at the end: {int(d['separated'][-1])}")


if __name__ == "__main__":
    main()
