"""Deck reading and validation: every error stops before step 0 with a message
naming the file, group and key, and sphf exits non-zero."""
import re
import subprocess

import numpy as np
import pytest

import pysph_f
from pysph_f import Deck, DeckError, _core

GOOD = """\
! a small valid deck
&run dim = 1, t_end = 0.01 /
&output path = 'out.h5' /
&material name = 'gas', model = 'ideal_gas', gamma = 1.4 /
&region lo = 0.0, hi = 1.0, material = 'gas', spacing = 0.01, rho = 1.0, p = 1.0 /
"""

# (what to change, words the message must contain)
BAD = [
    ("&rn dim = 1 /\n", ["&rn", "unknown group"]),
    ("&run dim = 1, t_end = 0.01, colour = 3 /\n" + GOOD.split("\n", 2)[2], ["&run", "colour", "unknown key"]),
    (GOOD.replace("dim = 1, ", ""), ["&run", "dim", "missing"]),
    (GOOD.replace("dim = 1", "dim = 4"), ["&run", "dim", "out of range"]),
    (GOOD.replace("t_end = 0.01", "t_end = -1"), ["&run", "t_end", "out of range"]),
    (GOOD.replace("t_end = 0.01", "t_end = NaN"), ["&run", "t_end", "finite"]),
    (GOOD.replace("spacing = 0.01", "spacing = 0"), ["&region", "spacing", "out of range"]),
    (GOOD.replace("spacing = 0.01", "spacing = -0.01"), ["&region", "spacing", "> 0"]),
    (GOOD.replace("rho = 1.0", "rho = -1.0"), ["&region", "rho", "out of range"]),
    (GOOD.replace("gamma = 1.4", "gamma = 0.9"), ["&material", "gamma", "out of range"]),
    (GOOD.replace(", gamma = 1.4", ""), ["&material", "gamma", "missing"]),
    (GOOD.replace("'ideal_gas'", "'unobtainium'"), ["&material", "model", "not known"]),
    (GOOD.replace("material = 'gas', spacing", "material = 'air', spacing"), ["&region", "material", "not defined"]),
    (GOOD.replace("hi = 1.0", "hi = 0.0"), ["&region", "hi", "empty"]),
    (GOOD.replace(", p = 1.0", ""), ["&region", "p", "missing"]),
    (GOOD.replace("p = 1.0", "p = 1.0, e = 2.0"), ["&region", "both"]),
    (GOOD + "&region lo = 0.5, hi = 1.5, material = 'gas', spacing = 0.01, rho = 1, p = 1 /\n",
     ["&region #2", "overlaps"]),
    (GOOD.replace("t_end = 0.01", "t_end = 'soon'"), ["&run"]),
    (GOOD.replace("&output path = 'out.h5' /", "&output path = 'out.h5'"), ["&output", "not closed"]),
    (GOOD.replace("&run dim = 1, t_end = 0.01 /", "&run dim = 1, t_end = 0.01, periodic = T /"),
     ["&run", "domain_lo"]),
    (GOOD.replace("&run dim = 1, t_end = 0.01 /", "&run dim = 1, t_end = 0.01, dt = 1.0 /"), ["&run", "dt"]),
    (GOOD.replace("&run dim = 1, t_end = 0.01 /", "&run dim = 1, t_end = 0.01, cfl = 3 /"), ["&run", "cfl"]),
    (GOOD.replace("&material", "&numerics alpha = -1 /\n&material"), ["&numerics", "alpha", "out of range"]),
    (GOOD + "&material name = 'gas', model = 'ideal_gas', gamma = 1.3 /\n", ["&material", "used twice"]),
    (GOOD.replace("&run dim = 1, t_end = 0.01 /\n", ""), ["&run", "exactly one"]),
]


