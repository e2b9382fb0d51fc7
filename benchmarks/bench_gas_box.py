#!/usr/bin/env python3
"""Benchmark: a 3D ideal-gas box (periodic, jittered lattice, h = 1.5 dx) for a
fixed number of steps on 1 and 2 threads, through the sphf executable.

Prints and writes (results/gas_box.md) microseconds per particle-step, total and
per phase, neighbours per particle, parallel efficiency and peak memory per
particle. Not a test: nothing here asserts a time.

    python benchmarks/bench_gas_box.py [--n 100000] [--steps 30]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
from pathlib import Path

import pysph_f
from pysph_f import Deck

HERE = Path(__file__).resolve().parent
PHASES = ("neighbours", "eos", "continuity", "momentum", "integrate", "output")


def box_deck(n_target: int, steps: int, output: str) -> Deck:
    side = max(4, round(n_target ** (1 / 3)))
    dx = 1.0 / side
    return Deck.from_dict({
        "run": {"dim": 3, "t_end": 1.0, "max_steps": steps, "periodic": [True, True, True],
                "domain_lo": [0.0, 0.0, 0.0], "domain_hi": [1.0, 1.0, 1.0], "title": "gas box benchmark"},
        "output": {"path": output, "interval": 1.0, "progress": 0.0},
        "numerics": {"alpha": 1.0, "beta": 2.0},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4},
        "region": [{"lo": [0.0, 0.0, 0.0], "hi": [1.0, 1.0, 1.0], "material": "gas", "spacing": dx,
                    "rho": 1.0, "p": 1.0, "jitter": 0.1, "h_factor": 1.5}],
    })


def run_sphf(deck_path: Path, threads: int) -> int:
    """Run sphf; return the peak resident memory (bytes) of that process alone."""
    proc = subprocess.Popen([pysph_f.sphf_path(), "--quiet", "--threads", str(threads), str(deck_path)],
                            cwd=deck_path.parent, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(proc.stderr.read().decode())
    return usage.ru_maxrss * 1024


def measure(n_target: int, steps: int, threads: int, tmp: Path) -> dict:
    deck = box_deck(n_target, steps, "box.h5")
    path = tmp / f"box_{threads}.nml"
    deck.save(path)
    peak = run_sphf(path, threads)
    res = pysph_f.Results(tmp / "box.h5")
    a = res.attrs
    psteps = float(a["particle_steps"])
    row = {"n": res.n, "threads": threads, "steps": int(a["steps"]), "wall_s": float(a["wall_seconds"]),
           "neighbours": float(a["mean_neighbours"]), "peak_bytes": peak}
    row["core_us"] = 1e6 * row["wall_s"] * threads / psteps
    row["wall_us"] = 1e6 * row["wall_s"] / psteps
    for ph in PHASES:
        row[f"phase_{ph}"] = 1e6 * float(a[f"seconds_{ph}"]) * threads / psteps
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--steps", type=int, default=30)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = run_sphf_baseline(tmp)
        rows = [measure(args.n, args.steps, t, tmp) for t in (1, 2)]
    speedup = rows[0]["wall_s"] / rows[1]["wall_s"]
    lines = [f"# 3D ideal-gas box: {rows[0]['n']} particles, {rows[0]['steps']} steps, h = 1.5 dx", "",
             "Produced by `python benchmarks/bench_gas_box.py`. core-us = wall x threads / particle-steps;",
             "per-phase columns in the same unit. Memory: peak resident set of sphf, less that of a",
             f"tiny run ({base / 2**20:.1f} MiB), per particle.", "",
             "| threads | wall (s) | wall-us/p-step | core-us/p-step | " + " | ".join(PHASES)
             + " | neighbours/particle | bytes/particle |",
             "|---" * (6 + len(PHASES)) + "|"]
    for r in rows:
        lines.append(f"| {r['threads']} | {r['wall_s']:.2f} | {r['wall_us']:.2f} | {r['core_us']:.2f} | "
                     + " | ".join(f"{r[f'phase_{p}']:.2f}" for p in PHASES)
                     + f" | {r['neighbours']:.1f} | {(r['peak_bytes'] - base) / r['n']:.0f} |")
    lines += ["", f"Speed-up on 2 threads: {speedup:.2f}x (parallel efficiency {100 * speedup / 2:.0f} %)."]
    text = "\n".join(lines) + "\n"
    print(text)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "gas_box.md").write_text(text)


def run_sphf_baseline(tmp: Path) -> int:
    deck = box_deck(1000, 1, "tiny.h5")
    path = tmp / "tiny.nml"
    deck.save(path)
    return run_sphf(path, 1)


if __name__ == "__main__":
    main()
