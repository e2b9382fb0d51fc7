"""The sand-collapse case (the paper's Sec. 4.2) and its measures.

A plane-strain column of dry sand (Table 2), 0.4 m wide and 0.1 m high, centred
on x = 0 on a no-slip floor 1.4 m long, held between two vertical plates. The
deck starts it from the geostatic stress, lets it settle between the plates
(t < 0, damped), removes both plates at t = 0 and runs the collapse to rest.
The case script and the tests measure it with the functions below, so a test
asserts exactly what the case reports.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .deck import Deck
from .results import Results

G = 9.81
RHO_SAND = 2100.0
COLUMN_WIDTH = 0.4
COLUMN_HEIGHT = 0.1
FLOOR_HALF_LENGTH = 0.7      # 0.5 m of floor beyond each side of the column (at 2 mm grains thrown off the toes reached 0.5 m)
WALL_LAYERS = 3
MODELS = ("drucker_prager", "hypoplastic")
K0_JAKY = 1.0 - np.sin(np.radians(30.0))


def sand_collapse_deck(model: str, dx: float, output: str = "sand_collapse.h5", t_end: float = 0.4,
                       settle_time: float = 0.05, settle_damping: float = 100.0, frames: int = 8,
                       threads: int = 0, width: float = COLUMN_WIDTH, height: float = COLUMN_HEIGHT,
                       remove_plates: bool = True, alpha: float = 0.1, beta: float = 1.0,
                       rest_fraction: float = 0.0, rest_time: float = 0.05,
                       grain_separation: float | None = None) -> Deck:
    """The collapse deck for one soil model at spacing dx (m).

    Frames fall on t = -settle_time, on t = 0 (the settled, confined column) and
    every t_end/frames after. ``remove_plates=False`` keeps the plates (the
    confined column only). ``rest_fraction`` > 0 stops the run before t_end once
    the kinetic energy has stayed below that fraction of its peak for
    ``rest_time`` (&run rest_fraction, rest_time). ``grain_separation``: a grain
    that has lost contact with the pile (fewer than about one neighbour at the
    spacing) carries no stress (&numerics grain_separation; 0 keeps it). By
    default 1 for Drucker-Prager sand, which has nothing else to free such a
    grain of its stress, and 0 for hypoplastic sand, whose floor does it; the
    rule's resets of re-stiffening grains to that floor made the 4 mm
    hypoplastic collapse blow up after 0.6 s."""
    if model not in MODELS:
        raise ValueError(f"model = {model!r}: expected one of {MODELS}")
    if grain_separation is None:
        grain_separation = 1.0 if model == "drucker_prager" else 0.0
    if not dx > 0 or width / dx < 4 or height / dx < 4:
        raise ValueError(f"dx = {dx}: expected a spacing > 0 with at least 4 particles across the column")
    wall = WALL_LAYERS * dx
    half = width / 2
    floor = max(FLOOR_HALF_LENGTH, half + 0.3)
    plate_top = height + 4 * dx
    interval = t_end / frames
    groups = {
        "run": {"dim": 2, "t_end": t_end, "gravity": G, "settle_time": settle_time,
                "settle_damping": settle_damping, "threads": threads,
                "title": f"sand collapse, {model}, dx = {dx * 1e3:g} mm"},
        "output": {"path": output, "interval": min(interval, settle_time) if settle_time > 0 else interval,
                   "progress": 0.0},
        "numerics": {"alpha": alpha, "beta": beta, "grain_separation": grain_separation},
        "material": {"name": "sand", "model": model, "preset": "sand"},
    }
    if settle_time > 0:
        # frames must land on t = 0: an interval that divides the settle phase
        n_settle = max(1, int(np.ceil(settle_time / interval)))
        groups["output"]["interval"] = settle_time / n_settle
    if rest_fraction > 0:
        groups["run"].update(rest_fraction=rest_fraction, rest_time=rest_time)
    deck = Deck.from_dict(groups)
    deck.add("region", lo=[-half, 0.0], hi=[half, height], material="sand", spacing=dx, stress="geostatic")
    deck.add("region", lo=[-floor - wall, -wall], hi=[floor + wall, 0.0], material="sand", spacing=dx,
             wall="no_slip")
    plate = {"wall": "no_slip"}
    if remove_plates:
        plate["wall_remove_time"] = 0.0
    deck.add("region", lo=[-half - wall, 0.0], hi=[-half, plate_top], material="sand", spacing=dx, **plate)
    deck.add("region", lo=[half, 0.0], hi=[half + wall, plate_top], material="sand", spacing=dx, **plate)
    return deck


def _sand(fr: dict) -> np.ndarray:
    wall = fr.get("wall")
    return np.ones(len(fr["m"]), bool) if wall is None else wall == 0


def settled_stress(res: Results, t: float = 0.0, skip_rows: int = 2) -> dict[str, float]:
    """The confined column at time t (default: the end of the settle phase).

    Depths are measured from the column's top surface (top particle row + dx/2).
    For each particle row below the top ``skip_rows`` the row means of sigma_zz
    and sigma_xx/sigma_zz are compared with rho0 g depth and K0; returns the
    largest relative errors over those rows, and the 95th percentile of the
    particle-wise sigma_zz error."""
    k = int(np.argmin(np.abs(res.times - t)))
    fr = res.frame(k)
    sand = _sand(fr)
    x, z = fr["x"][sand, 0], fr["x"][sand, 1]
    s = fr["sigma"][sand]
    dx = float(np.sqrt(np.median(fr["m"][sand] / fr["rho"][sand])))
    top = z.max() + dx / 2
    rows = np.round((top - z) / dx - 0.5).astype(int)
    k0 = float(res.attrs.get("k0", K0_JAKY))
    err_zz, err_k0 = [], []
    for r in range(skip_rows, rows.max() + 1):
        sel = rows == r
        if not sel.any():
            continue
        depth = top - z[sel].mean()
        szz = s[sel, 2].mean()
        sxx = s[sel, 0].mean()
        err_zz.append(abs(-szz - RHO_SAND * G * depth) / (RHO_SAND * G * depth))
        err_k0.append(abs(sxx / szz - k0) / k0)
    deep = rows >= skip_rows
    depth_p = top - z[deep]
    pointwise = np.abs(-s[deep, 2] - RHO_SAND * G * depth_p) / (RHO_SAND * G * depth_p)
    return {"t": float(fr["t"]), "sigma_zz_row_error": float(max(err_zz)), "k0_row_error": float(max(err_k0)),
            "sigma_zz_p95_error": float(np.percentile(pointwise, 95)), "rows": int(rows.max() + 1),
            "dx": dx, "x_span": float(x.max() - x.min())}


@dataclass
class Collapse:
    """Measures of a collapse at one frame (PHYSICS.md, validation case 2)."""
    t: float
    runout_left: float      #: initial left edge to the left toe, m
    runout_right: float     #: initial right edge to the right toe, m
    central_height: float   #: top of the sand above the floor at x = 0, m
    surface_x: np.ndarray   #: bin centres of the surface profile, m
    surface_z: np.ndarray   #: top of the sand in each bin (nan where empty), m
    deposit_left: float = 0.0    #: run-out of the deposit alone (stray grains past a gap left out), m
    deposit_right: float = 0.0   #: the same on the right, m


def collapse_measures(res: Results, frame: int = -1, half_width: float = COLUMN_WIDTH / 2) -> Collapse:
    """Run-out per side: from the initial edge (x = -+half_width) to the toe, the
    farthest sand particle within 2 dx of the floor. Central height: the highest
    sand particle with |x| < dx, plus dx/2 (the top of its row). Surface profile:
    the same top, in bins of width dx."""
    fr = res.frame(frame)
    sand = _sand(fr)
    x, z = fr["x"][sand, 0], fr["x"][sand, 1]
    dx = float(np.sqrt(np.median(fr["m"][sand] / fr["rho"][sand])))
    low = z < 2 * dx
    right = float(x[low].max() - half_width) if low.any() else 0.0
    left = float(-half_width - x[low].min()) if low.any() else 0.0
    centre = np.abs(x) < dx
    height = float(z[centre].max() + dx / 2) if centre.any() else 0.0
    edges = np.arange(x.min() - dx / 2, x.max() + dx, dx)
    idx = np.digitize(x, edges) - 1
    top = np.full(len(edges) - 1, np.nan)
    np.fmax.at(top, idx, z + dx / 2)
    deposit = [_deposit_toe(-x, low, dx) - half_width, _deposit_toe(x, low, dx) - half_width]
    return Collapse(float(fr["t"]), left, right, height, 0.5 * (edges[1:] + edges[:-1]), top, *deposit)


def _deposit_toe(x: np.ndarray, low: np.ndarray, dx: float) -> float:
    """The largest x >= 0 of the low particles that the sand reaches from x = 0
    without a gap wider than the kernel's support (2 h = 3 dx at h = 1.5 dx):
    a grain beyond such a gap has no neighbour on the deposit's side."""
    order = np.argsort(x)
    xs, ls = x[order], low[order]
    keep = xs >= 0
    xs, ls = xs[keep], ls[keep]
    if len(xs) == 0:
        return 0.0
    gaps = np.flatnonzero(np.diff(xs) > 3.0 * dx)
    end = gaps[0] + 1 if len(gaps) else len(xs)
    return float(xs[:end][ls[:end]].max()) if ls[:end].any() else 0.0


