#!/usr/bin/env python3
"""The detonation products' thermodynamic state, frame by frame: the lowest specific internal
energy, the lowest isentrope constant against the CJ state's (C/C_CJ, pysph_f.jwl.JWL.isentrope_constant:
a burnt particle starts at or above 1 and no physical process lowers it), the mass fraction below
0.9, and per layer of the charge (by height at t = 0) its mean height, its density range and its
energy range.

    python cases/landmine_3d/inspect_products.py work/RUN.h5 [--every 2]
"""
from __future__ import annotations

import argparse

import numpy as np

from pysph_f.jwl import C4, cj_state
from pysph_f.results import Results

PRODUCTS = 2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("h5")
    ap.add_argument("--every", type=int, default=1, help="every this many frames (default 1)")
    args = ap.parse_args()
    res = Results(args.h5)
    cj = cj_state(C4)
    c_cj = C4.isentrope_constant(cj.rho, cj.e)
    f0 = res.frame(0)
    idx = np.where((f0["mat"] == PRODUCTS) & (f0["wall"] == 0))[0]
    z0 = np.round(f0["x"][idx, 2] * 1e3, 1)
    print(f"{args.h5}: {len(idx)} products particles in {len(set(z0))} layers")
    for k in range(1, res.nframes, args.every):
        fr = res.frame(k)
        rho, e, m = fr["rho"][idx], fr["e"][idx], fr["m"][idx]
        ratio = C4.isentrope_constant(rho, e) / c_cj
        print(f"  t = {fr['t'] * 1e6:5.1f} us: lowest e {e.min() / 1e6:7.2f} MJ/kg, lowest C/C_CJ {ratio.min():7.2f}, "
              f"mass below 0.9 C_CJ {m[ratio < 0.9].sum() / m.sum():.2f}")
        for z in sorted(set(z0)):
            sel = z0 == z
            print(f"      layer z0 = {z:6.1f} mm: z {fr['x'][idx[sel], 2].mean() * 1e3:7.1f} mm, rho {rho[sel].min():5.0f}-"
                  f"{rho[sel].max():5.0f} kg/m3, e {e[sel].min() / 1e6:6.2f} to {e[sel].max() / 1e6:5.2f} MJ/kg")


if __name__ == "__main__":
    main()
