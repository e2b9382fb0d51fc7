"""Test setup: always test the installed package, never the source tree.

A source checkout's pysph_f/ has no compiled _core; if the repository root were
on sys.path it would shadow the installed package.
"""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path[:] = [p for p in sys.path if Path(p or os.getcwd()).resolve() != ROOT]

import pysph_f  # noqa: E402

if Path(pysph_f.__file__).resolve().parent == ROOT / "pysph_f":
    raise RuntimeError("tests must run against the installed pysph_f, not the source tree")


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """Run in a fresh directory so relative output paths land there."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def pytest_report_header(config):
    return f"pysph_f from {Path(pysph_f.__file__).parent}"