def surface_reach(c: Collapse, height: float, half_width: float = COLUMN_WIDTH / 2) -> tuple[float, float]:
    """Run-out (left, right) of the sand thicker than ``height``: from the initial
    edge to the outer edge of the last surface bin, walking out from x = 0, whose
    top is at least ``height``. Unlike the toe, which at best is one particle row
    thick (dx), this measure resolves the same physical depth at every spacing, so
    the runs of a resolution study can be compared on the body of the deposit."""
    x, z = c.surface_x, c.surface_z
    half_bin = 0.5 * float(x[1] - x[0]) if len(x) > 1 else 0.0
    thick = np.nan_to_num(z, nan=0.0) >= height
    reach = []
    for side in (x < 0, x >= 0):
        xs, ts = np.abs(x[side]), thick[side]
        order = np.argsort(xs)
        xs, ts = xs[order], ts[order]
        thin = np.flatnonzero(~ts)
        n = thin[0] if len(thin) else len(xs)
        reach.append(float(xs[n - 1] + half_bin - half_width) if n > 0 else -half_width)
    return reach[0], reach[1]


def kinetic_energy_ratio(res: Results) -> float:
    """Kinetic energy at the end over its peak after the plates were removed (t >= 0)."""
    d = res.diagnostics
    after = d["t"] >= 0
    ke = d["kinetic"][after]
    return float(ke[-1] / ke.max()) if ke.max() > 0 else 0.0


