"""Reading a run's HDF5 output as numpy arrays by frame and field."""
from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np


class Results:
    """A run's output file.

    ``res.times`` are the frame times; ``res.frame(k)`` is a dict of arrays
    (x, v, rho, p, e, h, m, mat, id; particles in input order) for frame k
    (negative k counts from the end); ``res.field("rho", k)`` one of them;
    ``res.diagnostics`` the time series (t, kinetic, internal, total, ...).
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path}: no such output file")
        with h5py.File(self.path, "r") as f:
            self.names = sorted(f["frames"].keys())
            self.times = np.array([f["frames"][k].attrs["t"] for k in self.names])
            self.steps = np.array([f["frames"][k].attrs["step"] for k in self.names])
            self.attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
            self.diagnostics = {k: f["diagnostics"][k][()] for k in f["diagnostics"]}
        self.dim = int(self.attrs["dim"])
        self.n = int(self.attrs["n"])

    @property
    def nframes(self) -> int:
        return len(self.names)

    def _name(self, k: int) -> str:
        if not -self.nframes <= k < self.nframes:
            raise IndexError(f"frame {k} does not exist; the run has {self.nframes} frames")
        return self.names[k]

    def frame(self, k: int = -1) -> dict[str, np.ndarray]:
        with h5py.File(self.path, "r") as f:
            g = f["frames"][self._name(k)]
            out = {name: g[name][()] for name in g}
            out["t"] = float(g.attrs["t"])
            out["step"] = int(g.attrs["step"])
        return out

    def field(self, name: str, k: int = -1) -> np.ndarray:
        with h5py.File(self.path, "r") as f:
            g = f["frames"][self._name(k)]
            if name not in g:
                raise KeyError(f"field {name!r} is not in the output; expected one of {sorted(g)}")
            return g[name][()]

    def frame_at(self, t: float) -> int:
        """Index of the frame closest to time t."""
        return int(np.argmin(np.abs(self.times - t)))

    def cost(self) -> dict:
        """The run's cost from its own timers, in core-microseconds (wall x threads) per
        particle-step. ``total`` and ``phases`` (per timed phase) count every particle the
        solver held: real, dummies, mirror images and their parked pool. Runs that carry the
        solver's counters add ``scene_particles`` (real and dummies, not images or the pool),
        ``per_scene`` (the same total per particle-step of those), ``per_computed`` (per
        particle-step the rate passes computed: those given a neighbour row) and
        ``pairs_per_computed``."""
        a = self.attrs
        core_us = 1e6 * float(a["wall_seconds"]) * float(a["threads"])
        held = float(a["particle_steps"])
        out = {"total": core_us / held,
               "phases": {k[8:]: 1e6 * float(a[k]) * float(a["threads"]) / held
                          for k in a if k.startswith("seconds_")}}
        if "computed_particle_steps" in a:
            out["scene_particles"] = int(a["scene_particles"])
            out["per_scene"] = core_us / (float(a["scene_particles"]) * float(a["steps"]))
            out["per_computed"] = core_us / float(a["computed_particle_steps"])
            out["pairs_per_computed"] = float(a["pair_steps"]) / float(a["computed_particle_steps"])
        return out

    @property
    def deck_text(self) -> str:
        return str(self.attrs.get("deck", ""))

    def __repr__(self) -> str:
        return f"<Results {self.path}: dim {self.dim}, {self.n} particles, {self.nframes} frames>"


def open_results(path: str | os.PathLike) -> Results:
    return Results(path)
