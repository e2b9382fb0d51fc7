"""Deck fuzzing: thousands of malformed and adversarial decks against the reader.

Every deck made here is broken on purpose (an unknown key or group, a value of
the wrong type, NaN or an infinity, a value out of range, an empty, overlapping
or stray region, a detonation point outside the explosive, a fixed dt far above
the stability limit, an absurd particle count or memory need, a string too
long, a key given twice, an unterminated group, binary garbage, an empty or
missing file). Each must be refused before step 0 with a message that names the
group and, where there is one, the key; none may crash, hang or run.

Two paths: the solver's reader in-process (``pysph_f._core.deck_check``, as
``Deck.check`` calls it) for the thousands, and ``sphf`` itself as a subprocess
for a sample (exit status 2, the key named on stderr, no output written).
The in-process checks run in a worker process, so that a Fortran runtime error
or a segfault inside the extension, which would kill the Python process, is
caught and reported with the deck that caused it, and a hang is caught by a
timeout.

The default suite runs a fixed (derandomised) sample in well under a minute;
``-m validation`` runs ten times as many examples.
"""
from __future__ import annotations

import json
import math
import os
import re
import select
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import pysph_f
from pysph_f import Deck, DeckError

# ---------------------------------------------------------------- the worker

WORKER = r"""
import json, sys
from pysph_f import _core
for line in sys.stdin:
    path = line.rstrip("\n")
    status, message, n, mem, limit = _core.core_api.deck_check(path)
    text = message.decode("utf-8", "replace").rstrip("\x00 ").strip()
    sys.stdout.write(json.dumps([int(status), text, float(n), float(mem), float(limit)]) + "\n")
    sys.stdout.flush()
"""

#: seconds a single deck check may take before it counts as a hang
CHECK_TIMEOUT = 20.0


