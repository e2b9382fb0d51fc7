#!/usr/bin/env python3
"""The paper's sand collapse (Sec. 4.2, Figs. 7-8): a plane-strain column of
Table 2 sand, 0.4 m wide and 0.1 m high, on a no-slip floor between two plates.
It settles between the plates (t < 0, damped), the plates are removed at t = 0
and the sand runs out on both sides until it comes to rest. Both soil models,
at dx = 8, 4 and 2 mm (the 2 mm run is the paper's 10,000 particles and the
reference of the speed-against-error table).

    python cases/sand_collapse/run_sand_collapse.py                 # every run, then the report
    python cases/sand_collapse/run_sand_collapse.py --only hypoplastic:4
    python cases/sand_collapse/run_sand_collapse.py --report        # tables and PNGs from results/
    python cases/sand_collapse/run_sand_collapse.py --only hypoplastic:8 --creep 0.5 --t-end 4   # past rest

Each run leaves work/<name>.h5 and results/<name>.json; the report writes
results/sand_collapse.md, results/profiles_<model>.csv and the PNGs.
"""
from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pysph_f  # noqa: E402
from pysph_f.results import Results  # noqa: E402
from pysph_f.sand import (MODELS, Collapse, collapse_measures, creep_history, kinetic_energy_ratio,  # noqa: E402
                          sand_collapse_deck, settled_stress, surface_reach)

HERE = Path(__file__).resolve().parent
SPACINGS_MM = [8, 4, 2]
T_END = 3.0            # s: the longest a run may take after the plates are removed (the hypoplastic
                       # column at 8 mm passes under the rest threshold at about 2 s, and creeps on) ...
REST_FRACTION = 1e-4   # ... it stops earlier, at rest: kinetic energy below 1e-4 of its peak (the acceptance) ...
REACH_HEIGHTS = (0.01, 0.02, 0.04, 0.06)   # m: the depths whose reach the report compares across spacings
REST_TIME = 0.05       # ... for 0.05 s, several periods of the pile's slowest elastic ringing


def run_name(model: str, dx_mm: float) -> str:
    return f"{model}_{dx_mm:g}mm"


def run_one(model: str, dx_mm: float, threads: int, work: Path, out: Path, t_end: float = T_END,
            grain_separation: float | None = None, alpha: float | None = None, p_min: float | None = None,
            creep_window: float = 0.0, igs_r: float | None = None) -> dict:
    """One run and its row (results/<name>.json); with creep_window > 0 the run goes on
    to t_end past rest and writes its creep instead (results/creep/<name>.json). igs_r:
    the hypoplastic sand with the intergranular strain of that size R (&material igs_r)."""
    name = (run_name(model, dx_mm) + ("" if grain_separation is None else f"_sep{grain_separation:g}")
            + ("" if alpha is None else f"_alpha{alpha:g}") + ("" if p_min is None else f"_pmin{p_min:g}")
            + ("" if igs_r is None else f"_igs{igs_r:g}") + ("_creep" if creep_window > 0 else ""))
    if igs_r is not None and model != "hypoplastic":
        raise ValueError(f"igs_r = {igs_r}: the intergranular strain is for the hypoplastic sand, not {model}")
    viscosity = {} if alpha is None else {"alpha": alpha}
    deck = sand_collapse_deck(model, dx_mm * 1e-3, output=str(work / f"{name}.h5"), t_end=t_end,
                              frames=int(round(t_end / 0.05)), threads=threads,
                              rest_fraction=0.0 if creep_window > 0 else REST_FRACTION,
                              rest_time=REST_TIME, grain_separation=grain_separation, **viscosity)
    if p_min is not None:
        deck.set("material", "p_min", p_min)
    if igs_r is not None:
        deck.set("material", "igs_r", igs_r)
    deck.save(work / f"{name}.nml")
    t0 = time.perf_counter()
    res = pysph_f.run(deck, progress=False)
    if creep_window > 0:
        return write_creep(model, dx_mm, res, deck, creep_window, name, out)
    return write_row(model, dx_mm, res, time.perf_counter() - t0, t_end, float(deck.get("numerics", "alpha")),
                     name, out, igs_r=0.0 if igs_r is None else igs_r)


