"""Checkpoint and restart: a run stopped (between two steps, by SIGINT or SIGTERM,
or killed outright) and restarted from the checkpoint in its output gives bitwise
the results of the run never stopped: every field of every frame and every
diagnostics column but wall_time, compared with np.array_equal. A restart refuses
a file without a checkpoint and a deck that differs from the run's where it
matters; a SIGKILL leaves every finished frame readable."""
from __future__ import annotations

import io
import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

import pysph_f
from pysph_f import _core
from pysph_f.cases import c4_slab_deck
from pysph_f.sand import G, sand_collapse_deck

SLAB_PARTICLES = 1000          # about 3 s at threads = 1: long enough to be interrupted


def _slab(output="slab.h5", particles=SLAB_PARTICLES, **output_keys):
    deck = c4_slab_deck(particles, output=output, threads=1)
    for key, value in output_keys.items():
        deck.set("output", key, value)
    return deck


def _soil(case: str, output: str = "soil.h5") -> pysph_f.Deck:
    """Soil scenes with every kind of wall state: the sand collapse (geostatic
    start, damped settle phase, no-slip floor, plates removed at t = 0), and a
    layer pushed by a moving no-slip plate against a free-slip wall."""
    if case in ("drucker_prager", "hypoplastic"):
        return sand_collapse_deck(case, 0.01, output=output, t_end=0.03, settle_time=0.01, frames=6, threads=1)
    if case == "landmine":
        # the blast in hypoplastic sand: detonation, modified continuity, KGC, stress substeps,
        # density floor, mirror images across two planes
        from pysph_f.landmine import landmine_deck
        return landmine_deck("hypoplastic", 0.0125, output=output, t_end=8e-6, frames=2, threads=1)
    if case == "landmine_active":
        # the active set: which sand sleeps, and the KGC matrices it keeps, go through the checkpoint
        from pysph_f.landmine import landmine_deck
        return landmine_deck("drucker_prager", 0.0125, output=output, t_end=2e-5, frames=2, threads=1,
                             active_set=True)
    if case == "landmine_sort_every":
        # the particle arrays follow the cells every 7th step: the stops fall between two sorts
        from pysph_f.landmine import landmine_deck
        return landmine_deck("drucker_prager", 0.0125, output=output, t_end=2e-5, frames=2, threads=1,
                             active_set=True, sort_every=7)
    if case == "collapse_active":
        # the active set after a settle phase: the sand falls asleep at t = 0, stopped before and after
        deck = sand_collapse_deck("drucker_prager", 0.01, output=output, t_end=0.03, settle_time=0.01, frames=6,
                                  threads=1)
        deck.set("numerics", "active_set", True)
        return deck
    if case == "symmetry":
        # half a hypoplastic column on its symmetry plane (mirror images, KGC, twins of the floor)
        dx = 0.005
        deck = pysph_f.Deck.from_dict({
            "run": {"dim": 2, "t_end": 0.02, "gravity": G, "threads": 1},
            "output": {"path": output, "interval": 0.004, "progress": 0.0},
            "numerics": {"alpha": 0.1, "beta": 1.0, "kgc": True},
            "material": {"name": "sand", "model": "hypoplastic", "preset": "sand"},
        })
        deck.add("region", lo=[0.0, 0.0], hi=[0.04, 0.04], material="sand", spacing=dx, stress="geostatic")
        deck.add("region", lo=[-0.04, -3 * dx], hi=[0.16, 0.0], material="sand", spacing=dx, wall="no_slip")
        deck.add("region", lo=[-0.04, 0.2], hi=[0.0, 0.3], material="sand", spacing=dx, wall="symmetry",
                 wall_normal=[1.0, 0.0])
        return deck
    dx = 0.01
    w = 3 * dx
    deck = pysph_f.Deck.from_dict({
        "run": {"dim": 2, "t_end": 0.02, "gravity": G, "threads": 1},
        "output": {"path": output, "interval": 0.004, "progress": 0.0},
        "numerics": {"alpha": 0.1, "beta": 1.0},
        "material": {"name": "sand", "model": "drucker_prager", "preset": "sand"},
    })
    deck.add("region", lo=[0.0, 0.0], hi=[0.2, 0.05], material="sand", spacing=dx, stress="geostatic")
    deck.add("region", lo=[-w, -w], hi=[0.3, 0.0], material="sand", spacing=dx, wall="no_slip")
    deck.add("region", lo=[-w, 0.0], hi=[0.0, 0.1], material="sand", spacing=dx, wall="free_slip",
             wall_normal=[1.0, 0.0])
    deck.add("region", lo=[0.21, 0.01], hi=[0.21 + w, 0.1], material="sand", spacing=dx, wall="no_slip",
             wall_velocity=[-1.0, 0.0])
    return deck


