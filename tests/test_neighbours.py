"""The cell-list neighbour search equals brute force, for variable h, in 1D, 2D, 3D."""
import numpy as np
import pytest

from pysph_f import _core

api = _core.core_api


def brute_force(x, h, periodic, lo, hi):
    n, dim = x.shape
    d = x[:, None, :] - x[None, :, :]
    for a in range(dim):
        if periodic[a]:
            L = hi[a] - lo[a]
            d[:, :, a] -= L * np.round(d[:, :, a] / L)
    r2 = np.sum(d * d, axis=2)
    rad = h[:, None] + h[None, :]
    mask = r2 < rad * rad
    np.fill_diagonal(mask, False)
    return [set(np.nonzero(mask[i])[0] + 1) for i in range(n)]


def cell_list(x, h, periodic, lo, hi, threads=2, prior_pairs=-1):
    n, dim = x.shape
    maxpairs = n * n
    lo3 = np.zeros(3)
    hi3 = np.zeros(3)
    lo3[:dim] = lo
    hi3[:dim] = hi
    per = np.zeros(3, dtype=np.int32)
    per[:dim] = periodic
    counts, pairs, npairs, status = api.neighbour_rows(x.T, h, per, lo3, hi3, maxpairs, threads, prior_pairs)
    assert status == 0
    rows, pos = [], 0
    for c in counts:
        rows.append(pairs[pos:pos + c])
        pos += c
    assert pos == npairs
    return rows


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True])
def test_matches_brute_force(dim, periodic):
    rng = np.random.default_rng(10 + dim + 7 * periodic)
    n = {1: 300, 2: 700, 3: 900}[dim]
    lo = np.zeros(dim)
    hi = np.ones(dim)
    x = rng.uniform(lo, hi, size=(n, dim))
    spacing = n ** (-1.0 / dim)
    # variable h over a factor of 4.5, with a few large ones (periodic: 2 h_max < L/2)
    h = spacing * rng.uniform(0.5, 1.5, size=n)
    h[:5] *= 1.5
    per = [periodic] * dim
    ref = brute_force(x, h, per, lo, hi)
    rows = cell_list(x, h, per, lo, hi)
    for i in range(n):
        assert len(rows[i]) == len(set(rows[i])), "duplicate neighbour"
        assert set(rows[i]) == ref[i], f"particle {i}"
    # symmetry: i sees j exactly when j sees i
    for i in range(n):
        for j in rows[i]:
            assert i + 1 in set(rows[j - 1])


def test_clustered_and_far_flung_particles():
    """A dense cluster plus isolated particles far away (the grid must not explode)."""
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(0, 0.01, size=(400, 3)), [[1e3, 0, 0], [-5e2, 7e2, 1e3]]])
    h = np.full(len(x), 0.004)
    h[-2:] = 1.0
    ref = brute_force(x, h, [False] * 3, None, None)
    rows = cell_list(x, h, [False] * 3, np.zeros(3), np.zeros(3))
    assert all(set(rows[i]) == ref[i] for i in range(len(x)))


@pytest.mark.parametrize("dim", [2, 3])
def test_a_cluster_of_large_h_among_small_h(dim):
    """The landmine's late state: a few particles of large h (the products) in a lattice of
    small h (the sand). Each scan reaches only as far as the largest h of the cells near it
    allows (sph_neighbours cell_hnear), so a sand particle far from the cluster searches 3
    cells a side and one beside it the cluster's reach. A level of cell_hnear made wrongly
    (an axis not swept, a neighbour across a cell face missed) or read for too small a reach
    loses the pairs of the large-h particles with sand several cells away, along the
    diagonals first (made along one axis only, it fails)."""
    rng = np.random.default_rng(20 + dim)
    m = {2: 40, 3: 14}[dim]
    g = (np.indices((m,) * dim).reshape(dim, -1).T + 0.5) / m
    x = g + rng.uniform(-0.2, 0.2, size=g.shape) / m
    h = np.full(len(x), 1.3 / m)
    # the cluster: the particles within 0.12 of a point off the centre carry 4.5 times the h
    centre = np.full(dim, 0.37)
    big = np.sum((x - centre) ** 2, axis=1) < 0.12 ** 2
    h[big] *= 4.5
    assert 5 < big.sum() < len(x) // 10
    per = [False] * dim
    lo, hi = np.zeros(dim), np.ones(dim)
    ref = brute_force(x, h, per, lo, hi)
    rows = cell_list(x, h, per, lo, hi)
    far = [i for i in range(len(x)) if any(big[j - 1] for j in ref[i]) and not big[i]
           and np.sqrt(np.sum((x[i] - centre) ** 2)) > 0.12 + 3.0 / m]
    assert far, "no sand particle pairs with the cluster from more than three spacings out"
    for i in range(len(x)):
        assert set(rows[i]) == ref[i], f"particle {i}"


