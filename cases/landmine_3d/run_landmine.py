#!/usr/bin/env python3
"""The paper's 3D landmine (Sec. 5, Table 3): C4 buried 28 mm deep in a
sand-filled container; soil ejecta height and width at 0.03, 0.10, 0.14 and
0.18 ms beside the experiment and the paper's two models.

    python cases/landmine_3d/run_landmine.py --dx 12.5            # both soil models, quarter domain
    python cases/landmine_3d/run_landmine.py --dx 12.5 --full     # the whole container
    python cases/landmine_3d/run_landmine.py --report             # tables and PNGs from results/

Each run leaves work/<name>.h5 and results/<name>.json; the report writes
results/table3.md (every run), and per run results/ejecta_<name>.png (height and
width against time with the experiment, Fig. 14), energy_<name>.png (kinetic and
internal energy of products and sand, released chemical energy, total: Fig. 15),
surface_<name>.png (the sand surface z_s(r) against time) and midplane_<name>.png
(speed and density on the vertical mid-plane at 0.01, 0.05, 0.10, 0.18 ms: Figs.
10, 11, 13). ``--dt-limit`` runs the hypoplastic sand with the global stress-rate
step limit instead of substeps (numerics stress_substeps = F), named *_dtlimit.
"""
from __future__ import annotations

import argparse
import csv
import json
import re
import shutil
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pysph_f  # noqa: E402
from pysph_f.landmine import (CHARGE_COVER, COURANT, HYPO_P_MAX, MIN_CHARGE_LAYERS, SOIL_MODELS,  # noqa: E402
                              TABLE3_TIMES, at_times, charge_layers as charge_layers_at, cover_gap, ejecta,
                              landmine_deck, sand_surface)
from pysph_f.results import Results  # noqa: E402

#: the experiment's depth of burial (sand surface to the charge's top face), mm
DEFAULT_COVER_MM = round(CHARGE_COVER * 1e3, 6)

HERE = Path(__file__).resolve().parent
PAPER_COLUMN = {"drucker_prager": "paper_elastoplastic", "hypoplastic": "paper_hypoplastic"}


def table3() -> dict[str, dict[float, tuple[float, float]]]:
    """The paper's Table 3 (mm), from table3_ejecta.csv beside this script."""
    out: dict[str, dict[float, tuple[float, float]]] = {}
    with open(HERE / "table3_ejecta.csv") as f:
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            out.setdefault(row["source"], {})[float(row["t_ms"])] = (float(row["height_mm"]), float(row["width_mm"]))
    return out


def run_name(model: str, dx_mm: float, quarter: bool, initiation: str, substeps: bool = True,
             t_end_ms: float = 0.18, lockup: bool = False, momentum_form: str = "paper",
             active_set: bool = False, kgc: bool = True, continuity: str = "auto",
             repulsion: bool = False, p_max_mpa: float = 0.0, sort_every: int = 1, igs_r: float = 0.0,
             cfl: float = COURANT, aligned: bool = True, energy_form: str = "paper", charge_layers: int = 0,
             cover_mm: float = DEFAULT_COVER_MM, air_mm: float = 0.0) -> str:
    tail = "" if substeps or model != "hypoplastic" else "_dtlimit"
    if p_max_mpa > 0:
        tail += f"_pmax{p_max_mpa:g}MPa"
    if igs_r > 0:
        tail += f"_igs{igs_r:g}"
    if active_set:
        tail += "_active"
    if not kgc:
        tail += "_nokgc"
    if continuity != "auto":
        tail += f"_{continuity}_continuity"
    if repulsion:
        tail += "_repulsion"
    if sort_every != 1:
        tail += f"_sort{sort_every}"
    if cfl != COURANT:
        tail += f"_cfl{cfl:g}"
    if aligned:
        # the default scene since the sand's layers were aligned to the charge; the runs on record
        # without the tag were made on one lattice (--one-lattice)
        tail += "_aligned"
    if lockup:
        tail += "_lockup"
    if momentum_form != "paper":
        tail += f"_{momentum_form}"
    if energy_form != "paper":
        tail += f"_{energy_form}_energy"
    if charge_layers:
        tail += f"_charge{charge_layers}layers"
    if cover_mm != DEFAULT_COVER_MM:
        tail += f"_cover{cover_mm:g}mm"
    if air_mm > 0:
        tail += f"_air{air_mm:g}mm"
    if abs(t_end_ms - 0.18) > 1e-9:
        tail += f"_to{t_end_ms:g}ms"
    return f"{model}_{dx_mm:g}mm_{'quarter' if quarter else 'full'}_{initiation}{tail}"


