#!/usr/bin/env python3
"""The cost of a step against how much of the scene it computes, from a finished run's own
diagnostics: wall seconds a step and sleeping particles, by windows of steps, and the least-
squares line  seconds/step = floor + slope x (particles awake beyond the first step's).

With the active set most of a landmine scene is not computed, yet every step still sweeps
every particle it holds (the sort, the symmetry images, the guards, the walls' watch...). The
line's intercept is what a step costs with only the first step's awake particles (the charge
and the sand beside it): those sweeps, and the rows of that first awake set.
Not a test: nothing here asserts a time, and a run's wall times carry the machine's hour.

    python benchmarks/step_floor.py cases/landmine_3d/work/RUN.h5 [--windows 0 50 100 200 400 800 1200 1600]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import numpy as np


def step_costs(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Wall seconds of each step and the particles asleep at its start, from /diagnostics. With
    a row every diag_every steps (and one more at each frame: rows of one step are merged), each
    step of an interval between rows takes the interval's mean and its first row's count."""
    with h5py.File(path, "r") as f:
        if "diagnostics" not in f:
            raise ValueError(f"{path}: no /diagnostics; expected the output of a finished sphf run")
        diag = f["diagnostics"]
        for column in ("step", "wall_time", "asleep"):
            if column not in diag:
                raise ValueError(f"{path}: /diagnostics has no '{column}' column")
        step = np.rint(diag["step"][()]).astype(np.int64)
        wall, asleep = diag["wall_time"][()], diag["asleep"][()]
    last = np.append(step[1:] != step[:-1], True)      # the last row of each step
    step, wall, asleep = step[last], wall[last], asleep[last]
    steps = np.diff(step)
    # one entry a step: an interval's mean cost for each of its steps
    return np.repeat(np.diff(wall) / steps, steps), np.repeat(asleep[:-1], steps)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", type=Path, help="a run's HDF5 output")
    ap.add_argument("--windows", type=int, nargs="+", default=[0, 50, 100, 200, 400, 800, 1200, 1600],
                    help="first steps of the windows (the last runs to the end)")
    args = ap.parse_args()
    seconds, asleep = step_costs(args.run)
    awake = asleep[0] - asleep          # particles woken since the first step
    edges = [w for w in args.windows if w < seconds.size] + [seconds.size]
    print(f"{args.run.name}: {seconds.size} steps, {seconds.sum():.1f} s")
    print("| steps | s/step | asleep at the window's start |")
    print("|---|---|---|")
    for a, b in zip(edges[:-1], edges[1:]):
        print(f"| {a}-{b} | {seconds[a:b].mean():.4f} | {int(asleep[a])} |")
    slope, floor = np.polyfit(awake, seconds, 1)
    print(f"least squares: s/step = {floor:.4f} + {slope * 1e6:.2f} us x particles woken "
          f"(floor x steps: {floor * seconds.size:.0f} s of {seconds.sum():.0f} s)")


if __name__ == "__main__":
    main()
