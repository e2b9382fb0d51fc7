#!/usr/bin/env python3
"""Sod shock-tube validation: 1D and 3D resolution studies against the exact
Riemann solution. Writes results/sod_convergence.{md,csv} and PNGs.

    python cases/sod/run_sod.py            # the full study, without and with KGC (about 10 minutes)
    python cases/sod/run_sod.py --quick    # two coarse resolutions per dim
"""
from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pysph_f  # noqa: E402
from pysph_f.cases import observed_orders, sod_deck, sod_exact_profile, sod_l1_errors, sod_plateau  # noqa: E402
from pysph_f.plot import plot_profiles  # noqa: E402

HERE = Path(__file__).resolve().parent
STUDY = {1: [1 / 200, 1 / 400, 1 / 800, 1 / 1600], 3: [0.02, 0.01, 0.005]}
QUICK = {1: [1 / 200, 1 / 400], 3: [0.02]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    work = HERE / "work"
    out = HERE / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    study = QUICK if args.quick else STUDY
    rows = []
    for kgc in (False, True):
        for dim, dxs in study.items():
            for dx in dxs:
                rows.append(run_one(dim, dx, kgc, args.threads, work))
    write_tables(rows, out)
    plot_study(rows, out)


def run_one(dim: int, dx: float, kgc: bool, threads: int, work: Path) -> dict:
    name = f"sod_{dim}d_{1 / dx:.0f}" + ("_kgc" if kgc else "")
    deck = sod_deck(dim, dx, output=str(work / f"{name}.h5"), threads=threads)
    deck.set("numerics", "kgc", kgc)
    deck.save(work / f"{name}.nml")
    t0 = time.perf_counter()
    res = pysph_f.run(deck, progress=True)
    wall = time.perf_counter() - t0
    err = sod_l1_errors(res)
    plateau = sod_plateau(res)
    threads_used = int(res.attrs["threads"])
    print(f"dim {dim} dx {dx:.5f} kgc {kgc}: {res.n} particles, {wall:.1f} s, L1 rho {err['rho']:.4g} "
          f"v {err['v']:.4g} p {err['p']:.4g}, plateau rho {plateau['rho']:.4f} p {plateau['p']:.4f}")
    return {"dim": dim, "kgc": kgc, "dx_left": dx, "particles": res.n, "steps": int(res.attrs["steps"]),
            "threads": threads_used, "wall_s": wall,
            "us_per_particle_step": 1e6 * wall * threads_used / res.attrs["particle_steps"],
            "L1_rho": err["rho"], "L1_v": err["v"], "L1_p": err["p"],
            "energy_error": float(res.attrs["max_abs_energy_error"]),
            "plateau_rho": plateau["rho"], "plateau_p": plateau["p"], "path": res.path}


def write_tables(rows: list[dict], out: Path) -> None:
    keys = [k for k in rows[0] if k != "path"]
    with open(out / "sod_convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in keys})
    lines = ["# Sod shock tube: L1 errors against the exact Riemann solution (t = 0.2, -0.5 < x < 0.5)", "",
             "Produced by `python cases/sod/run_sod.py`. Volume-weighted L1 norm; dx is the left-state",
             "spacing (the right state has 8x in 1D, 2x in 3D: equal-mass particles). Wall time on this",
             "machine; core-us = wall x threads / particle-steps. Order: between this row and the previous one.",
             "Plateau: mean rho and p for 0 < x < 0.15, left of the contact (exact 0.4263 and 0.3031).",
             "", "| dim | KGC | dx | particles | steps | threads | wall (s) | core-us/particle-step | L1 rho | L1 v "
             "| L1 p | order rho | order v | order p | max energy error | plateau rho | plateau p |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for dim, kgc in sorted({(r["dim"], r["kgc"]) for r in rows}):
        sub = [r for r in rows if r["dim"] == dim and r["kgc"] == kgc]
        dx = np.array([r["dx_left"] for r in sub])
        orders = {q: np.concatenate([[np.nan], observed_orders(dx, [r[f"L1_{q}"] for r in sub])]) if len(sub) > 1
                  else [np.nan] for q in ("rho", "v", "p")}
        for i, r in enumerate(sub):
            o = [f"{orders[q][i]:.2f}" if np.isfinite(orders[q][i]) else "-" for q in ("rho", "v", "p")]
            lines.append(f"| {dim} | {'on' if kgc else 'off'} | 1/{1 / r['dx_left']:.0f} | {r['particles']} | {r['steps']} | {r['threads']} | "
                         f"{r['wall_s']:.2f} | {r['us_per_particle_step']:.2f} | {r['L1_rho']:.4f} | {r['L1_v']:.4f} | "
                         f"{r['L1_p']:.4f} | {o[0]} | {o[1]} | {o[2]} | {r['energy_error']:.1e} | "
                         f"{r['plateau_rho']:.4f} | {r['plateau_p']:.4f} |")
    (out / "sod_convergence.md").write_text("\n".join(lines) + "\n")
    print((out / "sod_convergence.md").read_text())


def plot_study(rows: list[dict], out: Path) -> None:
    for dim in sorted({r["dim"] for r in rows}):
        finest = [r for r in rows if r["dim"] == dim and not r["kgc"]][-1]
        res = pysph_f.Results(finest["path"])
        xe, ex = sod_exact_profile(res.times[-1])
        plot_profiles(res, -1, exact=ex, exact_x=xe, path=out / f"sod_{dim}d_profiles.png",
                      title=f"Sod tube {dim}D, dx = 1/{1 / finest['dx_left']:.0f}, t = 0.2, {res.n} particles")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for (dim, kgc), marker in (((1, False), "o-"), ((3, False), "s-"), ((1, True), "o--"), ((3, True), "s--")):
        sub = [r for r in rows if r["dim"] == dim and r["kgc"] == kgc]
        if not sub:
            continue
        tag = f"{dim}D{' KGC' if kgc else ''}"
        for q, color in (("rho", "C0"), ("v", "C1"), ("p", "C2")):
            dx = [r["dx_left"] for r in sub]
            e = [r[f"L1_{q}"] for r in sub]
            a.loglog(dx, e, marker, color=color, label=f"{tag} {q}")
            b.loglog([r["wall_s"] for r in sub], e, marker, color=color, label=f"{tag} {q}")
    a.set_xlabel("dx (left state)")
    a.set_ylabel("L1 error")
    a.legend(fontsize=7, ncol=2)
    b.set_xlabel("wall time (s)")
    b.set_ylabel("L1 error")
    b.set_title("speed against error")
    fig.tight_layout()
    fig.savefig(out / "sod_convergence.png", dpi=130)


if __name__ == "__main__":
    main()