def _differences(a, b) -> list[str]:
    """Every frame field, frame attribute and diagnostics column (but wall_time) of
    two runs' outputs that is not bitwise equal."""
    bad = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names_a, names_b = sorted(fa["frames"]), sorted(fb["frames"])
        if names_a != names_b:
            bad.append(f"frames {names_a} != {names_b}")
        for k in names_a:
            if k not in fb["frames"]:
                continue
            ga, gb = fa["frames"][k], fb["frames"][k]
            if set(ga) != set(gb):
                bad.append(f"frame {k}: fields {sorted(set(ga) ^ set(gb))}")
            for name in ga:
                if name in gb and not np.array_equal(ga[name][()], gb[name][()]):
                    bad.append(f"frame {k}: {name}")
            for name in ("t", "step"):
                if ga.attrs[name] != gb.attrs[name]:
                    bad.append(f"frame {k}: attribute {name}")
        if set(fa["diagnostics"]) != set(fb["diagnostics"]):
            bad.append("diagnostics columns")
        for name in fa["diagnostics"]:
            if name == "wall_time":
                continue
            x, y = fa["diagnostics"][name][()], fb["diagnostics"][name][()]
            if x.shape != y.shape or not np.array_equal(x, y):
                bad.append(f"diagnostics {name} ({x.shape} against {y.shape})")
    return bad


def _read_every_frame(path) -> int:
    """Open with a fresh h5py handle and read every dataset of every frame; the frame count."""
    with h5py.File(path, "r") as f:
        for k in f["frames"]:
            for name in f["frames"][k]:
                assert np.all(np.isfinite(f["frames"][k][name][()]))
        return len(f["frames"])


def _stop_after(deck, steps: int, checkpoint: bool = True):
    """Run a deck in-process for `steps` steps, checkpoint (or not) and close, as an
    interrupted run would; returns the step the checkpoint holds."""
    deck.save("stopped.nml")
    status, message, _n, _dim = _core.core_api.sim_open("stopped.nml", 1, "")
    assert status == 0, message
    try:
        status, message = _core.core_api.sim_advance(steps, 0.0)
        assert status == 0, message
        step = _core.core_api.sim_status()[0]
        if checkpoint:
            status, message, step = _core.core_api.sim_checkpoint()
            assert status == 0, message
    finally:
        _core.core_api.sim_close()
    return step


