"""&run rest_fraction and rest_time: a run that stops once it has come to rest.

The scene is a small Drucker-Prager column (0.1 m by 0.05 m at 12.5 mm) that
settles between two plates, is let go at t = 0 and spreads on a no-slip floor,
so its kinetic energy rises to a peak and decays. The stop must come at the
first time the kinetic energy has stayed below the fraction of its peak for the
hold time, not earlier and not later; it must not change a single step before
it; and a restart inside the hold must stop at the same step."""
from __future__ import annotations

import h5py
import numpy as np
import pytest

import pysph_f
from pysph_f import _core
from pysph_f.sand import sand_collapse_deck

FRACTION = 1e-3
HOLD = 0.02      # s: several periods of the column's elastic ringing (a few ms)
T_END = 1.0      # s: the column is at rest well before


def _column(output: str, rest: bool = True, max_steps: int = 0) -> pysph_f.Deck:
    # without grain_separation, this small column comes to rest well before t_end; with it, it had not
    # come below 1e-3 of its peak by t_end (the stop is the subject here, not the rule)
    deck = sand_collapse_deck("drucker_prager", 0.0125, output=output, t_end=T_END, frames=20, threads=1,
                              width=0.1, height=0.05, grain_separation=0.0)
    if rest:
        deck.set("run", "rest_fraction", FRACTION)
        deck.set("run", "rest_time", HOLD)
    if max_steps:
        deck.set("run", "max_steps", max_steps)
    return deck


@pytest.fixture(scope="module")
def at_rest(tmp_path_factory):
    """The run that stops at rest, and its diagnostics."""
    path = tmp_path_factory.mktemp("rest") / "rest.h5"
    res = pysph_f.run(_column(str(path)), progress=False)
    return path, res


def test_stops_at_the_first_lasting_rest(at_rest):
    """It stops before t_end; from rest_since to the end every row is below the
    fraction of the peak, the row before rest_since is not, and the hold is one
    step more than rest_time at most. Every earlier dip below the fraction was
    shorter than the hold (so none of them should have stopped it)."""
    _, res = at_rest
    d = res.diagnostics
    t, ke = d["t"], d["kinetic"]
    peak = ke[t >= 0].max()
    assert res.attrs["kinetic_peak"] == peak
    since = res.attrs["rest_since"]
    assert 0 < since < t[-1] < T_END
    below = (ke < FRACTION * peak) & (t >= 0)
    held = t >= since
    assert below[held].all()
    first = np.flatnonzero(held)[0]
    assert not below[first - 1]
    assert HOLD <= t[-1] - since <= HOLD + d["dt"][-1] * 1.01
    # earlier dips (if any) lasted less than the hold
    runs = np.split(np.flatnonzero(below[:first]), np.flatnonzero(np.diff(np.flatnonzero(below[:first])) > 1) + 1)
    for r in runs:
        if len(r):
            assert t[r[-1] + 1] - t[r[0]] < HOLD
    # the run came to rest from a real collapse: its peak is far above the settled column's
    assert peak > 1e3 * ke[np.searchsorted(t, 0.0)]
    # the last frame is the stop
    assert res.frame(-1)["t"] == t[-1]


def test_the_stop_changes_no_step_before_it(at_rest, tmp_path):
    """The same deck without the stop, bounded to the same number of steps:
    every diagnostics row bitwise the same (the test only reads energies)."""
    _, res = at_rest
    steps = int(res.attrs["steps"])
    free = pysph_f.run(_column(str(tmp_path / "free.h5"), rest=False, max_steps=steps), progress=False)
    for column in ("t", "kinetic", "internal", "potential", "total", "wall_crossed"):
        assert np.array_equal(free.diagnostics[column], res.diagnostics[column]), column
    assert "rest_since" not in free.attrs
    assert free.attrs["kinetic_peak"] == res.attrs["kinetic_peak"]


def test_a_restart_inside_the_hold_stops_at_the_same_step(at_rest, tmp_path):
    """Stopped halfway through the hold (the checkpoint carries the peak and the
    time the hold began) and restarted: it stops at the same step, bitwise. A
    checkpoint without them would start the hold again and stop later."""
    path, res = at_rest
    d = res.diagnostics
    steps = int(res.attrs["steps"])
    mid = int(d["step"][np.searchsorted(d["t"], res.attrs["rest_since"] + HOLD / 2)])
    assert steps - mid > 10
    out = tmp_path / "restarted.h5"
    deck = _column(str(out))
    deck.save(tmp_path / "restarted.nml")
    status, message, *_ = _core.core_api.sim_open(str(tmp_path / "restarted.nml"), 1, "")
    assert status == 0, message
    try:
        status, message = _core.core_api.sim_advance(mid, 0.0)
        assert status == 0, message
        status, message, _ = _core.core_api.sim_checkpoint()
        assert status == 0, message
    finally:
        _core.core_api.sim_close()
    again = pysph_f.restart(str(out), progress=False)
    assert int(again.attrs["steps"]) == steps
    assert again.attrs["rest_since"] == res.attrs["rest_since"]
    assert np.array_equal(again.diagnostics["kinetic"], d["kinetic"])


@pytest.mark.parametrize("keys, expected", [
    ({"rest_fraction": 1e-4}, "rest_time: missing required value"),
    ({"rest_fraction": 1.0, "rest_time": 0.1}, "rest_fraction = 1"),
    ({"rest_fraction": -1e-4, "rest_time": 0.1}, "rest_fraction = -"),
    ({"rest_fraction": 1e-4, "rest_time": -1.0}, "rest_time = -1"),
])
def test_deck_refuses_a_bad_rest(keys, expected, tmp_path):
    deck = _column(str(tmp_path / "bad.h5"), rest=False)
    for key, value in keys.items():
        deck.set("run", key, value)
    with pytest.raises(pysph_f.DeckError, match=expected):
        pysph_f.run(deck, progress=False)
