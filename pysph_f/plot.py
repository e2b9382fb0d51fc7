"""Plots of a run's results (matplotlib, no display needed)."""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .results import Results  # noqa: E402

LABELS = {"rho": "density", "v": "velocity", "p": "pressure", "e": "specific internal energy", "h": "h"}


def plot_profiles(res: Results, frame: int = -1, fields=("rho", "v", "p", "e"), axis: int = 0,
                  exact: dict[str, np.ndarray] | None = None, exact_x: np.ndarray | None = None,
                  path: str | os.PathLike | None = None, title: str | None = None):
    """Fields against one coordinate (axis) at one frame, optionally beside an exact solution."""
    fr = res.frame(frame)
    x = fr["x"][:, axis]
    order = np.argsort(x)
    fig, axes = plt.subplots(1, len(fields), figsize=(4.0 * len(fields), 3.4), squeeze=False)
    for ax, name in zip(axes[0], fields):
        q = fr[name]
        if q.ndim == 2:
            q = q[:, axis]
        ax.plot(x[order], q[order], ".", ms=2.5, label="pysph_f")
        if exact is not None and name in exact:
            ax.plot(exact_x, exact[name], "k-", lw=1.0, label="exact")
        name_axis = "xyz"[axis] if res.dim == 3 else ("x" if axis == 0 else "z")
        ax.set_xlabel(f"{name_axis} (m)")
        ax.set_title(LABELS.get(name, name))
    axes[0][0].legend(loc="best", fontsize=8)
    fig.suptitle(title or f"{res.path.name}, t = {fr['t']:.4g} s")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=130)
        plt.close(fig)
    return fig


def plot_energy(res: Results, path: str | os.PathLike | None = None):
    """Energy balance against time: kinetic, internal, total and its relative error."""
    d = res.diagnostics
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.4))
    for name in ("kinetic", "internal", "potential", "chemical", "total"):
        if name in d and np.any(d[name] != 0):
            a.plot(d["t"], d[name], label=name)
    a.set_xlabel("t (s)")
    a.set_ylabel("energy (J)")
    a.legend(fontsize=8)
    b.plot(d["t"], d["energy_error"])
    b.set_xlabel("t (s)")
    b.set_ylabel("relative energy error")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=130)
        plt.close(fig)
    return fig


def plot_pressure_history(res: Results, path: str | os.PathLike | None = None, axis: int = 0):
    """Pressure along one coordinate at every frame (the detonation's Fig. 5)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for k in range(1, res.nframes):
        fr = res.frame(k)
        x = fr["x"][:, axis]
        o = np.argsort(x)
        ax.plot(x[o], fr["p"][o] / 1e9, lw=1, label=f"{fr['t'] * 1e6:.2f} us")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("pressure (GPa)")
    ax.set_title(res.attrs.get("title", res.path.name))
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=130)
        plt.close(fig)
    return fig


def default_plot(res: Results, path: str | os.PathLike) -> Path:
    """The plot `pysph-f plot` draws: for a 1D detonation the pressure at every
    frame; otherwise profiles along x at the last frame, with the exact Sod
    solution when the run is a Sod tube."""
    from .cases import is_sod, sod_exact_profile

    if res.dim == 1 and np.any(res.field("lit", -1)):
        plot_pressure_history(res, path)
        return Path(path)
    exact = exact_x = None
    if is_sod(res):
        exact_x, exact = sod_exact_profile(res.times[-1])
    plot_profiles(res, -1, exact=exact, exact_x=exact_x, path=path)
    return Path(path)
