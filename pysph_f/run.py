"""Running a deck: in-process through the extension, or through the sphf executable."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
from pathlib import Path

from . import _core
from .deck import Deck, DeckError, _text
from .results import Results


class RunError(RuntimeError):
    """The solver stopped with an error; the message says where and why."""


class RestartError(RunError):
    """A run cannot be restarted from the file given (missing, not the output of
    a pysph_f run, or no complete checkpoint in it)."""


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by KeyboardInterrupt (SIGINT) or SIGTERM, with a checkpoint
    written: ``pysph_f.restart(path)`` continues it. A KeyboardInterrupt, so
    ``except KeyboardInterrupt`` still catches it.

    path: the run's output; step, t: where the checkpoint stands (step -1 when
    no checkpoint could be written, checkpoint_error then says why); signal:
    'SIGINT' or 'SIGTERM'."""

    def __init__(self, message: str, path: str | None = None, step: int = -1, t: float = float("nan"),
                 signal_name: str = "SIGINT", checkpoint_error: str = ""):
        super().__init__(message)
        self.path = path
        self.step = step
        self.t = t
        self.signal = signal_name
        self.checkpoint_error = checkpoint_error


class _Terminated(KeyboardInterrupt):
    """Raised in the main thread by run()'s SIGTERM handler."""


def _raise_terminated(signum, frame):
    raise _Terminated("SIGTERM")


def _progress_line(step: int, t: float, t_end: float, rate: float, eta: float, width: int = 30) -> str:
    frac = min(max(t / t_end, 0.0), 1.0) if t_end > 0 else 1.0
    bar = "#" * int(round(frac * width))
    return (f"\r[{bar:<{width}}] {100 * frac:5.1f}%  step {step:7d}  t {t:.4e} s  "
            f"{rate:9.3e} particle-steps/s  ETA {eta:7.1f} s")