@dataclass(frozen=True)
class Creep:
    """How fast the sand still moves between two frames: displacements of the same
    grains (matched by id) over the time between, in m/s."""
    t0: float
    t1: float
    mean_speed: float       #: mean |displacement| / (t1 - t0) over every sand grain
    outward_speed: float    #: mean of sign(x) dx / (t1 - t0) over the grains of the band (away from x = 0)
    down_speed: float       #: mean of -dz / (t1 - t0) over the same grains
    band_grains: int        #: grains in the band at t0


def creep_between(first: dict, second: dict, band: tuple[float, float] = (0.1, np.inf)) -> Creep:
    """Creep of the sand from frame ``first`` to frame ``second`` (Results.frame
    dicts). The band is the range of |x| at the first frame whose grains give the
    outward and downward rates: by default the slopes and what lies beyond them
    (|x| >= 0.1 m), not the column's middle, which barely moves. A pile can hold
    its kinetic energy below a rest threshold and still creep; this says whether it does."""
    span = float(second["t"] - first["t"])
    if not span > 0:
        raise ValueError(f"frames at t = {first['t']} and {second['t']}: expected the second later than the first")
    sand0, sand1 = _sand(first), _sand(second)
    common, i0, i1 = np.intersect1d(first["id"][sand0], second["id"][sand1], assume_unique=True,
                                    return_indices=True)
    if len(common) == 0:
        raise ValueError("the two frames share no sand grain (by id): expected frames of one run")
    x0 = first["x"][sand0][i0]
    x1 = second["x"][sand1][i1]
    step = x1 - x0
    inside = (np.abs(x0[:, 0]) >= band[0]) & (np.abs(x0[:, 0]) < band[1])
    outward = float(np.mean(np.sign(x0[inside, 0]) * step[inside, 0])) / span if inside.any() else 0.0
    down = float(np.mean(-step[inside, -1])) / span if inside.any() else 0.0
    return Creep(float(first["t"]), float(second["t"]), float(np.linalg.norm(step, axis=1).mean()) / span,
                 outward, down, int(inside.sum()))


