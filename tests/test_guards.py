"""Runtime guards: each one is triggered by a deck made to break it, stops the run
with its own exit status and a message naming step, time, particle, material and
position, and leaves the frame of that step and the offending particles in /fault."""
from __future__ import annotations

import subprocess

import h5py
import numpy as np
import pytest

import pysph_f


def _gas(dim=1, **run):
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": dim, "t_end": 0.2, "threads": 1, **run},
        "output": {"path": "guard.h5", "interval": 0.1, "progress": 0.0},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4},
    })
    return deck


def _run(deck, workdir):
    deck.save(workdir / "guard.nml")
    return subprocess.run([pysph_f.sphf_path(), "guard.nml"], cwd=workdir, capture_output=True, text=True,
                          timeout=120)


def _fault(workdir):
    with h5py.File(workdir / "guard.h5") as f:
        assert "fault" in f
        g = f["fault"]
        last = sorted(f["frames"])[-1]
        return dict(g.attrs), g["id"][()], g["x"][()], int(f["frames"][last].attrs["step"])


def test_density_guard(workdir):
    """A near-vacuum gas beside a dense one: the light particles' density is driven
    through zero by the standard continuity equation (status 11). With a CFL step the
    density limit (dt <= C rho/|drho/dt|) keeps it positive; a fixed dt, which the
    solver takes as given (counted when above the CFL), does not."""
    deck = _gas()
    deck.set("run", "t_end", 0.5)
    deck.set("run", "dt", 5e-5)
    deck.add("numerics", continuity="standard", alpha=0.0, beta=0.0)
    deck.add("region", lo=[0.0], hi=[0.5], material="gas", spacing=0.01, rho=1000.0, p=1e5)
    deck.add("region", lo=[0.5], hi=[1.0], material="gas", spacing=0.01, rho=1e-3, p=1e-6, v=[50.0])
    proc = _run(deck, workdir)
    assert proc.returncode == 11, proc.stderr
    assert "density <= 0" in proc.stderr and "material 'gas'" in proc.stderr and "x = (" in proc.stderr
    attrs, ids, x, step = _fault(workdir)
    assert attrs["status"] == 11 and attrs["step"] == step and len(ids) >= 1


def test_domain_guard(workdir):
    """A gas flying off at 100 m/s out of a 1 m domain box (status 13)."""
    deck = _gas(domain_lo=[-1.0], domain_hi=[1.2])
    deck.add("region", lo=[0.0], hi=[1.0], material="gas", spacing=0.05, rho=1.0, p=1.0, v=[100.0])
    proc = _run(deck, workdir)
    assert proc.returncode == 13, proc.stderr
    assert "outside the domain box" in proc.stderr
    attrs, ids, x, _ = _fault(workdir)
    assert np.all(x[:, 0] > 1.2)


def test_smoothing_length_guard(workdir):
    """An expanding gas whose h grows past h_limit (status 12)."""
    deck = _gas()
    deck.add("numerics", h_limit=0.06)
    deck.add("region", lo=[0.0], hi=[1.0], material="gas", spacing=0.02, rho=1.0, p=10.0)
    proc = _run(deck, workdir)
    assert proc.returncode == 12, proc.stderr
    assert "smoothing length past h_limit" in proc.stderr
    attrs, ids, x, _ = _fault(workdir)
    assert attrs["value"] > 0.06


def test_neighbour_guard(workdir):
    """max_neighbours below what a 3D lattice at h = 1.5 dx gives (status 14)."""
    deck = _gas(dim=3)
    deck.add("numerics", max_neighbours=20)
    deck.add("region", lo=[0.0, 0.0, 0.0], hi=[0.2, 0.2, 0.2], material="gas", spacing=0.02, rho=1.0, p=1.0)
    proc = _run(deck, workdir)
    assert proc.returncode == 14, proc.stderr
    assert "neighbour count" in proc.stderr


def test_time_step_guard(workdir):
    """A gas that heats itself by strong compression: dt collapses below dt_min (status 15)."""
    deck = _gas(dt_min=1e-4)
    deck.add("region", lo=[0.0], hi=[0.5], material="gas", spacing=0.01, rho=1.0, p=1.0, v=[20.0])
    deck.add("region", lo=[0.5], hi=[1.0], material="gas", spacing=0.01, rho=1.0, p=1.0, v=[-20.0])
    proc = _run(deck, workdir)
    assert proc.returncode == 15, proc.stderr
    assert "time step below dt_min" in proc.stderr


def test_non_finite_guard(workdir):
    """A gas at e = 1e300 beside one at rest: its first steps overflow the
    double-precision range and a non-finite value appears (status 10)."""
    deck = _gas(max_steps=50)
    deck.add("region", lo=[0.0], hi=[0.5], material="gas", spacing=0.01, rho=1.0, e=1e300)
    deck.add("region", lo=[0.5], hi=[1.0], material="gas", spacing=0.01, rho=1.0, p=1.0)
    proc = _run(deck, workdir)
    assert proc.returncode == 10, proc.stderr
    assert "non-finite value" in proc.stderr and "particle " in proc.stderr
    attrs, ids, x, step = _fault(workdir)
    assert attrs["status"] == 10 and len(ids) >= 1
