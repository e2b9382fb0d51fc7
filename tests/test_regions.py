"""Region shapes: cylinders (full, clipped, annular) and cuts, against a brute-force
numpy lattice and exact volumes; the landmine's charge and sand; the refusals.

The lattice of a region is its box's (round((hi-lo)/dx) cells per axis, a point at
each centre); a point is inside a shape when lo <= p < hi and inner <= r < radius;
a region's particles share rho times its net volume (its shape less what later
regions with cut = T take)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import pysph_f
from pysph_f import Deck, DeckError
from pysph_f.landmine import CHARGE_DIAMETER, CHARGE_HEIGHT, cover_gap, landmine_deck

RHO = 2.0


def _deck(*regions: dict, dim: int = 3) -> Deck:
    deck = Deck.from_dict({
        "run": {"dim": dim, "t_end": 1e-3},
        "output": {"path": "regions.h5", "progress": 0},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4},
    })
    for reg in regions:
        deck.add("region", **{"material": "gas", "rho": RHO, "p": 1.0, **reg})
    return deck


def cylinder(lo, hi, centre, radius, inner_radius=None, spacing=0.01, **extra) -> dict:
    reg = {"shape": "cylinder", "lo": list(lo), "hi": list(hi), "centre": list(centre), "radius": radius,
           "spacing": spacing, **extra}
    if inner_radius is not None:
        reg["inner_radius"] = inner_radius
    return reg


def lattice(reg: dict) -> np.ndarray:
    """The region box's lattice, in the fill's order (x fastest), as the solver computes it."""
    lo, hi, dx = np.array(reg["lo"], float), np.array(reg["hi"], float), float(reg["spacing"])
    nk = [max(1, int(math.floor((h - l) / dx + 0.5))) for l, h in zip(lo, hi)]
    axes = [l + (np.arange(1, n + 1) - 0.5) * ((h - l) / n) for l, h, n in zip(lo, hi, nk)]
    zz, yy, xx = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.stack([xx.ravel(), yy.ravel(), zz.ravel()], axis=1)


def inside(reg: dict, p: np.ndarray) -> np.ndarray:
    """The solver's membership test, in numpy: lo <= p < hi, inner <= r < radius."""
    ok = np.all(p >= np.array(reg["lo"]), axis=1) & np.all(p < np.array(reg["hi"]), axis=1)
    if reg.get("shape") == "cylinder":
        cx, cy = reg["centre"]
        r2 = (p[:, 0] - cx) ** 2 + (p[:, 1] - cy) ** 2
        ok &= (r2 < reg["radius"] ** 2) & (r2 >= reg.get("inner_radius", 0.0) ** 2)
    return ok


R = 0.1
SHAPES = {
    # name: (region, exact volume)
    "full": (cylinder([-R, -R, 0], [R, R, 0.05], [0, 0], R), math.pi * R**2 * 0.05),
    "quarter": (cylinder([0, 0, 0], [R, R, 0.05], [0, 0], R), math.pi * R**2 * 0.05 / 4),
    "half": (cylinder([-R, 0, 0], [R, R, 0.05], [0, 0], R), math.pi * R**2 * 0.05 / 2),
    "annulus": (cylinder([-R, -R, 0], [R, R, 0.05], [0, 0], R, 0.06), math.pi * (R**2 - 0.06**2) * 0.05),
    "quarter annulus": (cylinder([0, 0, 0], [R, R, 0.05], [0, 0], R, 0.06), math.pi * (R**2 - 0.06**2) * 0.05 / 4),
    # off the lattice: a spacing that does not divide the box, an axis off the origin
    "off lattice": (cylinder([0.3 - 0.0731, 0.2 - 0.0731, 0.01], [0.3 + 0.0731, 0.2 + 0.0731, 0.0537],
                             [0.3, 0.2], 0.0731, spacing=0.0093), math.pi * 0.0731**2 * 0.0437),
    # the box cuts a chord off the disc: the segment x > a is R^2 acos(a/R) - a sqrt(R^2 - a^2)
    "chord": (cylinder([-R, -R, 0], [0.04, R, 0.03], [0, 0], R),
              (math.pi * R**2 - (R**2 * math.acos(0.04 / R) - 0.04 * math.sqrt(R**2 - 0.04**2))) * 0.03),
    # a box larger than the disc on every side: the whole disc
    "loose box": (cylinder([-0.2, -0.15, 0], [0.3, 0.12, 0.02], [0.01, -0.02], 0.09), math.pi * 0.09**2 * 0.02),
}