def write_creep(model: str, dx_mm: float, res: Results, deck: pysph_f.Deck, window: float, name: str,
                out: Path) -> dict:
    """How a run carried on past rest still moves: in each window of `window` seconds
    from t = window on, the kinetic energy's range over its peak (from t = 0) and the
    creep of the grains past |x| = 0.1 m (pysph_f.sand.creep_history), to results/creep/<name>.json."""
    windows = [{"t0": w.creep.t0, "t1": w.creep.t1, "ke_min": w.ke_min, "ke_max": w.ke_max,
                "outward_m_s": w.creep.outward_speed, "down_m_s": w.creep.down_speed,
                "mean_speed_m_s": w.creep.mean_speed, "grains": w.creep.band_grains}
               for w in creep_history(res, window)]
    row = {"name": name, "model": model, "dx_mm": dx_mm, "alpha": float(deck.get("numerics", "alpha")),
           "p_min": float(deck.get("material", "p_min", default=1.0)),   # 1 Pa: &material p_min's default
           "igs_r": float(deck.get("material", "igs_r", default=0.0)),   # 0: the paper's law
           "t_end_s": float(deck.get("run", "t_end")), "window_s": window, "windows": windows}
    (out / "creep").mkdir(exist_ok=True)
    (out / "creep" / f"{name}.json").write_text(json.dumps(row, indent=1))
    print(f"{name}: outward creep by window (mm/s) "
          + ", ".join(f"{1e3 * w['outward_m_s']:.2f}" for w in windows), flush=True)
    return row


