"""Helpers for the validation cases: deck builders and error measures.

The case scripts in cases/*/ and the tests use these, so that a test measures
exactly what the case reports.
"""
from __future__ import annotations

import numpy as np

from .deck import Deck
from .results import Results
from .riemann import SOD_LEFT, SOD_RIGHT, exact_riemann

SOD_GAMMA = 1.4
SOD_T_END = 0.2
SOD_WINDOW = (-0.5, 0.5)   # where the L1 error is measured
SOD_HALF_LENGTH = 1.0      # the tube spans -1..1 and is periodic along x


def sod_deck(dim: int, dx_left: float, output: str = "sod.h5", threads: int = 0,
             transverse_cells: int = 8, frames: int = 4) -> Deck:
    """The Sod tube with equal-mass particles: spacing dx_left on the left and
    dx_left * 8**(1/dim) on the right (8 in 1D, 2 in 3D).

    The tube -1 < x < 1 is periodic along x, so a second, mirrored Riemann problem
    sits at x = +-1; by t = 0.2 its waves reach x = -0.76 and 0.65, outside the
    window -0.5..0.5 where errors are measured. (Free ends would let gas expand
    into vacuum and its smoothing length grow without bound.) In 3D the tube is
    also periodic across, ``transverse_cells`` right-hand spacings wide, so the
    flow is 1D."""
    if dim not in (1, 3):
        raise ValueError(f"dim = {dim}: the Sod deck is built for dim 1 or 3")
    ratio = 8.0 ** (1.0 / dim)
    dx_right = dx_left * ratio
    L = SOD_HALF_LENGTH
    groups = {
        "run": {"dim": dim, "t_end": SOD_T_END, "threads": threads, "title": f"Sod shock tube, {dim}D"},
        "output": {"path": output, "interval": SOD_T_END / frames, "progress": 0.0},
        "numerics": {"alpha": 1.0, "beta": 2.0, "initial_density": "summation"},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": SOD_GAMMA},
    }
    if dim == 1:
        groups["run"].update({"periodic": [True], "domain_lo": [-L], "domain_hi": [L]})
        left = {"lo": [-L], "hi": [0.0]}
        right = {"lo": [0.0], "hi": [L]}
    else:
        w = transverse_cells * dx_right
        groups["run"].update({"periodic": [True, True, True], "domain_lo": [-L, 0.0, 0.0],
                              "domain_hi": [L, w, w]})
        left = {"lo": [-L, 0.0, 0.0], "hi": [0.0, w, w]}
        right = {"lo": [0.0, 0.0, 0.0], "hi": [L, w, w]}
    deck = Deck.from_dict(groups)
    deck.add("region", **left, material="gas", spacing=dx_left, rho=SOD_LEFT.rho, p=SOD_LEFT.p)
    deck.add("region", **right, material="gas", spacing=dx_right, rho=SOD_RIGHT.rho, p=SOD_RIGHT.p)
    return deck


def is_sod(res: Results) -> bool:
    return "Sod" in str(res.attrs.get("title", ""))


def sod_exact_profile(t: float, npoints: int = 2001) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    x = np.linspace(SOD_WINDOW[0] - 0.2, SOD_WINDOW[1] + 0.2, npoints)
    return x, exact_riemann(x, t, SOD_LEFT, SOD_RIGHT, SOD_GAMMA)


def sod_l1_errors(res: Results, frame: int = -1) -> dict[str, float]:
    """Volume-weighted L1 errors of density, velocity and pressure in the window,
    (1/|window|) * sum_i V_i |q_i - q_exact(x_i)|, with V_i = m_i/rho_i per unit
    cross-section."""
    fr = res.frame(frame)
    x = fr["x"][:, 0]
    inside = (x >= SOD_WINDOW[0]) & (x <= SOD_WINDOW[1])
    exact = exact_riemann(x[inside], fr["t"], SOD_LEFT, SOD_RIGHT, SOD_GAMMA)
    vol = fr["m"][inside] / fr["rho"][inside]
    errors = {}
    for name in ("rho", "v", "p"):
        q = fr[name][inside]
        if q.ndim == 2:
            q = q[:, 0]
        errors[name] = float(np.sum(vol * np.abs(q - exact[name])) / np.sum(vol))
    return errors


def sod_plateau(res: Results, frame: int = -1, window: tuple[float, float] = (0.0, 0.15)) -> dict[str, float]:
    """Mean density and pressure on the left of the contact, 0 < x < 0.15 at t = 0.2
    (between the rarefaction tail at -0.014 and the contact at 0.185), against the
    exact star state (0.4263, 0.3031)."""
    fr = res.frame(frame)
    x = fr["x"][:, 0]
    inside = (x > window[0]) & (x < window[1])
    exact = exact_riemann(np.array([0.5 * sum(window)]), fr["t"], SOD_LEFT, SOD_RIGHT, SOD_GAMMA)
    return {"rho": float(fr["rho"][inside].mean()), "p": float(fr["p"][inside].mean()),
            "rho_exact": float(exact["rho"][0]), "p_exact": float(exact["p"][0])}