@pytest.mark.parametrize("name", list(SHAPES))
def test_cylinder_lattice_matches_brute_force(name):
    """The particles of a cylinder are exactly the box lattice's points inside it."""
    reg, _ = SHAPES[name]
    sc = _deck(reg).scene()
    pts = lattice(reg)
    expected = pts[inside(reg, pts)]
    assert len(sc["x"]) == len(expected) > 0
    np.testing.assert_array_equal(sc["x"], expected)


@pytest.mark.parametrize("name", list(SHAPES))
def test_region_mass_is_rho_times_exact_volume(name):
    reg, volume = SHAPES[name]
    deck = _deck(reg)
    sc = deck.scene()
    assert sc["m"].sum() == pytest.approx(RHO * volume, rel=1e-12)
    assert np.ptp(sc["m"]) == 0.0      # equal masses
    (summary,) = deck.regions()
    assert summary["volume"] == pytest.approx(volume, rel=1e-12)
    assert summary["particles"] == len(sc["m"])


def test_count_before_step_0_is_the_count_filled():
    """Deck.check (scene_count, before step 0), the region summary and the fill agree, cuts included."""
    sand = cylinder([-R, -R, -0.08], [R, R, 0.0], [0, 0], R, spacing=0.0071)
    hole = cylinder([-R, -R, -0.05], [R, R, -0.02], [0.013, -0.02], 0.035, spacing=0.005, cut=True)
    box = {"lo": [-0.03, -0.03, -0.07], "hi": [0.02, 0.04, -0.04], "spacing": 0.004, "cut": True}
    deck = _deck(sand, hole, box)
    sc = deck.scene()
    assert deck.check() == len(sc["m"]) == sum(r["particles"] for r in deck.regions())
    np.testing.assert_array_equal(np.bincount(sc["region"])[1:], [r["particles"] for r in deck.regions()])


def test_coaxial_cut_removes_exactly_the_points_inside_and_keeps_the_exact_mass():
    sand = cylinder([-R, -R, -0.08], [R, R, 0.0], [0, 0], R, spacing=0.0071)
    charge = cylinder([-R, -R, -0.05], [R, R, -0.02], [0, 0], 0.035, spacing=0.005, cut=True)
    deck = _deck(sand, charge)
    sc = deck.scene()
    pts = lattice(sand)
    expected = pts[inside(sand, pts) & ~inside(charge, pts)]
    np.testing.assert_array_equal(sc["x"][sc["region"] == 1], expected)
    v_sand, v_charge = math.pi * R**2 * 0.08, math.pi * 0.035**2 * 0.03
    assert sc["m"][sc["region"] == 1].sum() == pytest.approx(RHO * (v_sand - v_charge), rel=1e-12)
    assert sc["m"][sc["region"] == 2].sum() == pytest.approx(RHO * v_charge, rel=1e-12)


def _lens(d: float, r1: float, r2: float) -> float:
    """Area common to two discs whose centres are d apart."""
    a1 = r1**2 * math.acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1))
    a2 = r2**2 * math.acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2))
    return a1 + a2 - 0.5 * math.sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))


@pytest.mark.parametrize("offset", [0.03, 0.09, 0.12])
def test_non_coaxial_cut_volume_by_quadrature(offset):
    """A cylinder off the axis cuts a lens out of the sand (inside it, or across its edge):
    the quadrature of the chord length gets the lens to 1e-9 and the fill removes the points inside."""
    sand = cylinder([-R, -R, -0.08], [R, R, 0.0], [0, 0], R, spacing=0.0071)
    hole = cylinder([-0.2, -0.2, -0.05], [0.2, 0.2, -0.02], [offset, 0.0], 0.04, spacing=0.005, cut=True)
    deck = _deck(sand, hole)
    regions = deck.regions()
    cut = math.pi * 0.04**2 if offset + 0.04 <= R else _lens(offset, R, 0.04)
    assert regions[0]["volume"] == pytest.approx(math.pi * R**2 * 0.08 - cut * 0.03, rel=1e-9)
    sc = deck.scene()
    pts = lattice(sand)
    np.testing.assert_array_equal(sc["x"][sc["region"] == 1], pts[inside(sand, pts) & ~inside(hole, pts)])
    assert sc["m"][sc["region"] == 1].sum() == pytest.approx(RHO * regions[0]["volume"], rel=1e-12)


