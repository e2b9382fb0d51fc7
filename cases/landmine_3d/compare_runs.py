#!/usr/bin/env python3
"""Compare two landmine runs frame by frame over the frames they share: sand kinetic
energy, the largest sand pressure and density, ejecta height and width (mm).

    python cases/landmine_3d/compare_runs.py work/A.h5 work/B.h5 --dx 12.5 [--full]

Used for the hypoplastic substeps against the global stress-rate step limit
(results/substeps_vs_dtlimit.md)."""
from __future__ import annotations

import argparse

import numpy as np

from pysph_f.landmine import ejecta
from pysph_f.results import Results


def sand_state(frame: dict) -> tuple[float, float, float]:
    sand = (frame["mat"] == 1) & (frame["wall"] == 0)
    ke = 0.5 * (frame["m"][sand] * (frame["v"][sand] ** 2).sum(axis=1)).sum()
    p = -frame["sigma"][sand][:, :3].mean(axis=1)
    return float(ke), float(p.max()), float(frame["rho"][sand].max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--dx", type=float, required=True, help="spacing in mm")
    ap.add_argument("--full", action="store_true", help="whole-container runs (default: quarter)")
    args = ap.parse_args()
    ra, rb = Results(args.a), Results(args.b)
    n = min(ra.nframes, rb.nframes)
    ea, eb = ejecta(ra, args.dx * 1e-3, quarter=not args.full), ejecta(rb, args.dx * 1e-3, quarter=not args.full)
    steps = [int(np.searchsorted(r.diagnostics["t"], r.times[n - 1])) for r in (ra, rb)]
    print(f"A = {args.a}\nB = {args.b}\nsteps to t = {ra.times[n - 1] * 1e3:.3f} ms: A {steps[0]}, B {steps[1]}\n")
    print("| t (ms) | sand KE A (J) | B | rel. diff | max sand p A (Pa) | B | max rho A | B | "
          "H A (mm) | H B | W A (mm) | W B |")
    print("|" + "---|" * 12)
    for k in range(n):
        ka, pa, da = sand_state(ra.frame(k))
        kb, pb, db = sand_state(rb.frame(k))
        rel = abs(ka - kb) / max(abs(kb), 1e-300)
        print(f"| {ra.times[k] * 1e3:.3f} | {ka:.1f} | {kb:.1f} | {rel:.1e} | {pa:.3e} | {pb:.3e} | {da:.0f} | "
              f"{db:.0f} | {ea.height[k] * 1e3:.2f} | {eb.height[k] * 1e3:.2f} | {ea.width[k] * 1e3:.1f} | "
              f"{eb.width[k] * 1e3:.1f} |")


if __name__ == "__main__":
    main()
