#!/usr/bin/env python3
"""Compare two landmine runs by their results/*.json (no HDF5 needed): ejecta height
and width at the Table 3 times and at every frame, and the energies of products and
sand at every frame, each as the largest relative difference of B against A.

    python cases/landmine_3d/compare_results.py results/A.json results/B.json [--out results/X.md] [--h5 work/B.h5]

Made for the active set against the run that computes everything (issue 6: they must
agree within 0.5 %)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

SLEEP_TIMES = (0.0, 0.01, 0.03, 0.05, 0.10, 0.14, 0.18)
ENERGIES = ("kinetic_products", "kinetic_sand", "internal_products", "internal_sand", "chemical", "total")


def largest_relative(a, b, floor: float = 0.0) -> float:
    """max |b - a| / max(|a|, floor) over the entries both have."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    k = min(len(a), len(b))
    if k == 0:
        return float("nan")
    scale = np.maximum(np.abs(a[:k]), floor)
    return float(np.max(np.abs(b[:k] - a[:k]) / np.where(scale > 0, scale, 1.0)))


def compare(a: dict, b: dict) -> list[tuple[str, float]]:
    rows = [("height at the Table 3 times", largest_relative(a["height_mm"], b["height_mm"])),
            ("width at the Table 3 times", largest_relative(a["width_mm"], b["width_mm"])),
            # a frame's height may be ~0 early on: relative to the largest height instead
            ("height at every frame (of its largest)", largest_relative(
                a["frames_height_mm"], b["frames_height_mm"], floor=max(np.abs(a["frames_height_mm"])))),
            ("width at every frame (of its largest)", largest_relative(
                a["frames_width_mm"], b["frames_width_mm"], floor=max(np.abs(a["frames_width_mm"]))))]
    ea, eb = a.get("energy_frames", {}), b.get("energy_frames", {})
    for key in ENERGIES:
        if key in ea and key in eb:
            rows.append((f"{key.replace('_', ' ')} energy at every frame (of its largest)",
                         largest_relative(ea[key], eb[key], floor=max(np.abs(ea[key])))))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a", type=Path)
    ap.add_argument("b", type=Path)
    ap.add_argument("--out", type=Path, help="also write the table here (markdown)")
    ap.add_argument("--h5", type=Path, help="B's output (work/B.h5): the share of its particles asleep at "
                    "0, 0.01, 0.03, 0.05, 0.10, 0.14 and 0.18 ms, from its diagnostics")
    args = ap.parse_args()
    a, b = (json.loads(p.read_text()) for p in (args.a, args.b))
    lines = [f"# {b['name']} against {a['name']}", "",
             f"Produced by `python cases/landmine_3d/compare_results.py {args.a.name} {args.b.name}`. "
             f"A: {a['steps']} steps, {a['wall_s']:.0f} s on {a['threads']} threads; B: {b['steps']} steps, "
             f"{b['wall_s']:.0f} s on {b['threads']} threads"
             + (f"; B left {b['asleep_fraction']:.0%} of its particle-steps asleep" if b.get("asleep_fraction")
                else "") + ".", "",
             "| quantity | largest relative difference, B against A |", "|---|---|"]
    for what, value in compare(a, b):
        lines.append(f"| {what} | {value:.2e} |")
    if args.h5:
        from pysph_f.results import Results
        res = Results(args.h5)
        d = res.diagnostics
        lines += ["", "Share of B's particles asleep (not computed), every particle held counting:", "",
                  "| t (ms) | " + " | ".join(f"{t:g}" for t in SLEEP_TIMES) + " |",
                  "|---" * (len(SLEEP_TIMES) + 1) + "|",
                  "| asleep | " + " | ".join(f"{np.interp(t * 1e-3, d['t'], d['asleep']) / res.n:.0%}"
                                             for t in SLEEP_TIMES) + " |"]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