def test_two_overlapping_cuts_count_their_common_part_once():
    """Inclusion-exclusion: two coaxial cutters that overlap each other (the later one may)."""
    sand = cylinder([-R, -R, -0.08], [R, R, 0.0], [0, 0], R, spacing=0.0071)
    a = cylinder([-R, -R, -0.06], [R, R, -0.02], [0, 0], 0.04, spacing=0.005, cut=True)
    b = cylinder([-R, -R, -0.04], [R, R, -0.01], [0, 0], 0.06, inner_radius=0.02, spacing=0.005, cut=True)
    deck = _deck(sand, a, b)
    v = deck.regions()
    union = math.pi * (0.04**2 * 0.04 + 0.06**2 * 0.03 - 0.02**2 * 0.03 - (0.04**2 - 0.02**2) * 0.02)
    assert v[0]["volume"] == pytest.approx(math.pi * R**2 * 0.08 - union, rel=1e-12)
    # the first cutter loses to the second what lies inside it: the ring 0.02 < r < 0.04, -0.04 < z < -0.02
    assert v[1]["volume"] == pytest.approx(math.pi * (0.04**2 * 0.04 - (0.04**2 - 0.02**2) * 0.02), rel=1e-12)


# ------------------------------------------------------------------ the landmine

@pytest.mark.parametrize("quarter", [True, False], ids=["quarter", "full"])
@pytest.mark.parametrize("dx", [0.0125, 0.00834, 0.00417])
def test_landmine_charge_weighs_its_volume(dx, quarter):
    """The charge (57.1 mm across, 19.0 mm high, rho0 1601) weighs rho0 pi r^2 h whatever the lattice
    (8 particles in the quarter at 12.5 mm), and the quarter a quarter of it.

    That is 77.89 g: the reconstruction's 57.1 x 19.0 mm (3:1, rounded to 0.1 mm) comes out 0.13 %
    under the experiment's 78.0 g, so against 78.0 g the tolerance is 0.15 %, not 0.1 %."""
    deck = landmine_deck("drucker_prager", dx, quarter=quarter)
    charge = deck.regions()[1]
    exact = 1601.0 * math.pi * (CHARGE_DIAMETER / 2) ** 2 * CHARGE_HEIGHT / (4 if quarter else 1)
    assert charge["mass"] == pytest.approx(exact, rel=1e-12)
    assert charge["mass"] == pytest.approx(78.0e-3 / (4 if quarter else 1), rel=1.5e-3)
    assert charge["particles"] > 0


@pytest.mark.parametrize("quarter", [True, False], ids=["quarter", "full"])
def test_landmine_cut_removes_exactly_the_sand_inside_the_charge(quarter):
    deck = landmine_deck("hypoplastic", 0.0125, quarter=quarter, aligned=False)   # the sand on one lattice
    sand, charge = deck.groups("region")[:2]
    sc = deck.scene()
    assert deck.check() == len(sc["m"])
    pts = lattice(sand)
    kept = inside(sand, pts)
    in_charge = kept & inside(charge, pts)
    assert in_charge.sum() > 0
    np.testing.assert_array_equal(sc["x"][sc["region"] == 1], pts[kept & ~in_charge])
    # the charge's own lattice fills the hole
    assert (sc["region"] == 2).sum() == in_charge.sum()
    rho_sand = 2100.0
    v_sand = math.pi * 0.25**2 * 0.375 / (4 if quarter else 1)
    v_charge = math.pi * (CHARGE_DIAMETER / 2) ** 2 * CHARGE_HEIGHT / (4 if quarter else 1)
    assert sc["m"][sc["region"] == 1].sum() == pytest.approx(rho_sand * (v_sand - v_charge), rel=1e-12)


def test_landmine_quarter_lattice_is_a_quarter_of_the_full_one():
    """The full domain's lattice is the mirror image of the quarter's (the same points in each quadrant)."""
    for dx in (0.0125, 0.00834):
        q = landmine_deck("drucker_prager", dx, quarter=True).scene()
        f = landmine_deck("drucker_prager", dx, quarter=False).scene()
        for region in (1, 2):
            xq = q["x"][q["region"] == region]
            xf = f["x"][f["region"] == region]
            first = xf[(xf[:, 0] > 0) & (xf[:, 1] > 0)]
            assert len(xf) == 4 * len(xq)
            np.testing.assert_allclose(np.sort(first, axis=0), np.sort(xq, axis=0), atol=1e-12)


# ------------------------------------------------------------------ refusals

