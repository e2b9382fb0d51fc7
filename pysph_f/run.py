"""Running a deck: in-process through the extension, or through the sphf executable."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

from . import _core
from .deck import Deck, DeckError, _text
from .results import Results


class RunError(RuntimeError):
    """The solver stopped with an error; the message says where and why."""


def _progress_line(step: int, t: float, t_end: float, rate: float, eta: float, width: int = 30) -> str:
    frac = min(max(t / t_end, 0.0), 1.0) if t_end > 0 else 1.0
    bar = "#" * int(round(frac * width))
    return (f"\r[{bar:<{width}}] {100 * frac:5.1f}%  step {step:7d}  t {t:.4e} s  "
            f"{rate:9.3e} particle-steps/s  ETA {eta:7.1f} s")


def run(deck: Deck | str | os.PathLike, threads: int = 0, output: str | os.PathLike | None = None,
        progress: bool = True, chunk_seconds: float = 0.5, stream=None) -> Results:
    """Run a deck in-process and return its results.

    deck: a :class:`Deck` or the path of a deck file. threads: OpenMP threads
    (0: the deck's ``&run threads``, else every core). output: the HDF5 file
    (default: the deck's ``&output path``). progress: draw a progress bar on
    stderr. The GIL is released while the solver works.
    """
    stream = stream if stream is not None else sys.stderr
    with tempfile.TemporaryDirectory() as tmp:
        if isinstance(deck, Deck):
            shown = str(deck.path) if deck.path else "<deck>"
            deck_path = Path(tmp) / "deck.nml"
            deck_path.write_text(deck.to_string())
        else:
            shown = str(deck)
            deck_path = Path(deck)
            if not deck_path.is_file():
                raise DeckError(f"{deck_path}: the deck file does not exist; expected the path of a namelist deck")
        status, message, n, _dim = _core.core_api.sim_open(str(deck_path), int(threads),
                                                           str(output) if output else "")
        if status != 0:
            text = _text(message).replace(str(deck_path), shown)
            raise DeckError(text) if status == 2 else RunError(text)
        tty = hasattr(stream, "isatty") and stream.isatty()
        try:
            wall0 = time.perf_counter()
            last_line = -1e9
            while True:
                status, message = _core.core_api.sim_advance(0, float(chunk_seconds))
                step, t, _dt, t_end, done, psteps, _err, _thr = _core.core_api.sim_status()
                if status != 0:
                    raise RunError(_text(message))
                wall = time.perf_counter() - wall0
                # a bar redrawn in place on a terminal; a line every 10 s in a log
                if progress and (tty or done or wall - last_line >= 10.0):
                    rate = psteps / max(wall, 1e-9)
                    eta = wall * (t_end - t) / t if t > 0 else float("nan")
                    line = _progress_line(step, t, t_end, rate, eta)
                    stream.write(line if tty else line.lstrip("\r") + "\n")
                    stream.flush()
                    last_line = wall
                if done:
                    break
        finally:
            _core.core_api.sim_close()
            if progress and tty:
                stream.write("\n")
    if output is None:
        d = deck if isinstance(deck, Deck) else Deck.load(deck)
        output = d.get("output", "path", default="run.h5")
    return Results(output)


def sphf_path() -> str:
    """The installed sphf executable (next to this Python, else on PATH)."""
    candidate = Path(sysconfig.get_path("scripts")) / "sphf"
    if candidate.is_file():
        return str(candidate)
    found = shutil.which("sphf")
    if found is None:
        raise RunError("sphf is not installed; expected it beside this Python (pip install .)")
    return found


def run_sphf(deck_path: str | os.PathLike, threads: int = 0, output: str | os.PathLike | None = None,
             quiet: bool = True, cwd: str | os.PathLike | None = None) -> subprocess.CompletedProcess:
    """Run the sphf executable on a deck file; raises nothing, returns the completed process."""
    cmd = [sphf_path()]
    if threads:
        cmd += ["--threads", str(threads)]
    if output:
        cmd += ["--output", str(output)]
    if quiet:
        cmd += ["--quiet"]
    cmd.append(str(deck_path))
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
