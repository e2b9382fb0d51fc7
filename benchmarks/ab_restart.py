#!/usr/bin/env python3
"""A/B of sphf builds on a late state of a run: each build restarts a fresh copy of the
run's output from its newest checkpoint for a fixed number of steps, the builds in turn,
several times; prints each build's phase seconds (the least over the repeats: this
machine's speed moves by a quarter from minute to minute, and alternating the builds
keeps the comparison fair) and whether its last frame equals the first build's to the bit.

A state late in a run is the workload that matters (the blast has spread, branches are no
longer the regular pattern of a lattice at rest); a benchmark from t = 0 is not that.
Not a test: nothing here asserts a time.

    python benchmarks/ab_restart.py RUN.h5 DECK.nml OLD_SPHF NEW_SPHF [--steps 30] [--repeat 3] [--threads 1]
    python benchmarks/ab_restart.py --from-start DECK.nml OLD_SPHF NEW_SPHF [...]
    python benchmarks/ab_restart.py RUN.h5 DECK.nml SPHF --threads 1 2   # one build's speed-up

With several --threads each build runs at each count in turn; one build is then enough, and
each row adds its speed-up against the build's first count.

DECK is the run's deck (cases/landmine_3d/work/<name>.nml); its t_end is lifted and its
output path redirected to the scratch copy, so the run's own file is never written.
With --from-start there is no run: each build runs DECK from t = 0 for --steps steps (the
scene of benchmarks/bench_landmine.py, made by pysph_f.landmine.landmine_deck).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import h5py
import numpy as np

import pysph_f


def newest_checkpoint(path: Path) -> tuple[int, dict[str, float]]:
    """The step of the newest complete checkpoint in a run's output, and the phase timers
    it holds (none in checkpoints older than the timers: a restart then starts them at 0)."""
    with h5py.File(path, "r") as f:
        if "checkpoint" not in f:
            raise ValueError(f"{path}: no /checkpoint group; expected the output of a run that passed a checkpoint")
        slots = [g for g in f["checkpoint"].values() if g.attrs.get("complete", 0) == 1]
        if not slots:
            raise ValueError(f"{path}: no complete checkpoint")
        newest = max(slots, key=lambda g: int(g.attrs["step"]))
        timers = {k[len("seconds_"):]: float(v) for k, v in newest.attrs.items() if k.startswith("seconds_")}
        return int(newest.attrs["step"]), timers


def last_frame(path: Path) -> dict[str, np.ndarray]:
    """The last frame's fields, and the diagnostics of every step (less the wall time) as
    'diagnostics/<column>'."""
    with h5py.File(path, "r") as f:
        frames = f["frames"]
        last = frames[sorted(frames, key=int)[-1]]
        fields = {k: last[k][()] for k in last if isinstance(last[k], h5py.Dataset)}
        diag = f.get("diagnostics")
        if diag is not None:
            fields.update({f"diagnostics/{k}": diag[k][()] for k in diag if k != "wall_time"})
        return fields


def symmetry_regions(deck: "pysph_f.Deck") -> set[int]:
    """The 1-based indices of the deck's regions that are symmetry pools (wall = 'symmetry')."""
    return {k + 1 for k, r in enumerate(deck.groups("region")) if str(r.get("wall", "")).lower() == "symmetry"}


def compare(ref: dict[str, np.ndarray], new: dict[str, np.ndarray], pool_regions: set[int]) -> str:
    """How a last frame and the diagnostics compare with the reference's: bitwise the same; the
    same on every particle outside the symmetry pool (its slots hold the mirror images and the
    parked slots, whose values no computation reads before it overwrites them) and in every
    diagnostic; or different."""
    if all(np.array_equal(ref[k], new[k], equal_nan=True) for k in ref):
        return "bitwise the reference"
    wall = ref.get("wall")
    if wall is not None and pool_regions and np.array_equal(wall, new.get("wall")):
        pool = np.isin(np.abs(wall), list(pool_regions))     # frames hold one particle a row
        outside = all(np.array_equal(ref[k][~pool], new[k][~pool], equal_nan=True)
                      if not k.startswith("diagnostics/") else np.array_equal(ref[k], new[k], equal_nan=True)
                      for k in ref)
        if outside:
            return "bitwise the reference on every particle outside the symmetry pool (its slots differ)"
    return "differs from the reference"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("paths", type=Path, nargs="+",
                    help="RUN.h5 (a run's output with a checkpoint; not with --from-start), DECK.nml, "
                         "then the sphf executables, the first the reference")
    ap.add_argument("--from-start", action="store_true", help="run the deck from t = 0, not from a checkpoint")
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1], help="thread counts, each run in turn")
    args = ap.parse_args()
    args.run = None if args.from_start else args.paths.pop(0)
    needed = 2 if len(args.threads) > 1 else 3
    if len(args.paths) < needed:
        ap.error(f"expected a deck and at least {needed - 1} sphf build(s) after it"
                 + ("" if args.from_start else " (after the run's HDF5 output)"))
    args.deck, args.builds = args.paths[0], args.paths[1:]
    cases = [(b, t) for b in args.builds for t in args.threads]
    start, at_checkpoint = (0, {}) if args.run is None else newest_checkpoint(args.run)
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE", HDF5_USE_FILE_LOCKING="FALSE")
    times: dict[tuple[Path, int], list[dict[str, float]]] = {c: [] for c in cases}
    frames: dict[tuple[Path, int], dict[str, np.ndarray]] = {}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        deck = pysph_f.Deck.load(args.deck)
        pool_regions = symmetry_regions(deck)
        deck.set("run", "t_end", 10.0 * float(deck.get("run", "t_end")))
        deck.set("run", "max_steps", start + args.steps)
        deck.set("output", "path", str(tmp / "run.h5"))
        deck.save(tmp / "deck.nml")
        for _ in range(args.repeat):
            for build, threads in cases:
                if args.run is None:
                    (tmp / "run.h5").unlink(missing_ok=True)
                    command = [str(build), str(tmp / "deck.nml")]
                else:
                    shutil.copy(args.run, tmp / "run.h5")
                    command = [str(build), "--restart", str(tmp / "run.h5"), str(tmp / "deck.nml")]
                subprocess.run(command + ["--threads", str(threads), "--quiet"], check=True, env=env,
                               stdout=subprocess.DEVNULL)
                with h5py.File(tmp / "run.h5", "r") as f:
                    times[build, threads].append({k[len("seconds_"):]: float(v) - at_checkpoint.get(k[len("seconds_"):], 0.0)
                                         for k, v in f.attrs.items() if k.startswith("seconds_")})
                frames[build, threads] = last_frame(tmp / "run.h5")
    source = args.deck.name + " from t = 0" if args.run is None else args.run.name + f" from step {start}"
    print(f"{source}: {args.steps} steps, least of {args.repeat} runs, seconds of each phase")
    reference = cases[0]
    totals = {c: min(sum(t.values()) for t in times[c]) for c in cases}
    for build, threads in cases:
        phases = {k: min(t[k] for t in times[build, threads]) for k in times[build, threads][0]}
        same = compare(frames[reference], frames[build, threads], pool_regions)
        shown = " ".join(f"{k} {v:.2f}" for k, v in phases.items() if v >= 0.01)
        speedup = ("" if threads == args.threads[0] else
                   f", {totals[build, args.threads[0]] / totals[build, threads]:.2f}x on {threads} threads")
        print(f"  {build}, {threads} thread(s): {shown}, total {totals[build, threads]:.2f}{speedup}; last frame "
              f"{same}")


if __name__ == "__main__":
    main()
