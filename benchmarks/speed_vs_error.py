#!/usr/bin/env python3
"""Speed against error: the wall time of every validation run beside the error it
makes, for every case and option on record (issue 6).

    python benchmarks/speed_vs_error.py            # table and plot from the cases' results/
    python benchmarks/speed_vs_error.py --run      # first run the 12.5 mm landmine options missing

It reads what the validation cases wrote (it runs nothing by default):

- the 1D C4 slab (cases/c4_slab_1d/results/c4_slab.csv, from run_c4_slab.py): error =
  |peak pressure - p_CJ| / p_CJ, options: resolution, KGC, burn ramp, beta burn;
- the sand collapse (cases/sand_collapse/results/*.json, from run_sand_collapse.py):
  error = |run-out - run-out of the finest run of the same model| / that run-out;
- the landmine (cases/landmine_3d/results/*.json, from run_landmine.py): error = the
  paper's mean relative error over Table 3's six entries at 0.10-0.18 ms; options:
  resolution, quarter or full container, active set, KGC, modified continuity,
  initiation point, lock-up, momentum form.

``--run`` runs, through cases/landmine_3d/run_landmine.py, the Drucker-Prager 12.5 mm
quarter landmine with each option switched (KGC off, standard continuity, active set,
full container) where its result is not on record yet: a few minutes on 2 cores.

Writes benchmarks/results/speed_vs_error.md and speed_vs_error.png. Wall times are the
runs' own, on this machine, with the thread count in the table; runs made while the
machine was shared are slower than they would be alone, as the cases' tables say.
"""
from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pysph_f.landmine import COURANT

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CASES = ROOT / "cases"


@dataclass
class Point:
    """One run: its case, the option it varies, its size, wall time and error."""
    case: str
    option: str
    label: str
    particles: int
    threads: int
    wall_s: float
    error: float          # relative, >= 0
    what: str             # what the error measures