@pytest.mark.parametrize("text, words", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_bad_deck_is_rejected_with_a_precise_message(text, words, workdir):
    path = workdir / "deck.nml"
    path.write_text(text)
    proc = pysph_f.run_sphf(path)
    assert proc.returncode == 2, proc.stderr
    message = proc.stderr
    assert str(path) in message
    for w in words:
        assert w in message, f"{w!r} not in {message!r}"
    assert "expected" in message
    assert not (workdir / "out.h5").exists(), "a rejected deck must not start a run"
    assert "Backtrace" not in message
    # the Python validation (the same reader, through the extension) gives the same message
    with pytest.raises(DeckError) as err:
        _check_raw(path)
    assert str(err.value) in message


def _check_raw(path):
    status, message, *_ = _core.core_api.deck_check(str(path))
    if status != 0:
        raise DeckError(message.decode().strip())


def test_missing_deck_file(workdir):
    proc = pysph_f.run_sphf(workdir / "nope.nml")
    assert proc.returncode == 2 and "does not exist" in proc.stderr


def test_good_deck_runs_and_exits_zero(workdir):
    (workdir / "deck.nml").write_text(GOOD)
    proc = pysph_f.run_sphf(workdir / "deck.nml", cwd=workdir)
    assert proc.returncode == 0, proc.stderr
    assert (workdir / "out.h5").is_file() and (workdir / "out.xmf").is_file()


def test_check_option_validates_without_running(workdir):
    (workdir / "deck.nml").write_text(GOOD)
    proc = subprocess.run([pysph_f.sphf_path(), "--check", "deck.nml"], capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 0 and "100 particles" in proc.stdout
    assert not (workdir / "out.h5").exists()


def test_help_documents_every_key_and_every_key_is_read(workdir):
    """sphf --help lists every key of the table, and the reader accepts each one."""
    help_text = subprocess.run([pysph_f.sphf_path(), "--help"], capture_output=True, text=True).stdout
    keys = re.findall(r"^  (\w+)\s+(\S+)\s+(\S+)", pysph_f.deck_help(), flags=re.M)
    assert len(keys) > 30
    for key, kind, unit in keys:
        assert re.search(rf"^\s+{key}\s+{re.escape(kind)}\s+{re.escape(unit)}", help_text, flags=re.M), key
    # a deck that sets every key explicitly is valid
    full = """&run dim = 3, t_end = 0.01, dt = 0, cfl = 0.2, threads = 1, seed = 3, max_steps = 5,
  periodic = F F F, domain_lo = -1 -1 -1, domain_hi = 2 2 2, title = 'all keys', memory_limit = 0,
  gravity = 9.81, settle_time = 0, settle_damping = 0, dt_min = 0, rest_fraction = 0, rest_time = 0 /
&output path = 'all.h5', interval = 0.005, diag_every = 1, progress = 0, xdmf = T, checkpoint_every = 1,
  checkpoint_wall = 0 /
&numerics alpha = 1, beta = 2, eps_phi = 0.1, h_max = 1, continuity = 'standard', ratio_threshold = 10,
  kgc = F, kgc_det_min = 0.1, initial_density = 'deck', wall_stress = 'extrapolate', modified_pairs = 'gas hx',
  h_limit = 0, max_neighbours = 1000, stress_substeps = F, momentum_form = 'paper', energy_form = 'paper', active_set = F,
  wake_speed = 1e-3, interface_repel = F, wall_contact = 'friction', grain_separation = 0, sort_every = 1 /
&material name = 'gas', model = 'ideal_gas', rho0 = 1.0, gamma = 1.4, rho_min = 0, p_ambient = 0 /
&region shape = 'box', lo = 0 0 0, hi = 0.1 0.1 0.1, material = 'gas', spacing = 0.02, rho = 1.0,
  p = 1.0, v = 0 0 0, h_factor = 1.5, jitter = 0.1 /
&region lo = 0.2 0 0, hi = 0.3 0.1 0.1, material = 'gas', spacing = 0.02, e = 2.5 /
&region shape = 'cylinder', centre = 0.05 0.05, radius = 0.03, inner_radius = 0.01, cut = T,
  lo = 0 0 0.04, hi = 0.1 0.1 0.08, material = 'gas', spacing = 0.02, p = 2.0 /
&material name = 'hx', model = 'jwl', preset = 'C4', a = 6e11, b = 1.3e10, r1 = 4.5, r2 = 1.4, w = 0.25,
  e0 = 5.6e6, d = 8193 /
&region lo = 0.4 0 0, hi = 0.5 0.1 0.1, material = 'hx', spacing = 0.02, e = 0 /
&detonation shape = 'plane', points = 0.45 0.05 0.05, normal = 1 0 0, time = 0, velocity = 0, ramp = 0,
  beta_burn = F /
&material name = 'soil', model = 'drucker_prager', preset = 'sand', young = 2e7, poisson = 0.25,
  friction_angle = 30, dilatancy_angle = 1, cohesion = 0, dilatancy = 'paper', k0 = 0.5,
  lockup_density = 2650, lockup_modulus = 3.7e10 /
&material name = 'hsoil', model = 'hypoplastic', preset = 'sand', c1 = -55.6, c2 = -171.2,
  c3 = -540.9, c4 = -170.9, p_min = 1, p_max = 1e8, friction_angle = 30, k0 = 0.5, igs_r = 1e-4,
  igs_m_r = 5, igs_m_t = 2, igs_beta_r = 0.5, igs_chi = 6 /
&region lo = 0.6 0 0, hi = 0.7 0.1 0.1, material = 'soil', spacing = 0.02, stress = 'geostatic', surface = 0.1 /
&region lo = 0.6 0 -0.06, hi = 0.7 0.1 0, material = 'soil', spacing = 0.02, wall = 'free_slip',
  wall_normal = 0 0 1, wall_velocity = 0 0 0, wall_remove_time = 1 /
"""
    (workdir / "all.nml").write_text(full)
    n = Deck.load(workdir / "all.nml").check()
    assert n == 575   # the annulus (16 points) replaces the 16 of the first box it is cut out of
    groups = re.findall(r"^&(\w+)", full, flags=re.M)
    set_keys = {(g, k) for g, body in re.findall(r"^&(\w+)(.*?)/\s*$", full, flags=re.M | re.S)
                for k in re.findall(r"(\w+)\s*=", body)}
    table = re.findall(r"^&(\w+)\n((?:  .*\n?)*)", pysph_f.deck_help(), flags=re.M)
    documented = {(g, line.split()[0]) for g, body in table for line in body.splitlines() if line.strip()}
    assert documented == set_keys, documented ^ set_keys
    assert set(groups) == {g for g, _ in documented}


def test_python_deck_load_edit_save_roundtrip(workdir):
    (workdir / "deck.nml").write_text(GOOD)
    deck = Deck.load(workdir / "deck.nml")
    assert deck.get("region", "spacing") == 0.01
    deck.set("region", "spacing", 0.02).set("run", "title", "edited")
    deck.add("region", lo=[2.0], hi=[3.0], material="gas", spacing=0.05, rho=0.5, p=0.5)
    deck.save(workdir / "edited.nml")
    again = Deck.load(workdir / "edited.nml")
    assert again.get("region", "spacing", index=0) == 0.02
    assert again.get("region", "rho", index=1) == 0.5
    assert again.check() == 50 + 20
    with pytest.raises(DeckError, match="only once"):
        again.add("run", dim=2)


def test_deck_from_dict_and_in_process_run(workdir):
    deck = Deck.from_dict({
        "run": {"dim": 2, "t_end": 0.002},
        "output": {"path": "box2d.h5", "progress": 0},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4},
        "region": [{"lo": [0, 0], "hi": [0.1, 0.1], "material": "gas", "spacing": 0.01, "rho": 1, "p": 1}],
    })
    res = pysph_f.run(deck, progress=False)
    assert res.n == 100 and res.dim == 2
    assert np.all(np.isfinite(res.field("rho")))
