"""Load a case's runner script (cases/<case>/<script>.py) by path, for the tests
that run a case the way its script does."""
from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

CASES = Path(__file__).resolve().parents[1] / "cases"


def load_case_script(case: str, script: str) -> tuple[ModuleType, Path]:
    """The module of cases/<case>/<script>.py and the case's folder."""
    path = CASES / case / f"{script}.py"
    spec = importlib.util.spec_from_file_location(script, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, path.parent