BOX = {"lo": [0, 0, 0], "hi": [0.1, 0.1, 0.1], "spacing": 0.01}
CYL = cylinder([-R, -R, 0], [R, R, 0.05], [0, 0], R)

REFUSED = [
    ("centre on a box", [{**BOX, "centre": [0.0, 0.0]}], ["&region #1", "centre", "does not apply", "'box'"]),
    ("radius on a box", [{**BOX, "radius": 0.1}], ["&region #1", "radius", "does not apply"]),
    ("inner_radius on a box", [{**BOX, "inner_radius": 0.1}], ["&region #1", "inner_radius", "does not apply"]),
    ("no centre", [{k: v for k, v in CYL.items() if k != "centre"}], ["&region #1", "centre", "missing"]),
    ("no radius", [{k: v for k, v in CYL.items() if k != "radius"}], ["&region #1", "radius", "missing"]),
    ("radius 0", [{**CYL, "radius": 0.0}], ["&region #1", "radius", "out of range", "> 0"]),
    ("radius < 0", [{**CYL, "radius": -0.1}], ["&region #1", "radius", "out of range"]),
    ("radius nan", [{**CYL, "radius": math.nan}], ["&region #1", "radius", "finite"]),
    ("centre inf", [{**CYL, "centre": [0.0, math.inf]}], ["&region #1", "centre", "finite"]),
    ("inner = radius", [{**CYL, "inner_radius": R}], ["&region #1", "inner_radius", "out of range"]),
    ("inner < 0", [{**CYL, "inner_radius": -0.01}], ["&region #1", "inner_radius", "out of range"]),
    ("no lattice point", [cylinder([0, 0, 0], [0.1, 0.1, 0.05], [0.05, 0.05], 0.004)],
     ["&region #1", "spacing", "no lattice point", "smaller spacing"]),
    ("cylinder off its box", [cylinder([0, 0, 0], [0.1, 0.1, 0.05], [0.5, 0.5], 0.1)],
     ["&region #1", "outside its box"]),
    ("cut on the first region", [{**BOX, "cut": True}], ["&region #1", "cut", "no earlier region"]),
    ("cut that cuts nothing", [BOX, {**BOX, "lo": [0.2, 0, 0], "hi": [0.3, 0.1, 0.1], "cut": True}],
     ["&region #2", "cut", "cuts nothing"]),
    ("cylinder overlaps a cylinder", [CYL, cylinder([-R, -R, 0], [R, R, 0.05], [0, 0], 0.03)],
     ["&region #2", "overlaps", "&region #1", "cut = T"]),
    ("box overlaps a cylinder", [CYL, {**BOX, "lo": [0.0, 0.0, 0.0], "hi": [0.05, 0.05, 0.05]}],
     ["&region #2", "overlaps", "&region #1"]),
    ("annulus overlaps a disc", [CYL, cylinder([-0.2, -0.2, 0], [0.2, 0.2, 0.05], [0, 0], 0.2, 0.09)],
     ["&region #2", "overlaps", "&region #1"]),
    ("cut away entirely", [CYL, {"lo": [-0.2, -0.2, -0.1], "hi": [0.2, 0.2, 0.1], "spacing": 0.05, "cut": True}],
     ["&region #1", "cut", "all of its cylinder"]),
]


@pytest.mark.parametrize("what, regions, words", REFUSED, ids=[r[0] for r in REFUSED])
def test_bad_regions_are_refused_with_a_precise_message(what, regions, words):
    with pytest.raises(DeckError) as err:
        _deck(*regions).check()
    message = str(err.value)
    for w in words:
        assert w in message, f"{w!r} not in {message!r}"
    assert "expected" in message


def test_cylinder_is_3d_only():
    deck = _deck({"shape": "cylinder", "lo": [0, 0], "hi": [0.1, 0.1], "centre": [0.05, 0.05], "radius": 0.05,
                  "spacing": 0.01}, dim=2)
    with pytest.raises(DeckError, match=r"&region #1: shape = 'cylinder': .*dim = 3"):
        deck.check()


def test_touching_shapes_are_not_an_overlap():
    """Sand r < R and its container R <= r <= R + w touch; coaxial annuli share no point."""
    wall = cylinder([-0.13, -0.13, 0], [0.13, 0.13, 0.05], [0, 0], 0.13, R)
    deck = _deck(CYL, wall)
    sc = deck.scene()
    assert deck.check() == len(sc["m"])
    r = np.hypot(sc["x"][:, 0], sc["x"][:, 1])
    assert r[sc["region"] == 1].max() < R <= r[sc["region"] == 2].min()