def creep_report(out: Path) -> None:
    """results/creep.md from results/creep/*.json (nothing if there are none)."""
    rows = [json.loads(p.read_text()) for p in sorted((out / "creep").glob("*.json"))]
    if not rows:
        return
    lines = ["# Sand collapse: creep past rest", "",
             "Produced by `python cases/sand_collapse/run_sand_collapse.py --only MODEL:DX --creep 0.5 --t-end T "
             "[--alpha A] [--p-min P] [--igs R]`: the case's deck run on to t_end without the rest stop. "
             "igs R: the hypoplastic sand with the intergranular strain of size R (0: the paper's law). Kinetic energy over "
             "its peak (from t = 0), least and largest in each window; creep: the mean displacement rate, away "
             "from x = 0 and down, of the grains past |x| = 0.1 m between the frames that open and close the "
             "window (`pysph_f.sand.creep`), mm/s.", "",
             "| run | model | dx mm | alpha | p_min Pa | igs R | window s | kinetic energy / peak | outward mm/s | "
             "down mm/s |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        for w in r["windows"]:
            lines.append(f"| {r['name']} | {r['model']} | {r['dx_mm']:g} | {r['alpha']:g} | {r['p_min']:g} | "
                         f"{r.get('igs_r', 0.0):g} | {w['t0']:.2f}-{w['t1']:.2f} | {w['ke_min']:.1e} - {w['ke_max']:.1e} | "
                         f"{1e3 * w['outward_m_s']:+.2f} | {1e3 * w['down_m_s']:+.2f} |")
    (out / "creep.md").write_text("\n".join(lines) + "\n")


def write_row(model: str, dx_mm: float, res: Results, wall: float, t_end: float, alpha: float, name: str,
              out: Path, igs_r: float = 0.0) -> dict:
    """The run's row of the report, written to results/<name>.json (and returned); igs_r:
    the intergranular strain's size R of a hypoplastic run (0: the paper's law)."""
    end = collapse_measures(res, -1)
    settled = settled_stress(res, t=0.0)
    d = res.diagnostics
    row = {"model": model, "dx_mm": dx_mm, "particles": res.n,
           "sand_particles": int((res.frame(0)["wall"] == 0).sum()),
           "steps": int(res.attrs["steps"]), "threads": int(res.attrs["threads"]), "wall_s": wall,
           "runout_left_m": end.runout_left, "runout_right_m": end.runout_right,
           "deposit_left_m": end.deposit_left, "deposit_right_m": end.deposit_right,
           "central_height_m": end.central_height, "ke_end_over_peak": kinetic_energy_ratio(res),
           "t_end_s": t_end, "t_stop_s": float(d["t"][-1]), "rest_since_s": float(res.attrs["rest_since"]),
           "wall_crossed": int(d["wall_crossed"].max()), "wall_depth_dx": float(d["wall_depth"].max()),
           "wall_contact_steps": contact_steps(res),
           "max_energy_error": float(np.abs(d["energy_error"]).max()),
           "nan": bool(not np.isfinite(res.frame(-1)["sigma"]).all()),
           "settled_sigma_zz_row_error": settled["sigma_zz_row_error"],
           "settled_k0_row_error": settled["k0_row_error"],
           "alpha": alpha, "igs_r": igs_r,
           "reach_m": mean_reach(end)}
    (out / f"{name}.json").write_text(json.dumps(row, indent=1))
    print(f"{name}: {row['particles']} particles, {row['steps']} steps, {wall:.0f} s, run-out "
          f"{end.runout_left:.4f}/{end.runout_right:.4f} m, height {end.central_height:.4f} m, reach of "
          + ", ".join(f"{100 * float(z):g} cm {r:.4f} m" for z, r in row["reach_m"].items()), flush=True)
    return row


def stop_label(r: dict) -> str:
    """When a run stopped: 'rest' at rest, 'stopped' when a signal ended it before t_end."""
    if r["rest_since_s"] >= 0:
        return f"{r['t_stop_s']:.3f} rest"
    return f"{r['t_stop_s']:.3f}" + (" stopped" if r["t_stop_s"] < r["t_end_s"] - 1e-9 else "")


def mean_reach(c: Collapse) -> dict[str, float]:
    """The reach of the sand thicker than each of REACH_HEIGHTS, mean of both sides, keyed by the depth in m."""
    return {f"{z:g}": 0.5 * sum(surface_reach(c, z)) for z in REACH_HEIGHTS}


def contact_steps(res: Results) -> int:
    """Particle-steps the wall contact put a grain back on a wall's first dummy
    layer (the diagnostics have a row a step); -1 for a run from before the
    contact existed."""
    d = res.diagnostics
    return int(d["wall_contacts"].sum()) if "wall_contacts" in d else -1


def igs_table(out: Path) -> list[str]:
    """The hypoplastic runs with the intergranular strain (results/*mm_igs*.json, made with
    --igs R), each run-out against the finest run of the same R."""
    rows = [json.loads(p.read_text()) for p in sorted(out.glob("*mm_igs*.json"))]
    if not rows:
        return []
    for r, p in zip(rows, sorted(out.glob("*mm_igs*.json"))):
        # rows written before the JSON kept R: it is in the run's name
        r.setdefault("igs_r", float(p.stem.split("_igs")[1]))
    lines = ["", "The hypoplastic sand with the intergranular strain (`--igs R`, &material igs_r; beyond the paper): "
             "otherwise the case's deck. Run-out, deposit and height errors against the finest run of the same R; "
             "reach: as in the reach table below.", "",
             "| model | R | dx mm | particles | steps | threads | wall s | stop s | run-out m | run-out err | "
             "deposit m | deposit err | height m | height err | KE end/peak | crossed | energy err | settled szz err | "
             "settled K0 err | " + " | ".join(f"reach z >= {100 * z:g} cm" for z in REACH_HEIGHTS) + " |",
             "|" + "---|" * (19 + len(REACH_HEIGHTS))]
    for r in sorted(rows, key=lambda r: (r["model"], r["igs_r"], -r["dx_mm"])):
        ref = min((q for q in rows if q["model"] == r["model"] and q["igs_r"] == r["igs_r"]),
                  key=lambda q: q["dx_mm"])
        run = 0.5 * (r["runout_left_m"] + r["runout_right_m"])
        run_ref = 0.5 * (ref["runout_left_m"] + ref["runout_right_m"])
        deposit = 0.5 * (r["deposit_left_m"] + r["deposit_right_m"])
        deposit_ref = 0.5 * (ref["deposit_left_m"] + ref["deposit_right_m"])
        lines.append(f"| {r['model']} | {r['igs_r']:g} | {r['dx_mm']:g} | {r['particles']} | {r['steps']} | "
                     f"{r['threads']} | {r['wall_s']:.0f} | {stop_label(r)} | {run:.4f} | {run / run_ref - 1:+.1%} | "
                     f"{deposit:.4f} | {deposit / deposit_ref - 1:+.1%} | {r['central_height_m']:.4f} | "
                     f"{r['central_height_m'] / ref['central_height_m'] - 1:+.1%} | {r['ke_end_over_peak']:.1e} | "
                     f"{r['wall_crossed']} | {r['max_energy_error']:.1e} | {r['settled_sigma_zz_row_error']:.1%} | "
                     f"{r['settled_k0_row_error']:.1%} | "
                     + " | ".join(f"{r['reach_m'][f'{z:g}']:.4f}" for z in REACH_HEIGHTS) + " |")
    return lines


def report(work: Path, out: Path) -> None:
    rows = []
    for path in sorted(out.glob("*mm.json")):
        row = json.loads(path.read_text())
        h5 = work / f"{path.stem}.h5"
        if "wall_contact_steps" not in row and h5.exists():
            # a run whose script predates the column: complete it from its own diagnostics
            row["wall_contact_steps"] = contact_steps(Results(h5))
            path.write_text(json.dumps(row, indent=1))
        if h5.exists():
            # the deposit run-out from the run's last frame (older runs predate the measure)
            end = collapse_measures(Results(h5), -1)
            row["deposit_left_m"], row["deposit_right_m"] = end.deposit_left, end.deposit_right
            row["reach_m"] = mean_reach(end)
            path.write_text(json.dumps(row, indent=1))
        rows.append(row)
    if not rows:
        raise SystemExit(f"no results in {out}; run the cases first")
    lines = ["# Sand collapse (Sec. 4.2): both soil models, three spacings", "",
             "Produced by `python cases/sand_collapse/run_sand_collapse.py` (settle 0.05 s, plates removed at "
             f"t = 0). Each run stops at rest (&run rest_fraction = {REST_FRACTION:g}, rest_time = {REST_TIME:g} s: "
             "the kinetic energy has stayed below that fraction of its peak for that long) or at its t_end; "
             "'stop s' is when it stopped, marked 'rest' when at rest and 'stopped' when a signal ended it "
             "before its t_end (a checkpoint: pysph_f.restart continues it). Deposit: the run-out of the deposit alone, without grains thrown "
             "past a gap wider than the kernel's support, 3 dx (mean of both sides). Run-out: initial edge to the toe (farthest sand "
             "particle within 2 dx of the floor); height: top of the sand at x = 0; error: against the "
             "2 mm run of the same model. Contacts: particle-steps the wall contact (&numerics wall_contact) put a "
             "grain back on a wall's first dummy layer ('-': run made before it existed). Settled: the confined column at t = 0, largest row-mean error of "
             "sigma_zz against rho g depth and of sigma_xx/sigma_zz against K0 = 0.5, below the top two rows.",
             "", "| model | dx mm | particles | steps | threads | wall s | stop s | run-out L m | run-out R m | "
             "run-out err | deposit m | height m | height err | KE end/peak | crossed | max depth dx | contacts | energy err | "
             "settled szz err | settled K0 err |",
             "|" + "---|" * 20]
    for model in MODELS:
        mine = sorted((r for r in rows if r["model"] == model), key=lambda r: -r["dx_mm"])
        ref = next((r for r in mine if r["dx_mm"] == min(SPACINGS_MM)), None)
        for r in mine:
            run_err = height_err = "-"
            if ref is not None:
                run_ref = 0.5 * (ref["runout_left_m"] + ref["runout_right_m"])
                run_err = f"{0.5 * (r['runout_left_m'] + r['runout_right_m']) / run_ref - 1:+.1%}"
                height_err = f"{r['central_height_m'] / ref['central_height_m'] - 1:+.1%}"
            contacts = r.get("wall_contact_steps", -1)
            contacts = "-" if contacts < 0 else contacts
            if "t_stop_s" in r:
                stop = stop_label(r)
            else:
                stop = "0.8, no test"
            deposit = (f"{0.5 * (r['deposit_left_m'] + r['deposit_right_m']):.4f}" if "deposit_left_m" in r
                       else "-")
            lines.append(f"| {model} | {r['dx_mm']:g} | {r['particles']} | {r['steps']} | {r['threads']} | "
                         f"{r['wall_s']:.0f} | {stop} | {r['runout_left_m']:.4f} | {r['runout_right_m']:.4f} | {run_err} | "
                         f"{deposit} | "
                         f"{r['central_height_m']:.4f} | {height_err} | {r['ke_end_over_peak']:.1e} | "
                         f"{r['wall_crossed']} | {r['wall_depth_dx']:.2f} | {contacts} | {r['max_energy_error']:.1e} | "
                         f"{r['settled_sigma_zz_row_error']:.1%} | {r['settled_k0_row_error']:.1%} |")
    lines += igs_table(out)
    reach_lines = ["", "Reach of the deposit's body: the run-out (m, mean of both sides) of the sand thicker than "
                   "a given depth (`pysph_f.sand.surface_reach` on the final surface profile, bins of dx); the toe, "
                   "at best one particle row thick, is left out, so every spacing resolves these depths.", "",
                   "| model | dx mm | " + " | ".join(f"z >= {100 * z:g} cm" for z in REACH_HEIGHTS) + " | deposit |",
                   "|" + "---|" * (3 + len(REACH_HEIGHTS))]
    for model in MODELS:
        # from the rows (each JSON keeps its reach), so that a clone without work/ keeps the table
        for r in sorted((r for r in rows if r["model"] == model and "reach_m" in r), key=lambda r: -r["dx_mm"]):
            cells = [f"{r['reach_m'][f'{z:g}']:.4f}" for z in REACH_HEIGHTS]
            reach_lines.append(f"| {model} | {r['dx_mm']:g} | " + " | ".join(cells) +
                               f" | {0.5 * (r['deposit_left_m'] + r['deposit_right_m']):.4f} |")
    for model in MODELS:
        done = sorted((r["dx_mm"] for r in rows if r["model"] == model))
        if not done:
            continue
        finest = run_name(model, done[0])
        if (work / f"{finest}.h5").exists():
            res = Results(work / f"{finest}.h5")
            snapshots(res, model, out / f"snapshots_{model}.png")
            stresses(res, model, out / f"stress_{model}.png")
        missing = [dx for dx in done if not (work / f"{run_name(model, dx)}.h5").exists()]
        if missing:
            # the profiles need every run's output (a fresh clone has only the results/ JSONs)
            print(f"{model}: no work/ output for dx = {missing} mm; its profiles (and, without the finest, "
                  f"its snapshots) are left as they are")
            continue
        profiles = {}
        for dx in done:
            c = collapse_measures(Results(work / f"{run_name(model, dx)}.h5"), -1)
            profiles[dx] = c
        with open(out / f"profiles_{model}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["dx_mm", "x_m", "surface_z_m"])
            for dx, c in profiles.items():
                for x, z in zip(c.surface_x, c.surface_z):
                    if np.isfinite(z):
                        w.writerow([dx, f"{x:.5f}", f"{z:.5f}"])
        fig, ax = plt.subplots(figsize=(8, 3))
        for dx, c in profiles.items():
            ax.plot(c.surface_x, c.surface_z, label=f"dx = {dx:g} mm")
        ax.set(xlabel="x (m)", ylabel="surface z (m)", title=f"final surface, {model}")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / f"profile_{model}.png", dpi=120)
        plt.close(fig)
    _write_report(out, lines + viscosity_table(rows, out), reach_lines)


def viscosity_table(rows: list[dict], out: Path) -> list[str]:
    """The runs made with --alpha beside the case's own (alpha = 0.1) of the same model:
    how far the deposit runs out against the artificial viscosity's length alpha dx."""
    extra = [json.loads(p.read_text()) for p in sorted(out.glob("*mm_alpha*.json"))]
    if not extra:
        return []
    models = {r["model"] for r in extra}
    table = [r for r in rows if r["model"] in models] + extra
    table.sort(key=lambda r: (r["model"], -r.get("alpha", 0.1) * r["dx_mm"], -r["dx_mm"]))
    lines = ["", "Artificial viscosity (`--alpha A`, runs named *_alpha<A>, beside the case's alpha = 0.1): "
             "the linear term's viscosity scales with alpha h, so alpha dx is the length it acts over.", "",
             "| model | dx mm | alpha | alpha dx mm | stop s | deposit m | run-out m | "
             + " | ".join(f"reach z >= {100 * z:g} cm" for z in REACH_HEIGHTS) + " |",
             "|" + "---|" * (7 + len(REACH_HEIGHTS))]
    for r in table:
        alpha = r.get("alpha", 0.1)
        reach = r.get("reach_m", {})
        stop = stop_label(r) if "t_stop_s" in r else "-"
        cells = [f"{reach[f'{z:g}']:.4f}" if f"{z:g}" in reach else "-" for z in REACH_HEIGHTS]
        lines.append(f"| {r['model']} | {r['dx_mm']:g} | {alpha:g} | {alpha * r['dx_mm']:g} | {stop} | "
                     f"{0.5 * (r['deposit_left_m'] + r['deposit_right_m']):.4f} | "
                     f"{0.5 * (r['runout_left_m'] + r['runout_right_m']):.4f} | " + " | ".join(cells) + " |")
    return lines


def _write_report(out: Path, lines: list[str], reach_lines: list[str]) -> None:
    text = "\n".join(lines + (reach_lines if len(reach_lines) > 5 else [])) + "\n"
    (out / "sand_collapse.md").write_text(text)
    print(text)


def snapshots(res: Results, model: str, path: Path) -> None:
    """Fig. 7: the particles at four times, coloured by speed."""
    times = [0.0, 0.1, 0.3, res.times[-1]]
    fig, axes = plt.subplots(len(times), 1, figsize=(8, 1.6 * len(times)), sharex=True)
    for ax, t in zip(axes, times):
        fr = res.frame(res.frame_at(t))
        sand = fr["wall"] == 0
        speed = np.linalg.norm(fr["v"][sand], axis=1)
        ax.scatter(fr["x"][sand, 0], fr["x"][sand, 1], c=speed, s=1, cmap="viridis", vmin=0, vmax=0.5)
        standing = fr["wall"] > 0          # removed plates (wall < 0) are not drawn
        ax.scatter(fr["x"][standing, 0], fr["x"][standing, 1], c="0.6", s=1)
        ax.set_aspect("equal")
        ax.set_ylim(-0.01, 0.13)
        ax.set_title(f"{model}, t = {fr['t']:.2f} s", fontsize=9)
    axes[-1].set_xlabel("x (m)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def stresses(res: Results, model: str, path: Path) -> None:
    """Fig. 8: sigma_xx, sigma_zz and sigma_xz of the settled, confined column
    (t = 0) and after the collapse (output order xx yy zz xy yz zx: zx is index 5)."""
    fig, axes = plt.subplots(3, 2, figsize=(12, 6))
    for col, t in enumerate([0.0, res.times[-1]]):
        fr = res.frame(res.frame_at(t))
        sand = fr["wall"] == 0
        for row, (k, label) in enumerate([(0, "sigma_xx"), (2, "sigma_zz"), (5, "sigma_xz")]):
            ax = axes[row, col]
            sc = ax.scatter(fr["x"][sand, 0], fr["x"][sand, 1], c=fr["sigma"][sand, k] / 1e3, s=2, cmap="coolwarm")
            fig.colorbar(sc, ax=ax, label=f"{label} (kPa)")
            ax.set_aspect("equal")
            ax.set_xlim(-0.5, 0.5)
            ax.set_ylim(-0.01, 0.12)
            ax.set_title(f"{model}, t = {fr['t']:.2f} s", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", action="append", default=[], help="model:dx_mm, e.g. hypoplastic:4 (repeatable)")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--t-end", type=float, default=T_END,
                    help=f"longest run after the plates are removed, s (default {T_END}; a run stops earlier at rest)")
    ap.add_argument("--grain-separation", type=float, default=None,
                    help="&numerics grain_separation instead of the model's default (1 Drucker-Prager, 0 "
                         "hypoplastic); the run is named <model>_<dx>mm_sep<value> and left out of the report")
    ap.add_argument("--alpha", type=float, default=None,
                    help="&numerics alpha (the linear artificial viscosity) instead of the case's 0.1; the run "
                         "is named <model>_<dx>mm_alpha<value> and left out of the report")
    ap.add_argument("--p-min", type=float, default=None,
                    help="&material p_min (the hypoplastic floor, Pa) instead of the preset's 1; the run is named "
                         "<model>_<dx>mm_pmin<value> and left out of the report")
    ap.add_argument("--igs", type=float, default=None, metavar="R",
                    help="hypoplastic sand with the intergranular strain of size R (&material igs_r, e.g. 1e-4; "
                         "beyond the paper); the run is named <model>_<dx>mm_igs<R> and left out of the report")
    ap.add_argument("--creep", type=float, default=0.0, metavar="S",
                    help="run on to --t-end past rest and write the creep in windows of S seconds "
                         "(results/creep/<name>_creep.json, results/creep.md) instead of a row of the report")
    ap.add_argument("--measure", metavar="H5", help="write the row of a run stopped before its end (by a signal: "
                    "it has a checkpoint, and pysph_f.restart continues it) from its output, then the report; "
                    "the run's name is the file's")
    ap.add_argument("--report", action="store_true", help="only write the tables and PNGs from results/")
    args = ap.parse_args()
    work, out = HERE / "work", HERE / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    if args.measure:
        h5 = Path(args.measure)
        res = Results(h5)
        deck = pysph_f.Deck.load(h5.with_suffix(".nml"))
        model = deck.get("material", "model")
        dx_mm = 1e3 * float(deck.get("region", "spacing"))   # the column's spacing, the first region
        write_row(model, dx_mm, res, float(res.attrs["wall_seconds"]), float(deck.get("run", "t_end")),
                  float(deck.get("numerics", "alpha")), h5.stem, out,
                  igs_r=float(deck.get("material", "igs_r", default=0.0)))
    elif not args.report:
        todo = [(m, dx) for dx in SPACINGS_MM for m in MODELS]
        if args.only:
            todo = [(s.split(":")[0], float(s.split(":")[1])) for s in args.only]
        for model, dx in todo:
            run_one(model, dx, args.threads, work, out, args.t_end, args.grain_separation, args.alpha, args.p_min,
                    args.creep, args.igs)
    creep_report(out)
    if args.creep > 0:
        return
    report(work, out)


if __name__ == "__main__":
    main()
