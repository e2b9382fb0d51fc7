#!/usr/bin/env python3
"""The paper's 1D C4 slab (Sec. 4.1, Figs. 5-6): 0.2 m of C4 initiated at its
midpoint, h = 1.5 dx. Writes results/c4_slab.md (the resolution study beside the
computed CJ pressure and the paper's 28.5 GPa), results/c4_slab.csv and the PNGs.
Variants: the default (KGC and beta burn on, no ramp), beta burn off, a 2 h burn
ramp without beta burn, and KGC off.

    python cases/c4_slab_1d/run_c4_slab.py           # 250 ... 8000 particles
    python cases/c4_slab_1d/run_c4_slab.py --quick   # 250 ... 1000
    python cases/c4_slab_1d/run_c4_slab.py --viscosity 1:10 --viscosity 1:2   # alpha:beta at 2000-8000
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
from pysph_f.cases import c4_slab_deck, front_rise, slab_summary  # noqa: E402
from pysph_f.jwl import C4, cj_state  # noqa: E402

HERE = Path(__file__).resolve().parent
PAPER_PEAK = 28.5e9
RESOLUTIONS = [250, 500, 1000, 2000, 4000, 8000]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--replot", action="store_true", help="redraw the PNGs from results/c4_slab.csv and work/")
    ap.add_argument("--alpha", type=float, default=None,
                    help="only the default variant, with this linear viscosity (the paper's 1 otherwise); "
                         "writes results/c4_slab_alpha<A>.md")
    ap.add_argument("--ramp", type=float, default=None,
                    help="only the default variant (beta burn on) with a burn-fraction ramp over this many "
                         "smoothing lengths as well; writes results/c4_slab_ramp<R>.md")
    ap.add_argument("--energy-form", choices=("paper", "own_stress"), default=None,
                    help="only the default variant with this &numerics energy_form (eq. 8c, 'paper', otherwise); "
                         "writes results/c4_slab_<FORM>_energy.md")
    ap.add_argument("--viscosity", action="append", default=[], metavar="ALPHA:BETA",
                    help="only the default variant at 2000, 4000 and 8000 particles with this artificial "
                         "viscosity (repeatable); writes results/c4_slab_viscosity.md")
    args = ap.parse_args()
    work, out = HERE / "work", HERE / "results"
    work.mkdir(exist_ok=True)
    out.mkdir(exist_ok=True)
    cj = cj_state(C4)
    if args.replot:
        plot(read_rows(out / "c4_slab.csv", work), cj, out)
        return
    if args.viscosity:
        viscosity_study([tuple(float(v) for v in pair.split(":")) for pair in args.viscosity], args.threads, cj,
                        work, out)
        return
    rows = []
    resolutions = RESOLUTIONS[:3] if args.quick else RESOLUTIONS
    # (ramp in h, KGC, beta burn): the default first
    variants = [(0.0, True, True), (0.0, True, False), (2.0, True, False), (0.0, False, False)]
    alpha = 1.0 if args.alpha is None else args.alpha
    if args.alpha is not None:
        variants = variants[:1]
    if args.ramp is not None:
        variants = [(args.ramp, True, True)]
    if args.energy_form is not None:
        variants = variants[:1]
    single = args.alpha is not None or args.ramp is not None or args.energy_form is not None
    for ramp, kgc, beta in variants:
        for n in resolutions:
            name = (f"slab_{n}_ramp{ramp:g}_kgc{int(kgc)}_beta{int(beta)}"
                    + ("" if args.alpha is None else f"_alpha{alpha:g}")
                    + ("" if args.energy_form is None else f"_{args.energy_form}_energy"))
            deck = c4_slab_deck(n, output=str(work / f"{name}.h5"), threads=args.threads, ramp=ramp, frames=12,
                                kgc=kgc, beta_burn=beta, alpha=alpha)
            if args.energy_form is not None:
                deck.set("numerics", "energy_form", args.energy_form)
            deck.save(work / f"{name}.nml")
            t0 = time.perf_counter()
            res = pysph_f.run(deck, progress=False)
            wall = time.perf_counter() - t0
            s = slab_summary(res)
            rows.append({"particles": n, "ramp_h": ramp, "kgc": kgc, "beta_burn": beta, "steps": int(res.attrs["steps"]),
                         "threads": int(res.attrs["threads"]), "wall_s": wall, "peak_GPa": s["peak"] / 1e9,
                         "peak_error_vs_cj": s["peak"] / cj.p - 1, "steady_peak_GPa": s["peak_late"] / 1e9,
                         "front_speed": s["speed"], "speed_error_vs_D": s["speed"] / C4.D - 1,
                         "energy_error": s["energy_error"], "pressure_floor": s["pressure_floor"],
                         "sound_floor": s["sound_floor"], "min_rho": s["min_rho"], "finite": s["finite"],
                         "path": res.path})
            r = rows[-1]
            print(f"{n:5d} particles, ramp {ramp:g} h, kgc {kgc}, beta burn {beta}: peak {r['peak_GPa']:.2f} GPa ({100 * r['peak_error_vs_cj']:+.1f} % "
                  f"vs CJ), front {r['front_speed']:.0f} m/s, energy error {r['energy_error']:.1e}, {wall:.1f} s")
    if single:
        write_variant_table(rows, alpha, args.ramp, out, args.energy_form)
        return
    write_tables(rows, cj, out)
    plot(rows, cj, out)


def write_variant_table(rows, alpha: float, ramp: float | None, out: Path, energy_form: str | None = None) -> None:
    """The default variant with another alpha (results/c4_slab_alpha<A>.md), with a burn
    ramp beside the beta burn (results/c4_slab_ramp<R>.md) or with another energy equation
    (results/c4_slab_<FORM>_energy.md)."""
    if energy_form is not None:
        title = f"&numerics energy_form = '{energy_form}' (alpha {alpha:g}, beta 10, KGC, beta burn)"
        option, path = f"--energy-form {energy_form}", f"{energy_form}_energy"
    elif ramp is None:
        title, option, path = f"alpha = {alpha:g} (beta 10, KGC, beta burn)", f"--alpha {alpha:g}", f"alpha{alpha:g}"
    else:
        title = f"a burn ramp over {ramp:g} h beside the beta burn (alpha {alpha:g}, beta 10, KGC)"
        option, path = f"--ramp {ramp:g}", f"ramp{ramp:g}"
    lines = [f"# C4 slab, 1D, default variant with {title}", "",
             f"Produced by `python cases/c4_slab_1d/run_c4_slab.py {option}`. As c4_slab.md otherwise.", "",
             "| particles | steps | wall (s) | peak (GPa) | peak vs CJ | steady peak (GPa) | front vs D | energy error "
             "| p floor | c floor | min rho | finite |", "|" + "---|" * 12]
    for r in rows:
        lines.append(f"| {r['particles']} | {r['steps']} | {r['wall_s']:.2f} | {r['peak_GPa']:.2f} | "
                     f"{100 * r['peak_error_vs_cj']:+.1f} % | {r['steady_peak_GPa']:.2f} | "
                     f"{100 * r['speed_error_vs_D']:+.2f} % | {r['energy_error']:.1e} | {r['pressure_floor']} | "
                     f"{r['sound_floor']} | {r['min_rho']:.0f} | {r['finite']} |")
    (out / f"c4_slab_{path}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


VISCOSITY_RESOLUTIONS = [2000, 4000, 8000]   # the issue's 3 % bound holds at these


def viscosity_study(pairs: list[tuple[float, float]], threads: int, cj, work: Path, out: Path) -> None:
    """The default variant at the resolutions the 3 % bound names, for each (alpha, beta);
    also the front's rise in the last frame (peak to 10 % of it ahead, in dx)."""
    rows = []
    for alpha, beta in pairs:
        for n in VISCOSITY_RESOLUTIONS:
            name = f"slab_{n}_alpha{alpha:g}_beta{beta:g}"
            deck = c4_slab_deck(n, output=str(work / f"{name}.h5"), threads=threads, frames=12, alpha=alpha, beta=beta)
            deck.save(work / f"{name}.nml")
            t0 = time.perf_counter()
            res = pysph_f.run(deck, progress=False)
            wall = time.perf_counter() - t0
            s = slab_summary(res)
            last = res.frame(-1)
            dx = float(deck.get("region", "spacing"))
            rows.append({"alpha": alpha, "beta": beta, "particles": n, "steps": int(res.attrs["steps"]),
                         "threads": int(res.attrs["threads"]), "wall_s": wall,
                         "peak_error": s["peak"] / cj.p - 1, "speed_error": s["speed"] / C4.D - 1,
                         "rise_dx": front_rise(last["x"][:, 0], last["p"]) / dx, "energy_error": s["energy_error"],
                         "clean": bool(s["finite"] and s["min_rho"] > 0 and s["pressure_floor"] == 0
                                       and s["sound_floor"] == 0)})
            r = rows[-1]
            print(f"alpha {alpha:g}, beta {beta:g}, {n} particles: peak {100 * r['peak_error']:+.2f} % vs CJ, front "
                  f"rise {r['rise_dx']:.1f} dx, {wall:.1f} s", flush=True)
    lines = ["# C4 slab, 1D: the default variant against the artificial viscosity", "",
             "Produced by `python cases/c4_slab_1d/run_c4_slab.py " + " ".join(f"--viscosity {a:g}:{b:g}" for a, b in pairs)
             + "`. KGC and beta burn on, no ramp, to 12 us (the front has run 983 dx at 2000 particles, 1966 and",
             "3933 at 4000 and 8000 by 12 us). Peak: the largest pressure of the frames, against the computed p_CJ. Rise: in",
             "the last frame, the distance from the pressure peak forward to the first particle below 10 % of it. Clean:",
             "no NaN, no density <= 0, no pressure or sound-speed floor hit. Within 3 %: the issue's bound at all three.", "",
             "| alpha | beta | 2000: peak vs CJ | 4000 | 8000 | within 3 % at all three | rise at 2000 (dx) | front vs D, 2000 "
             "| energy error (max) | clean | steps at 2000 | wall s (2000 / 4000 / 8000, threads) |",
             "|" + "---|" * 12]
    for alpha, beta in pairs:
        sub = {r["particles"]: r for r in rows if r["alpha"] == alpha and r["beta"] == beta}
        ok = all(abs(sub[n]["peak_error"]) <= 0.03 for n in VISCOSITY_RESOLUTIONS)
        lines.append(f"| {alpha:g} | {beta:g} | " + " | ".join(f"{100 * sub[n]['peak_error']:+.2f} %"
                                                            for n in VISCOSITY_RESOLUTIONS)
                     + f" | {'yes' if ok else 'no'} | {sub[2000]['rise_dx']:.1f} | {100 * sub[2000]['speed_error']:+.2f} % | "
                     f"{max(r['energy_error'] for r in sub.values()):.1e} | {all(r['clean'] for r in sub.values())} | "
                     f"{sub[2000]['steps']} | " + " / ".join(f"{sub[n]['wall_s']:.0f}" for n in VISCOSITY_RESOLUTIONS)
                     + f", {sub[2000]['threads']} |")
    (out / "c4_slab_viscosity.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def read_rows(path: Path, work: Path) -> list[dict]:
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            row = {k: (v == "True") if v in ("True", "False") else float(v) for k, v in r.items()}
            row["particles"] = int(row["particles"])
            row["path"] = work / (f"slab_{row['particles']}_ramp{row['ramp_h']:g}_kgc{int(row['kgc'])}"
                                  f"_beta{int(row['beta_burn'])}.h5")
            rows.append(row)
    return rows


def write_tables(rows, cj, out: Path) -> None:
    keys = [k for k in rows[0] if k != "path"]
    with open(out / "c4_slab.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in keys})
    lines = ["# C4 slab, 1D: peak pressure against resolution", "",
             "Produced by `python cases/c4_slab_1d/run_c4_slab.py`. 0.2 m of C4 (Table 1) initiated at its midpoint,",
             f"h = 1.5 dx, alpha = 1, beta = 10, to t = 12 us. Computed CJ state of Table 1: p = {cj.p / 1e9:.2f} GPa,",
             f"rho = {cj.rho:.0f} kg/m3, D = {cj.D:.1f} m/s; the paper's peak: {PAPER_PEAK / 1e9} GPa. 'steady peak':",
             "the largest pressure of the frames after 4 us. Front speed: a fit of the pressure peak's position",
             "after 4 us. Energy error: max |kinetic + internal - released| / released. Wall time on 2 cores.", "",
             "| particles | ramp (h) | KGC | beta burn | steps | wall (s) | peak (GPa) | peak vs CJ | steady peak (GPa) "
             "| front (m/s) | front vs D | energy error | p floor | c floor | min rho | finite |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['particles']} | {r['ramp_h']:g} | {'on' if r['kgc'] else 'off'} | "
                     f"{'on' if r['beta_burn'] else 'off'} | {r['steps']} | {r['wall_s']:.2f} | {r['peak_GPa']:.2f} | "
                     f"{100 * r['peak_error_vs_cj']:+.1f} % | {r['steady_peak_GPa']:.2f} | {r['front_speed']:.0f} | "
                     f"{100 * r['speed_error_vs_D']:+.2f} % | {r['energy_error']:.1e} | {r['pressure_floor']} | "
                     f"{r['sound_floor']} | {r['min_rho']:.0f} | {r['finite']} |")
    (out / "c4_slab.md").write_text("\n".join(lines) + "\n")
    print((out / "c4_slab.md").read_text())


def plot(rows, cj, out: Path) -> None:
    main_rows = [r for r in rows if r["ramp_h"] == 0.0 and r["kgc"] and r["beta_burn"]]
    ref = next((r for r in main_rows if r["particles"] == 2000), main_rows[-1])
    res = pysph_f.Results(ref["path"])
    fig, ax = plt.subplots(figsize=(7, 4))
    for k in range(1, res.nframes, 2):
        fr = res.frame(k)
        o = np.argsort(fr["x"][:, 0])
        ax.plot(fr["x"][o, 0], fr["p"][o] / 1e9, lw=1, label=f"{fr['t'] * 1e6:.0f} us")
    ax.axhline(cj.p / 1e9, color="k", ls="--", lw=0.8, label="CJ (Table 1)")
    ax.axhline(PAPER_PEAK / 1e9, color="r", ls=":", lw=0.8, label="paper's peak")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("pressure (GPa)")
    ax.set_title(f"C4 slab, {ref['particles']} particles (cf. the paper's Fig. 5)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "c4_slab_profiles.png", dpi=130)
    fig, ax = plt.subplots(figsize=(6, 4))
    for (ramp, kgc, beta), marker in (((0.0, True, True), "o-"), ((0.0, True, False), "d-."),
                                      ((2.0, True, False), "s--"), ((0.0, False, False), "^:")):
        sub = [r for r in rows if r["ramp_h"] == ramp and r["kgc"] == kgc and r["beta_burn"] == beta]
        ax.semilogx([r["particles"] for r in sub], [r["peak_GPa"] for r in sub], marker,
                    label=f"ramp {ramp:g} h, KGC {'on' if kgc else 'off'}, beta burn {'on' if beta else 'off'}")
    ax.axhline(cj.p / 1e9, color="k", ls="--", lw=0.8, label="CJ (Table 1)")
    ax.axhline(PAPER_PEAK / 1e9, color="r", ls=":", lw=0.8, label="paper (2000 particles)")
    ticks = sorted({r["particles"] for r in rows})
    ax.set_xticks(ticks, [str(t) for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel("particles")
    ax.set_ylabel("peak pressure (GPa)")
    ax.set_title("Peak pressure against resolution (cf. Fig. 6)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "c4_slab_resolution.png", dpi=130)


if __name__ == "__main__":
    main()
