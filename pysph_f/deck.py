"""Input decks: Fortran namelist files, loaded, edited and saved with f90nml.

Validation is done by the solver core itself (the same code `sphf` runs), so a
deck that passes here passes there, with the same messages.
"""
from __future__ import annotations

import copy
import io
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import f90nml
import numpy as np

from . import _core

#: Deck groups that may appear more than once.
REPEATED_GROUPS = ("material", "region")


class DeckError(ValueError):
    """A deck was rejected; the message names the file, group, key and what was expected."""


@dataclass(frozen=True)
class DeckReport:
    """What the solver's reader found in a valid deck, before step 0.

    ``memory_bytes`` is the estimated peak memory of the run's particle data
    (particle set, neighbour list, output buffers; the program itself comes on
    top), ``memory_limit`` the limit it was checked against: ``&run
    memory_limit`` or the machine's MemAvailable (-1 when neither is known).
    """

    particles: int
    memory_bytes: float
    memory_limit: float

    @property
    def bytes_per_particle(self) -> float:
        return self.memory_bytes / self.particles if self.particles else 0.0


def check_file(path: str | os.PathLike) -> DeckReport:
    """Validate a deck file with the solver's own reader (exactly as ``sphf`` reads it).

    Returns the :class:`DeckReport` or raises :class:`DeckError` with the reader's message.
    """
    status, message, nparticles, memory_bytes, memory_limit = _core.core_api.deck_check(str(path))
    if status != 0:
        raise DeckError(_text(message))
    return DeckReport(int(nparticles), float(memory_bytes), float(memory_limit))


def _text(raw: Any) -> str:
    if isinstance(raw, bytes):
        raw = raw.decode("utf-8", "replace")
    return str(raw).rstrip("\x00 ").strip()


def deck_help() -> str:
    """The documentation of every deck group and key (the same as ``sphf --help``)."""
    return _text(_core.core_api.deck_help_text())


class Deck:
    """An input deck: groups of key = value settings (see :func:`deck_help`).

    Groups ``material`` and ``region`` may repeat; address them by ``index``.
    """

    def __init__(self, namelist: f90nml.Namelist | None = None, path: str | os.PathLike | None = None):
        self.nml = namelist if namelist is not None else f90nml.Namelist()
        self.path = Path(path) if path is not None else None

    # -- construction -------------------------------------------------------
    @classmethod
    def load(cls, path: str | os.PathLike) -> "Deck":
        """Read a deck file."""
        path = Path(path)
        if not path.is_file():
            raise DeckError(f"{path}: the deck file does not exist; expected the path of a namelist deck")
        return cls(f90nml.read(str(path)), path)

    @classmethod
    def from_dict(cls, groups: dict[str, Any]) -> "Deck":
        """Build a deck from ``{"run": {...}, "region": [{...}, {...}], ...}``."""
        deck = cls()
        for name, value in copy.deepcopy(list(groups.items())):
            for occurrence in value if isinstance(value, list) else [value]:
                deck.add(name, **occurrence)
        return deck

    def copy(self) -> "Deck":
        return Deck(copy.deepcopy(self.nml), self.path)

    # -- access -------------------------------------------------------------
    def groups(self, name: str) -> list[dict]:
        """All occurrences of a group, in file order."""
        value = self.nml.get(name)
        if value is None:
            return []
        return list(value) if isinstance(value, list) else [value]

    def get(self, group: str, key: str, index: int = 0, default: Any = None) -> Any:
        groups = self.groups(group)
        if index >= len(groups):
            return default
        return groups[index].get(key, default)

    def set(self, group: str, key: str, value: Any, index: int = 0) -> "Deck":
        """Set ``key`` in occurrence ``index`` of ``group`` (created if it is the next one)."""
        groups = self.groups(group)
        if index < len(groups):
            groups[index][key] = value
        elif index == len(groups):
            self.add(group, **{key: value})
        else:
            raise IndexError(f"&{group} has {len(groups)} occurrences; cannot set occurrence {index}")
        return self

    def add(self, group: str, **values: Any) -> "Deck":
        """Append an occurrence of a group (or create a single group)."""
        if group in REPEATED_GROUPS:
            self.nml.add_cogroup(group, f90nml.Namelist(values))
        elif group in self.nml:
            raise DeckError(f"&{group} may appear only once; set its keys instead")
        else:
            self.nml[group] = f90nml.Namelist(values)
        return self

    # -- files and validation ----------------------------------------------
    def to_string(self) -> str:
        buf = io.StringIO()
        self.nml.write(buf)
        return buf.getvalue()

    def save(self, path: str | os.PathLike) -> Path:
        path = Path(path)
        path.write_text(self.to_string())
        self.path = path
        return path

    def check(self) -> int:
        """Validate with the solver's own reader; return the particle count or raise DeckError."""
        return self.check_report().particles

    def check_report(self) -> DeckReport:
        """Validate with the solver's own reader; return the particle count and the
        memory estimate (:class:`DeckReport`) or raise DeckError."""
        with tempfile.TemporaryDirectory() as tmp:
            tmp_path = Path(tmp) / "deck.nml"
            tmp_path.write_text(self.to_string())
            try:
                return check_file(tmp_path)
            except DeckError as exc:
                shown = str(self.path) if self.path else "<deck>"
                raise DeckError(str(exc).replace(str(tmp_path), shown)) from None

    def regions(self) -> list[dict[str, float]]:
        """Each &region as the fill will make it, without filling: ``particles``,
        ``volume`` (its shape less what later regions with cut = T take, m3) and
        ``mass`` (rho times that volume, kg). Raises DeckError for an invalid deck."""
        nreg = len(self.groups("region"))
        with tempfile.TemporaryDirectory() as tmp:
            tmp_path = Path(tmp) / "deck.nml"
            tmp_path.write_text(self.to_string())
            count, volume, mass, status, message = _core.core_api.deck_regions(str(tmp_path), max(nreg, 1))
            if status != 0:
                shown = str(self.path) if self.path else "<deck>"
                raise DeckError(_text(message).replace(str(tmp_path), shown))
        return [{"particles": int(c), "volume": float(v), "mass": float(m)} for c, v, m in zip(count, volume, mass)]

    def scene(self) -> dict[str, np.ndarray]:
        """The particles the deck's regions make, before step 0, without running:
        ``x`` (n x dim), ``m``, ``mat`` and ``region`` (1-based, the &region each
        came from), in input order. Raises DeckError for an invalid deck."""
        with tempfile.TemporaryDirectory() as tmp:
            tmp_path = Path(tmp) / "deck.nml"
            tmp_path.write_text(self.to_string())
            try:
                n = check_file(tmp_path).particles
            except DeckError as exc:
                shown = str(self.path) if self.path else "<deck>"
                raise DeckError(str(exc).replace(str(tmp_path), shown)) from None
            dim = int(self.get("run", "dim"))
            x, m, mat, region, status, message = _core.core_api.deck_scene(str(tmp_path), dim, n)
            if status != 0:
                raise DeckError(_text(message))
        return {"x": np.asarray(x).T.copy() if dim > 1 else np.asarray(x).reshape(n, 1), "m": np.asarray(m),
                "mat": np.asarray(mat), "region": np.asarray(region)}

    def __repr__(self) -> str:
        where = f" from {self.path}" if self.path else ""
        return f"<Deck{where}: " + ", ".join(f"&{g}" for g in self.nml.keys()) + ">"
