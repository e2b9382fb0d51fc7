"""Output: the HDF5 schema of DESIGN.md, the XDMF sidecar read by real readers,
and the Python results API."""
import shutil
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

import pysph_f
from pysph_f.cases import sod_deck

DIAGNOSTICS = {"step", "t", "dt", "kinetic", "internal", "potential", "chemical", "wall_work", "total",
               "energy_error", "max_pressure", "momentum_x", "momentum_y", "momentum_z", "pressure_floor",
               "sound_floor", "lit", "kgc_fallback", "wall_time", "damping_work", "wall_crossed",
               "wall_depth", "return_mapped", "stress_floored", "density_floored",
               "substepped", "max_substeps", "dt_by", "asleep", "wall_contacts", "contact_work", "separated"}


@pytest.fixture(scope="module")
def run3d(tmp_path_factory):
    work = tmp_path_factory.mktemp("out3d")
    deck = sod_deck(3, 0.04, output=str(work / "tube.h5"), frames=4)
    deck.set("run", "t_end", 0.04).set("output", "interval", 0.01)
    deck.save(work / "tube.nml")
    proc = pysph_f.run_sphf(work / "tube.nml", cwd=work)
    assert proc.returncode == 0, proc.stderr
    return work / "tube.h5", deck


def test_hdf5_schema(run3d):
    path, deck = run3d
    with h5py.File(path) as f:
        frames = sorted(f["frames"])
        assert frames == [f"{k:06d}" for k in range(5)]
        n = int(f.attrs["n"])
        assert int(f.attrs["dim"]) == 3
        assert deck.to_string() == f.attrs["deck"].decode() if isinstance(f.attrs["deck"], bytes) \
            else deck.to_string() == f.attrs["deck"]
        times = [f["frames"][k].attrs["t"] for k in frames]
        np.testing.assert_allclose(times, [0.0, 0.01, 0.02, 0.03, 0.04], atol=1e-15)
        for k in frames:
            g = f["frames"][k]
            assert "step" in g.attrs
            for name in ("x", "v"):
                assert g[name].shape == (n, 3) and g[name].dtype == np.float64
            for name in ("rho", "p", "e", "h", "m"):
                assert g[name].shape == (n,)
            assert g["mat"].shape == (n,) and g["id"].dtype.kind == "i"
            assert np.array_equal(g["id"][()], np.arange(1, n + 1))
        assert set(f["diagnostics"]) == DIAGNOSTICS
        rows = len(f["diagnostics"]["t"])
        assert rows == int(f.attrs["steps"]) + 1
        assert all(len(f["diagnostics"][c]) == rows for c in DIAGNOSTICS)


def test_xdmf_time_series_with_meshio(run3d):
    meshio = pytest.importorskip("meshio")
    path, _ = run3d
    res = pysph_f.Results(path)
    with meshio.xdmf.TimeSeriesReader(str(path.with_suffix(".xmf"))) as reader:
        points, cells = reader.read_points_cells()
        assert points.shape == (res.n, 3)
        assert cells[0].type == "vertex" and len(cells[0].data) == res.n
        assert reader.num_steps == res.nframes
        for k in range(reader.num_steps):
            t, point_data, _ = reader.read_data(k)
            assert t == pytest.approx(res.times[k])
            np.testing.assert_array_equal(point_data["rho"], res.field("rho", k))
            np.testing.assert_array_equal(point_data["v"], res.field("v", k))


@pytest.mark.skipif(shutil.which("pvpython") is None, reason="ParaView's pvpython is not installed")
def test_xdmf_with_paraview(run3d):
    path, _ = run3d
    script = (f"from paraview.simple import *\nr = XDMFReader(FileNames=['{path.with_suffix('.xmf')}'])\n"
              "r.UpdatePipelineInformation()\nprint(len(r.TimestepValues))\n"
              "r.UpdatePipeline(r.TimestepValues[-1])\nprint(r.GetDataInformation().GetNumberOfPoints())\n")
    out = subprocess.run(["pvpython", "-c", script], capture_output=True, text=True, timeout=300)
    steps, points = out.stdout.split()[-2:]
    res = pysph_f.Results(path)
    assert int(steps) == res.nframes and int(points) == res.n


def test_results_api(run3d):
    path, _ = run3d
    res = pysph_f.open_results(path)
    assert res.nframes == 5 and res.dim == 3
    last = res.frame(-1)
    assert last["t"] == pytest.approx(0.04)
    assert res.frame_at(0.021) == 2
    np.testing.assert_array_equal(res.field("p", 2), res.frame(2)["p"])
    with pytest.raises(IndexError, match="frames"):
        res.frame(9)
    with pytest.raises(KeyError, match="expected one of"):
        res.field("temperature")
    d = res.diagnostics
    assert np.all(np.diff(d["t"]) > 0)
    assert np.allclose(d["total"], d["kinetic"] + d["internal"] + d["potential"] - d["chemical"] - d["wall_work"])


