#!/usr/bin/env python3
"""Benchmark: the 1D C4 slab and the 2D sand collapse (both soil models) for a fixed
number of steps, on 1 and 2 threads, through the sphf executable: the companions of
bench_landmine.py for the two smaller validation cases.

Prints and writes (results/cases.md) microseconds per particle-step, total and per
phase, neighbours per particle, the 2-thread speed-up and the peak resident memory of
sphf per particle (with its fixed part: these scenes are small, so it is large per
particle). Not a test: nothing here asserts a time.

    python benchmarks/bench_cases.py [--steps 2000] [--slab 2000 8000] [--collapse-dx 8 4]
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from bench_landmine import ALL_PHASES, timed_run
from pysph_f.cases import c4_slab_deck
from pysph_f.sand import sand_collapse_deck

HERE = Path(__file__).resolve().parent


def measure(case: str, size: float, steps: int, threads: int, tmp: Path) -> dict:
    if case == "c4_slab":
        deck = c4_slab_deck(int(size), output="case.h5", frames=1)
    else:
        # the collapse from its geostatic start, settle phase and run-out alike
        deck = sand_collapse_deck(case.split(":")[1], size * 1e-3, output="case.h5", frames=1)
    deck.set("run", "max_steps", steps)
    return timed_run(deck, tmp / f"case_{threads}.nml", threads, case=case, size=size)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--slab", type=int, nargs="+", default=[2000, 8000], help="slab particle counts")
    ap.add_argument("--collapse-dx", type=float, nargs="+", default=[8.0, 4.0], help="collapse spacings, mm")
    args = ap.parse_args()
    jobs = [("c4_slab", n) for n in args.slab]
    jobs += [(f"sand_collapse:{m}", dx) for m in ("drucker_prager", "hypoplastic") for dx in args.collapse_dx]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for case, size in jobs:
            pair = [measure(case, size, args.steps, t, Path(tmp)) for t in (1, 2)]
            pair[1]["speedup"] = pair[0]["wall_s"] / pair[1]["wall_s"]
            rows += pair
    lines = [f"# The C4 slab and the sand collapse, {args.steps} steps", "",
             "Produced by `python benchmarks/bench_cases.py`. Size: particles (slab) or dx in mm (collapse). "
             "core-us = wall x threads / particle-steps, every particle counting (dummies too); per-phase "
             "columns in the same unit. Memory: peak resident set of sphf per particle, the program's fixed "
             "part included.", "",
             "| case | size | particles | threads | steps | wall (s) | core-us/p-step | " + " | ".join(ALL_PHASES)
             + " | neighbours/particle | RSS bytes/particle | speed-up 1->2 |",
             "|---" * (10 + len(ALL_PHASES)) + "|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['size']:g} | {r['n']} | {r['threads']} | {r['steps']} | "
                     f"{r['wall_s']:.2f} | {r['core_us']:.2f} | "
                     + " | ".join(f"{r[f'phase_{p}']:.2f}" for p in ALL_PHASES)
                     + f" | {r['neighbours']:.1f} | {r['peak_bytes'] / r['n']:.0f} | "
                     + (f"{r['speedup']:.2f}x" if "speedup" in r else "") + " |")
    text = "\n".join(lines) + "\n"
    print(text)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "cases.md").write_text(text)


if __name__ == "__main__":
    main()
