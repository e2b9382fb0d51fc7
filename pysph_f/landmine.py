"""The 3D landmine (the paper's Sec. 5): C4 buried in a sand-filled container,
and the measurement of the soil ejecta (height and width, Table 3).

Scene: a rigid cylindrical container of 500 mm inner diameter holding 375 mm of
Table 2 sand (three layers of fixed no-slip dummies on the side and bottom, free
top surface, geostatic stress). The charge, reconstructed from the experiment
(78 g of plastic explosive as a 3:1 diameter-to-height cylinder): C4, 57.1 mm
across and 19.0 mm high, axis vertical on the container's axis, top face 28 mm
below the sand surface. Initiation at the centre of the top face (default) or at
the centre of the charge. ``quarter=True`` models x >= 0, y >= 0 with
symmetry planes at x = 0 and y = 0 by mirror images (``wall = 'symmetry'``), the
container continued across them as far as the images reach.

Numerics beyond the paper's (each measured on the 12.5 mm quarter, see the README):
h capped at 6 dx, the products' density floored at rho0/1000, the walls' stress by
the per-pair mirror.

Measurement (documented in the README): the sand surface z_s(r) is, in each
radial bin of width dx, the highest point on vertical lines where the
kernel-interpolated sand volume fraction sum_j V_j W(|p - x_j|, h_j) is at least
0.5 (so isolated spray does not count); z0(r) is the same surface at t = 0, bin by
bin. Ejecta height H = z_s(0) - z0(0); width W = 2 r*, r* the largest radius
where z_s(r) - z0(r) exceeds dx/4 (interpolated between bins). The highest sand
particle per bin is a second measure of the height.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .deck import Deck
from .kernel import kernel_w
from .results import Results

CONTAINER_RADIUS = 0.25
SAND_DEPTH = 0.375
CHARGE_DIAMETER = 0.0571
CHARGE_HEIGHT = 0.019
CHARGE_COVER = 0.028          # top face of the charge below the sand surface
TABLE3_TIMES = (0.03e-3, 0.10e-3, 0.14e-3, 0.18e-3)
WALL_LAYERS = 3
SOIL_MODELS = ("drucker_prager", "hypoplastic")
PRODUCTS_RHO_MIN = 1.601      # kg/m3, C4's rho0 / 1000
SAND_RHO_MIN = 21.0           # kg/m3, Table 2's rho0 / 100
SAND_LOCKUP_DENSITY = 2650.0  # kg/m3, the sand's solid (quartz grain) density
SAND_LOCKUP_MODULUS = 37.0e9  # Pa, the bulk modulus of quartz
H_MAX_FACTOR = 6.0            # the smoothing length cap, in spacings
AIR_DENSITY = 1.225           # kg/m3, sea-level air (ISA)
AIR_PRESSURE = 101325.0       # Pa
AIR_GAMMA = 1.4
AIR_RHO_MIN = 0.01 * AIR_DENSITY   # kg/m3: a rarefaction behind the dome may not empty a parcel
#: the Courant number of the landmine runs unless asked otherwise (&run cfl's own default)
COURANT = 0.2
# a bound on the hypoplastic stiffness that keeps the sand's CFL wave speed (689.2 p / rho at an
# isotropic state) near that of its quartz grains, about 6 km/s: 5.7 km/s at 100 MPa isotropic,
# 8.5 km/s on the law's triaxial limit surface (1503 p / rho; tests/test_soil_point.py)
HYPO_P_MAX = 100.0e6          # Pa


def landmine_deck(model: str, dx: float, output: str = "landmine.h5", quarter: bool = True,
                  t_end: float = 0.18e-3, initiation: str = "top", frames: int = 18, threads: int = 0,
                  dt: float = 0.0, h_max_factor: float = H_MAX_FACTOR, stress_substeps: bool = True,
                  lockup: bool = False, active_set: bool = False, wake_speed: float = 1.0e-3,
                  interface_repel: bool = False, hypo_p_max: float = 0.0, sort_every: int = 1,
                  cfl: float = COURANT, aligned: bool = True, charge_layers: int = 0,
                  energy_form: str = "paper", cover: float = CHARGE_COVER, air: float = 0.0) -> Deck:
    """The landmine deck for one soil model at spacing dx (m).

    The sand surface is z = 0 (the container bottom at z = -0.375 m); frames every
    t_end/frames. ``initiation``: 'top' (centre of the top face) or 'centre'.
    ``h_max_factor``: the cap on the smoothing length in spacings (the symmetry
    planes of the quarter are made deep enough for it). ``stress_substeps``: False cuts
    the global step to the hypoplastic stress rate instead (no effect on Drucker-Prager).
    ``active_set``: the sand no disturbance has reached is not computed until something
    within its support moves faster than ``wake_speed`` (m/s); &numerics active_set.
    ``interface_repel``: products-sand pairs keep the kernel gradient's peak below q = 2/3
    (&numerics interface_repel). ``hypo_p_max`` (Pa, hypoplastic only; 0 the literal law): the
    sand's stiffness stops growing above this mean pressure (&material p_max; HYPO_P_MAX is
    the bound at which its wave speed stays below its quartz grains'). ``sort_every``: the particle
    arrays follow the cells every this many steps, not every step (&numerics sort_every; the
    sums over neighbours change by round-off). ``cfl``: the Courant number C of the step
    C h/(c + |v| + 1.2 (alpha c + beta phi)) (&run cfl; the deck's default 0.2 is about 0.09 h/c
    with alpha = 1, against the paper's 0.2 h/c). ``aligned`` (the default): the sand in three layers of regions whose
    lattices meet the charge's top and bottom faces (beside the charge on its own lattice, so that
    the cut leaves the charge's points exactly; the cover; the bed): the gap between the products and
    the cover is then about one spacing at every dx (``cover_gap``). False: one lattice for the whole
    sand (the scene before), whose layers fall anywhere about the charge's faces, a gap of 0.68 to
    1.49 spacings over the resolution study. The regions are sand beside the charge, the charge, the
    cover and the bed (False: the sand and the charge), then the container and the symmetry pools.
    ``charge_layers`` (aligned only; 0: the lattice's own, nint(height/dx)): the charge and the sand beside
    it as that many stacked regions one particle layer thick each (each pair a sand region and the charge
    cut from it), so that the charge's height takes that many layers at any dx whose layer thickness
    height/charge_layers is 0.5 to 1.5 dx. ``energy_form``: &numerics energy_form ('paper', eq. 8c, or
    'own_stress'). ``cover`` (m): the depth of burial, from the sand surface to the charge's top face
    (the experiment's 28 mm by default; at least one spacing, and the charge at least three spacings above
    the container's bottom). ``air`` (m; 0, the paper's, none): a column of air that high above the
    sand, inside the container's radius (its wall stops 2 dx above the surface; above, the column's side
    and top are free at the ambient pressure), as an ideal gas in gauge form (&material p_ambient: at
    rest it exerts nothing on the sand and carries no weight, and it sleeps with the active set), on
    the sand's lattice. Its interface with the sand (density ratio 1700) takes the soil-gas pair
    rules of sph_rates (docs/landmine.md, "Air above the sand")."""
    if model not in SOIL_MODELS:
        raise ValueError(f"model = {model!r}: expected one of {SOIL_MODELS}")
    if initiation not in ("top", "centre"):
        raise ValueError(f"initiation = {initiation!r}: expected 'top' or 'centre'")
    if charge_layers and (not aligned or not 0.5 <= CHARGE_HEIGHT / charge_layers / dx < 1.5):
        raise ValueError(f"charge_layers = {charge_layers}: expected 0, or (with aligned) a count whose layer "
                         f"thickness {CHARGE_HEIGHT * 1e3:g} mm/charge_layers is 0.5 to 1.5 dx at dx = {dx}")
    if not 0 < dx <= CHARGE_HEIGHT / 1.5:
        raise ValueError(f"dx = {dx}: expected 0 < dx <= {CHARGE_HEIGHT / 1.5:.4f} m (a charge of at least "
                         "1.5 particles in height)")
    if not dx <= cover <= SAND_DEPTH - CHARGE_HEIGHT - 3 * dx:
        raise ValueError(f"cover = {cover}: expected a depth of burial from one spacing ({dx} m) to "
                         f"{SAND_DEPTH - CHARGE_HEIGHT - 3 * dx:.4f} m (the charge three spacings above the "
                         "container's bottom)")
    if not (air == 0.0 or 2 * dx <= air <= 2.0):
        raise ValueError(f"air = {air}: expected 0 (no air) or a column height from two spacings "
                         f"({2 * dx} m) to 2 m")
    R, wall = CONTAINER_RADIUS, WALL_LAYERS * dx
    # the reach of a mirror image across a symmetry plane (sph_symmetry): h_s + max h, + 10 %
    reach = (int(np.ceil(1.1 * (h_max_factor + 1.5))) + 1) * dx
    # the boxes that clip the cylinders: x, y >= 0 in the quarter (its container continued across
    # the planes as far as the images reach, so they see their walls); symmetric about the axis in
    # the full domain, so that its lattice is the quarter's mirrored into every quadrant
    lo_xy = [0.0, 0.0] if quarter else [-R, -R]
    lo_wall = [-reach, -reach] if quarter else [-R - wall, -R - wall]
    top_charge = -cover
    bottom_charge = top_charge - CHARGE_HEIGHT
    z_init = top_charge if initiation == "top" else 0.5 * (top_charge + bottom_charge)
    groups = {
        "run": {"dim": 3, "t_end": t_end, "dt": dt, "cfl": cfl, "gravity": 9.81, "threads": threads,
                "title": f"landmine, {model}, dx = {dx * 1e3:g} mm, {'quarter' if quarter else 'full'}"},
        "output": {"path": output, "interval": t_end / frames, "progress": 2.0},
        # wall_stress 'mirror' (each dummy takes the particle's own stress in the pair): the
        # symmetry planes of the quarter are free-slip walls, and an extrapolated stress varying
        # along them pushed the products sliding past (the walls booked 16 % of the released
        # energy as their work; 0.3 % with the mirror). Its weakness, half the weight gradient
        # beside a vertical wall, does not matter over 0.18 ms. The cap on h keeps the products'
        # kernel (they expand a hundredfold) within the planes' depth.
        # stress_substeps: the blast drives the hypoplastic sand at strain rates where its stress
        # would change many times over in a CFL step (stiffness follows stress); the particles
        # concerned integrate their law in substeps instead of cutting everyone's step tenfold
        "numerics": {"alpha": 1.0, "beta": 10.0, "continuity": "auto", "kgc": True, "wall_stress": "mirror",
                     "stress_substeps": stress_substeps, "energy_form": energy_form,
                     "active_set": active_set, "wake_speed": wake_speed, "sort_every": int(sort_every),
                     "interface_repel": interface_repel,
                     "h_max": h_max_factor * dx,
                     # a particle at the cap among sand at dx has a pair support of (cap + 1.5) dx:
                     # about 1800 neighbours. The guard sits one spacing beyond, and half again
                     # for compacted sand: at 4.17 mm and 0.76 ms a sand particle at its density
                     # floor and at the cap, in the crater's dense bottom, had 2608 neighbours
                     "max_neighbours": int(np.ceil(1.5 * 4.0 / 3.0 * np.pi * (h_max_factor + 2.5) ** 3))},
        # the products' density floor, a thousandth of rho0 (about the air they would meet): a
        # products particle vented alone into the sand takes its density rate from the sand's
        # masses and would reach zero density in finite time (at 12.5 mm it did at 0.12 ms)
        # and the sand's, a hundredth of its bulk density: the dome's top breaks into spray whose
        # parcels spread until their density reaches zero in finite time (at 6.25 mm one did at
        # 0.154 ms, and the density-rate limit then collapsed the step)
        "material": [{"name": "sand", "model": model, "preset": "sand", "rho_min": SAND_RHO_MIN},
                     {"name": "c4", "model": "jwl", "preset": "C4", "rho_min": PRODUCTS_RHO_MIN}],
    }
    if air > 0:
        groups["material"].append({"name": "air", "model": "ideal_gas", "gamma": AIR_GAMMA, "rho0": AIR_DENSITY,
                                   "p_ambient": AIR_PRESSURE, "rho_min": AIR_RHO_MIN})
    if hypo_p_max < 0 or (hypo_p_max > 0 and model != "hypoplastic"):
        raise ValueError(f"hypo_p_max = {hypo_p_max}: expected 0, or a pressure > 0 in Pa with the "
                         "hypoplastic model")
    if hypo_p_max > 0:
        groups["material"][0]["p_max"] = hypo_p_max
    if lockup:
        groups["material"][0].update(lockup_density=SAND_LOCKUP_DENSITY, lockup_modulus=SAND_LOCKUP_MODULUS)
    deck = Deck.from_dict(groups)
    # the sand, with the charge cut out of its first layer. Aligned: three layers whose lattices meet
    # the charge's faces, beside the charge (on the charge's own lattice, so that the cut leaves no
    # gap), the cover above it and the bed below; otherwise one lattice for the whole sand, which puts
    # the charge's top face anywhere between two sand layers (a gap of 0.68 dx to the cover at 4.17 mm,
    # 1.49 dx at 6.25 mm, against about one dx aligned). Every layer is geostatic from the surface z = 0
    # the charge's slabs (one unless charge_layers asks for more): each is cut from the sand region before it
    edges = np.linspace(bottom_charge, top_charge, max(charge_layers, 1) + 1)
    slabs = [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]
    layers = (slabs + [(top_charge, 0.0), (-SAND_DEPTH, bottom_charge)] if aligned else [(-SAND_DEPTH, 0.0)])
    for k, (z_lo, z_hi) in enumerate(layers):
        deck.add("region", shape="cylinder", centre=[0.0, 0.0], radius=R, lo=lo_xy + [z_lo], hi=[R, R, z_hi],
                 material="sand", spacing=dx, stress="geostatic", surface=0.0)
        if k < len(slabs):
            c_lo, c_hi = slabs[k]
            deck.add("region", shape="cylinder", centre=[0.0, 0.0], radius=CHARGE_DIAMETER / 2,
                     lo=lo_xy[:2] + [c_lo], hi=[R, R, c_hi], material="c4", spacing=dx, cut=True)
    if air > 0:
        # gauge pressure 0: the ambient state (e = 0), the sand's layers continued upward
        deck.add("region", shape="cylinder", centre=[0.0, 0.0], radius=R, lo=lo_xy + [0.0], hi=[R, R, air],
                 material="air", spacing=dx, p=0.0)
    # container: side (an annulus) and bottom, fixed no-slip dummies
    deck.add("region", shape="cylinder", centre=[0.0, 0.0], radius=R + wall, inner_radius=R,
             lo=lo_wall + [-SAND_DEPTH], hi=[R + wall, R + wall, 2 * dx], material="sand", spacing=dx,
             wall="no_slip")
    deck.add("region", shape="cylinder", centre=[0.0, 0.0], radius=R + wall, lo=lo_wall + [-SAND_DEPTH - wall],
             hi=[R + wall, R + wall, -SAND_DEPTH], material="sand", spacing=dx, wall="no_slip")
    if quarter:
        # symmetry planes x = 0 and y = 0 by mirror images: each region is a pool of particles
        # that become, every step, the images of the real particles within reach of its plane
        # (the plane is the box's face x = 0 or y = 0; where the pool sits does not matter, so it
        # waits above the container); 1.1 times the reach's lattice count for compression and
        # the images across both planes
        z_pool = 2 * dx + wall
        depth = SAND_DEPTH + wall + 2 * dx + air
        deck.add("region", lo=[-reach, 0.0, z_pool], hi=[0.0, R + wall, z_pool + 1.1 * depth], material="sand",
                 spacing=dx, wall="symmetry", wall_normal=[1.0, 0.0, 0.0])
        deck.add("region", lo=[0.0, -reach, z_pool], hi=[R + wall, 0.0, z_pool + 1.1 * depth], material="sand",
                 spacing=dx, wall="symmetry", wall_normal=[0.0, 1.0, 0.0])
    deck.add("detonation", shape="point", points=[0.0, 0.0, z_init])
    return deck


#: the fewest particle layers across the charge's height from which the resolution study converges
#: (docs/landmine.md: with three layers, 7.15 to 5.5 mm, the products drive the cover as a plug)
MIN_CHARGE_LAYERS = 4


def charge_layers(dx: float) -> int:
    """The particle layers across the charge's height at spacing dx (m): its region's lattice,
    nint(height/dx) cells."""
    return max(1, int(np.floor(CHARGE_HEIGHT / dx + 0.5)))   # nint, as the region fill takes it


def cover_gap(model: str, dx: float, quarter: bool = True, aligned: bool = True) -> float:
    """The vertical distance, in spacings, from the charge's top particle layer to the sand
    particle above it on the column nearest the axis, in the scene ``landmine_deck`` builds at t = 0
    (a lattice gives a gap of one spacing)."""
    deck = landmine_deck(model, dx, quarter=quarter, aligned=aligned)
    scene = deck.scene()
    x, region = scene["x"], scene["region"]
    regions = deck.groups("region")
    charge = [k + 1 for k, r in enumerate(regions) if r["material"] == "c4"]
    sand = [k + 1 for k, r in enumerate(regions) if r["material"] == "sand" and r.get("wall", "none") == "none"]
    xc, xs = x[np.isin(region, charge)], x[np.isin(region, sand)]
    top = xc[:, 2].max()
    column = xc[xc[:, 2] == top]
    column = column[np.argmin(np.hypot(column[:, 0], column[:, 1]))]
    same = (np.abs(xs[:, 0] - column[0]) < 1e-9 * dx) & (np.abs(xs[:, 1] - column[1]) < 1e-9 * dx) & (xs[:, 2] > top)
    if not same.any():
        raise ValueError(f"dx = {dx}: no sand above the charge's top layer on the column at {column[:2]}")
    return float((xs[same, 2].min() - top) / dx)


@dataclass
class Surface:
    r: np.ndarray            #: bin centres, m
    z_fraction: np.ndarray   #: surface by the volume fraction >= 0.5, m (nan: no sand)
    z_particle: np.ndarray   #: highest sand particle in the bin, m (nan: none)


def _azimuths(quarter: bool) -> np.ndarray:
    base = (np.arange(3) + 0.5) * (np.pi / 2) / 3
    return base if quarter else np.concatenate([base + k * np.pi / 2 for k in range(4)])


def sand_surface(frame: dict, dx: float, sand_mat: int = 1, quarter: bool = True,
                 r_max: float = CONTAINER_RADIUS) -> Surface:
    """The sand surface of one frame in radial bins of width dx (see the module doc)."""
    x = frame["x"]
    sand = (frame["mat"] == sand_mat)
    if "wall" in frame:
        sand &= frame["wall"] == 0
    xs, hs = x[sand], frame["h"][sand]
    vs = frame["m"][sand] / frame["rho"][sand]
    if quarter:
        # the symmetry planes x = 0 and y = 0 mirror the sand: without its images the volume
        # fraction within 2h of a plane sees half (at the axis a quarter) of the sand, and
        # never reaches 0.5 there
        reach = 2 * hs.max()
        images = [(xs, hs, vs)]
        for fx, fy in ((-1, 1), (1, -1), (-1, -1)):
            near = (xs[:, 0] < reach if fx < 0 else True) & (xs[:, 1] < reach if fy < 0 else True)
            images.append((xs[near] * np.array([fx, fy, 1]), hs[near], vs[near]))
        xs, hs, vs = (np.concatenate(parts) for parts in zip(*images))
    nb = int(np.ceil(r_max / dx))
    r_centres = (np.arange(nb) + 0.5) * dx
    rp = np.hypot(xs[:, 0], xs[:, 1])   # the images add no new radii: the highest particle is the same
    z_part = np.full(nb, np.nan)
    idx = np.minimum((rp / dx).astype(int), nb)
    ok = idx < nb
    np.fmax.at(z_part, idx[ok], xs[ok, 2])
    hmax = hs.max()
    z_fraction = np.full(nb, np.nan)
    theta = _azimuths(quarter)
    for b, r in enumerate(r_centres):
        if not np.isfinite(z_part[b]):
            continue
        tops = []
        for th in theta:
            px, py = r * np.cos(th), r * np.sin(th)
            # only particles whose own support reaches the vertical line add to the fraction on it
            q2 = (xs[:, 0] - px) ** 2 + (xs[:, 1] - py) ** 2
            near = q2 < (2 * hs) ** 2
            if not near.any():
                continue
            zn, hn, vn, qn = xs[near, 2], hs[near], vs[near], q2[near]
            z_hi = zn.max() + 2 * hmax
            z_lo = max(zn.min(), z_hi - 1.0)
            zs = np.arange(z_hi, z_lo, -dx / 8)
            top = _first_crossing(zs, lambda z: (vn[None, :] * kernel_w(
                3, np.sqrt(qn[None, :] + (z[:, None] - zn[None, :]) ** 2), hn[None, :])).sum(axis=1))
            if top is not None:
                tops.append(top)
        if tops:
            z_fraction[b] = float(np.mean(tops))
    return Surface(r_centres, z_fraction, z_part)


def _first_crossing(zs: np.ndarray, fraction, chunk: int = 48) -> float | None:
    """The highest z of the downward samples zs where fraction(z) >= 0.5, interpolated
    between the sample below 0.5 and the one at or above it; None if there is none.
    Evaluated a chunk at a time from the top, so a column is not scanned past its surface."""
    before = None
    for start in range(0, len(zs), chunk):
        z = zs[start:start + chunk]
        phi = fraction(z)
        above = np.nonzero(phi >= 0.5)[0]
        if above.size:
            k = above[0]
            if k > 0:
                z0, f0 = z[k - 1], phi[k - 1]
            elif before is not None:
                z0, f0 = before
            else:
                return float(z[0])
            f = (0.5 - f0) / (phi[k] - f0)
            return float(z0 + f * (z[k] - z0))
        before = (z[-1], phi[-1])
    return None


@dataclass
class Ejecta:
    t: np.ndarray        #: frame times, s
    height: np.ndarray   #: H = z_s(0) - z0(0), m
    width: np.ndarray    #: W = 2 r*, m
    height_particle: np.ndarray   #: the same height from the highest sand particle, m


def ejecta(res: Results, dx: float, quarter: bool = True, sand_mat: int = 1) -> Ejecta:
    """Height and width of the ejecta at every frame."""
    s0 = sand_surface(res.frame(0), dx, sand_mat, quarter)
    ts, hs, ws, hp = [], [], [], []
    for k in range(res.nframes):
        fr = res.frame(k)
        s = s0 if k == 0 else sand_surface(fr, dx, sand_mat, quarter)
        rise = s.z_fraction - s0.z_fraction
        ts.append(fr["t"])
        hs.append(rise[0])
        hp.append(s.z_particle[0] - s0.z_particle[0])
        ws.append(2 * outer_radius(s.r, rise, dx / 4, dx))
    return Ejecta(np.array(ts), np.array(hs), np.array(ws), np.array(hp))


def outer_radius(r: np.ndarray, rise: np.ndarray, threshold: float, bin_width: float) -> float:
    """r*: the largest bin centre r where the surface's rise exceeds threshold, moved on
    into the next bin (bin_width on) as far as the rise falls linearly to it; 0 where it
    nowhere does. The issue's width W = 2 r* at
    threshold dx/4; larger thresholds leave out a shallow swell ahead of the dome."""
    above = np.nonzero(rise > threshold)[0]
    if above.size == 0:
        return 0.0
    j = above[-1]
    r_star = float(r[j])
    if j + 1 < len(rise) and np.isfinite(rise[j + 1]):
        f = (rise[j] - threshold) / (rise[j] - rise[j + 1])
        r_star += f * bin_width
    return r_star


def at_times(ej: Ejecta, times=TABLE3_TIMES) -> dict[str, np.ndarray]:
    """Height and width interpolated between frames at the given times."""
    times = np.asarray(times)
    return {"t": times, "height": np.interp(times, ej.t, ej.height), "width": np.interp(times, ej.t, ej.width),
            "height_particle": np.interp(times, ej.t, ej.height_particle)}
