#!/usr/bin/env python3
"""The C4 slab's peak pressure frame by frame, for one resolution: how the front's
pressure approaches p_CJ as the detonation runs (the study's table gives only the
largest), with the largest density, and the profile around the last frame's peak.

    python cases/c4_slab_1d/peak_history.py --particles 2000
    python cases/c4_slab_1d/peak_history.py --particles 8000 --no-beta-burn
    python cases/c4_slab_1d/peak_history.py --particles 2000 --frames 1200 --last 1

With --frames N the 12 us are sampled by N frames; with --last T, instead of the table, the
peak's range over the frames of three windows of T us (from 4 us, from 8 us, and the last):
how much the frames' sampling of the front (it crosses a particle every dx/D) moves the peak.
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import pysph_f
from pysph_f.cases import c4_slab_deck
from pysph_f.jwl import C4, cj_state


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=int, default=2000)
    ap.add_argument("--no-beta-burn", action="store_true", help="the programmed burn alone")
    ap.add_argument("--alpha", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--frames", type=int, default=12, help="frames over the 12 us (default 12)")
    ap.add_argument("--last", type=float, metavar="T_US", help="print the peak's range over windows of T us "
                    "instead of the frame table")
    args = ap.parse_args()
    cj = cj_state(C4)
    dx = 0.2 / args.particles
    with tempfile.TemporaryDirectory() as tmp:
        deck = c4_slab_deck(args.particles, output=str(Path(tmp) / "slab.h5"), threads=args.threads,
                            frames=args.frames,
                            beta_burn=not args.no_beta_burn, alpha=args.alpha)
        res = pysph_f.run(deck, progress=False)
        print(f"{args.particles} particles, beta burn {'off' if args.no_beta_burn else 'on'}, alpha {args.alpha:g}; "
              f"p_CJ = {cj.p / 1e9:.2f} GPa, rho_CJ = {cj.rho:.0f} kg/m3")
        if args.last:
            t = np.array([res.frame(k)["t"] for k in range(res.nframes)])
            peak = np.array([res.frame(k)["p"].max() for k in range(res.nframes)]) / cj.p - 1
            t_end = t[-1]
            for lo in (4e-6, 8e-6, t_end - args.last * 1e-6):
                w = (t >= lo - 1e-12) & (t <= lo + args.last * 1e-6 + 1e-12)
                print(f"{lo * 1e6:5.2f}-{(lo + args.last * 1e-6) * 1e6:5.2f} us, {w.sum()} frames "
                      f"(the front crosses {C4.D * args.last * 1e-6 / dx:.0f} dx): peak vs CJ "
                      f"{peak[w].min():+.2%} to {peak[w].max():+.2%}, mean {peak[w].mean():+.2%}")
            return
        print("| t (us) | front run (dx) | peak (GPa) | peak vs CJ | largest rho (kg/m3) |")
        print("|---|---|---|---|---|")
        for k in range(1, res.nframes):
            fr = res.frame(k)
            print(f"| {fr['t'] * 1e6:.0f} | {C4.D * fr['t'] / dx:.0f} | {fr['p'].max() / 1e9:.2f} | "
                  f"{fr['p'].max() / cj.p - 1:+.1%} | {fr['rho'].max():.0f} |")
        fr = res.frame(res.nframes - 1)
        x = fr["x"][:, 0]
        right = x > 0
        order = np.argsort(x[right])
        xs, ps, rs = x[right][order], fr["p"][right][order], fr["rho"][right][order]
        i = int(np.argmax(ps))
        print(f"\nlast frame around its peak (x from the peak in dx; the front at D t = {C4.D * fr['t']:.5f} m):")
        for k in range(max(i - 8, 0), min(i + 6, len(xs))):
            print(f"  {(xs[k] - xs[i]) / dx:+6.2f} dx  p {ps[k] / 1e9:7.3f} GPa  rho {rs[k]:7.1f}")


if __name__ == "__main__":
    main()