def _landmine_module():
    path = CASES / "landmine_3d" / "run_landmine.py"
    spec = importlib.util.spec_from_file_location("run_landmine", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def slab_points(path: Path = CASES / "c4_slab_1d" / "results" / "c4_slab.csv") -> list[Point]:
    """The C4 slab rows: one per resolution and variant."""
    if not path.exists():
        return []
    out = []
    with path.open() as f:
        for row in csv.DictReader(f):
            kgc = row["kgc"] == "True"
            ramp = float(row["ramp_h"])
            beta = row["beta_burn"] == "True"
            option = ("default" if kgc and beta and ramp == 0 else
                      ", ".join(p for p in ("KGC off" if not kgc else "", f"ramp {ramp:g} h" if ramp else "",
                                            "beta burn off" if not beta else "") if p))
            out.append(Point("c4_slab", option, f"{row['particles']} particles", int(row["particles"]),
                             int(row["threads"]), float(row["wall_s"]), abs(float(row["peak_error_vs_cj"])),
                             "peak pressure vs CJ"))
    return out


def collapse_points(folder: Path = CASES / "sand_collapse" / "results") -> list[Point]:
    """The sand collapse runs, each against the finest run of its model (which
    itself has no error): the deposit run-out where both runs have it (grains
    thrown past the deposit left out), the run-out otherwise."""
    runs = [json.loads(p.read_text()) for p in sorted(folder.glob("*mm.json"))]
    # the hypoplastic sand with the intergranular strain (--igs R): a series of its own
    for p in sorted(folder.glob("*mm_igs*.json")):
        r = json.loads(p.read_text())
        r["model"] = f"{r['model']} + intergranular strain R = {r.get('igs_r', float(p.stem.split('_igs')[1])):g}"
        runs.append(r)
    out = []
    for model in sorted({r["model"] for r in runs}):
        mine = sorted((r for r in runs if r["model"] == model), key=lambda r: r["dx_mm"])
        if len(mine) < 2:
            continue                      # no finer run to measure it against
        ref = mine[0]
        for r in mine[1:]:
            key, what = ("deposit", "deposit run-out") if "deposit_left_m" in r and "deposit_left_m" in ref \
                else ("runout", "run-out")
            ref_value = 0.5 * (ref[f"{key}_left_m"] + ref[f"{key}_right_m"])
            value = 0.5 * (r[f"{key}_left_m"] + r[f"{key}_right_m"])
            out.append(Point("sand_collapse", model, f"{r['dx_mm']:g} mm (vs {ref['dx_mm']:g} mm)",
                             int(r["particles"]), int(r["threads"]), float(r["wall_s"]),
                             abs(value - ref_value) / ref_value, f"{what} vs the {ref['dx_mm']:g} mm run"))
    return out


def landmine_option(r: dict, default_cover_mm: float) -> str:
    """What a landmine run varies against the README's scene (quarter, top initiation, the
    charge's cover of run_landmine.DEFAULT_COVER_MM, ...)."""
    parts = []
    if not r["quarter"]:
        parts.append("full container")
    if r.get("active_set"):
        parts.append("active set")
    if not r.get("kgc", True):
        parts.append("KGC off")
    if r.get("continuity", "auto") != "auto":
        parts.append(f"{r['continuity']} continuity")
    if r["initiation"] != "top":
        parts.append(f"{r['initiation']} initiation")
    if r.get("lockup"):
        parts.append("lock-up")
    if r.get("momentum_form", "paper") != "paper":
        parts.append(f"{r['momentum_form']} momentum form")
    if r.get("energy_form", "paper") != "paper":
        parts.append(f"{r['energy_form'].replace('_', ' ')} energy form")
    if r.get("charge_layers", 0):
        parts.append(f"charge in {r['charge_layers']} layers")
    if r.get("cover_mm", default_cover_mm) != default_cover_mm:
        parts.append(f"cover {r['cover_mm']:g} mm")
    if r.get("air_mm", 0.0) > 0.0:
        parts.append(f"{r['air_mm']:g} mm of air")
    if r.get("interface_repel"):
        parts.append("interface repulsion")
    if not r.get("stress_substeps", True):
        parts.append("dt limit")
    if r.get("hypo_p_max_mpa", 0.0) > 0.0:
        parts.append(f"stiffness bound {r['hypo_p_max_mpa']:g} MPa")
    if r.get("sort_every", 1) > 1:
        parts.append(f"sort every {r['sort_every']}")
    if r.get("igs_r", 0.0) > 0.0:
        parts.append(f"intergranular strain R = {r['igs_r']:g}")
    if r.get("cfl", COURANT) != COURANT:
        parts.append(f"Courant number {r['cfl']:g}")
    if not r.get("aligned", False):
        # runs without the key were made before the sand's layers were aligned to the charge
        parts.append("sand on one lattice")
    return ", ".join(parts) or "default"


def landmine_points(folder: Path = CASES / "landmine_3d" / "results") -> list[Point]:
    """Every landmine run to 0.18 ms on record (runs stopped early have no Table 3 error)."""
    if not folder.exists():
        return []
    lm = _landmine_module()
    exp = lm.table3()["experiment"]
    out = []
    for p in sorted(folder.glob("*.json")):
        r = json.loads(p.read_text())
        if re.search(r"_to[0-9]", r["name"]) or len(r["t_ms"]) < 4:
            continue
        err = float(np.mean(lm.relative_errors(r, exp)))
        out.append(Point(f"landmine ({r['model']})", landmine_option(r, lm.DEFAULT_COVER_MM), f"{r['dx_mm']:g} mm",
                         int(r["particles"]), int(r["threads"]), float(r["wall_s"]), err,
                         "Table 3 mean error"))
    return out


def run_missing(threads: int) -> None:
    """The 12.5 mm Drucker-Prager quarter with each option switched, where not on record."""
    lm = _landmine_module()
    work, out = CASES / "landmine_3d" / "work", CASES / "landmine_3d" / "results"
    work.mkdir(exist_ok=True)
    variants = [dict(kgc=False), dict(continuity="standard"), dict(active_set=True), dict(quarter=False)]
    for v in variants:
        quarter = v.pop("quarter", True)
        name = lm.run_name("drucker_prager", 12.5, quarter, "top", **v)
        if (out / f"{name}.json").exists():
            print(f"{name}: on record")
            continue
        lm.run_one("drucker_prager", 12.5, quarter, "top", threads, work, out, **v)


def write_table(points: list[Point], path: Path) -> None:
    lines = ["# Speed against error", "",
             "Produced by `python benchmarks/speed_vs_error.py` from the validation cases' results/ "
             "(each case's own command made them; `--run` adds the 12.5 mm landmine options). Wall time is "
             "the run's own on this 2-core machine; core-s = wall s x threads. Error: see the column 'against'.",
             "", "| case | option | run | particles | threads | wall s | core-s | error | against |",
             "|---|---|---|---|---|---|---|---|---|"]
    for p in sorted(points, key=lambda p: (p.case, p.option, p.particles)):
        lines.append(f"| {p.case} | {p.option} | {p.label} | {p.particles} | {p.threads} | {p.wall_s:.1f} | "
                     f"{p.wall_s * p.threads:.1f} | {p.error:.1%} | {p.what} |")
    path.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def plot(points: list[Point], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cases = sorted({p.case for p in points})
    fig, axes = plt.subplots(1, len(cases), figsize=(4.6 * len(cases), 4.2), squeeze=False)
    for ax, case in zip(axes[0], cases):
        mine = [p for p in points if p.case == case]
        for option in sorted({p.option for p in mine}):
            sel = sorted((p for p in mine if p.option == option), key=lambda p: p.wall_s)
            ax.plot([p.wall_s * p.threads for p in sel], [max(p.error, 1e-4) * 100 for p in sel],
                    "o-" if len(sel) > 1 else "o", label=option)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("core-seconds")
        ax.set_ylabel(f"error, % ({mine[0].what})")
        ax.set_title(case)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", action="store_true", help="first run the 12.5 mm landmine options not on record")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    if args.run:
        run_missing(args.threads)
    points = slab_points() + collapse_points() + landmine_points()
    if not points:
        raise SystemExit("no validation results found under cases/*/results; run the cases first")
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    write_table(points, out / "speed_vs_error.md")
    plot(points, out / "speed_vs_error.png")
    print(f"wrote {out / 'speed_vs_error.md'} and {out / 'speed_vs_error.png'}")


if __name__ == "__main__":
    main()