def run_one(model: str, dx_mm: float, quarter: bool, initiation: str, threads: int, work: Path, out: Path,
            substeps: bool = True, t_end_ms: float = 0.18, lockup: bool = False, momentum_form: str = "paper",
            frame_ms: float = 0.01, extend_from_ms: float | None = None, active_set: bool = False,
            kgc: bool = True, continuity: str = "auto", repulsion: bool = False, p_max_mpa: float = 0.0,
            sort_every: int = 1, igs_r: float = 0.0, cfl: float = COURANT, aligned: bool = True,
            energy_form: str = "paper", charge_layers: int = 0, cover_mm: float = DEFAULT_COVER_MM,
            air_mm: float = 0.0) -> dict:
    """One run; with extend_from_ms, the finished run to that end time (same flags) is
    continued from its last checkpoint to t_end_ms instead (pysph_f's restart: bitwise
    the run made to t_end_ms from the start) under the longer run's name: a Table 3 run
    (to 0.18 ms) is copied and kept, a shorter one renamed."""
    name = run_name(model, dx_mm, quarter, initiation, substeps, t_end_ms, lockup, momentum_form, active_set, kgc,
                    continuity, repulsion, p_max_mpa, sort_every, igs_r, cfl, aligned, energy_form, charge_layers,
                    cover_mm, air_mm)
    dx = dx_mm * 1e-3
    layers = charge_layers or charge_layers_at(dx)
    if layers < MIN_CHARGE_LAYERS:
        print(f"note: at dx = {dx_mm:g} mm the charge is {layers} particles high; the resolution study "
              f"converges from {MIN_CHARGE_LAYERS} (dx <= 5.4 mm, or --charge-layers; docs/landmine.md)")
    deck = landmine_deck(model, dx, output=str(work / f"{name}.h5"), quarter=quarter, initiation=initiation,
                         threads=threads, stress_substeps=substeps, t_end=t_end_ms * 1e-3,
                         frames=max(1, round(t_end_ms / frame_ms)), lockup=lockup,
                         hypo_p_max=p_max_mpa * 1e6, sort_every=sort_every, cfl=cfl, aligned=aligned,
                         charge_layers=charge_layers, energy_form=energy_form, cover=cover_mm * 1e-3,
                         air=air_mm * 1e-3, **({"active_set": True} if active_set else {}))
    deck.set("numerics", "momentum_form", momentum_form)
    deck.set("numerics", "kgc", kgc)
    deck.set("numerics", "continuity", continuity)
    if repulsion:
        deck.set("numerics", "interface_repel", True)
    if igs_r > 0:
        # the hypoplastic sand's intergranular strain (beyond the paper); the substeps do not integrate it
        deck.set("material", "igs_r", igs_r)
    deck.save(work / f"{name}.nml")
    if extend_from_ms is not None:
        old = run_name(model, dx_mm, quarter, initiation, substeps, extend_from_ms, lockup, momentum_form,
                       active_set, kgc, continuity, repulsion, p_max_mpa, sort_every, igs_r, cfl, aligned,
                       energy_form, charge_layers, cover_mm, air_mm)
        # the frame times must stay those of the run, to the bit (t_end/frames may round otherwise)
        deck.set("output", "interval", pysph_f.Deck.load(work / f"{old}.nml").get("output", "interval"))
        deck.save(work / f"{name}.nml")
        # a Table 3 run (to 0.18 ms) is a record: it is copied and kept; a shorter one is renamed
        keep = round(extend_from_ms, 6) == 0.18
        if (work / f"{name}.h5").exists():
            pass   # a first attempt has copied or renamed it already
        elif not (work / f"{old}.h5").exists():
            raise SystemExit(f"{work / old}.h5: no such run to extend; expected the run made with the same "
                             f"flags and --t-end {extend_from_ms:g}")
        elif keep:
            shutil.copyfile(work / f"{old}.h5", work / f"{name}.h5")
        else:
            (work / f"{old}.h5").rename(work / f"{name}.h5")
        if not keep:
            (work / f"{old}.xmf").unlink(missing_ok=True)
            (out / f"{old}.json").unlink(missing_ok=True)
        res = pysph_f.run(deck, restart=str(work / f"{name}.h5"))
    else:
        res = pysph_f.run(deck)
    wall = float(res.attrs["wall_seconds"])     # summed over the run and its restarts
    ej = ejecta(res, dx, quarter=quarter)
    at = at_times(ej)
    d = res.diagnostics
    row = {"name": name, "model": model, "dx_mm": dx_mm, "quarter": quarter, "initiation": initiation,
           "stress_substeps": substeps, "lockup": lockup, "momentum_form": momentum_form,
           "active_set": active_set, "kgc": kgc, "continuity": continuity, "interface_repel": repulsion,
           "hypo_p_max_mpa": p_max_mpa, "sort_every": sort_every, "igs_r": igs_r, "cfl": cfl, "aligned": aligned,
           "energy_form": energy_form, "charge_layers": charge_layers, "cover_mm": cover_mm, "air_mm": air_mm,
           "asleep_fraction": phase_cost(res)["asleep"], "cost": phase_cost(res),
           "particles": res.n, "steps": int(res.attrs["steps"]), "threads": int(res.attrs["threads"]),
           "wall_s": wall, "t_ms": [t * 1e3 for t in at["t"]], "height_mm": [h * 1e3 for h in at["height"]],
           "width_mm": [w * 1e3 for w in at["width"]],
           "height_particle_mm": [h * 1e3 for h in at["height_particle"]],
           "frames_t_ms": [t * 1e3 for t in ej.t], "frames_height_mm": [h * 1e3 for h in ej.height],
           "frames_width_mm": [w * 1e3 for w in ej.width],
           "max_energy_error": float(np.abs(d["energy_error"]).max()),
           "wall_crossed": int(d["wall_crossed"].max()),
           "energy_frames": energy_split(res),
           "nan": bool(not all(np.isfinite(res.frame(-1)[k]).all() for k in ("x", "v", "rho")))}
    (out / f"{name}.json").write_text(json.dumps(row, indent=1))
    print(f"{name}: {res.n} particles, {row['steps']} steps, {wall:.0f} s; H = "
          + ", ".join(f"{h:.1f}" for h in row["height_mm"]) + " mm; W = "
          + ", ".join(f"{w:.1f}" for w in row["width_mm"]) + " mm", flush=True)
    return row


def phase_cost(res: Results) -> dict:
    """A run's cost from its own timers (Results.cost: core-microseconds per particle-step,
    every particle held counting, and per scene and per computed particle-step where the
    solver counted them), with the share of the particle-steps the active set left asleep
    (diagnostics every step)."""
    d = res.diagnostics
    asleep = float(d["asleep"][:-1].sum()) / float(res.attrs["particle_steps"]) if "asleep" in d else 0.0
    return {**res.cost(), "asleep": asleep}


def relative_errors(row: dict, ref: dict[float, tuple[float, float]]) -> list[float]:
    """|computed - experiment| / experiment for H and W at 0.10, 0.14, 0.18 ms (the
    paper's mean excludes 0.03 ms, which is about one dx here)."""
    errs = []
    for t, h, w in zip(row["t_ms"], row["height_mm"], row["width_mm"]):
        if round(t, 2) in (0.10, 0.14, 0.18):
            he, we = ref[round(t, 2)]
            errs += [abs(h - he) / he, abs(w - we) / we]
    return errs


def readme_options(r: dict) -> bool:
    """The run has the README scene's options (quarter, top initiation, substeps, the paper's
    forms, KGC, auto continuity, the default Courant number), whatever its spacing, sand lattice,
    stiffness bound, active set or sort interval."""
    return (r["quarter"] and r["initiation"] == "top" and r.get("stress_substeps", True)
            and not r.get("lockup", False) and r.get("momentum_form", "paper") == "paper"
            and r.get("energy_form", "paper") == "paper" and not r.get("charge_layers", 0)
            and r.get("cover_mm", DEFAULT_COVER_MM) == DEFAULT_COVER_MM and not r.get("air_mm", 0.0)
            and r.get("kgc", True) and r.get("continuity", "auto") == "auto"
            and not r.get("interface_repel", False) and r.get("cfl", COURANT) == COURANT)


def ejecta_cells(r: dict) -> str:
    """H and W of a run at the Table 3 times as two table cells ("h, h, h, h | w, w, w, w")."""
    return (", ".join(f"{h:.1f}" for h in r["height_mm"]) + " | "
            + ", ".join(f"{w:.1f}" for w in r["width_mm"]))


