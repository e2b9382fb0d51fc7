#!/usr/bin/env python3
"""The C4 slab at one resolution with several Courant numbers (&run cfl): whether
the peak pressure's distance from p_CJ is the time step's or the spacing's, and the
order of the energy balance's error in the step. Writes results/c4_slab_time_step.md.

    python cases/c4_slab_1d/time_step_study.py                      # 2000 particles, C = 0.05-0.3
    python cases/c4_slab_1d/time_step_study.py --particles 500 --cfl 0.1 0.2
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import pysph_f
from pysph_f.cases import c4_slab_deck, slab_summary
from pysph_f.jwl import C4, cj_state

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--particles", type=int, default=2000)
    ap.add_argument("--cfl", type=float, nargs="+", default=[0.05, 0.1, 0.2, 0.3],
                    help="Courant numbers, 0 < C <= 1 (default 0.05 0.1 0.2 0.3; the case's own is 0.2)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", type=Path, default=HERE / "results" / "c4_slab_time_step.md")
    args = ap.parse_args()
    p_cj = cj_state(C4).p
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for cfl in sorted(args.cfl):
            deck = c4_slab_deck(args.particles, output=str(Path(tmp) / f"slab_{cfl:g}.h5"),
                                threads=args.threads, frames=12)
            deck.set("run", "cfl", cfl)
            res = pysph_f.run(deck, threads=args.threads, progress=False)
            s = slab_summary(res)
            rows.append((cfl, int(res.attrs["steps"]), float(res.attrs["wall_seconds"]), s))
            print(f"C = {cfl:g}: {rows[-1][1]} steps, peak {s['peak'] / 1e9:.3f} GPa "
                  f"({s['peak'] / p_cj - 1:+.2%} of p_CJ), energy error {s['energy_error']:.1e}", flush=True)
    lines = [f"# C4 slab, {args.particles} particles: the time step", "",
             f"Produced by `python cases/c4_slab_1d/time_step_study.py --particles {args.particles} --cfl "
             + " ".join(f"{c:g}" for c in sorted(args.cfl)) + f"` ({args.threads} thread(s)); the case's deck "
             "otherwise (h = 1.5 dx, alpha = 1, beta = 10, KGC, beta burn, to 12 us). p_CJ = "
             f"{p_cj / 1e9:.2f} GPa. Order: log of the energy error's ratio over log of the step's, between "
             "neighbouring rows.", "",
             "| Courant number | steps | wall s | peak (GPa) | peak vs p_CJ | front (m/s) | energy error | order |",
             "|---|---|---|---|---|---|---|---|"]
    for k, (cfl, steps, wall, s) in enumerate(rows):
        order = "" if k == 0 else (
            f"{np.log(s['energy_error'] / rows[k - 1][3]['energy_error']) / np.log(cfl / rows[k - 1][0]):.2f}")
        lines.append(f"| {cfl:g} | {steps} | {wall:.1f} | {s['peak'] / 1e9:.3f} | {s['peak'] / p_cj - 1:+.2%} | "
                     f"{s['speed']:.0f} | {s['energy_error']:.1e} | {order} |")
    args.out.parent.mkdir(exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