def test_rows_do_not_depend_on_thread_count():
    rng = np.random.default_rng(5)
    x = rng.uniform(0, 1, size=(2000, 3))
    h = np.full(2000, 0.06)
    r1 = cell_list(x, h, [False] * 3, np.zeros(3), np.ones(3), threads=1)
    r2 = cell_list(x, h, [False] * 3, np.zeros(3), np.ones(3), threads=2)
    assert all(np.array_equal(a, b) for a, b in zip(r1, r2))


@pytest.mark.parametrize("threads", [1, 2])
def test_rows_do_not_depend_on_the_room_left_by_the_last_build(threads):
    """The build writes the rows into the list in rounds of 512-particle chunks (8 a thread
    a round); when they outgrow it, it counts the rest and writes all rows again into a list
    of the size counted. 20,000 particles of a jittered lattice (several rounds) give the same
    rows into a fresh list (the first step), into one with room (a later step) and into one
    that fills a third of the way through (pairs grown since): a round copied to the wrong
    place, or a row lost in the second writing, changes them."""
    rng = np.random.default_rng(8)
    m = 28
    g = (np.indices((m, m, m)).reshape(3, -1).T + 0.5) / m
    x = g[:20000] + rng.uniform(-0.2, 0.2, size=(20000, 3)) / m
    h = np.full(20000, 1.3 / m)
    h[rng.integers(0, 20000, 50)] *= 3.0                 # rows of very different lengths
    lo, hi = np.zeros(3), np.ones(3)
    fresh = cell_list(x, h, [False] * 3, lo, hi, threads)
    total = sum(len(r) for r in fresh)
    assert total > 20000 * 30
    ref = brute_force(x[:2000], h[:2000], [False] * 3, lo, hi)   # the rows are the right ones
    assert all(set(r[r <= 2000]) == ref[i] for i, r in enumerate(fresh[:2000]))
    for prior in (total, total // 3, 0):
        rows = cell_list(x, h, [False] * 3, lo, hi, threads, prior_pairs=prior)
        assert all(np.array_equal(a, b) for a, b in zip(fresh, rows)), prior


def test_sort_every_changes_sums_by_round_off_only(tmp_path):
    """&numerics sort_every: the particle arrays follow the cells every 7th step and the cells
    list the particles where they are in between. The landmine blast with the active set (the
    particles moving fastest, and the sleeping sand not moving at all) keeps every particle's
    state within round-off of the run that reorders every step; the rows change order, so not
    bitwise. A scan that lost or doubled a pair, or read a neighbour at its old index, would be
    off by far more (the products move over half a spacing)."""
    import pysph_f
    from pysph_f.landmine import landmine_deck

    runs = {}
    for k in (1, 7):
        deck = landmine_deck("drucker_prager", 0.0125, output=str(tmp_path / f"s{k}.h5"), t_end=2.0e-5,
                             frames=2, threads=1, active_set=True, sort_every=k)
        runs[k] = pysph_f.run(deck, progress=False)
    a, b = runs[1], runs[7]
    assert a.attrs["steps"] == b.attrs["steps"] > 20

    # the container's regions (a region's wall code is its index)
    container = [k + 1 for k, r in enumerate(deck.groups("region")) if r.get("wall") == "no_slip"]
    assert len(container) == 2

    def by_id(f):
        # the real particles and the container's dummies in id order (image slots fill by index)
        sel = np.flatnonzero((f["wall"] == 0) | np.isin(f["wall"], container))
        return sel[np.argsort(f["id"][sel])]

    f0, fa, fb = a.frame(0), a.frame(-1), b.frame(-1)
    i0, ia, ib = by_id(f0), by_id(fa), by_id(fb)
    assert np.array_equal(fa["id"][ia], fb["id"][ib]) and np.array_equal(f0["id"][i0], fa["id"][ia])
    assert np.abs(fa["x"][ia] - f0["x"][i0]).max() > 0.5 * 0.0125   # the products moved over half a spacing
    differ = False
    for field in ("x", "v", "rho", "e", "p"):
        x, y = fa[field][ia], fb[field][ib]
        differ = differ or not np.array_equal(x, y)
        np.testing.assert_allclose(y, x, rtol=1e-9, atol=1e-9 * np.abs(x).max(), err_msg=field)
    assert differ                                                  # the rows did change order
    for col in ("kinetic", "internal", "chemical", "total"):
        np.testing.assert_allclose(b.diagnostics[col], a.diagnostics[col], rtol=1e-10,
                                   atol=1e-10 * np.abs(a.diagnostics[col]).max(), err_msg=col)
