#!/usr/bin/env python3
"""Where does the ejecta's width come from? The sand surface's rise z_s(r) - z0(r) by
radial bin at one time, beside what the sand under it did since t = 0: in each bin,
for the sand that started in the top layers (the top ``--layers`` rows) and for the
sand below it down to ``--depth`` rows, the mean vertical and radial displacement,
the mean vertical velocity, the volumetric strain rho0/rho - 1 (positive: dilated)
and the mean pressure -tr(sigma)/3.

A rise carried by a dilating top layer (strain > 0, the column below at rest) is the
sand's own dilatancy; a rise with the column below moving up as much, at its initial
density, is the sand pushed from below. The issue's width counts every rise above
dx/4, so a shallow swell far from the dome widens W as much as the dome does; the
first table gives the width 2 r* at the Table 3 times for several thresholds of the
rise (pysph_f.landmine.outer_radius; dx/4 is the issue's).

    python cases/landmine_3d/inspect_heave.py work/RUN.h5 --dx 8.34 [--t 0.18] [--out results/heave_RUN.md]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pysph_f.landmine import TABLE3_TIMES, outer_radius, sand_surface
from pysph_f.results import Results

SAND = 1
THRESHOLDS_MM = (2.0, 5.0, 10.0)   # beside dx/4: fixed rises, the same at every spacing
COMPACTION = 0.01                  # the volumetric strain that marks the compaction front


def shown_path(path: str) -> str:
    """The run's path from the repository root when it lies inside it (the command as a
    reader would type it there), else as given."""
    here = Path(__file__).resolve().parents[2]
    try:
        return str(Path(path).resolve().relative_to(here))
    except ValueError:
        return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("h5")
    ap.add_argument("--dx", type=float, required=True, help="spacing in mm")
    ap.add_argument("--t", type=float, default=0.18, help="time in ms (the nearest frame)")
    ap.add_argument("--layers", type=int, default=2, help="rows counted as the top layer")
    ap.add_argument("--depth", type=int, default=8, help="rows down to which the layer below reaches")
    ap.add_argument("--full", action="store_true", help="the run is the whole container, not a quarter")
    ap.add_argument("--out", help="also write the tables to this markdown file")
    args = ap.parse_args()
    dx = args.dx * 1e-3
    res = Results(args.h5)
    k = res.frame_at(args.t * 1e-3)
    f0, fr = res.frame(0), res.frame(k)
    quarter = not args.full
    s0 = sand_surface(f0, dx, SAND, quarter)
    lines = [f"# Where the width comes from: {Path(args.h5).name}", "",
             f"`python cases/landmine_3d/inspect_heave.py {shown_path(args.h5)} --dx {args.dx:g} --t {args.t:g}"
             + (" --full" if args.full else "") + "`", "",
             "Width W = 2 r* (mm), r* the largest radius where the surface's rise exceeds the threshold:", "",
             "| t (ms) | dx/4 (the issue's) | " + " | ".join(f"{t:g} mm" for t in THRESHOLDS_MM) + " |",
             "|---|---|" + "---|" * len(THRESHOLDS_MM)]
    for t in TABLE3_TIMES:
        kt = res.frame_at(t)
        st = s0 if kt == 0 else sand_surface(res.frame(kt), dx, SAND, quarter)
        rt = st.z_fraction - s0.z_fraction
        widths = [2 * outer_radius(st.r, rt, thr, dx) * 1e3 for thr in (dx / 4,) + tuple(v * 1e-3 for v in THRESHOLDS_MM)]
        lines.append(f"| {res.times[kt] * 1e3:.2f} | " + " | ".join(f"{w:.1f}" for w in widths) + " |")
    s = sand_surface(fr, dx, SAND, quarter)
    rise = s.z_fraction - s0.z_fraction
    sand = (f0["mat"] == SAND) & (f0["wall"] == 0)
    z0 = f0["x"][:, 2]
    top = sand & (z0 > -args.layers * dx)
    below = sand & (z0 <= -args.layers * dx) & (z0 > -args.depth * dx)
    r0 = np.hypot(f0["x"][:, 0], f0["x"][:, 1])
    r1 = np.hypot(fr["x"][:, 0], fr["x"][:, 1])
    dz = fr["x"][:, 2] - z0
    dr = r1 - r0
    vz = fr["v"][:, 2]
    strain = f0["rho"] / fr["rho"] - 1.0
    p = -fr["sigma"][:, :3].sum(axis=1) / 3.0 if "sigma" in fr else fr["p"]
    # each particle's radial bin by where it started (bin b has its centre at s.r[b])
    start_bin = np.floor(r0 / dx).astype(int)

    def bin_mean(values: np.ndarray, group: np.ndarray, b: int) -> float:
        sel = group & (start_bin == b)
        return float(values[sel].mean()) if sel.any() else np.nan

    # the compaction front: the last bin where the layer below is compacted by more than COMPACTION
    compaction = np.array([-bin_mean(strain, below, b) for b in range(len(s.r))])
    front = outer_radius(s.r, compaction, COMPACTION, dx)
    lines += ["", f"At t = {fr['t'] * 1e3:.3f} ms, by radial bin of the sand's starting radius: the surface's "
              f"rise, and the mean of what the top layer (starting 0-{args.layers} dx deep) and the layer below "
              f"({args.layers}-{args.depth} dx) did since t = 0: vertical and radial displacement, vertical "
              "velocity, volumetric strain rho0/rho - 1 (positive: dilated), pressure -tr(sigma)/3.", "",
              f"Compaction front (the layer below compacted by more than {COMPACTION:.0%}, "
              f"rho0/rho - 1 < -{COMPACTION:g}): r = {front * 1e3:.1f} mm.", "",
              "| r (mm) | rise (mm) | top dz (mm) | top dr (mm) | top vz (m/s) | top strain | top p (kPa) "
              "| below dz (mm) | below dr (mm) | below vz (m/s) | below strain | below p (kPa) |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for b, r in enumerate(s.r):
        if r > 0.2:
            break
        cells = []
        for group in (top, below):
            dz_b, dr_b, vz_b, strain_b, p_b = (bin_mean(v, group, b) for v in (dz, dr, vz, strain, p))
            cells.append(" | " * 4 if np.isnan(dz_b) else
                         f"{dz_b * 1e3:.2f} | {dr_b * 1e3:.2f} | {vz_b:.1f} | {strain_b:.4f} | {p_b * 1e-3:.1f}")
        lines.append(f"| {r * 1e3:.1f} | {rise[b] * 1e3:.2f} | {cells[0]} | {cells[1]} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
