#!/usr/bin/env python3
"""Benchmark: the landmine scene (quarter container by its symmetry planes) for a fixed
number of steps from t = 0, both soil models, three sizes, on 1 and 2 threads, through
the sphf executable.

Prints and writes (results/landmine.md) microseconds per particle-step, total and per
phase, neighbours per particle, the parallel efficiency on 2 threads and the peak memory:
the whole resident set of sphf per particle (an upper bound), and the slope between
consecutive sizes (what one more particle costs). Every particle the solver holds counts in "per particle-step" (real,
container dummies, images and the parked pool alike). Three more columns divide by less: the
scene's own particles (real and dummies, not the mirror images or the pool of slots they are
drawn from), and the particle-steps the rate passes computed (those given a neighbour row),
with the neighbour pairs per computed particle. Not a test: nothing here asserts a time.

    python benchmarks/bench_landmine.py [--steps 20] [--dx 12.5 8.34 5.6] [--model drucker_prager] [--repeat 3]
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import pysph_f
from bench_gas_box import PHASES, run_sphf
from pysph_f.landmine import SOIL_MODELS, landmine_deck

HERE = Path(__file__).resolve().parent
ALL_PHASES = PHASES + ("stress", "other")


def timed_run(deck: pysph_f.Deck, path: Path, threads: int, **labels) -> dict:
    """Run a deck (its output in path's folder) through sphf on `threads`: the row of
    wall time, core-us per particle-step in total and per phase, neighbours per particle
    and peak memory, with `labels` first."""
    deck.save(path)
    peak = run_sphf(path, threads)
    res = pysph_f.Results(path.parent / deck.get("output", "path"))
    a = res.attrs
    cost = res.cost()
    row = {**labels, "n": res.n, "threads": threads, "steps": int(a["steps"]), "wall_s": float(a["wall_seconds"]),
           "neighbours": float(a["mean_neighbours"]), "peak_bytes": peak, "core_us": cost["total"],
           **{f"phase_{ph}": cost["phases"].get(ph, 0.0) for ph in ALL_PHASES},
           # the scene's own particles (real and dummies; not images, not the parked pool) and the
           # particle-steps the rate passes computed (those with a row), with their pairs
           "scene": cost["scene_particles"], "core_us_scene": cost["per_scene"],
           "core_us_computed": cost["per_computed"], "pairs_per_computed": cost["pairs_per_computed"]}
    return row


def measure(model: str, dx_mm: float, steps: int, threads: int, tmp: Path) -> dict:
    deck = landmine_deck(model, dx_mm * 1e-3, output="lm.h5", quarter=True, frames=1)
    deck.set("run", "max_steps", steps)
    return timed_run(deck, tmp / f"lm_{model}_{dx_mm:g}_{threads}.nml", threads, model=model, dx_mm=dx_mm)


def median_run(runs: list[dict]) -> dict:
    """The run of median wall time (the lower middle one of an even count), with
    the range of core-us per particle-step over all of them."""
    ordered = sorted(runs, key=lambda r: r["wall_s"])
    row = dict(ordered[(len(ordered) - 1) // 2])
    row["core_us_range"] = (ordered[0]["core_us"], ordered[-1]["core_us"])
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--dx", type=float, nargs="+", default=[12.5, 8.34, 5.6], help="spacings in mm")
    ap.add_argument("--model", choices=SOIL_MODELS, action="append", help="default: both")
    ap.add_argument("--output", default="landmine.md", help="the table's name in benchmarks/results/")
    ap.add_argument("--repeat", type=int, default=1, metavar="N",
                    help="measure each size N times, 1 and 2 threads in turn: the row is the run of median "
                         "wall time, with the range over the N (this machine's timings vary by a quarter "
                         "from run to run)")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat}: expected at least 1")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for model in args.model or SOIL_MODELS:
            for dx in args.dx:
                runs = [[measure(model, dx, args.steps, t, tmp) for t in (1, 2)] for _ in range(args.repeat)]
                pair = [median_run([r[k] for r in runs]) for k in (0, 1)]
                pair[1]["speedup"] = pair[0]["wall_s"] / pair[1]["wall_s"]
                ratios = [r[0]["wall_s"] / r[1]["wall_s"] for r in runs]
                pair[1]["speedup_range"] = (min(ratios), max(ratios))
                rows += pair
    lines = [f"# Landmine scene (quarter), {args.steps} steps from t = 0", "",
             "Produced by `python benchmarks/bench_landmine.py`. core-us = wall x threads / particle-steps, "
             "every particle held counting (real, dummies, images, parked pool); per-phase columns in the "
             "same unit. Memory: peak resident set of sphf per particle, and its slope against the previous "
             "size of the same model and threads."
             + (f" Each row is the run of median wall time of {args.repeat}, 1 and 2 threads measured in turn; "
                "the ranges are over those runs (a speed-up's over the pairs)." if args.repeat > 1 else ""), "",
             "| model | dx (mm) | particles | threads | wall (s) | core-us/p-step | "
             + " | ".join(ALL_PHASES) + " | neighbours/particle | RSS bytes/particle | slope bytes/particle | "
             "speed-up 1->2 | scene particles | core-us/scene p-step | RSS bytes/scene particle | "
             "core-us/computed p-step | pairs/computed particle |"
             + (" core-us range | speed-up range |" if args.repeat > 1 else ""),
             "|---" * (15 + len(ALL_PHASES) + (2 if args.repeat > 1 else 0)) + "|"]
    previous: dict = {}
    for r in rows:
        prev = previous.get((r["model"], r["threads"]))
        slope = (f"{(r['peak_bytes'] - prev['peak_bytes']) / (r['n'] - prev['n']):.0f}"
                 if prev and r["n"] != prev["n"] else "")
        previous[(r["model"], r["threads"])] = r
        lines.append(f"| {r['model']} | {r['dx_mm']:g} | {r['n']} | {r['threads']} | {r['wall_s']:.2f} | "
                     f"{r['core_us']:.2f} | " + " | ".join(f"{r[f'phase_{p}']:.2f}" for p in ALL_PHASES)
                     + f" | {r['neighbours']:.1f} | {r['peak_bytes'] / r['n']:.0f} | {slope} | "
                     + (f"{r['speedup']:.2f}x" if "speedup" in r else "") + " |"
                     + f" {r['scene']} | {r['core_us_scene']:.2f} | {r['peak_bytes'] / r['scene']:.0f} | "
                     f"{r['core_us_computed']:.2f} | {r['pairs_per_computed']:.1f} |"
                     + (f" {r['core_us_range'][0]:.2f}-{r['core_us_range'][1]:.2f} | "
                        + (f"{r['speedup_range'][0]:.2f}-{r['speedup_range'][1]:.2f}x" if "speedup_range" in r else "")
                        + " |" if args.repeat > 1 else ""))
    text = "\n".join(lines) + "\n"
    print(text)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / args.output).write_text(text)


if __name__ == "__main__":
    main()