def test_in_process_and_executable_agree(run3d, workdir):
    """pysph_f.run (through the extension) and sphf give bitwise the same results."""
    path, deck = run3d
    deck = deck.copy()
    deck.set("output", "path", "inproc.h5")
    res = pysph_f.run(deck, progress=False)
    ref = pysph_f.Results(path)
    for k in range(ref.nframes):
        assert np.array_equal(res.field("rho", k), ref.field("rho", k))
        assert np.array_equal(res.field("x", k), ref.field("x", k))


def test_2d_output_has_padded_vectors(workdir):
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": 0.001},
        "output": {"path": "plane.h5", "progress": 0},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4},
        "region": [{"lo": [0, 0], "hi": [0.1, 0.05], "material": "gas", "spacing": 0.01, "rho": 1, "p": 1}],
    })
    res = pysph_f.run(deck, progress=False)
    fr = res.frame(-1)
    assert fr["x"].shape == (50, 2)
    np.testing.assert_array_equal(fr["xyz"][:, 0], fr["x"][:, 0])
    np.testing.assert_array_equal(fr["xyz"][:, 2], fr["x"][:, 1])    # the plane is (x, z)
    assert np.all(fr["xyz"][:, 1] == 0)


def test_frames_past_one_block_keep_each_particle_whole(workdir):
    """A frame is written 32,768 particles at a time, in input order. A geostatic block of
    sand of 36 x 36 x 30 = 38,880 particles (two blocks), one step: in the first frame, written
    after the arrays were sorted by cell, the ids are 1..n, every lattice position appears once,
    and each particle's stress is its own depth's (sigma_zz = rho g (z - top), sigma_xx =
    sigma_yy = K0 sigma_zz, no shear, in DESIGN.md's order xx yy zz xy yz zx). A block written
    at the wrong offset, or datasets of one particle taken from another, break these."""
    dx = 0.01
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 3, "t_end": 1.0, "max_steps": 1, "gravity": 9.81, "threads": 2},
        "output": {"path": "block.h5", "progress": 0},
        "material": {"name": "sand", "model": "drucker_prager", "preset": "sand"},
        "region": [{"lo": [0, 0, 0], "hi": [0.36, 0.36, 0.30], "material": "sand", "spacing": dx,
                    "stress": "geostatic"}],
    })
    res = pysph_f.run(deck, progress=False)
    assert res.n == 38880 > 32768
    fr = res.frame(0)
    assert np.array_equal(fr["id"], np.arange(1, res.n + 1))
    cells = np.round(fr["x"] / dx - 0.5).astype(int)
    assert len({tuple(c) for c in cells}) == res.n and cells.min() == 0 and cells.max() == 35
    np.testing.assert_allclose(fr["x"], (cells + 0.5) * dx, atol=1e-12)
    s = fr["sigma"]
    rho = fr["rho"]
    depth = 0.30 - fr["x"][:, 2]
    np.testing.assert_allclose(s[:, 2], -rho * 9.81 * depth, rtol=1e-9, atol=1e-9)
    k0 = s[:, 0] / s[:, 2]
    assert 0.3 < k0.mean() < 0.7
    np.testing.assert_allclose(k0, k0.mean(), rtol=1e-9)
    np.testing.assert_array_equal(s[:, 0], s[:, 1])
    assert np.all(s[:, 3:] == 0)
    # the ordering the rest of the frame follows: the lattice is generated x fastest, then y, then z
    order = np.lexsort((cells[:, 0], cells[:, 1], cells[:, 2]))
    assert np.array_equal(order, np.arange(res.n))


def test_cost_divides_by_what_it_names(workdir):
    """Results.cost: the C4 slab holds no images, pool or sleepers, so per particle held, per
    scene particle and per computed particle-step are one figure; its phases add up to no
    more than the whole; a 1D support of 2h = 3 dx holds 4 neighbours, and the 2 at 3 dx on its
    edge where h has grown (measured: 5.04 a particle)."""
    from pysph_f.cases import c4_slab_deck

    res = pysph_f.run(c4_slab_deck(250, output="slab.h5", t_end=2.0e-6, frames=1), threads=1, progress=False)
    cost = res.cost()
    wall, steps = float(res.attrs["wall_seconds"]), float(res.attrs["steps"])
    assert cost["total"] == pytest.approx(1e6 * wall / (steps * res.n), rel=1e-12)
    assert cost["scene_particles"] == res.n
    assert cost["per_scene"] == pytest.approx(cost["total"], rel=1e-12)
    assert cost["per_computed"] == pytest.approx(cost["total"], rel=1e-12)
    assert 0 < sum(cost["phases"].values()) <= cost["total"] * (1 + 1e-9)
    assert 4.0 < cost["pairs_per_computed"] <= 6.0
