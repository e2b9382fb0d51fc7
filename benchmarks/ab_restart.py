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
    with h5py.File(path, "r") as f:
        frames = f["frames"]
        last = frames[sorted(frames, key=int)[-1]]
        return {k: last[k][()] for k in last if isinstance(last[k], h5py.Dataset)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("paths", type=Path, nargs="+",
                    help="RUN.h5 (a run's output with a checkpoint; not with --from-start), DECK.nml, "
                         "then the sphf executables, the first the reference")
    ap.add_argument("--from-start", action="store_true", help="run the deck from t = 0, not from a checkpoint")
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    args.run = None if args.from_start else args.paths.pop(0)
    if len(args.paths) < 3:
        ap.error("expected a deck and at least two sphf builds after it"
                 + ("" if args.from_start else " (after the run's HDF5 output)"))
    args.deck, args.builds = args.paths[0], args.paths[1:]
    start, at_checkpoint = (0, {}) if args.run is None else newest_checkpoint(args.run)
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE", HDF5_USE_FILE_LOCKING="FALSE")
    times: dict[Path, list[dict[str, float]]] = {b: [] for b in args.builds}
    frames: dict[Path, dict[str, np.ndarray]] = {}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        deck = pysph_f.Deck.load(args.deck)
        deck.set("run", "t_end", 10.0 * float(deck.get("run", "t_end")))
        deck.set("run", "max_steps", start + args.steps)
        deck.set("output", "path", str(tmp / "run.h5"))
        deck.save(tmp / "deck.nml")
        for _ in range(args.repeat):
            for build in args.builds:
                if args.run is None:
                    (tmp / "run.h5").unlink(missing_ok=True)
                    command = [str(build), str(tmp / "deck.nml")]
                else:
                    shutil.copy(args.run, tmp / "run.h5")
                    command = [str(build), "--restart", str(tmp / "run.h5"), str(tmp / "deck.nml")]
                subprocess.run(command + ["--threads", str(args.threads), "--quiet"], check=True, env=env,
                               stdout=subprocess.DEVNULL)
                with h5py.File(tmp / "run.h5", "r") as f:
                    times[build].append({k[len("seconds_"):]: float(v) - at_checkpoint.get(k[len("seconds_"):], 0.0)
                                         for k, v in f.attrs.items() if k.startswith("seconds_")})
                frames[build] = last_frame(tmp / "run.h5")
    source = args.deck.name + " from t = 0" if args.run is None else args.run.name + f" from step {start}"
    print(f"{source}: {args.steps} steps, {args.threads} thread(s), "
          f"least of {args.repeat} runs, seconds of each phase")
    reference = args.builds[0]
    for build in args.builds:
        phases = {k: min(t[k] for t in times[build]) for k in times[build][0]}
        total = min(sum(t.values()) for t in times[build])
        same = all(np.array_equal(frames[reference][k], frames[build][k], equal_nan=True)
                   for k in frames[reference])
        shown = " ".join(f"{k} {v:.2f}" for k, v in phases.items() if v >= 0.01)
        print(f"  {build}: {shown}, total {total:.2f}; last frame "
              f"{'bitwise the reference' if same else 'differs from the reference'}")


if __name__ == "__main__":
    main()