def report(work: Path, out: Path) -> None:
    every = [json.loads(p.read_text()) for p in sorted(out.glob("*.json"))]
    rows = [r for r in every if not re.search(r"_to[0-9]", r["name"])]   # runs stopped early: compared elsewhere
    if not rows:
        raise SystemExit(f"no results in {out}; run a case first")
    t3 = table3()
    exp = t3["experiment"]
    lines = ["# Landmine ejecta against Table 3", "",
             "Produced by `python cases/landmine_3d/run_landmine.py`. Height H = z_s(0) - z0(0) and width "
             "W = 2 r* of the sand surface by the kernel volume fraction (pysph_f.landmine, README); mm. "
             "Mean error: mean of |computed - experiment|/experiment over H and W at 0.10, 0.14 and 0.18 ms "
             "(the paper's 10.4 % elastoplastic, 8.5 % hypoplastic). 0.03 ms is about one dx at these "
             "resolutions.", "",
             "| run | particles | steps | threads | wall s | " + " | ".join(
                 f"H {t:g} | W {t:g}" for t in (0.03, 0.10, 0.14, 0.18)) + " | mean err | max H err | "
             "energy err | crossed |", "|" + "---|" * 18]
    for src in ("experiment", "paper_elastoplastic", "paper_hypoplastic"):
        vals = " | ".join(f"{t3[src][t][0]:.1f} | {t3[src][t][1]:.1f}" for t in (0.03, 0.10, 0.14, 0.18))
        lines.append(f"| {src} | | | | | {vals} | | | | |")
    for r in rows:
        errs = relative_errors(r, exp)
        herrs = errs[0::2]
        vals = " | ".join(f"{h:.1f} | {w:.1f}" for h, w in zip(r["height_mm"], r["width_mm"]))
        lines.append(f"| {r['name']} | {r['particles']} | {r['steps']} | {r['threads']} | {r['wall_s']:.0f} | "
                     f"{vals} | {np.mean(errs):.1%} | {max(herrs):.1%} | {r['max_energy_error']:.1e} | "
                     f"{r['wall_crossed']} |")
        draw_pictures(r, t3, work, out, (0.01, 0.05, 0.10, 0.18))
    lines += ["", "Cost per phase (core-microseconds per particle-step, every particle held counting: real, "
              "dummies, images, parked pool; from the runs' seconds_* attributes). The last three columns divide "
              "the same total by the scene's own particles (real and dummies: not the mirror images, not the pool "
              "of slots they are drawn from) and by the particle-steps the rate passes computed (given a "
              "neighbour row); runs made before the solver counted these show a dash:", "",
              "| run | particles | steps | threads | total | neighbours | continuity | momentum | stress | other | "
              "asleep | per scene particle-step | per computed particle-step | pairs per computed particle |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cost = r.get("cost")
        if cost is None and (work / f"{r['name']}.h5").exists():
            # rows written before the JSON carried the cost: take it from the run once and keep it
            # there, so the table does not lose the row when work/ is cleaned (a new checkout)
            cost = phase_cost(Results(work / f"{r['name']}.h5"))
            path = out / f"{r['name']}.json"
            saved = json.loads(path.read_text())
            saved["cost"] = cost
            path.write_text(json.dumps(saved, indent=1))
        if cost is None:
            continue
        ph = cost["phases"]
        rest = sum(v for k, v in ph.items() if k not in ("neighbours", "continuity", "momentum", "stress"))
        lines.append(f"| {r['name']} | {r['particles']} | {r['steps']} | {r['threads']} | "
                     f"{cost['total']:.1f} | {ph.get('neighbours', 0):.1f} | "
                     f"{ph.get('continuity', 0):.1f} | {ph.get('momentum', 0):.1f} | {ph.get('stress', 0):.1f} | "
                     f"{rest:.1f} | {cost['asleep']:.0%} | "
                     + (f"{cost['per_scene']:.1f} | {cost['per_computed']:.1f} | {cost['pairs_per_computed']:.0f} |"
                        if "per_computed" in cost else "- | - | - |"))
    bounds = sorted({r.get("hypo_p_max_mpa", 0.0) for r in every if r["model"] == "hypoplastic"})
    for model, p_max in [(m, 0.0) for m in SOIL_MODELS] + [("hypoplastic", b) for b in bounds if b > 0]:
        # the scene as the README describes it (runs that end early too: a shorter curve), and the
        # hypoplastic sand with each stiffness bound on record as a series of its own
        runs = sorted((r for r in every if r["model"] == model and readme_options(r)
                       and r.get("hypo_p_max_mpa", 0.0) == p_max and r.get("sort_every", 1) == 1
                       and not r.get("aligned", False)),
                      key=lambda r: (-r["dx_mm"], r.get("active_set", False)))
        # the active set changes none of the figures (results/active_set_4.17mm.md): its run stands in
        # for a spacing that has no run computing everything
        runs = [r for k, r in enumerate(runs) if k == 0 or r["dx_mm"] != runs[k - 1]["dx_mm"]]
        if len(runs) > 1:
            tag = model + (f"_pmax{p_max:g}MPa" if p_max > 0 else "")
            plot_resolution(runs, t3, out / f"resolution_{tag}.png")
            lines += ["", f"Resolution study ({model}{f', stiffness bound {p_max:g} MPa' if p_max > 0 else ''}, "
                          f"quarter, top initiation): results/resolution_{tag}.png"]
    for model in SOIL_MODELS:
        runs = aligned_series(rows, model)
        if len(runs) > 1:
            plot_resolution(runs, t3, out / f"resolution_{model}_aligned.png")
            resolution_table(runs, t3, out / f"resolution_{model}_aligned")
            lines += ["", f"Resolution study ({model}, quarter, top initiation, the sand's layers aligned to the "
                          f"charge): results/resolution_{model}_aligned.png, and H and W against dx in "
                          f"results/resolution_{model}_aligned.md and _dx.png"]
    (out / "table3.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    late_report(every, work, out)
    courant_report(rows, out)
    aligned_report(rows, out)
    cover_report(rows, out)


def aligned_series(rows: list[dict], model: str) -> list[dict]:
    """The resolution series of a soil model on the README's scene with the sand's layers aligned
    to the charge (the default), coarsest first, one run a spacing (the first by name): any active
    set and sort interval (they move the figures by round-off), the default Courant number, and
    for the hypoplastic sand the README's stiffness bound only (one series, not a mix of bounds)."""
    p_max = HYPO_P_MAX / 1e6 if model == "hypoplastic" else 0.0
    runs = sorted((r for r in rows if r["model"] == model and readme_options(r) and r.get("aligned", False)
                   and r.get("hypo_p_max_mpa", 0.0) == p_max),
                  key=lambda r: (-r["dx_mm"], r["name"]))
    return [r for k, r in enumerate(runs) if k == 0 or r["dx_mm"] != runs[k - 1]["dx_mm"]]


def aligned_report(rows: list[dict], out: Path) -> None:
    """results/aligned.md: each run on one lattice (``--one-lattice``) beside the same run with the
    sand's layers aligned to the charge (the default): the gap between the products and the sand at t = 0, the Table 3 row,
    the errors and the largest change of height and width."""
    exp = table3()["experiment"]
    by_name = {r["name"]: r for r in rows}
    pairs = [(by_name[r["name"].replace("_aligned", "")], r) for r in rows
             if r.get("aligned", False) and r["name"].replace("_aligned", "") in by_name]
    if not pairs:
        return
    lines = ["# The sand's lattice at the charge", "",
             "Produced by `python cases/landmine_3d/run_landmine.py` (the default, aligned) beside the same run with "
             "`--one-lattice`. "
             "'one lattice': the sand fills the container on one lattice and the charge is cut out of it, so "
             "the charge's top face falls anywhere between two sand layers; 'aligned': the sand in three "
             "layers (beside the charge on the charge's own lattice, the cover above, the bed below) whose "
             "lattices meet the charge's faces. Gap: the vertical distance from the charge's top layer to the "
             "sand layer above it on the axis column, in dx (`pysph_f.landmine.cover_gap`). H and W in mm at "
             "0.03, 0.10, 0.14, 0.18 ms; dH, dW: the largest change at 0.10-0.18 ms.", "",
             "| run | sand lattice | gap (dx) | particles | steps | H | W | mean err | worst H | dH | dW |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for box, al in sorted(pairs, key=lambda p: (p[0]["model"], -p[0]["dx_mm"])):
        for r, label in ((box, "one lattice"), (al, "aligned")):
            errs = relative_errors(r, exp)
            change = "- | -"
            if r is al:
                dh = float(np.max(np.abs(np.divide(al["height_mm"][1:], box["height_mm"][1:]) - 1.0)))
                dw = float(np.max(np.abs(np.divide(al["width_mm"][1:], box["width_mm"][1:]) - 1.0)))
                change = f"{dh:.1%} | {dw:.1%}"
            gap = cover_gap(r["model"], r["dx_mm"] * 1e-3, aligned=r is al)
            lines.append(f"| {box['name']} | {label} | {gap:.2f} | {r['particles']} | {r['steps']} | "
                         + ejecta_cells(r) + f" | {np.mean(errs):.1%} | {max(errs[0::2]):.1%} | {change} |")
    (out / "aligned.md").write_text("\n".join(lines) + "\n")


def variants(rows: list[dict], tag: str, key: str, default: float) -> dict[str, list[dict]]:
    """The runs that differ only in one option: grouped by their name without its tag (a regular
    expression, absent from the default's name), each group of two or more sorted by the option's
    value (the JSON's ``key``, ``default`` where a run predates it)."""
    groups: dict[str, list[dict]] = {}
    for r in rows:
        groups.setdefault(re.sub(tag, "", r["name"]), []).append(r)
    return {k: sorted(v, key=lambda r: r.get(key, default)) for k, v in groups.items() if len(v) > 1}


def cover_report(rows: list[dict], out: Path) -> None:
    """results/cover.md: the runs that differ only in their depth of burial (``--cover``), beside
    the same run at the experiment's 28 mm: the Table 3 row of each, and at each Table 3 time from
    0.10 ms the sensitivity of H and W to the depth, the slope of a straight line fitted to them
    against it (mm per mm of cover, and in % of the 28 mm run's value per mm)."""
    exp = table3()["experiment"]
    groups = {k: v for k, v in variants(rows, r"_cover[0-9.]+mm", "cover_mm", DEFAULT_COVER_MM).items()
              if any(r.get("cover_mm", DEFAULT_COVER_MM) == DEFAULT_COVER_MM for r in v)}
    if not groups:
        return
    lines = ["# The depth of burial", "",
             "Produced by `python cases/landmine_3d/run_landmine.py ... --cover C` (the same run with the "
             "charge's top face C mm below the sand surface; the experiment's, and the default, is 28 mm). H and W "
             "in mm at 0.03, 0.10, 0.14, 0.18 ms; mean error and worst height against the experiment as in "
             "table3.md.", ""]
    for base, runs in sorted(groups.items()):
        ref = next(r for r in runs if r.get("cover_mm", DEFAULT_COVER_MM) == DEFAULT_COVER_MM)
        covers = np.array([r.get("cover_mm", DEFAULT_COVER_MM) for r in runs])
        lines += [f"## {base}", "", "| cover mm | particles | steps | wall s | H | W | mean err | worst H |",
                  "|---|---|---|---|---|---|---|---|"]
        for r, c in zip(runs, covers):
            errs = relative_errors(r, exp)
            lines.append(f"| {c:g} | {r['particles']} | {r['steps']} | {r['wall_s']:.0f} | " + ejecta_cells(r)
                         + f" | {np.mean(errs):.1%} | {max(errs[0::2]):.1%} |")
        lines += ["", f"Slope against the cover over {covers.min():g}-{covers.max():g} mm (least squares), "
                      "and in % of the 28 mm run's value per mm:", "",
                  "| t ms | dH/dcover | dH/dcover / H(28) | dW/dcover | dW/dcover / W(28) |", "|---|---|---|---|---|"]
        for k, t in enumerate(ref["t_ms"]):
            if round(t, 2) < 0.10:
                continue
            sh = float(np.polyfit(covers, [r["height_mm"][k] for r in runs], 1)[0])
            sw = float(np.polyfit(covers, [r["width_mm"][k] for r in runs], 1)[0])
            lines.append(f"| {t:.2f} | {sh:+.2f} | {sh / ref['height_mm'][k]:+.1%} | {sw:+.2f} | "
                         f"{sw / ref['width_mm'][k]:+.1%} |")
        lines.append("")
    (out / "cover.md").write_text("\n".join(lines))


def courant_report(rows: list[dict], out: Path) -> None:
    """results/courant.md: the runs that differ only in their Courant number (``--cfl``),
    side by side, each with its steps, wall time, Table 3 row and errors, and its largest
    change of height and width against the run of the smallest number (the time-step
    error the longer step costs)."""
    exp = table3()["experiment"]
    groups = variants(rows, r"_cfl[0-9.]+", "cfl", COURANT)
    if not groups:
        return
    lines = ["# The landmine's time step", "",
             "Produced by `python cases/landmine_3d/run_landmine.py ... --cfl C` (the same run with another "
             "Courant number C of the step C h/(c + |v| + 1.2 (alpha c + beta phi)); the default 0.2 is about "
             "0.09 h/c at alpha = 1, the paper's 0.2 h/c about C = 0.44). H and W in mm at 0.03, 0.10, 0.14, "
             "0.18 ms; dH, dW: the largest change at those times against the run of the smallest C; wall "
             "times are each run's own, on 2 threads of this machine, whose speed moves 10-25 % from hour "
             "to hour (the steps do not).", "",
             "| run | C | steps | wall s | H | W | dH | dW | mean err | worst H | energy err |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for base, runs in sorted(groups.items()):
        ref = runs[0]
        for r in runs:
            errs = relative_errors(r, exp)
            dh = float(np.max(np.abs(np.divide(r["height_mm"], ref["height_mm"]) - 1.0)))
            dw = float(np.max(np.abs(np.divide(r["width_mm"], ref["width_mm"]) - 1.0)))
            lines.append(f"| {base} | {r.get('cfl', COURANT):g} | {r['steps']} | {r['wall_s']:.0f} | "
                         + ejecta_cells(r) + f" | {dh:.2%} | {dw:.2%} | {np.mean(errs):.2%} | {max(errs[0::2]):.2%} | "
                         f"{r['max_energy_error']:.1e} |")
    (out / "courant.md").write_text("\n".join(lines) + "\n")


#: the paper's times of its velocity and density pictures (Figs. 10, 11 and 13), ms
PAPER_FIGURE_TIMES = (0.01, 0.05, 0.10, 0.35, 0.60, 0.84)
#: the late-time table's times, ms
LATE_TIMES = (0.18, 0.35, 0.60, 0.84)


def rupture_ms(t_ms, height_mm) -> float | None:
    """When the dome opens on the axis: the first frame after its highest that has no
    sand surface on the axis (the volume fraction nowhere reaches 1/2 there) or one below
    half the highest height. None if it has not opened by the last frame."""
    h = np.asarray(height_mm, float)
    finite = np.isfinite(h)
    if not finite.any():
        return None
    top = int(np.nanargmax(h))
    for k in range(top + 1, len(h)):
        if not finite[k] or h[k] < 0.5 * h[top]:
            return float(t_ms[k])
    return None


def late_report(every: list[dict], work: Path, out: Path) -> None:
    """results/late_time.md for the runs past 0.18 ms (``--t-end 0.84``, the paper's last
    picture): the dome's height by the volume fraction and by the highest sand particle,
    its width, when it opens on the axis, the energy balance; and per run the mid-plane
    pictures at the paper's times, height and width against time, and the energy."""
    rows = sorted((r for r in every if r["frames_t_ms"][-1] > 0.18 + 1e-6),
                  key=lambda r: (r["model"], -r["dx_mm"]))
    if not rows:
        return
    t3 = table3()
    for r in rows:
        h5 = work / f"{r['name']}.h5"
        if "frames_top_mm" not in r and h5.exists():
            # measured once from the run and kept in its JSON
            r["frames_top_mm"] = [z * 1e3 for z in spray_top(Results(h5))]
            (out / f"{r['name']}.json").write_text(json.dumps(r, indent=1))
    lines = ["# The landmine after 0.18 ms", "",
             "Produced by `python cases/landmine_3d/run_landmine.py --t-end 0.84 ...` (the paper's Figs. 10, 11 "
             "and 13 run to 0.84 ms; Table 3 ends at 0.18 ms and there are no measurements after it). H: the "
             "height of the sand surface on the axis by the volume fraction (the issue's measure, as in "
             "table3.md); top: the highest sand particle anywhere (spray counts) above the highest at t = 0; W: "
             "the width (dx/4 rise), "
             "which cannot pass the container's diameter, 500 mm (beyond its rim there is no surface at t = 0 to "
             "rise from). Open: the first frame after the dome's highest with no surface on the axis or one "
             "below half that height. mm, ms; energy error: the largest of the run.", "",
             "| run | particles | steps | threads | wall s | " + " | ".join(f"H {t:g}" for t in LATE_TIMES) + " | "
             + " | ".join(f"top {t:g}" for t in LATE_TIMES) + " | " + " | ".join(f"W {t:g}" for t in LATE_TIMES)
             + " | highest H (at) | open at | energy err | crossed |", "|" + "---|" * 22]
    for r in rows:
        t = np.asarray(r["frames_t_ms"])
        reached = [tm for tm in LATE_TIMES if tm <= t[-1] + 1e-9]

        def at(key: str) -> str:
            vals = np.interp(reached, t, np.asarray(r[key], float)) if key in r else [np.nan] * len(reached)
            cells = ["no sand" if not np.isfinite(v) else f"{v:.1f}" for v in vals]
            return " | ".join(cells + ["-"] * (len(LATE_TIMES) - len(reached)))

        h = np.asarray(r["frames_height_mm"], float)
        top = int(np.nanargmax(h))
        opened = rupture_ms(t, h)
        lines.append(f"| {r['name']} | {r['particles']} | {r['steps']} | {r['threads']} | {r['wall_s']:.0f} | "
                     f"{at('frames_height_mm')} | {at('frames_top_mm')} | {at('frames_width_mm')} | "
                     f"{h[top]:.1f} ({t[top]:.2f}) | {'-' if opened is None else f'{opened:.2f}'} | "
                     f"{r['max_energy_error']:.1e} | {r['wall_crossed']} |")
        draw_pictures(r, t3, work, out, [tm for tm in PAPER_FIGURE_TIMES if tm <= t[-1] + 1e-9])
    for model in SOIL_MODELS:
        runs = [r for r in rows if r["model"] == model and r["quarter"]]
        if runs:
            plot_late_heights(runs, out / f"late_heights_{model}.png")
            lines += ["", f"Height against time ({model}, every spacing run past 0.18 ms): "
                          f"results/late_heights_{model}.png"]
    (out / "late_time.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def spray_top(res: Results, sand_mat: int = 1) -> list[float]:
    """The highest real sand particle of each frame above the highest at t = 0, m."""
    tops = []
    for k in range(res.nframes):
        fr = res.frame(k)
        sand = (fr["mat"] == sand_mat) & (fr["wall"] == 0)
        tops.append(float(fr["x"][sand, 2].max()))
    return [z - tops[0] for z in tops]


def plot_late_heights(runs: list[dict], path: Path) -> None:
    """The dome's height on the axis against time for each run past 0.18 ms, by the
    volume fraction (solid), and the highest sand particle anywhere (dotted), with
    Table 3's experiment (to 0.18 ms)."""
    t3 = table3()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for r in runs:
        line, = ax.plot(r["frames_t_ms"], r["frames_height_mm"], "-",
                        label=f"{r['name']} ({r['wall_s']:.0f} s, {r['threads']} threads)")
        if "frames_top_mm" in r:
            ax.plot(r["frames_t_ms"], r["frames_top_mm"], ":", color=line.get_color())
    ts = sorted(t3["experiment"])
    ax.plot(ts, [t3["experiment"][t][0] for t in ts], "ks", label="experiment (Table 3)")
    ax.set(xlabel="t (ms)", ylabel="height on the axis (mm)",
           title="solid: volume fraction >= 1/2 on the axis; dotted: highest sand particle")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_pictures(r: dict, t3: dict, work: Path, out: Path, midplane_ms) -> None:
    """A run's ejecta, energy, surface and mid-plane (at midplane_ms) pictures, each drawn
    again only when the run's results are newer than it."""
    stamp = (out / f"{r['name']}.json").stat().st_mtime
    fresh = lambda png: png.exists() and png.stat().st_mtime > stamp   # noqa: E731
    if not fresh(out / f"ejecta_{r['name']}.png"):
        plot_ejecta(r, t3, out / f"ejecta_{r['name']}.png")
    if "energy_frames" in r and not fresh(out / f"energy_{r['name']}.png"):
        plot_energy(r, out / f"energy_{r['name']}.png")
    h5 = work / f"{r['name']}.h5"
    if h5.exists() and not (fresh(out / f"surface_{r['name']}.png") and fresh(out / f"midplane_{r['name']}.png")):
        res = Results(h5)
        plot_surfaces(res, r, out / f"surface_{r['name']}.png")
        plot_midplane(res, r, out / f"midplane_{r['name']}.png", midplane_ms)


def resolution_table(runs: list[dict], t3: dict, stem: Path) -> None:
    """<stem>.md: one row per spacing (H, W at the Table 3 times, errors, steps, wall time), and
    <stem>_dx.png: H and W at 0.10, 0.14 and 0.18 ms against dx beside the experiment's."""
    exp = t3["experiment"]
    model = runs[0]["model"]
    bounds = sorted({r.get("hypo_p_max_mpa", 0.0) for r in runs})
    bound = f" --hypo-p-max {bounds[0]:g}" if len(bounds) == 1 and bounds[0] > 0 else ""
    lines = [f"# Resolution study, {model} (quarter, top initiation, the sand's layers aligned to the "
             "charge)", "",
             f"Produced by `python cases/landmine_3d/run_landmine.py --dx D --model {model}{bound} --active-set "
             "--sort-every 10 --threads 2` for each D, then `--report`. H and W in mm at 0.03, 0.10, 0.14, 0.18 ms; mean error "
             "over H and W at 0.10-0.18 ms against the experiment; wall time on 2 threads of this machine.", "",
             "| dx mm | particles | steps | wall s | H | W | mean err | worst H |",
             "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        errs = relative_errors(r, exp)
        lines.append(f"| {r['dx_mm']:g} | {r['particles']} | {r['steps']} | {r['wall_s']:.0f} | "
                     + ejecta_cells(r) + f" | {np.mean(errs):.1%} | {max(errs[0::2]):.1%} |")
    stem.with_suffix(".md").write_text("\n".join(lines) + "\n")
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    dxs = [r["dx_mm"] for r in runs]
    for ax, key, col in ((axes[0], "height_mm", 0), (axes[1], "width_mm", 1)):
        for t in (0.10, 0.14, 0.18):
            i = [round(x, 2) for x in runs[0]["t_ms"]].index(t)
            line, = ax.plot(dxs, [r[key][i] for r in runs], "-o", label=f"{t:.2f} ms")
            ax.axhline(exp[t][col], color=line.get_color(), ls=":", lw=1)
        ax.set(xlabel="dx (mm)", ylabel=("height" if col == 0 else "width") + " (mm)",
               title=f"{runs[0]['model']}: dotted, the experiment")
        ax.invert_xaxis()
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(stem.parent / (stem.name + "_dx.png"), dpi=110)
    plt.close(fig)


def plot_resolution(runs: list[dict], t3: dict, path: Path) -> None:
    """Height and width against time for each spacing (the paper's Fig. 12), wall time in
    the legend, with the experiment's points."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, col in ((axes[0], "frames_height_mm", 0), (axes[1], "frames_width_mm", 1)):
        for r in runs:
            ax.plot(r["frames_t_ms"], r[key], "-", label=f"dx {r['dx_mm']:g} mm ({r['wall_s']:.0f} s, "
                    f"{r['threads']} threads)")
        ts = sorted(t3["experiment"])
        ax.plot(ts, [t3["experiment"][t][col] for t in ts], "ks", label="experiment")
        paper = PAPER_COLUMN[runs[0]["model"]]
        ax.plot(ts, [t3[paper][t][col] for t in ts], "r^", label=paper)
        ax.set(xlabel="t (ms)", ylabel=("height" if col == 0 else "width") + " (mm)", title=runs[0]["model"])
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_ejecta(row: dict, t3: dict, path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, col in ((axes[0], "frames_height_mm", 0), (axes[1], "frames_width_mm", 1)):
        ax.plot(row["frames_t_ms"], row[key], "-o", ms=3, label=row["name"])
        for src, style in (("experiment", "ks"), ("paper_elastoplastic", "r^"), ("paper_hypoplastic", "bv")):
            ts = sorted(t3[src])
            ax.plot(ts, [t3[src][t][col] for t in ts], style, label=src)
        ax.set(xlabel="t (ms)", ylabel=("height" if col == 0 else "width") + " (mm)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def energy_split(res: Results) -> dict[str, list[float]]:
    """Kinetic and internal energy of the products (material 2) and of the sand
    (material 1, real particles) at each frame, with the released chemical energy and
    the total of the diagnostics interpolated to the frame times (J, quarter or full
    domain as run)."""
    d = res.diagnostics
    out: dict[str, list[float]] = {k: [] for k in ("t_ms", "kinetic_products", "kinetic_sand",
                                                    "internal_products", "internal_sand")}
    for k in range(res.nframes):
        fr = res.frame(k)
        real = fr["wall"] == 0 if "wall" in fr else np.ones(len(fr["m"]), bool)
        ke = 0.5 * fr["m"] * (fr["v"] ** 2).sum(axis=1)
        ie = fr["m"] * fr["e"]
        out["t_ms"].append(float(fr["t"]) * 1e3 if "t" in fr else float(res.times[k]) * 1e3)
        for mat, tag in ((2, "products"), (1, "sand")):
            sel = real & (fr["mat"] == mat)
            out[f"kinetic_{tag}"].append(float(ke[sel].sum()))
            out[f"internal_{tag}"].append(float(ie[sel].sum()))
    t = np.array(out["t_ms"]) * 1e-3
    for k in ("chemical", "total", "kinetic", "internal"):
        out[k] = [float(v) for v in np.interp(t, d["t"], d[k])]
    return out


def plot_energy(row: dict, path: Path) -> None:
    e = row["energy_frames"]
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, style in (("kinetic_sand", "-"), ("kinetic_products", "--"), ("internal_products", "-."),
                     ("internal_sand", ":"), ("chemical", "k-"), ("total", "k--")):
        ax.plot(e["t_ms"], e[k], style, label=k.replace("_", " ") + (" released" if k == "chemical" else ""))
    ax.set(xlabel="t (ms)", ylabel="energy (J)", title=row["name"])
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_surfaces(res: Results, row: dict, path: Path) -> None:
    """The sand surface z_s(r) of every frame (kernel volume fraction 0.5)."""
    dx = row["dx_mm"] * 1e-3
    fig, ax = plt.subplots(figsize=(6, 4))
    cmap = plt.get_cmap("viridis")
    for k in range(res.nframes):
        surf = sand_surface(res.frame(k), dx, quarter=row["quarter"])
        ax.plot(surf.r * 1e3, surf.z_fraction * 1e3, color=cmap(k / max(res.nframes - 1, 1)), lw=1)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, res.times[-1] * 1e3))
    fig.colorbar(sm, ax=ax, label="t (ms)")
    ax.set(xlabel="r (mm)", ylabel="z_s (mm)", title=row["name"])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_midplane(res: Results, row: dict, path: Path, times_ms=(0.01, 0.05, 0.10, 0.18)) -> None:
    """Speed and density of the real particles within dx of the vertical mid-plane y = 0
    (in the quarter, its symmetry plane: the layer nearest it, mirrored to x < 0)."""
    dx = row["dx_mm"] * 1e-3
    fig, axes = plt.subplots(2, len(times_ms), figsize=(4 * len(times_ms), 6.5), squeeze=False)
    for c, tm in enumerate(times_ms):
        fr = res.frame(res.frame_at(tm * 1e-3))
        real = fr["wall"] == 0
        # the layer of particles next to the plane y = 0 (the lattice has them at y = +-dx/2)
        sel = real & (np.abs(fr["x"][:, 1]) < dx) & (fr["x"][:, 2] > -0.2)
        x, z = fr["x"][sel, 0], fr["x"][sel, 2]
        if row["quarter"]:
            x, z = np.concatenate([x, -x]), np.concatenate([z, z])
        speed = np.linalg.norm(fr["v"][sel], axis=1)
        rho = fr["rho"][sel]
        if row["quarter"]:
            speed, rho = np.tile(speed, 2), np.tile(rho, 2)
        for r_, (vals, label, norm) in enumerate(((speed, "speed (m/s)", None),
                                                   (rho, "density (kg/m3)", matplotlib.colors.LogNorm(
                                                       vmin=max(rho.min(), 1.0), vmax=rho.max())))):
            ax = axes[r_, c]
            sc = ax.scatter(x * 1e3, z * 1e3, c=vals, s=4, cmap="jet", norm=norm)
            fig.colorbar(sc, ax=ax, label=label)
            ax.set(aspect="equal", xlabel="x (mm)", ylabel="z (mm)", title=f"t = {fr_time(res, tm):.2f} ms")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fr_time(res: Results, t_ms: float) -> float:
    return float(res.times[res.frame_at(t_ms * 1e-3)]) * 1e3


def measure(h5: Path, dx_mm: float, quarter: bool) -> None:
    """Height and width of every frame of a run, and at the Table 3 times up to its last frame."""
    res = Results(h5)
    ej = ejecta(res, dx_mm * 1e-3, quarter=quarter)
    d = res.diagnostics
    print(f"{h5}: {res.nframes} frames to t = {res.times[-1] * 1e3:.3f} ms, {len(d['t'])} steps"
          + (f", stopped by a guard: {res.attrs['fault']}" if "fault" in res.attrs else ""))
    for t, h, w in zip(ej.t, ej.height, ej.width):
        print(f"  t = {t * 1e3:.3f} ms: H = {h * 1e3:6.1f} mm, W = {w * 1e3:6.1f} mm")
    reached = [t for t in TABLE3_TIMES if t <= res.times[-1] + 1e-12]
    if reached:
        at = at_times(ej, reached)
        print("  Table 3 times: " + "; ".join(f"{t * 1e3:.2f} ms H {h * 1e3:.1f} W {w * 1e3:.1f}"
                                             for t, h, w in zip(at["t"], at["height"], at["width"])))


def quickstart(here: Path, threads: int) -> None:
    """Run the flagship at its coarsest and leave its file and two pictures in ``here``."""
    dx_mm = 12.5
    # the active set: the sand the blast has not reached is not computed (the same table, README "Speed")
    deck = landmine_deck("drucker_prager", dx_mm * 1e-3, output=str(here / "landmine.h5"), threads=threads,
                         active_set=True)
    t0 = time.perf_counter()
    res = pysph_f.run(deck)
    wall = time.perf_counter() - t0
    ej = ejecta(res, dx_mm * 1e-3)
    at = at_times(ej)
    row = {"name": "landmine (12.5 mm quarter, Drucker-Prager)", "dx_mm": dx_mm, "quarter": True,
           "frames_t_ms": [t * 1e3 for t in ej.t], "frames_height_mm": [h * 1e3 for h in ej.height],
           "frames_width_mm": [w * 1e3 for w in ej.width]}
    plot_ejecta(row, table3(), here / "landmine.png")
    plot_midplane(res, row, here / "landmine_midplane.png")
    exp = table3()["experiment"]
    print(f"landmine: {res.n} particles, {int(res.attrs['steps'])} steps, {wall:.0f} s wall")
    for t, h, w in zip(at["t"], at["height"], at["width"]):
        he, we = exp[round(t * 1e3, 2)]
        print(f"  t = {t * 1e3:.2f} ms: height {h * 1e3:6.1f} mm (experiment {he:6.1f}), "
              f"width {w * 1e3:6.1f} mm (experiment {we:6.1f})")
    print(f"wrote {here / 'landmine.h5'}, {here / 'landmine.xmf'}, {here / 'landmine.png'}, "
          f"{here / 'landmine_midplane.png'} (12.5 mm is the coarsest of the resolution study: see the README)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dx", type=float, default=12.5, help="particle spacing in mm (paper: 4.17)")
    ap.add_argument("--model", choices=SOIL_MODELS, action="append", help="default: both")
    ap.add_argument("--full", action="store_true", help="the whole container instead of a quarter")
    ap.add_argument("--initiation", choices=("top", "centre"), default="top")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--dt-limit", action="store_true",
                    help="hypoplastic: the global stress-rate step limit instead of substeps")
    ap.add_argument("--t-end", type=float, default=0.18, help="end time in ms (other than 0.18: *_to<t>ms, "
                    "kept out of table3.md)")
    ap.add_argument("--lockup", action="store_true", help="the sand locks up at its grain density (2650 kg/m3, "
                    "K = 37 GPa): &material lockup_density, lockup_modulus; named *_lockup")
    ap.add_argument("--momentum-form", choices=("paper", "standard"), default="paper",
                    help="&numerics momentum_form; 'standard' runs are named *_standard")
    ap.add_argument("--energy-form", choices=("paper", "own_stress"), default="paper",
                    help="&numerics energy_form; 'own_stress' runs are named *_own_stress_energy")
    ap.add_argument("--charge-layers", type=int, default=0, metavar="N",
                    help="the charge (and the sand beside it) in N particle layers, whatever dx gives (landmine_deck "
                         "charge_layers; 19 mm/N must be 0.5 to 1.5 dx); named *_charge<N>layers")
    ap.add_argument("--cover", type=float, default=DEFAULT_COVER_MM, metavar="MM",
                    help=f"the depth of burial, sand surface to the charge's top face, in mm (default "
                         f"{DEFAULT_COVER_MM:g}, the experiment's; landmine_deck cover); named *_cover<MM>mm")
    ap.add_argument("--air", type=float, default=0.0, metavar="MM",
                    help="a column of air this high above the sand (ideal gas in gauge form; landmine_deck air; "
                         "beyond the paper, which has none; docs/landmine.md); named *_air<MM>mm")
    ap.add_argument("--frame-every", type=float, default=0.01, help="frame interval in ms (default 0.01)")
    ap.add_argument("--extend-from", type=float, metavar="T_MS", help="continue the finished run made with the "
                    "same flags and --t-end T_MS to this --t-end (from its checkpoint) under the longer run's name; a "
                    "Table 3 run (T_MS = 0.18) is copied and kept, a shorter one renamed")
    ap.add_argument("--active-set", action="store_true", help="&numerics active_set: the sand no disturbance "
                    "has reached is not computed; named *_active")
    ap.add_argument("--no-kgc", action="store_true", help="&numerics kgc = F (no kernel gradient correction); "
                    "named *_nokgc")
    ap.add_argument("--continuity", choices=("auto", "standard"), default="auto",
                    help="&numerics continuity: 'standard' drops the modified form at the products-sand "
                         "interface; named *_standard_continuity")
    ap.add_argument("--interface-repel", action="store_true", help="&numerics interface_repel: "
                    "products-sand pairs keep the kernel gradient's peak below q = 2/3; named *_repulsion")
    ap.add_argument("--hypo-p-max", type=float, default=0.0, metavar="MPA",
                    help="hypoplastic: bound the sand's stiffness above this mean pressure (&material p_max; "
                         f"{HYPO_P_MAX / 1e6:g} keeps its wave speed below its quartz grains'); named *_pmax<MPA>MPa")
    ap.add_argument("--igs", type=float, default=0.0, metavar="R",
                    help="hypoplastic: the intergranular strain of size R (&material igs_r, beyond the paper; "
                         "needs --dt-limit, since the substeps do not integrate it); named *_igs<R>")
    ap.add_argument("--sort-every", type=int, default=1, metavar="N",
                    help="&numerics sort_every: the particle arrays follow the cells every N steps; named *_sort<N>")
    ap.add_argument("--cfl", type=float, default=COURANT, metavar="C",
                    help="&run cfl, the Courant number of the step C h/(c + |v| + 1.2 (alpha c + beta phi)) "
                         "(default 0.2, about 0.09 h/c against the paper's 0.2 h/c); named *_cfl<C>")
    ap.add_argument("--one-lattice", action="store_true",
                    help="the sand on one lattice with the charge cut out of it (the scene before the default's "
                         "three layers aligned to the charge's faces, named *_aligned)")
    ap.add_argument("--report", action="store_true", help="only write the tables and PNGs from results/")
    ap.add_argument("--measure", metavar="H5", help="print the ejecta height and width of an existing run's "
                    "frames (also one a guard stopped) and at the Table 3 times it reached; needs --dx")
    ap.add_argument("--quickstart", action="store_true",
                    help="the README's first command: the 12.5 mm quarter (Drucker-Prager) into the current "
                         "directory as landmine.h5/.xmf, landmine.png (ejecta against Table 3) and "
                         "landmine_midplane.png")
    args = ap.parse_args()
    if args.quickstart:
        quickstart(Path.cwd(), args.threads)
        return
    if args.measure:
        measure(Path(args.measure), args.dx, not args.full)
        return
    work, out = HERE / "work", HERE / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    if not args.report:
        for model in args.model or SOIL_MODELS:
            run_one(model, args.dx, not args.full, args.initiation, args.threads, work, out,
                    substeps=not args.dt_limit, t_end_ms=args.t_end, lockup=args.lockup,
                    momentum_form=args.momentum_form, frame_ms=args.frame_every, extend_from_ms=args.extend_from,
                    active_set=args.active_set, kgc=not args.no_kgc, continuity=args.continuity,
                    repulsion=args.interface_repel, p_max_mpa=args.hypo_p_max if model == "hypoplastic" else 0.0,
                    sort_every=args.sort_every, igs_r=args.igs if model == "hypoplastic" else 0.0,
                    cfl=args.cfl, aligned=not args.one_lattice, energy_form=args.energy_form,
                    charge_layers=args.charge_layers, cover_mm=args.cover, air_mm=args.air)
    report(work, out)


if __name__ == "__main__":
    main()