def observed_orders(dx: np.ndarray, err: np.ndarray) -> np.ndarray:
    """Convergence order between successive resolutions: log(e1/e2)/log(dx1/dx2)."""
    dx = np.asarray(dx, float)
    err = np.asarray(err, float)
    return np.log(err[:-1] / err[1:]) / np.log(dx[:-1] / dx[1:])


# ----------------------------------------------------------------- the C4 slab

C4_SLAB_HALF = 0.1          # the slab spans -0.1..0.1 m, initiated at its midpoint
C4_SLAB_T_END = 12.0e-6     # the front reaches the free ends at 0.1/8193 = 12.2 us


def c4_slab_deck(particles: int = 2000, output: str = "c4_slab.h5", threads: int = 0, ramp: float = 0.0,
                 t_end: float = C4_SLAB_T_END, frames: int = 6, kgc: bool = True, beta_burn: bool = True,
                 alpha: float = 1.0, beta: float = 10.0) -> Deck:
    """The paper's 1D C4 slab (Sec. 4.1): 0.2 m of C4 (Table 1) initiated at its
    midpoint, h = 1.5 dx, free ends, the paper's viscosity alpha = 1, beta = 10, kernel gradient
    correction on (without it the cubic spline's 1.2 % lattice error at h = 1.5 dx,
    amplified by the tangency of the CJ point, leaves the front 14 % under p_CJ),
    and the compression (beta) burn on (without it, explosive compressed ahead of
    its lighting time feeds a front spike that runs away at 8000 particles)."""
    dx = 2 * C4_SLAB_HALF / particles
    deck = Deck.from_dict({
        "run": {"dim": 1, "t_end": t_end, "threads": threads, "title": f"C4 slab 1D, {particles} particles"},
        "output": {"path": output, "interval": t_end / frames, "progress": 0.0},
        "numerics": {"alpha": alpha, "beta": beta, "kgc": kgc},
        "material": {"name": "C4", "model": "jwl"},
        "detonation": {"shape": "point", "points": [0.0], "time": 0.0, "ramp": ramp, "beta_burn": beta_burn},
    })
    deck.add("region", lo=[-C4_SLAB_HALF], hi=[C4_SLAB_HALF], material="C4", spacing=dx, h_factor=1.5)
    return deck


def detonation_front(res: Results) -> dict[str, np.ndarray]:
    """Per frame: time, the position of the pressure peak on the right half, and
    the peak pressure."""
    t, xs, ps = [], [], []
    for k in range(res.nframes):
        fr = res.frame(k)
        x = fr["x"][:, 0]
        right = x > 0
        i = np.argmax(fr["p"][right])
        t.append(fr["t"])
        xs.append(x[right][i])
        ps.append(fr["p"][right][i])
    return {"t": np.array(t), "x": np.array(xs), "p": np.array(ps)}


def front_rise(x: np.ndarray, p: np.ndarray, fraction: float = 0.1) -> float:
    """The width of a right-running detonation front: the distance from the
    pressure peak (of x > 0) forward to the first point, sorted by x, whose
    pressure is below `fraction` of the peak (in the units of x)."""
    right = x > 0
    order = np.argsort(x[right])
    xs, ps = x[right][order], p[right][order]
    i = int(np.argmax(ps))
    ahead = np.nonzero(ps[i:] < fraction * ps[i])[0]
    if ahead.size == 0:
        raise ValueError(f"no point ahead of the peak at x = {xs[i]:g} falls below {fraction:g} of it")
    return float(xs[i + ahead[0]] - xs[i])


def slab_summary(res: Results) -> dict[str, float]:
    """Peak pressure (over the run, and over the frames after 4 us when the front
    is established), front speed fitted to those frames, energy balance error
    (kinetic + internal against the released chemical energy), and the guards."""
    d = res.diagnostics
    front = detonation_front(res)
    late = front["t"] > 4e-6
    speed = float(np.polyfit(front["t"][late], front["x"][late], 1)[0]) if np.count_nonzero(late) > 1 else np.nan
    released = d["chemical"][-1]
    frames = [res.frame(k) for k in range(res.nframes)]
    return {
        "peak": float(d["max_pressure"].max()),
        "peak_late": float(front["p"][late].max()) if np.any(late) else np.nan,
        "speed": speed,
        "energy_error": float(np.max(np.abs(d["kinetic"] + d["internal"] - d["chemical"])) / released),
        "pressure_floor": int(d["pressure_floor"].max()),
        "sound_floor": int(d["sound_floor"].max()),
        "min_rho": float(min(f["rho"].min() for f in frames)),
        "finite": bool(all(np.all(np.isfinite(f["p"])) and np.all(np.isfinite(f["v"])) for f in frames)),
    }