def run(deck: Deck | str | os.PathLike | None = None, threads: int = 0, output: str | os.PathLike | None = None,
        progress: bool = True, chunk_seconds: float = 0.5, stream=None,
        restart: str | os.PathLike | None = None) -> Results:
    """Run a deck in-process and return its results.

    deck: a :class:`Deck` or the path of a deck file. threads: OpenMP threads
    (0: the deck's ``&run threads``, else every core). output: the HDF5 file
    (default: the deck's ``&output path``). progress: draw a progress bar on
    stderr. The GIL is released while the solver works.

    restart: the output file of an earlier run, continued from its newest
    checkpoint into that same file (the frames and diagnostics rows written
    after the checkpoint are written again). The deck is then optional: without
    one the run's own (stored in the file) is used; a deck given must agree with
    it but for the keys a restart may change (``sphf --help``), else
    :class:`DeckError` names the group and key. :class:`RestartError` when the
    file holds no checkpoint.

    KeyboardInterrupt (SIGINT) and, when called from the main thread, SIGTERM
    stop the run between two steps: a checkpoint is written, the file closed,
    and :class:`RunInterrupted` raised; ``pysph_f.restart(path)`` continues.
    """
    stream = stream if stream is not None else sys.stderr
    if deck is None and restart is None:
        raise DeckError("no deck given; expected a Deck or the path of a deck file (or restart=RUN.h5)")
    with tempfile.TemporaryDirectory() as tmp:
        shown = ""
        deck_path: Path | None = None
        if isinstance(deck, Deck):
            shown = str(deck.path) if deck.path else "<deck>"
            deck_path = Path(tmp) / "deck.nml"
            deck_path.write_text(deck.to_string())
        elif deck is not None:
            shown = str(deck)
            deck_path = Path(deck)
            if not deck_path.is_file():
                raise DeckError(f"{deck_path}: the deck file does not exist; expected the path of a namelist deck")
        if restart is not None:
            if output is not None and Path(output) != Path(restart):
                raise RunError(f"output = {output}: a restart writes into the run's own file {restart}; "
                               "expected output=None")
            output = restart
            status, message, n, _dim, _step = _core.core_api.sim_restart(
                str(restart), str(deck_path) if deck_path else "", int(threads))
        else:
            status, message, n, _dim = _core.core_api.sim_open(str(deck_path), int(threads),
                                                               str(output) if output else "")
        if status != 0:
            text = _text(message)
            if deck_path is not None:
                text = text.replace(str(deck_path), shown)
            if status == 2:
                raise DeckError(text)
            raise RestartError(text) if status == 5 else RunError(text)
        if output is None:
            d = deck if isinstance(deck, Deck) else Deck.load(deck)
            output = d.get("output", "path", default="run.h5")
        tty = hasattr(stream, "isatty") and stream.isatty()
        previous_term = None
        if threading.current_thread() is threading.main_thread():
            previous_term = signal.signal(signal.SIGTERM, _raise_terminated)
        interrupted: KeyboardInterrupt | None = None
        stopped = None
        try:
            wall0 = time.perf_counter()
            first = _core.core_api.sim_status()
            t0, psteps0 = first[1], first[5]      # a restart begins part way
            last_line = -1e9
            while True:
                status, message = _core.core_api.sim_advance(0, float(chunk_seconds))
                step, t, _dt, t_end, done, psteps, _err, _thr = _core.core_api.sim_status()
                if status != 0:
                    raise RunError(_text(message))
                wall = time.perf_counter() - wall0
                # a bar redrawn in place on a terminal; a line every 10 s in a log
                if progress and (tty or done or wall - last_line >= 10.0):
                    rate = (psteps - psteps0) / max(wall, 1e-9)
                    eta = wall * (t_end - t) / (t - t0) if t > t0 else float("nan")
                    line = _progress_line(step, t, t_end, rate, eta)
                    stream.write(line if tty else line.lstrip("\r") + "\n")
                    stream.flush()
                    last_line = wall
                if done:
                    break
        except KeyboardInterrupt as exc:
            # between two calls into the solver: the run stands between two steps
            interrupted = exc
            status, message, step = _core.core_api.sim_checkpoint()
            _s, t, *_ = _core.core_api.sim_status()
            stopped = (int(status), _text(message), int(step), float(t))
        finally:
            _core.core_api.sim_close()
            if previous_term is not None:
                signal.signal(signal.SIGTERM, previous_term)
            if progress and tty:
                stream.write("\n")
    if interrupted is not None:
        name = "SIGTERM" if isinstance(interrupted, _Terminated) else "SIGINT"
        status, message, step, t = stopped
        if status != 0:
            raise RunInterrupted(f"{output}: stopped by {name}, but the checkpoint could not be written: {message}",
                                 path=str(output), signal_name=name, checkpoint_error=message) from interrupted
        raise RunInterrupted(f"{output}: stopped by {name} at step {step}, t = {t:.6g} s; checkpoint written; "
                             f"continue with pysph_f.restart({str(output)!r})", path=str(output), step=step, t=t,
                             signal_name=name) from interrupted
    return Results(output)


def restart(path: str | os.PathLike, deck: Deck | str | os.PathLike | None = None, threads: int = 0,
            progress: bool = True, **kwargs) -> Results:
    """Continue the run whose output is `path` from its newest checkpoint, into
    the same file: ``run(deck, threads, restart=path)``. Without `deck` the
    run's own deck (stored in the file) is used."""
    return run(deck, threads=threads, progress=progress, restart=path, **kwargs)


def sphf_path() -> str:
    """The installed sphf executable (next to this Python, else on PATH)."""
    candidate = Path(sysconfig.get_path("scripts")) / "sphf"
    if candidate.is_file():
        return str(candidate)
    found = shutil.which("sphf")
    if found is None:
        raise RunError("sphf is not installed; expected it beside this Python (pip install .)")
    return found


def run_sphf(deck_path: str | os.PathLike | None, threads: int = 0, output: str | os.PathLike | None = None,
             quiet: bool = True, cwd: str | os.PathLike | None = None,
             restart: str | os.PathLike | None = None) -> subprocess.CompletedProcess:
    """Run the sphf executable on a deck file (or ``sphf --restart RUN.h5 [DECK]``);
    raises nothing, returns the completed process."""
    cmd = [sphf_path()]
    if threads:
        cmd += ["--threads", str(threads)]
    if output:
        cmd += ["--output", str(output)]
    if quiet:
        cmd += ["--quiet"]
    if restart is not None:
        cmd += ["--restart", str(restart)]
    if deck_path is not None:
        cmd.append(str(deck_path))
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