def test_detonation_point_must_lie_in_the_cylinder_not_just_its_box():
    deck = Deck.from_dict({
        "run": {"dim": 3, "t_end": 1e-6},
        "output": {"path": "det.h5", "progress": 0},
        "material": {"name": "c4", "model": "jwl", "preset": "C4"},
    })
    deck.add("region", **cylinder([0, 0, 0], [0.05, 0.05, 0.02], [0, 0], 0.05, spacing=0.005), material="c4")
    deck.add("detonation", points=[0.0, 0.0, 0.02])     # the centre of the top face, on its boundary: fine
    assert deck.check() > 0
    deck.set("detonation", "points", [0.049, 0.049, 0.01])   # in the box, outside the quarter disc
    with pytest.raises(DeckError, match=r"&detonation: points: point 1 lies outside every explosive region"):
        deck.check()


# ------------------------------------------------------------------ the landmine's sand aligned to its charge

LANDMINE_SPACINGS = (0.0125, 0.00834, 0.00625, 0.00417)


def test_aligned_sand_meets_the_charge_one_spacing_away():
    """With the sand's layers aligned to the charge's faces the gap from the charge's top layer to the
    cover is about one spacing at every spacing of the resolution study; on one lattice it was not
    (0.68 dx at 4.17 mm, 1.49 at 6.25 mm: the charge's top face falls anywhere between two sand layers)."""
    one = [cover_gap("drucker_prager", dx, aligned=False) for dx in LANDMINE_SPACINGS]
    aligned = [cover_gap("drucker_prager", dx, aligned=True) for dx in LANDMINE_SPACINGS]
    assert min(one) < 0.7 and max(one) > 1.4
    assert all(0.85 < g < 1.15 for g in aligned), aligned


@pytest.mark.parametrize("quarter", [True, False], ids=["quarter", "full"])
def test_aligned_sand_weighs_its_volume_and_the_charge_takes_its_points(quarter):
    """The three sand layers weigh the container's sand less the charge, exactly; the charge weighs
    its own volume and stands on the very points cut from the sand beside it (one lattice)."""
    deck = landmine_deck("drucker_prager", 0.0125, quarter=quarter, aligned=True)
    regions = deck.groups("region")
    beside, charge = regions[:2]
    assert [r["material"] for r in regions[:4]] == ["sand", "c4", "sand", "sand"]
    sc = deck.scene()
    pts = lattice(beside)
    kept = inside(beside, pts)
    in_charge = kept & inside(charge, pts)
    assert in_charge.sum() > 0
    np.testing.assert_array_equal(sc["x"][sc["region"] == 1], pts[kept & ~in_charge])
    np.testing.assert_array_equal(sc["x"][sc["region"] == 2], pts[in_charge])
    quarter_of = 4 if quarter else 1
    v_sand = math.pi * 0.25**2 * 0.375 / quarter_of
    v_charge = math.pi * (CHARGE_DIAMETER / 2) ** 2 * CHARGE_HEIGHT / quarter_of
    sand = np.isin(sc["region"], [1, 3, 4])
    assert sc["m"][sand].sum() == pytest.approx(2100.0 * (v_sand - v_charge), rel=1e-12)
    assert sc["m"][sc["region"] == 2].sum() == pytest.approx(1601.0 * v_charge, rel=1e-12)
    # the geostatic stress of every layer is measured from the sand's surface z = 0
    assert regions[0]["surface"] == 0.0 and regions[3]["surface"] == 0.0


def test_charge_layers_count_the_charge_lattice():
    """charge_layers is the charge region's own lattice count at every spacing of the study (the
    resolution study converges from MIN_CHARGE_LAYERS = 4: docs/landmine.md)."""
    from pysph_f.landmine import MIN_CHARGE_LAYERS, charge_layers
    for dx, layers in ((0.0125, 2), (0.00834, 2), (0.00625, 3), (0.0055, 3), (0.0054, 4), (0.00417, 5)):
        assert charge_layers(dx) == layers
        charge = landmine_deck("drucker_prager", dx, quarter=True).groups("region")[1]
        z = lattice(charge)[:, 2]
        assert len(np.unique(np.round(z, 12))) == layers
    assert [dx for dx in (0.00715, 0.0055, 0.0054) if charge_layers(dx) >= MIN_CHARGE_LAYERS] == [0.0054]