class ReaderWorker:
    """A Python process that checks decks with the extension, one per request.

    It survives every deck or the test fails naming the deck that killed it.
    """

    def __init__(self, workdir: Path):
        self.workdir = workdir
        self.proc: subprocess.Popen | None = None
        self.checked = 0

    def start(self) -> None:
        self.proc = subprocess.Popen([sys.executable, "-c", WORKER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, cwd=self.workdir, text=True, bufsize=1)

    def check(self, path: Path) -> tuple[int, str, float, float, float]:
        if self.proc is None or self.proc.poll() is not None:
            self.start()
        assert "\n" not in str(path)
        self.proc.stdin.write(f"{path}\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], CHECK_TIMEOUT)
        if not ready:
            self.proc.kill()
            self.proc.wait()
            self.proc = None
            pytest.fail(f"the reader hung (> {CHECK_TIMEOUT} s) on {path}:\n{_show(path)}")
        line = self.proc.stdout.readline()
        if not line:
            code = self.proc.wait()
            err = self.proc.stderr.read()
            self.proc = None
            pytest.fail(f"the reader crashed the Python process (exit {code}) on {path}:\n{_show(path)}\n"
                        f"stderr: {err[-2000:]}")
        self.checked += 1
        STATS["in-process checks"] = STATS.get("in-process checks", 0) + 1
        status, message, n, mem, limit = json.loads(line)
        return status, message, n, mem, limit

    def close(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=10)


def _show(path: Path) -> str:
    try:
        return repr(Path(path).read_bytes()[:3000])
    except OSError as exc:
        return f"<{exc}>"


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def reader(fuzz_dir):
    worker = ReaderWorker(fuzz_dir)
    worker.start()
    yield worker
    worker.close()


#: counts reported at the end of the module (pytest -s shows them)
STATS: dict[str, float] = {}

# ---------------------------------------------------------------- decks as data


@dataclass
class Group:
    name: str
    keys: list[tuple[str, str]] = field(default_factory=list)   # (key, value text as written)

    def get(self, key: str) -> str | None:
        for k, v in self.keys:
            if k == key:
                return v
        return None

    def set(self, key: str, value: str) -> None:
        for i, (k, _) in enumerate(self.keys):
            if k == key:
                self.keys[i] = (key, value)
                return
        self.keys.append((key, value))


@dataclass
class DeckModel:
    """A deck as groups of key = value text; rendered in one of a few layouts."""
    dim: int
    groups: list[Group]
    layout: int = 0

    def find(self, name: str, index: int = 0) -> Group:
        return [g for g in self.groups if g.name == name][index]

    def count(self, name: str) -> int:
        return sum(g.name == name for g in self.groups)

    def render(self) -> str:
        out = ["! made by the deck fuzzer"]
        for g in self.groups:
            if self.layout in (0, 3):  # one key a line, as f90nml writes (3: with CRLF line ends)
                out.append(f"&{g.name}")
                out += [f"    {k} = {v}" for k, v in g.keys]
                out.append("/")
            elif self.layout == 1:    # one group a line, commas
                out.append(f"&{g.name} " + ", ".join(f"{k} = {v}" for k, v in g.keys) + " /")
            else:                     # upper case names, blanks only, &end, comments
                out.append(f"&{g.name.upper()}  ! group")
                out += [f"  {k.upper()}={v}   ! {k}" for k, v in g.keys]
                out.append("&END")
            out.append("")
        return ("\r\n" if self.layout == 3 else "\n").join(out) + "\n"


def vec(values) -> str:
    return " ".join(repr(float(v)) for v in values)


@st.composite
def valid_decks(draw) -> DeckModel:
    """Small valid decks: 1 to 3 gas regions along x, maybe a C4 charge and its detonation."""
    dim = draw(st.integers(1, 3))
    run = Group("run", [("dim", str(dim)), ("t_end", repr(draw(st.sampled_from([1e-3, 0.01, 0.2]))))])
    if draw(st.booleans()):
        run.set("cfl", repr(draw(st.sampled_from([0.1, 0.2, 0.5]))))
    if draw(st.booleans()):
        run.set("threads", "1")
    if draw(st.booleans()):
        run.set("title", "'fuzz base deck'")
    if draw(st.booleans()):
        run.set("memory_limit", draw(st.sampled_from(["0", "1e12"])))
    nregion = draw(st.integers(1, 3))
    explosive = draw(st.booleans())
    periodic = draw(st.booleans()) and not explosive
    if periodic:
        run.set("periodic", "T")
        run.set("domain_lo", vec([-1.5] + [-2.0] * (dim - 1)))
        run.set("domain_hi", vec([1.0 * nregion + 1.5] + [3.0] * (dim - 1)))
    groups = [run, Group("output", [("path", "'fuzz.h5'"), ("progress", "0")])]
    if draw(st.booleans()):
        groups.append(Group("numerics", [("alpha", "1.0"), ("beta", "2.0"),
                                         ("kgc", draw(st.sampled_from(["T", "F", ".true."])))]))
    groups.append(Group("material", [("name", "'gas'"), ("model", "'ideal_gas'"),
                                     ("gamma", repr(draw(st.sampled_from([1.4, 5 / 3, 1.2]))))]))
    for r in range(nregion):
        lo = [1.0 * r] + [0.0] * (dim - 1)
        hi = [1.0 * r + 0.5] + [0.5] * (dim - 1)
        reg = Group("region", [("lo", vec(lo)), ("hi", vec(hi)), ("material", "'gas'"),
                               ("spacing", repr(draw(st.sampled_from([0.1, 0.125, 0.25])))),
                               ("rho", repr(draw(st.sampled_from([1.0, 0.125, 1000.0]))))])
        if draw(st.booleans()):
            reg.set("p", repr(draw(st.sampled_from([1.0, 0.1, 1e5]))))
        else:
            reg.set("e", repr(draw(st.sampled_from([2.5, 1e3]))))
        if draw(st.booleans()):
            reg.set("v", vec([0.0] * dim))
        if draw(st.booleans()):
            reg.set("h_factor", repr(draw(st.sampled_from([1.2, 1.5, 2.0]))))
        groups.append(reg)
    if explosive:
        groups.append(Group("material", [("name", "'C4'"), ("model", "'jwl'")]))
        lo = [1.0 * nregion] + [0.0] * (dim - 1)
        hi = [1.0 * nregion + 0.5] + [0.5] * (dim - 1)
        groups.append(Group("region", [("lo", vec(lo)), ("hi", vec(hi)), ("material", "'C4'"),
                                       ("spacing", "0.125")]))
        centre = [(a + b) / 2 for a, b in zip(lo, hi)]
        det = Group("detonation", [("points", vec(centre))])
        if draw(st.booleans()):
            det.set("beta_burn", "T")
        groups.append(det)
    return DeckModel(dim, groups, layout=draw(st.integers(0, 3)))


# ---------------------------------------------------------------- mutations

# Every key of the reader's table with its kind, as sphf --help documents it.
KEYS = {(g, k): kind for g, body in re.findall(r"^&(\w+)\n((?:  .*\n?)*)", pysph_f.deck_help(), flags=re.M)
        for k, kind in (line.split()[:2] for line in body.splitlines() if line.strip())}

NON_FINITE = ["nan", "NaN", "+inf", "-inf", "Inf", "-Infinity", "+Infinity", "1e999", "-1e400"]
NOT_AN_INTEGER = ["1.5", "2.0", "'three'", ".true.", "abc", "1e3", "0x10", "(1,2)", "3..", "--2", "99999999999999"]
NOT_A_REAL = ["'x'", ".true.", "abc", "1.0.0", "0x1p3", "(1,2)", "1e", "--1", "1.2.3e4", "T", "#"]
NOT_A_LOGICAL = ["2", "'yes'", "1.5", "(T)", "*", "yes", "x", "#"]
#: (group, key) -> values out of its documented range
OUT_OF_RANGE = {
    ("run", "dim"): ["0", "4", "-1", "2147483647"],
    ("run", "t_end"): ["0", "-1", "-1e-30"],
    ("run", "dt"): ["-1e-6", "-1"],
    ("run", "cfl"): ["0", "-0.2", "1.5", "1e30"],
    ("run", "threads"): ["-1", "1025", "-2147483647"],
    ("run", "max_steps"): ["-1", "-2147483647"],
    ("run", "memory_limit"): ["-1", "-1e30"],
    ("output", "interval"): ["-1", "-1e-9"],
    ("output", "diag_every"): ["0", "-3"],
    ("output", "progress"): ["-1"],
    ("output", "checkpoint_every"): ["-1", "-2147483647"],
    ("output", "checkpoint_wall"): ["-1", "-1e-9"],
    ("numerics", "alpha"): ["-1", "101", "1e300"],
    ("numerics", "beta"): ["-0.1", "1000"],
    ("numerics", "eps_phi"): ["0", "-1", "2"],
    ("numerics", "h_max"): ["-1"],
    ("numerics", "ratio_threshold"): ["0.5", "-10", "0"],
    ("numerics", "kgc_det_min"): ["0", "1", "-0.5", "7"],
    ("numerics", "wake_speed"): ["0", "-1e-3"],
    ("numerics", "sort_every"): ["0", "-1", "-2147483647"],
    ("material", "gamma"): ["1", "0.9", "0", "-1.4", "100", "1e300"],
    ("material", "rho0"): ["0", "-1", "-1e-300"],
    ("region", "spacing"): ["0", "-0.01", "-1e300"],
    ("region", "rho"): ["0", "-1", "-1e-300"],
    ("region", "p"): ["-1", "-1e5"],
    ("region", "e"): ["-1", "-2.5"],
    ("region", "h_factor"): ["0", "-1.5", "0.4", "4.5", "1e10"],
    ("region", "jitter"): ["-0.1", "0.5", "0.9", "1e10"],
}
#: explosive-only keys, out of range on the C4 material and the detonation
OUT_OF_RANGE_JWL = {
    ("material", "a"): ["-1"], ("material", "b"): ["-1e10"], ("material", "r1"): ["0", "-4.5"],
    ("material", "r2"): ["0", "-1"], ("material", "w"): ["0", "-0.25", "10", "11"],
    ("material", "e0"): ["-1"], ("material", "d"): ["0", "-8193"], ("material", "rho0"): ["0", "-1601"],
    ("detonation", "time"): ["-1e-6"], ("detonation", "velocity"): ["-1"],
    ("detonation", "ramp"): ["-1", "21", "1e9"],
}
BAD_WORDS = {
    ("numerics", "continuity"): ["'sometimes'", "'Standardd'", "''"],
    ("numerics", "initial_density"): ["'guess'", "''"],
    ("material", "model"): ["'unobtainium'", "''", "'ideal gas'"],
    ("material", "name"): ["''"],
    ("region", "material"): ["'air'", "''", "'gass'"],
    ("region", "shape"): ["'sphere'", "''"],
    ("output", "path"): ["''"],
    ("detonation", "shape"): ["'line'", "''"],
    ("numerics", "wall_stress"): ["'reflect'", "''"],
    ("numerics", "momentum_form"): ["'monaghan'", "''"],
    ("numerics", "energy_form"): ["'symmetric'", "''"],
    ("region", "wall"): ["'sideways'", "''"],
    ("region", "stress"): ["'lithostatic'", "''"],
}
#: the reader's buffer for each string key
STRING_CAPACITY = {("run", "title"): 128, ("output", "path"): 512, ("numerics", "continuity"): 16,
                   ("numerics", "initial_density"): 16, ("material", "name"): 32, ("material", "model"): 32,
                   ("material", "preset"): 32, ("region", "shape"): 16, ("region", "material"): 32,
                   ("detonation", "shape"): 16, ("numerics", "wall_stress"): 16, ("material", "dilatancy"): 16,
                   ("region", "wall"): 16, ("region", "stress"): 16, ("numerics", "modified_pairs"): 80,
                   ("numerics", "momentum_form"): 16, ("numerics", "energy_form"): 16,
                   ("numerics", "wall_contact"): 16}


@dataclass
class Case:
    """A broken deck and what its message must name."""
    what: str
    text: bytes | None                   # None: no file at all
    group: str | None                    # '&group' the message must name (None: no group applies)
    keys: tuple[str, ...] = ()           # one of these keys must be named
    path_kind: str = "file"              # 'file', 'missing' or 'directory'


def _group_for(model: DeckModel, group: str, key: str) -> Group | None:
    """The occurrence of `group` a key mutation goes into (the gas material and regions first)."""
    for g in model.groups:
        if g.name != group:
            continue
        if group == "material" and key in ("a", "b", "r1", "r2", "w", "e0", "d") and g.get("model") != "'jwl'":
            continue
        if group == "material" and key == "gamma" and g.get("model") == "'jwl'":
            continue
        return g
    return None


def _ensure(model: DeckModel, group: str) -> Group:
    for g in model.groups:
        if g.name == group:
            return g
    g = Group(group)
    model.groups.insert(1, g)
    return g


VECTOR_KEYS = {"lo", "hi", "v", "domain_lo", "domain_hi", "points", "normal"}
GROUP_START = re.compile(r"^&(?!end\b)(\w+)", flags=re.M | re.I)


def value_targets(m: DeckModel, kind: str) -> list[tuple[str, str]]:
    """The keys of deck m that a value mutation of this kind can break."""
    if kind == "out_of_range":
        table = dict(OUT_OF_RANGE)
        if m.count("detonation"):
            table.update(OUT_OF_RANGE_JWL)
        return list(table)
    targets = [(g, k) for (g, k), t in KEYS.items()
               if _group_for(m, g, k) is not None or g in ("output", "numerics")]
    if kind == "non_finite":
        return [(g, k) for g, k in targets if KEYS[(g, k)].startswith("real")]
    return [(g, k) for g, k in targets if not KEYS[(g, k)].startswith("string")]


def bad_values(kind: str, group: str, key: str) -> list[str]:
    if kind == "out_of_range":
        return {**OUT_OF_RANGE, **OUT_OF_RANGE_JWL}[(group, key)]
    if kind == "non_finite":
        return NON_FINITE
    t = KEYS[(group, key)]
    if t.startswith("integer"):
        return NOT_AN_INTEGER
    if t.startswith("logical"):
        return NOT_A_LOGICAL
    return NOT_A_REAL


def set_bad(m: DeckModel, kind: str, group: str, key: str, value: str, component: int = 0) -> Case:
    """Deck m with `group key = value` (a vector key: in one component), and what must be named."""
    if key in VECTOR_KEYS:
        parts = ["0.25"] * m.dim
        parts[component % m.dim] = value
        value = " ".join(parts)
    explosives = [g for g in m.groups if g.name == "material" and g.get("model") == "'jwl'"]
    if kind == "out_of_range" and (group, key) in OUT_OF_RANGE_JWL and group == "material" and explosives:
        g = explosives[0]
    else:
        g = _group_for(m, group, key) or _ensure(m, group)
    if group == "region" and key in ("p", "e"):
        g.keys = [(k, v) for k, v in g.keys if k not in ("p", "e")]
    g.set(key, value)
    return Case(f"{kind} {group}.{key} = {value}", m.render().encode(), group, (key,))


def full_deck(dim: int, plane: bool = False, layout: int = 0) -> DeckModel:
    """A valid deck that sets a value for nearly every key: gas and C4 regions and a detonation."""
    lo, hi = [0.0] * dim, [0.5] * dim
    lo2, hi2 = [1.0] + [0.0] * (dim - 1), [1.5] + [0.5] * (dim - 1)
    groups = [
        Group("run", [("dim", str(dim)), ("t_end", "1e-4"), ("dt", "0"), ("cfl", "0.2"), ("threads", "1"),
                      ("seed", "3"), ("max_steps", "5"), ("periodic", "F"), ("domain_lo", vec([-1.0] * dim)),
                      ("domain_hi", vec([3.0] * dim)), ("title", "'full'"), ("memory_limit", "0")]),
        Group("output", [("path", "'fuzz.h5'"), ("interval", "1e-5"), ("diag_every", "1"), ("progress", "0"),
                         ("xdmf", "T")]),
        Group("numerics", [("alpha", "1"), ("beta", "2"), ("eps_phi", "0.1"), ("h_max", "0"),
                           ("continuity", "'auto'"), ("ratio_threshold", "10"), ("kgc", "F"),
                           ("kgc_det_min", "0.1"), ("initial_density", "'deck'")]),
        Group("material", [("name", "'gas'"), ("model", "'ideal_gas'"), ("rho0", "1.0"), ("gamma", "1.4")]),
        Group("material", [("name", "'hx'"), ("model", "'jwl'"), ("preset", "'C4'"), ("rho0", "1601"),
                           ("a", "6.098e11"), ("b", "1.3e10"), ("r1", "4.5"), ("r2", "1.4"), ("w", "0.25"),
                           ("e0", "5.621e6"), ("d", "8193")]),
        Group("region", [("shape", "'box'"), ("lo", vec(lo)), ("hi", vec(hi)), ("material", "'gas'"),
                         ("spacing", "0.125"), ("rho", "1.0"), ("p", "1e5"), ("v", vec([0.0] * dim)),
                         ("h_factor", "1.5"), ("jitter", "0.1")]),
        Group("region", [("lo", vec(lo2)), ("hi", vec(hi2)), ("material", "'hx'"), ("spacing", "0.125"),
                         ("e", "0")]),
        Group("detonation", [("shape", "'plane'" if plane else "'point'"),
                             ("points", vec([1.25] + [0.25] * (dim - 1))), ("time", "0"), ("velocity", "0"),
                             ("ramp", "0"), ("beta_burn", "F")] + ([("normal", vec([1.0] + [0.0] * (dim - 1)))]
                                                                   if plane else [])),
    ]
    return DeckModel(dim, groups, layout)


@st.composite
def broken_decks(draw) -> Case:
    base = draw(valid_decks())
    kind = draw(st.sampled_from([
        "wrong_type", "non_finite", "out_of_range", "wrong_type", "non_finite", "out_of_range",
        "unknown_key", "unknown_group", "wrong_type", "non_finite", "out_of_range", "bad_word", "empty_region",
        "overlap", "outside_domain", "stray_detonation", "dt_too_big", "too_many_particles", "string_too_long",
        "duplicate_key", "unterminated", "garbage", "truncated", "missing_required", "beyond_dim",
        "foreign_key", "text_between_groups", "whole_file", "too_many_steps", "h_max_small", "too_many_frames",
        "points_beyond", "subscript_twice", "repeat_count"]))
    m = base
    if kind == "unknown_key":
        g = draw(st.sampled_from(m.groups))
        key = draw(st.sampled_from(["colour", "spacingg", "dims", "t_stop", "x", "gamma2", "Density", "lo_"]))
        g.keys.insert(draw(st.integers(0, len(g.keys))), (key, "1"))
        return Case(kind, m.render().encode(), g.name, (key.lower(),))
    if kind == "unknown_group":
        name = draw(st.sampled_from(["rn", "materials", "regions", "soil", "output2", "end_", "x"]))
        m.groups.insert(draw(st.integers(0, len(m.groups))), Group(name, [("dim", "1")]))
        return Case(kind, m.render().encode(), name)
    if kind in ("wrong_type", "non_finite", "out_of_range"):
        choices = sorted(value_targets(m, kind))
        group, key = draw(st.sampled_from(choices))
        value = draw(st.sampled_from(bad_values(kind, group, key)))
        return set_bad(m, kind, group, key, value, draw(st.integers(0, m.dim - 1)))
    if kind == "bad_word":
        choices = sorted(k for k in BAD_WORDS if k[0] != "detonation" or m.count("detonation"))
        group, key = draw(st.sampled_from(choices))
        value = draw(st.sampled_from(BAD_WORDS[(group, key)]))
        g = _group_for(m, group, key) or _ensure(m, group)
        g.set(key, value)
        return Case(f"{kind} {group}.{key} = {value}", m.render().encode(), group, (key,))
    if kind == "empty_region":
        r = draw(st.integers(0, m.count("region") - 1))
        g = m.find("region", r)
        lo = [float(x) for x in g.get("lo").split()]
        hi = [float(x) for x in g.get("hi").split()]
        a = draw(st.integers(0, m.dim - 1))
        how = draw(st.sampled_from(["equal", "reversed"]))
        hi[a] = lo[a] if how == "equal" else lo[a] - 0.25
        g.set("hi", vec(hi))
        return Case(kind, m.render().encode(), "region", ("hi", "lo"))
    if kind == "overlap":
        g = m.find("region", 0)
        copy = Group("region", list(g.keys))
        lo = [float(x) for x in g.get("lo").split()]
        shift = draw(st.sampled_from([0.0, 0.25, -0.25, 0.49]))
        copy.set("lo", vec([lo[0] + shift] + lo[1:]))
        copy.set("hi", vec([lo[0] + shift + 0.5] + [float(x) for x in g.get("hi").split()][1:]))
        m.groups.insert(draw(st.integers(1, len(m.groups))), copy)
        return Case(kind, m.render().encode(), "region", ("lo", "hi"))
    if kind == "outside_domain":
        run = m.find("run")
        run.set("domain_lo", vec([-0.5] + [-1.0] * (m.dim - 1)))
        run.set("domain_hi", vec([draw(st.sampled_from([0.3, 0.45]))] + [2.0] * (m.dim - 1)))
        return Case(kind, m.render().encode(), "region", ("lo", "hi"))
    if kind == "stray_detonation":
        if not m.count("detonation"):
            m = draw(valid_decks().filter(lambda d: d.count("detonation") > 0))
        g = m.find("detonation")
        where = draw(st.sampled_from([[0.25], [-5.0], [1e6], [0.99]]))
        g.set("points", vec(where * m.dim))
        return Case(kind, m.render().encode(), "detonation", ("points",))
    if kind == "dt_too_big":
        run = m.find("run")
        run.set("t_end", "1.0")
        run.set("dt", draw(st.sampled_from(["0.5", "0.9", "1.0", "0.2"])))
        for g in m.groups:
            if g.name == "region" and g.get("material") == "'gas'":
                g.keys = [(k, v) for k, v in g.keys if k not in ("p", "e")]
                g.set("p", "1e5")
        return Case(kind, m.render().encode(), "run", ("dt",))
    if kind == "too_many_particles":
        r = draw(st.integers(0, m.count("region") - 1))
        g = m.find("region", r)
        # 1e12 particles and other absurd counts (refused whatever the memory), or a count the
        # memory limit refuses: 2.5e8 particles need some 80 GB, more than the 1 GB allowed
        g.set("spacing", draw(st.sampled_from(["1e-12", "1e-9", "1e-6", "5e-7", "1e-300", "4.9e-324"]))
              if m.dim > 1 else draw(st.sampled_from(["1e-12", "1e-10", "2e-9", "1e-300", "4.9e-324"])))
        if g.get("spacing") == "2e-9":
            m.find("run").set("memory_limit", draw(st.sampled_from(["1e9", "1e10"])))
        return Case(kind, m.render().encode(), "region", ("spacing",))
    if kind == "string_too_long":
        choices = sorted(k for k in STRING_CAPACITY if k[0] != "detonation" or m.count("detonation"))
        group, key = draw(st.sampled_from(choices))
        cap = STRING_CAPACITY[(group, key)]
        length = draw(st.sampled_from([cap + 1, cap + 7, 2 * cap, 5000]))
        quote = draw(st.sampled_from(["'", '"']))
        g = _group_for(m, group, key) or _ensure(m, group)
        g.set(key, quote + "a" * length + quote)
        return Case(f"{kind} {group}.{key} ({length})", m.render().encode(), group, (key,))
    if kind == "duplicate_key":
        g = draw(st.sampled_from([g for g in m.groups if g.keys]))
        k, v = draw(st.sampled_from(g.keys))
        g.keys.insert(draw(st.integers(0, len(g.keys))), (k, v))
        return Case(kind, m.render().encode(), g.name, (k,))
    if kind == "unterminated":
        m.layout = draw(st.sampled_from([0, 1]))
        text = m.render()
        ends = [i for i, ch in enumerate(text) if ch == "/"]
        i = draw(st.sampled_from(ends))
        text = text[:i] + text[i + 1:]
        # the group whose '/' went missing
        name = re.findall(r"&(\w+)", text[:i])[-1]
        return Case(kind, text.encode(), name)
    if kind == "garbage":
        # binary garbage between groups (inside a group it is the random-edit test's business)
        text = m.render()
        starts = [mm.start() for mm in re.finditer(r"^&(?!end\b)", text, flags=re.M | re.I)]
        k = draw(st.integers(0, len(starts) - 1))
        blob = draw(st.binary(min_size=1, max_size=64).filter(
            lambda b: b.lstrip(b" \t\r\n\x0c")[:1] not in (b"", b"!", b"&", b"$")))
        before = GROUP_START.findall(text[:starts[k]])
        return Case(kind, text[:starts[k]].encode() + blob + b"\n" + text[starts[k]:].encode(),
                    before[-1].lower() if before else None)
    if kind == "truncated":
        # cut inside the last group: what is left of it is not closed
        text = m.render()
        last = text.rindex("/") if m.layout != 2 else text.rindex("&END")
        start = [mm.start() for mm in GROUP_START.finditer(text)][-1]
        at = draw(st.integers(start + 1, last))
        name = GROUP_START.findall(text)[-1]
        return Case(kind, text[:at].encode(), name.lower() if at > start + len(name) + 1 else None)
    if kind == "missing_required":
        group, key = draw(st.sampled_from([("run", "dim"), ("run", "t_end"), ("material", "name"),
                                           ("material", "model"), ("region", "lo"), ("region", "hi"),
                                           ("region", "material"), ("region", "spacing"), ("material", "gamma")]))
        g = _group_for(m, group, key)
        g.keys = [(k, v) for k, v in g.keys if k != key]
        return Case(f"{kind} {group}.{key}", m.render().encode(), group, (key,))
    if kind == "beyond_dim":
        if m.dim == 3:
            m = draw(valid_decks().filter(lambda d: d.dim < 3))
        key = draw(st.sampled_from(["lo", "hi", "v"]))
        g = m.find("region", 0)
        g.set(key, vec([0.0] * m.dim + [0.5] * draw(st.integers(1, 3 - m.dim))))
        return Case(f"{kind} {key}", m.render().encode(), "region", (key,))
    if kind == "foreign_key":
        g = _group_for(m, "material", "gamma")
        key = draw(st.sampled_from(["a", "b", "r1", "r2", "w", "e0", "d", "preset"]))
        g.set(key, "'C4'" if key == "preset" else "1.0")
        return Case(f"{kind} {key}", m.render().encode(), "material", (key,))
    if kind == "text_between_groups":
        text = m.render()
        starts = [mm.start() for mm in re.finditer(r"^&(?!end\b)", text, flags=re.M | re.I)][1:]
        at = draw(st.sampled_from(starts))
        stray = draw(st.sampled_from(["cfl = 0.5 /\n", "dim = 2\n", "run dim = 1 /\n", "x\n", "'quoted'\n",
                                      "/ \n"]))
        name = GROUP_START.findall(text[:at])[-1].lower()
        return Case(kind, (text[:at] + stray + text[at:]).encode(), name)
    if kind == "too_many_steps":
        run = m.find("run")
        if draw(st.booleans()):
            run.set("dt", draw(st.sampled_from(["1e-300", "1e-15", "4.9e-324"])))
            return Case(kind, m.render().encode(), "run", ("dt",))
        run.set("t_end", draw(st.sampled_from(["1e10", "1e300", "1e30"])))
        return Case(kind, m.render().encode(), "run", ("t_end",))
    if kind == "h_max_small":
        _ensure(m, "numerics").set("h_max", draw(st.sampled_from(["1e-300", "1e-3", "0.1"])))
        return Case(kind, m.render().encode(), "numerics", ("h_max",))
    if kind == "too_many_frames":
        out = m.find("output")
        out.set("interval", draw(st.sampled_from(["1e-300", "1e-12", "4.9e-324"])))
        return Case(kind, m.render().encode(), "output", ("interval",))
    if kind == "points_beyond":
        if not m.count("detonation"):
            m = draw(valid_decks().filter(lambda d: d.count("detonation") > 0))
        g = m.find("detonation")
        first = g.get("points")
        if draw(st.booleans()):      # more than 16 points
            g.set("points", " ".join([first] * draw(st.integers(17, max(17, 48 // m.dim)))))
        else:                        # a gap: point 1, then point 3 by subscript
            g.set("points(1:%d,1)" % m.dim, first)
            g.keys = [(k, v) for k, v in g.keys if k != "points"]
            g.set("points(1:%d,3)" % m.dim, first)
        return Case(kind, m.render().encode(), "detonation", ("points",))
    if kind == "subscript_twice":
        g = m.find("region", 0)
        g.set("lo(1)", "0.0")
        g.keys.append(("lo(1)", "0.1"))
        return Case(kind, m.render().encode(), "region", ("lo",))
    if kind == "repeat_count":
        g = m.find("region", 0)
        g.set("lo", draw(st.sampled_from(["1000000000*0.0", "4*0.0", "99999999999999999999*1", "0*1", "-1*0",
                                           "2**0"])))
        return Case(kind, m.render().encode(), "region", ("lo",))
    # whole_file
    what = draw(st.sampled_from(["empty", "blanks", "binary", "missing", "directory", "only_comments",
                                 "no_run", "no_material", "no_region", "two_runs", "huge"]))
    if what == "huge":
        return Case(what, m.render().encode() + b"!" + b"x" * (16 * 1024 * 1024) + b"\n", None)
    if what == "empty":
        return Case(what, b"", "run")
    if what == "blanks":
        return Case(what, b" \n\t\n\r\n", "run")
    if what == "binary":
        return Case(what, draw(st.binary(min_size=1, max_size=400)), None)
    if what == "missing":
        return Case(what, None, None, path_kind="missing")
    if what == "directory":
        return Case(what, None, None, path_kind="directory")
    if what == "only_comments":
        return Case(what, b"! &run dim = 1, t_end = 1 /\n! nothing else\n", "run")
    name = {"no_run": "run", "no_material": "material", "no_region": "region"}.get(what)
    if name:
        m.groups = [g for g in m.groups if g.name != name and (name != "material" or g.name != "detonation")]
        return Case(what, m.render().encode(), name)
    m.groups.insert(0, Group("run", list(m.find("run").keys)))
    return Case(what, m.render().encode(), "run")


# ---------------------------------------------------------------- the checks


def _key_named(message: str, key: str) -> bool:
    """The key appears as a key ('key:', 'key =', 'lo/hi', "'key'") in the message."""
    return re.search(rf"(?<![\w]){re.escape(key)}(?=:| =|,|/|')|(?<=/){re.escape(key)}(?=:)|'{re.escape(key)}'",
                     message, flags=re.I) is not None


def _write(case: Case, where: Path, n: int) -> Path:
    if case.path_kind == "missing":
        return where / f"no_such_deck_{n}.nml"
    if case.path_kind == "directory":
        d = where / f"a_directory_{n}.nml"
        d.mkdir(exist_ok=True)
        return d
    path = where / f"deck_{n}.nml"
    path.write_bytes(case.text)
    return path


def _assert_refused(case: Case, path: Path, status: int, message: str) -> None:
    shown = f"{case.what}: {_show(path)}\nmessage: {message!r}"
    assert status != 0, f"a broken deck was accepted ({case.what}):\n{shown}"
    assert message.startswith(str(path)), shown
    assert "expected" in message, shown
    if case.group is not None:
        # the group the message is about comes first: 'DECK: &group #k (line n): key: ...'
        subject = message[len(str(path)) + 2:]
        assert re.match(rf"&{case.group}\b", subject, flags=re.I), f"the message is not about &{case.group}:\n{shown}"
    if case.keys:
        assert any(_key_named(message, k) for k in case.keys), f"the message names none of {case.keys}:\n{shown}"


COUNTER = iter(range(10**9))

FAST = settings(max_examples=2500, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                       HealthCheck.function_scoped_fixture])
LARGE = settings(FAST, max_examples=25000)


#: a valid deck read after every broken one: a failed read must leave nothing behind
#: (gfortran 12 kept the state of a failed internal namelist read for the next read,
#: which then assigned nothing and reported success)
AFTER_DECK = full_deck(3, layout=1).render()


def _in_process(case: Case, reader: ReaderWorker, where: Path) -> None:
    path = _write(case, where, next(COUNTER))
    status, message, *_ = reader.check(path)
    after = where / "after.nml"
    if not after.exists():
        after.write_text(AFTER_DECK)
    assert reader.check(after)[:3] == (0, "", 128.0), f"a valid deck read wrong after {case.what}"
    event(case.what.split()[0])
    if os.environ.get("PYSPH_F_FUZZ_LOG"):
        with open(os.environ["PYSPH_F_FUZZ_LOG"], "a") as log:
            log.write(json.dumps([case.what, message.replace(str(path), "DECK")]) + "\n")
    _assert_refused(case, path, status, message)
    if case.path_kind == "file":
        path.unlink()


@FAST
@given(case=broken_decks())
def test_fuzz_reader_refuses_every_broken_deck(case, reader, fuzz_dir):
    _in_process(case, reader, fuzz_dir)


@pytest.mark.validation
@LARGE
@given(case=broken_decks())
def test_fuzz_reader_refuses_every_broken_deck_large(case, reader, fuzz_dir):
    _in_process(case, reader, fuzz_dir)


def test_every_string_key_has_a_known_capacity():
    """The pre-scan refuses strings longer than the reader's buffers (string_capacity in
    sph_deck.f90); a string key added to the table needs its capacity there and here."""
    strings = {k for k, kind in KEYS.items() if kind.startswith("string")}
    assert strings == set(STRING_CAPACITY), strings ^ set(STRING_CAPACITY)


@pytest.mark.parametrize("dim, plane", [(1, False), (2, False), (3, False), (3, True)])
def test_every_key_with_every_bad_value(dim, plane, reader, fuzz_dir):
    """The exhaustive sweep: each key of the table, each wrong type, non-finite and out-of-range
    value of it, on a deck that uses every group (the random decks above explore around it)."""
    path = _write(Case("full", full_deck(dim, plane).render().encode(), None), fuzz_dir, next(COUNTER))
    status, message, *_ = reader.check(path)
    assert status == 0, message
    failures, count = [], 0
    after = fuzz_dir / "after.nml"
    after.write_text(AFTER_DECK)
    for kind in ("wrong_type", "non_finite", "out_of_range"):
        for group, key in sorted(value_targets(full_deck(dim, plane), kind)):
            for value in bad_values(kind, group, key):
                for component in sorted({0, dim - 1}) if key in VECTOR_KEYS else [0]:
                    case = set_bad(full_deck(dim, plane, layout=count % 3), kind, group, key, value, component)
                    path = _write(case, fuzz_dir, next(COUNTER))
                    status, message, *_ = reader.check(path)
                    count += 1
                    try:
                        _assert_refused(case, path, status, message)
                    except AssertionError as exc:
                        failures.append(str(exc).splitlines()[0] + f" [{case.what}] -> {message!r}")
                    path.unlink()
                    if reader.check(after)[:3] != (0, "", 128.0):
                        failures.append(f"a valid deck read wrong after [{case.what}]")
    STATS[f"sweep decks dim {dim}{' plane' if plane else ''}"] = count
    assert not failures, f"{len(failures)} of {count} broken decks:\n" + "\n".join(failures[:40])


@settings(FAST, max_examples=300)
@given(deck=valid_decks())
def test_fuzz_base_decks_are_valid(deck, reader, fuzz_dir):
    """The decks the mutations start from pass, so each mutation is what breaks its deck."""
    path = _write(Case("valid", deck.render().encode(), None), fuzz_dir, next(COUNTER))
    status, message, n, mem, limit = reader.check(path)
    assert status == 0, f"{deck.render()}\n{message}"
    assert n > 0 and mem > 0


@settings(FAST, max_examples=1500)
@given(deck=valid_decks(), data=st.data())
def test_fuzz_random_edits_never_crash_or_hang(deck, data, reader, fuzz_dir):
    """Arbitrary byte edits of a valid deck: the reader either accepts the deck or names what is wrong."""
    _random_edits(deck, data, reader, fuzz_dir)


@pytest.mark.validation
@settings(FAST, max_examples=15000)
@given(deck=valid_decks(), data=st.data())
def test_fuzz_random_edits_never_crash_or_hang_large(deck, data, reader, fuzz_dir):
    _random_edits(deck, data, reader, fuzz_dir)


def _random_edits(deck, data, reader, fuzz_dir) -> None:
    text = bytearray(deck.render().encode())
    for _ in range(data.draw(st.integers(1, 4))):
        op = data.draw(st.sampled_from(["flip", "insert", "delete", "replace_value"]))
        at = data.draw(st.integers(0, max(len(text) - 1, 0)))
        if op == "flip" and text:
            text[at] = data.draw(st.integers(0, 255))
        elif op == "insert":
            text[at:at] = data.draw(st.binary(min_size=1, max_size=8))
        elif op == "delete" and text:
            del text[at:at + data.draw(st.integers(1, 8))]
        else:
            text = bytearray(re.sub(rb"= [^\n,/]*", lambda mm: b"= " + data.draw(
                st.text(alphabet=st.characters(codec="ascii"), max_size=12)).encode(), bytes(text), count=1))
    path = _write(Case("edit", bytes(text), None), fuzz_dir, next(COUNTER))
    status, message, *_ = reader.check(path)
    if status != 0:
        assert message.startswith(str(path)) and "expected" in message, message
    path.unlink()
    after = fuzz_dir / "after.nml"
    after.write_text(AFTER_DECK)
    assert reader.check(after)[:3] == (0, "", 128.0), "a valid deck read wrong after a random edit"


@settings(FAST, max_examples=150)
@given(case=broken_decks())
def test_fuzz_sphf_exits_2_and_names_the_key(case, fuzz_dir):
    """The executable: exit status 2 before step 0, the key on stderr, no output written."""
    _sphf_refuses(case, fuzz_dir)


@pytest.mark.validation
@settings(FAST, max_examples=1500)
@given(case=broken_decks())
def test_fuzz_sphf_exits_2_and_names_the_key_large(case, fuzz_dir):
    _sphf_refuses(case, fuzz_dir)


def _sphf_refuses(case: Case, fuzz_dir: Path) -> None:
    work = fuzz_dir / f"sphf_{next(COUNTER)}"
    work.mkdir()
    path = _write(case, work, 0)
    start = time.perf_counter()
    try:
        proc = subprocess.run([pysph_f.sphf_path(), "--threads", "1", str(path)], capture_output=True, text=True,
                              errors="replace", cwd=work, timeout=30)
    except subprocess.TimeoutExpired:
        pytest.fail(f"sphf hung on {case.what}: {_show(path)}")
    STATS["sphf seconds"] = STATS.get("sphf seconds", 0.0) + time.perf_counter() - start
    STATS["sphf runs"] = STATS.get("sphf runs", 0) + 1
    assert proc.returncode == 2, f"exit {proc.returncode} on {case.what}: {_show(path)}\n{proc.stderr[-2000:]}"
    assert "Backtrace" not in proc.stderr and "runtime error" not in proc.stderr.lower(), proc.stderr
    message = proc.stderr.strip()
    assert message.startswith("sphf: error: "), message
    _assert_refused(case, path, 1, message[len("sphf: error: "):])
    assert not (work / "fuzz.h5").exists(), "a refused deck must not start a run"


# ---------------------------------------------------------------- the Python API


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("group, key, index", [("run", "t_end", 0), ("region", "spacing", 0), ("region", "rho", 0),
                                               ("material", "gamma", 0), ("numerics", "alpha", 0),
                                               ("output", "interval", 0), ("run", "dt", 0), ("run", "cfl", 0)])
def test_deck_check_refuses_non_finite_python_values(group, key, index, value):
    """Deck.check (f90nml writes nan and inf literals): DeckError naming the group and key."""
    deck = Deck.from_dict({
        "run": {"dim": 1, "t_end": 0.01},
        "output": {"path": "x.h5", "interval": 0.001},
        "numerics": {"alpha": 1.0},
        "material": {"name": "gas", "model": "ideal_gas", "gamma": 1.4},
        "region": [{"lo": [0.0], "hi": [1.0], "material": "gas", "spacing": 0.01, "rho": 1.0, "p": 1.0}],
    })
    assert deck.check() == 100
    deck.set(group, key, value, index=index)
    with pytest.raises(DeckError) as err:
        deck.check()
    message = str(err.value)
    assert f"&{group}" in message and _key_named(message, key), message


@pytest.mark.parametrize("text", [
    b"",
    b"\x00\xff garbage",
    full_deck(1).render().encode() + b"!" + b"x" * (16 * 1024 * 1024 + 1),
    full_deck(2).render().replace("spacing = 0.125", "spacing = 1e-9", 1).encode(),
    full_deck(3).render().replace("kgc = F", "kgc = 2 /", 1).encode(),
], ids=["empty", "binary", "huge", "too_big", "bad_logical"])
def test_run_in_process_refuses_with_deck_error(text, workdir):
    """pysph_f.run (the extension's sim_open): a refused deck is a DeckError, whatever its message."""
    (workdir / "deck.nml").write_bytes(text)
    with pytest.raises(DeckError):
        pysph_f.run(workdir / "deck.nml", progress=False)
    assert not (workdir / "fuzz.h5").exists()


@pytest.fixture(scope="module", autouse=True)
def fuzz_statistics(request):
    """Not a test: after the module, prints what the fuzzing did (pytest -s to see it)."""
    yield
    if STATS:
        with request.config.pluginmanager.getplugin("capturemanager").global_and_fixture_disabled():
            print("\nfuzz:", ", ".join(f"{k} {v:.0f}" if isinstance(v, int) else f"{k} {v:.1f}"
                                        for k, v in STATS.items()))
