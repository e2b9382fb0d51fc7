"""The landmine case's report helpers (cases/landmine_3d/run_landmine.py), on synthetic rows:
the errors are the paper's, the resolution table has one row a spacing with its figures, and
the scene filter keeps out the runs whose options differ from the README's."""
from __future__ import annotations

import pytest

from case_scripts import load_case_script

rl, _ = load_case_script("landmine_3d", "run_landmine")

T_MS = [0.03, 0.10, 0.14, 0.18]


def row(dx_mm: float, scale: float, **options) -> dict:
    """A run whose H and W are the experiment's times scale (so its errors are known)."""
    exp = rl.table3()["experiment"]
    r = {"name": f"hypoplastic_{dx_mm:g}mm", "model": "hypoplastic", "dx_mm": dx_mm, "quarter": True,
         "initiation": "top", "particles": 1000, "steps": 10, "wall_s": 1.0, "threads": 2,
         "t_ms": T_MS, "height_mm": [scale * exp[t][0] for t in T_MS],
         "width_mm": [scale * exp[t][1] for t in T_MS], "hypo_p_max_mpa": 100.0, "aligned": True}
    r.update(options)
    return r


def test_relative_errors_are_the_papers_six_entries():
    exp = rl.table3()["experiment"]
    errs = rl.relative_errors(row(5.0, 1.25), exp)
    assert len(errs) == 6        # H and W at 0.10, 0.14, 0.18 ms, not 0.03
    assert errs == pytest.approx([0.25] * 6)


def test_readme_options_keep_out_other_scenes():
    assert rl.readme_options(row(5.0, 1.0))
    assert not rl.readme_options(row(5.0, 1.0, charge_layers=4))
    assert not rl.readme_options(row(5.0, 1.0, cfl=0.3))
    assert not rl.readme_options(row(5.0, 1.0, quarter=False))
    assert not rl.readme_options(row(5.0, 1.0, energy_form="own_stress"))
    assert not rl.readme_options(row(5.0, 1.0, cover_mm=24.0))


def test_resolution_table_rows_and_command(tmp_path):
    runs = [row(12.5, 1.5), row(5.0, 1.1)]
    rl.resolution_table(runs, rl.table3(), tmp_path / "res")
    text = (tmp_path / "res.md").read_text()
    assert "--model hypoplastic --hypo-p-max 100 --active-set" in text
    lines = [line for line in text.splitlines() if line.startswith("| 12.5 ") or line.startswith("| 5 ")]
    assert len(lines) == 2
    assert lines[0].endswith("| 50.0% | 50.0% |")      # mean error, worst height
    assert lines[1].endswith("| 10.0% | 10.0% |")
    assert (tmp_path / "res_dx.png").stat().st_size > 0


def test_aligned_series_is_one_scene_one_bound_one_run_a_spacing():
    rows = [row(5.0, 1.1, name="b_5mm"), row(5.0, 1.2, name="a_5mm"), row(12.5, 1.5),
            row(8.34, 1.3, hypo_p_max_mpa=10.0),          # another stiffness bound
            row(6.25, 1.3, aligned=False),                # the sand on one lattice
            row(4.17, 1.3, cfl=0.3),                      # another Courant number
            row(4.17, 1.3, model="drucker_prager", hypo_p_max_mpa=0.0)]
    series = rl.aligned_series(rows, "hypoplastic")
    assert [r["dx_mm"] for r in series] == [12.5, 5.0]
    assert series[1]["name"] == "a_5mm"
    dp = rl.aligned_series(rows, "drucker_prager")
    assert [r["dx_mm"] for r in dp] == [4.17]