def creep(res: Results, t0: float, t1: float, band: tuple[float, float] = (0.1, np.inf)) -> Creep:
    """creep_between on the frames of ``res`` nearest t0 and t1."""
    return creep_between(res.frame(res.frame_at(t0)), res.frame(res.frame_at(t1)), band)


def mobilised_friction(sigma: np.ndarray) -> np.ndarray:
    """The friction angle (degrees) each plane-strain stress mobilises in the x-z plane:
    asin of the in-plane Mohr circle's radius over its centre, compression positive.
    sigma is (n, 6) in the output order xx yy zz xy yz zx, tension positive; NaN where
    the circle's centre is not in compression. Compared with the soil's plane-strain
    peak angle it says how far inside its limit a grain's stress is."""
    s = np.atleast_2d(np.asarray(sigma, dtype=float))
    if s.shape[-1] != 6:
        raise ValueError(f"sigma of shape {s.shape}: expected (n, 6) in the order xx yy zz xy yz zx")
    centre = -0.5 * (s[:, 0] + s[:, 2])
    radius = np.hypot(0.5 * (s[:, 0] - s[:, 2]), s[:, 5])
    angle = np.full(len(s), np.nan)
    ok = centre > 0
    angle[ok] = np.degrees(np.arcsin(np.minimum(radius[ok] / centre[ok], 1.0)))
    return angle


@dataclass(frozen=True)
class CreepWindow:
    """One window of a run's history past rest: its kinetic energy's range over the
    peak (from t = 0), the creep across it, and the in-plane friction the grains of
    the band mobilise at its end (median and 90th percentile, degrees)."""
    ke_min: float
    ke_max: float
    creep: Creep
    friction_median: float
    friction_p90: float


def creep_history(res: Results, window: float, band: tuple[float, float] = (0.1, np.inf)) -> list[CreepWindow]:
    """Windows of ``window`` seconds from t = window to the last frame: what the case
    script's --creep writes and inspect_rest.py --creep prints."""
    if not window > 0:
        raise ValueError(f"window = {window}: expected a positive length in s")
    d = res.diagnostics
    after = d["t"] >= 0
    t, ke = d["t"][after], d["kinetic"][after] / d["kinetic"][after].max()
    out = []
    for lo in np.arange(window, float(res.times[-1]) - window + 1e-9, window):
        inside = (t >= lo) & (t < lo + window)
        end = res.frame(res.frame_at(lo + window))
        ax = np.abs(end["x"][:, 0])
        phi = mobilised_friction(end["sigma"][_sand(end) & (ax >= band[0]) & (ax < band[1])])
        phi = phi[np.isfinite(phi)]
        out.append(CreepWindow(float(ke[inside].min()), float(ke[inside].max()), creep(res, lo, lo + window, band),
                               float(np.median(phi)) if len(phi) else np.nan,
                               float(np.percentile(phi, 90)) if len(phi) else np.nan))
    return out