def _frames_at_least(path, count: int, proc, timeout: float = 60.0) -> None:
    """Wait until the output of a running sphf holds `count` frames (a fresh
    read-only open each time; HDF5's file lock is the writer's, so the reader skips it)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the run ended before it could be stopped"
        try:
            with h5py.File(path, "r", locking=False) as f:
                if len(f["frames"]) >= count:
                    return
        except (OSError, KeyError):
            pass                                  # not created yet, or caught mid-write
        time.sleep(0.05)
    pytest.fail(f"{path} did not reach {count} frames in {timeout} s")


@pytest.fixture(scope="module")
def slab_reference(tmp_path_factory):
    """The C4 slab run uninterrupted by sphf (frames at every 2 us of 12 us)."""
    d = tmp_path_factory.mktemp("slab_reference")
    _slab("ref.h5").save(d / "slab.nml")
    proc = pysph_f.run_sphf(d / "slab.nml", cwd=d)
    assert proc.returncode == 0, proc.stderr
    return d / "ref.h5", d / "slab.nml"


# ------------------------------------------------------------------ bitwise

@pytest.mark.parametrize("steps", [1, 1234])
def test_restart_c4_slab_is_bitwise(steps, slab_reference, workdir):
    """The C4 slab stopped after the first step, or mid-run between two frames,
    and restarted in-process: bitwise the uninterrupted run (burn state, lit count,
    released energy, KGC, the beta burn)."""
    ref, _ = slab_reference
    deck = _slab("slab.h5")
    assert _stop_after(deck, steps) == steps
    with h5py.File("slab.h5", "r") as f:
        assert len(f["frames"]) < 7
        # the phase timers go through the checkpoint, so that seconds_* sum over the parts
        newest = max(f["checkpoint"].values(), key=lambda g: g.attrs["sequence"])
        timers = {k: newest.attrs[k] for k in newest.attrs if k.startswith("seconds_")}
    assert len(timers) == 8 and timers["seconds_momentum"] > 0
    res = pysph_f.restart("slab.h5", progress=False)
    assert res.attrs["restarts"] == 1
    assert _differences(ref, "slab.h5") == []
    assert all(res.attrs[k] >= v for k, v in timers.items())


@pytest.mark.parametrize("case", ["drucker_prager", "hypoplastic", "moving_wall", "symmetry", "landmine",
                                  "landmine_active", "landmine_sort_every", "collapse_active"])
def test_restart_soil_is_bitwise(case, workdir):
    """Soil with walls and gravity, stopped in the settle phase and again after
    the plates went (or while a plate moves), restarted each time: bitwise the
    uninterrupted run (stress and its rate, removed walls, wall and damping work,
    crossed counts)."""
    _soil(case, "ref.h5").save("ref.nml")
    proc = pysph_f.run_sphf("ref.nml")
    assert proc.returncode == 0, proc.stderr
    with h5py.File("ref.h5", "r") as f:
        steps = len(f["diagnostics/step"])
        assert "sigma" in f["frames/000000"]
        if case in ("drucker_prager", "hypoplastic"):
            assert f["diagnostics/damping_work"][-1] < 0             # the settle phase was damped
        elif case == "moving_wall":
            assert f["diagnostics/wall_work"][-1] != 0               # the plate did work
        elif case == "landmine":
            assert f["diagnostics/substepped"][()].max() > 0         # stresses were substepped
            assert f["diagnostics/lit"][-1] == 8                     # the charge burnt
        elif case in ("landmine_active", "landmine_sort_every"):
            asleep = f["diagnostics/asleep"][()]
            assert asleep.max() > 0 and asleep[-1] < asleep.max()    # sand slept, and some woke
        elif case == "collapse_active":
            # the floor beyond the run-out sleeps from t = 0 (the column itself moves)
            asleep = f["diagnostics/asleep"][()]
            t = f["diagnostics/t"][()]
            assert (asleep[t < 0] == 0).all() and asleep[-1] > 0
    deck = _soil(case, "soil.h5")
    first = _stop_after(deck, max(steps // 5, 1))
    # the second stop, from the restart, by the same low-level calls
    status, message, *_ = _core.core_api.sim_restart("soil.h5", "", 1)
    assert status == 0, message
    try:
        status, message = _core.core_api.sim_advance(max(steps // 2, 2), 0.0)
        assert status == 0, message
        status, message, second = _core.core_api.sim_checkpoint()
        assert status == 0, message
    finally:
        _core.core_api.sim_close()
    assert second > first
    pysph_f.restart("soil.h5", progress=False)
    assert _differences("ref.h5", "soil.h5") == []


def test_restart_from_a_checkpoint_without_p_and_c(workdir):
    """With the active set the EOS leaves the frozen sleepers' p and c as they are, so a
    checkpoint keeps them; one written before it did (here: with them deleted) gets them
    from the EOS again. For this scene's sand that is to the bit what they were (p =
    -tr(sigma)/3), so the restart is still bitwise the uninterrupted run; without the
    EOS call the sleepers would carry p = c = 0."""
    _soil("landmine_active", "ref.h5").save("ref.nml")
    proc = pysph_f.run_sphf("ref.nml")
    assert proc.returncode == 0, proc.stderr
    with h5py.File("ref.h5", "r") as f:
        steps = len(f["diagnostics/step"])
        asleep = f["diagnostics/asleep"][()]
    stop = steps // 2
    assert asleep[stop] > 0                                   # frozen sleepers at the stop
    _stop_after(_soil("landmine_active", "soil.h5"), stop)
    with h5py.File("soil.h5", "r+") as f:
        for slot in f["checkpoint"].values():
            for name in ("p", "c"):
                if name in slot:
                    del slot[name]
    pysph_f.restart("soil.h5", progress=False)
    assert _differences("ref.h5", "soil.h5") == []


def test_frames_after_the_checkpoint_are_written_again(slab_reference, workdir):
    """checkpoint_every = 2: a run stopped (without a checkpoint of its own) after
    the third frame holds frames written after its newest checkpoint; the restart
    drops them and the diagnostics rows after it, and writes them again."""
    ref, _ = slab_reference
    deck = _slab("slab.h5", checkpoint_every=2)
    _stop_after(deck, 2000, checkpoint=False)             # frames at steps 0, 729, 1466: three
    with h5py.File("slab.h5", "r") as f:
        assert len(f["frames"]) == 3
        slots = [dict(f["checkpoint"][s].attrs) for s in f["checkpoint"]]
        newest = max(slots, key=lambda a: a["sequence"])
        assert newest["frames"] == 2 and newest["complete"] == 1
        assert len(f["diagnostics/t"]) == 2000
    pysph_f.restart("slab.h5", progress=False)
    assert _differences(ref, "slab.h5") == []


def test_restart_with_a_longer_t_end_continues(workdir):
    """t_end may change: a finished run restarted with a later t_end (frame
    times unchanged) equals the run made with that t_end from the start."""
    short = _slab("short.h5", interval=2e-6)
    short.set("run", "t_end", 6e-6)
    short.save("short.nml")
    long = _slab("long.h5", interval=2e-6)
    long.set("run", "t_end", 8e-6)
    long.save("long.nml")
    for deck in ("short.nml", "long.nml"):
        proc = pysph_f.run_sphf(deck)
        assert proc.returncode == 0, proc.stderr
    proc = pysph_f.run_sphf("long.nml", restart="short.h5", threads=1)
    assert proc.returncode == 0, proc.stderr
    assert _differences("long.h5", "short.h5") == []
    assert "t_end = 8e-06" in pysph_f.Results("short.h5").deck_text    # the deck it continued with


def test_a_run_stopped_by_a_guard_continues_with_the_guard_raised(slab_reference, workdir):
    """The guards &numerics h_limit and max_neighbours stop a run but cannot change it.
    A run that h_limit stopped (status 12, here in its first microsecond) restarts from
    its checkpoint with the guard off and gives bitwise the run made without it; a
    finished run continued to a later t_end with max_neighbours changed is bitwise the
    run made to that t_end. Any other key still refuses (test_restart_refuses_a_deck_that_differs)."""
    ref, _ = slab_reference

    def saved(deck_path: str, output: str, group: str, key: str, value) -> str:
        deck = _slab(output, interval=2e-6)
        deck.set(group, key, value)
        deck.save(deck_path)
        return deck_path

    # the products' h passes 3.39e-4 at step 28 (3.394e-4)
    proc = pysph_f.run_sphf(saved("stopped.nml", "slab.h5", "numerics", "h_limit", 3.39e-4))
    assert proc.returncode == 12, proc.stderr
    proc = pysph_f.run_sphf(saved("raised.nml", "slab.h5", "numerics", "h_limit", 0.0), restart="slab.h5", threads=1)
    assert proc.returncode == 0, proc.stderr
    assert _differences(ref, "slab.h5") == []
    assert pysph_f.run_sphf(saved("short.nml", "short.h5", "run", "t_end", 6e-6)).returncode == 0
    proc = pysph_f.run_sphf(saved("longer.nml", "short.h5", "numerics", "max_neighbours", 50), restart="short.h5",
                            threads=1)
    assert proc.returncode == 0, proc.stderr
    assert _differences(ref, "short.h5") == []


def test_checkpoint_by_wall_time(workdir):
    """checkpoint_every = 0 with checkpoint_wall: checkpoints by wall-clock time
    only (here after every step), overwriting two slots in place; the newest
    stands one step before the end, and its restart finishes the run bitwise."""
    _slab("wall.h5", particles=200, checkpoint_every=0, checkpoint_wall=1e-9).save("wall.nml")
    assert pysph_f.run_sphf("wall.nml").returncode == 0
    shutil.copy("wall.h5", "ref.h5")
    with h5py.File("wall.h5", "r") as f:
        slots = {s: dict(f["checkpoint"][s].attrs) for s in f["checkpoint"]}
        last = int(f["frames"][sorted(f["frames"])[-1]].attrs["step"])
    assert sorted(slots) == ["0", "1"]
    newest = max(slots.values(), key=lambda a: a["sequence"])
    assert newest["step"] == last and newest["sequence"] == last       # one a step, from step 1 on
    assert pysph_f.run_sphf(None, restart="wall.h5").returncode == 0
    assert _differences("ref.h5", "wall.h5") == []


# ------------------------------------------------------------------ signals and kills

@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_sphf_signal_writes_a_checkpoint_and_restarts_bitwise(signum, slab_reference, workdir):
    """SIGINT or SIGTERM mid-run: sphf stops between two steps with a checkpoint
    (status 20, the step and the restart command on stderr); the file is valid,
    and sphf --restart finishes the run bitwise as the run never stopped."""
    ref, deck_path = slab_reference
    proc = subprocess.Popen([pysph_f.sphf_path(), "--output", "run.h5", str(deck_path)], stderr=subprocess.PIPE,
                            text=True)
    try:
        _frames_at_least("run.h5", 2, proc)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 20, err
    name = "SIGINT" if signum == signal.SIGINT else "SIGTERM"
    assert f"stopped by {name} at step" in err and "sphf --restart run.h5" in err
    frames = _read_every_frame("run.h5")
    assert 2 <= frames < 7
    with h5py.File("run.h5", "r") as f:
        newest = max((dict(f["checkpoint"][s].attrs) for s in f["checkpoint"]), key=lambda a: a["sequence"])
        stopped_at = int(newest["step"])
        assert stopped_at == len(f["diagnostics/t"])           # a checkpoint of the step it stopped after
    proc = pysph_f.run_sphf(None, restart="run.h5", quiet=False)
    assert proc.returncode == 0, proc.stderr
    assert f"restarted from the checkpoint at step {stopped_at}" in proc.stderr
    assert _differences(ref, "run.h5") == []


def test_sigkill_leaves_every_frame_readable(slab_reference, workdir):
    """kill -9 once the output holds two frames: every frame in the file is
    readable by h5py, and a restart from the newest checkpoint gives the
    uninterrupted result."""
    ref, deck_path = slab_reference
    proc = subprocess.Popen([pysph_f.sphf_path(), "--quiet", "--output", "run.h5", str(deck_path)])
    try:
        _frames_at_least("run.h5", 2, proc)
    finally:
        proc.kill()
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    assert _read_every_frame("run.h5") >= 2
    proc = pysph_f.run_sphf(None, restart="run.h5")
    assert proc.returncode == 0, proc.stderr
    assert _differences(ref, "run.h5") == []


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_python_run_interrupted_checkpoints_and_restarts(signum, slab_reference, workdir):
    """pysph_f.run: KeyboardInterrupt (a real SIGINT) or SIGTERM stops the run
    between two steps, writes a checkpoint, closes the file and raises
    RunInterrupted (a KeyboardInterrupt); pysph_f.restart finishes it bitwise."""
    ref, _ = slab_reference

    class SignalOnFirstLine(io.StringIO):
        """A terminal-like progress stream that signals the process at the first
        progress line, after the first chunk of steps (deterministic, where a timer
        could fire after a fast run had ended)."""
        sent = False

        def isatty(self) -> bool:
            return True

        def write(self, text: str) -> int:
            if not self.sent:
                self.sent = True
                os.kill(os.getpid(), signum)
            return super().write(text)

    # a shell starts background jobs with SIGINT ignored, and Python keeps it so: give
    # SIGINT its usual KeyboardInterrupt for this test (the suite run in the background
    # otherwise failed here, the run never interrupted)
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(pysph_f.RunInterrupted) as info:
            pysph_f.run(_slab("run.h5"), progress=True, stream=SignalOnFirstLine(), chunk_seconds=0.05)
    finally:
        signal.signal(signal.SIGINT, previous_int)
    exc = info.value
    assert isinstance(exc, KeyboardInterrupt)
    assert exc.signal == ("SIGINT" if signum == signal.SIGINT else "SIGTERM") and exc.step > 0
    assert "pysph_f.restart('run.h5')" in str(exc)
    _read_every_frame("run.h5")
    res = pysph_f.restart("run.h5", progress=False)
    assert res.nframes == 7
    assert _differences(ref, "run.h5") == []


# ------------------------------------------------------------------ refusals

def test_restart_refuses_a_file_without_a_checkpoint(workdir):
    """checkpoint_every = 0 and no signal: the finished run has no checkpoint;
    sphf refuses with status 5 naming /checkpoint, pysph_f raises RestartError;
    the file is left as it was."""
    _slab("none.h5", particles=200, checkpoint_every=0).save("none.nml")
    assert pysph_f.run_sphf("none.nml").returncode == 0
    before = open("none.h5", "rb").read()
    proc = pysph_f.run_sphf(None, restart="none.h5")
    assert proc.returncode == 5, proc.stderr
    assert "none.h5: /checkpoint: the file holds no complete checkpoint" in proc.stderr
    with pytest.raises(pysph_f.RestartError, match="no complete checkpoint"):
        pysph_f.restart("none.h5", progress=False)
    assert open("none.h5", "rb").read() == before


def test_restart_refuses_what_is_not_a_run(workdir):
    with h5py.File("other.h5", "w") as f:
        f["x"] = np.arange(3)
    open("text.h5", "w").write("not HDF5\n")
    for path, what in [("other.h5", "no deck attribute"), ("text.h5", "cannot open it as an HDF5 file"),
                       ("missing.h5", "no such file")]:
        proc = pysph_f.run_sphf(None, restart=path)
        assert proc.returncode == 5, proc.stderr
        assert f"{path}: " in proc.stderr and what in proc.stderr
    proc = pysph_f.run_sphf(None, restart="other.h5", output="x.h5")
    assert proc.returncode == 1 and "--output with --restart" in proc.stderr


@pytest.mark.parametrize("group, key, value, index", [
    ("numerics", "alpha", 0.5, None),
    ("region", "spacing", 0.1 / 400, 0),
    ("detonation", "beta_burn", False, None),
    ("output", "interval", 1e-6, None),
])
def test_restart_refuses_a_deck_that_differs(group, key, value, index, workdir):
    """A deck given to the restart must be the run's where it matters: the
    message names the group and key (status 2; DeckError in Python), and the
    file is left as it was. threads, title and progress may change."""
    _slab("run.h5", particles=200).save("run.nml")
    assert pysph_f.run_sphf("run.nml").returncode == 0
    changed = _slab("run.h5", particles=200)
    changed.set(group, key, value, **({"index": index} if index is not None else {}))
    changed.save("changed.nml")
    before = open("run.h5", "rb").read()
    proc = pysph_f.run_sphf("changed.nml", restart="run.h5")
    assert proc.returncode == 2, proc.stderr
    assert f"changed.nml: &{group}" in proc.stderr and f"{key}" in proc.stderr and "run.h5" in proc.stderr
    with pytest.raises(pysph_f.DeckError, match=f"&{group}"):
        pysph_f.restart("run.h5", deck=changed, progress=False)
    assert open("run.h5", "rb").read() == before
    harmless = _slab("run.h5", particles=200, progress=5.0)
    harmless.set("run", "threads", 2)
    harmless.set("run", "title", "another title")
    harmless.save("harmless.nml")
    proc = pysph_f.run_sphf("harmless.nml", restart="run.h5", threads=1)
    assert proc.returncode == 0, proc.stderr


def test_help_documents_restart_and_checkpoint_keys():
    out = subprocess.run([pysph_f.sphf_path(), "--help"], capture_output=True, text=True).stdout
    assert "--restart RUN.h5" in out and "20 stopped by SIGINT" in out
    assert "checkpoint_every" in out and "checkpoint_wall" in out