@pytest.mark.parametrize("dx, layers", [(0.00625, 4), (0.0054, 3), (0.0125, 3)])
def test_forced_charge_layers_stack_the_charge_at_any_spacing(dx, layers):
    """landmine_deck(charge_layers=N) builds the charge, and the sand beside it, as N stacked regions one
    particle layer thick: the charge stands on N levels whatever nint(19 mm/dx) is, weighs its volume, and
    the sand beside it keeps its points on the charge's levels (one lattice with the charge)."""
    from pysph_f.landmine import charge_layers
    deck = landmine_deck("drucker_prager", dx, quarter=True, charge_layers=layers)
    assert charge_layers(dx) != layers
    regions = deck.groups("region")
    assert [r["material"] for r in regions[:2 * layers]] == ["sand", "c4"] * layers
    sc = deck.scene()
    charge_ids = [k + 1 for k, r in enumerate(regions) if r["material"] == "c4"]
    beside_ids = [k + 1 for k in range(0, 2 * layers, 2)]
    zc = np.unique(np.round(sc["x"][np.isin(sc["region"], charge_ids), 2], 12))
    zb = np.unique(np.round(sc["x"][np.isin(sc["region"], beside_ids), 2], 12))
    assert len(zc) == layers
    np.testing.assert_array_equal(zb, zc)
    np.testing.assert_allclose(np.diff(zc), CHARGE_HEIGHT / layers, rtol=1e-9)
    v_charge = math.pi * (CHARGE_DIAMETER / 2) ** 2 * CHARGE_HEIGHT / 4
    assert sc["m"][np.isin(sc["region"], charge_ids)].sum() == pytest.approx(1601.0 * v_charge, rel=1e-12)
    with pytest.raises(ValueError, match="charge_layers = 9"):
        landmine_deck("drucker_prager", dx, charge_layers=9)


@pytest.mark.parametrize("cover", [0.020, 0.032])
def test_depth_of_burial_moves_the_charge_and_only_the_charge(cover):
    """landmine_deck(cover=C): the charge's top face C below the sand surface. Its layers sit
    between -C - 19 mm and -C, it weighs its volume, the sand above it still reaches the surface
    z = 0 (its top layer half a cover layer below), the sand weighs its volume, and the default (28 mm) is the deck built without the argument. A cover
    under one spacing, or one that puts the charge on the container's bottom, is refused."""
    from pysph_f.landmine import CHARGE_COVER, SAND_DEPTH
    dx = 0.00834
    base, moved = (landmine_deck("drucker_prager", dx, quarter=True, **kw) for kw in ({}, {"cover": cover}))
    assert landmine_deck("drucker_prager", dx, quarter=True, cover=CHARGE_COVER).nml == base.nml
    scenes = [d.scene() for d in (base, moved)]
    for deck, sc, c in zip((base, moved), scenes, (CHARGE_COVER, cover)):
        regions = deck.groups("region")
        charge = np.isin(sc["region"], [k + 1 for k, r in enumerate(regions) if r["material"] == "c4"])
        z = sc["x"][charge, 2]
        assert -c - CHARGE_HEIGHT < z.min() and z.max() < -c
        # a lattice point within half a layer of each face: the charge fills its height
        layer = CHARGE_HEIGHT / np.unique(np.round(z, 12)).size
        assert z.max() == pytest.approx(-c - layer / 2, abs=1e-9)
        v_charge = math.pi * (CHARGE_DIAMETER / 2) ** 2 * CHARGE_HEIGHT / 4
        assert sc["m"][charge].sum() == pytest.approx(1601.0 * v_charge, rel=1e-12)
        sand = np.isin(sc["region"], [k + 1 for k, r in enumerate(regions)
                                      if r["material"] == "sand" and r.get("wall", "none") == "none"])
        # the cover is its own region, nint(C/dx) layers to the surface z = 0
        cover_layer = c / round(c / dx)
        assert sc["x"][sand, 2].max() == pytest.approx(-cover_layer / 2, abs=1e-12)
        sand_volume = math.pi * 0.25 ** 2 * SAND_DEPTH / 4 - v_charge
        assert sc["m"][sand].sum() == pytest.approx(2100.0 * sand_volume, rel=1e-9)
    for bad in (0.5 * dx, SAND_DEPTH - CHARGE_HEIGHT - 2 * dx):
        with pytest.raises(ValueError, match="cover = "):
            landmine_deck("drucker_prager", dx, cover=bad)
