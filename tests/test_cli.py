"""The pysph-f command line and the sphf executable's options and exit statuses."""
import shutil
import subprocess
import sys
from pathlib import Path

import pysph_f

ROOT = Path(__file__).resolve().parents[1]


def pysph_f_cli():
    return [str(Path(sys.executable).parent / "pysph-f")]


def test_cli_run_and_plot(workdir):
    shutil.copy(ROOT / "cases" / "sod" / "deck_1d.nml", workdir)
    proc = subprocess.run(pysph_f_cli() + ["run", "deck_1d.nml", "--plot", "--quiet"], capture_output=True,
                          text=True, cwd=workdir)
    assert proc.returncode == 0, proc.stderr
    assert (workdir / "sod_1d.h5").is_file() and (workdir / "sod_1d.png").stat().st_size > 10000
    proc = subprocess.run(pysph_f_cli() + ["plot", "sod_1d.h5", "--out", "again.png", "--energy"],
                          capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 0, proc.stderr
    assert (workdir / "again.png").is_file() and (workdir / "again_energy.png").is_file()


def test_cli_check_and_keys(workdir):
    proc = subprocess.run(pysph_f_cli() + ["check", str(ROOT / "cases" / "sod" / "deck_3d.nml")],
                          capture_output=True, text=True)
    assert proc.returncode == 0 and "14400 particles" in proc.stdout
    (workdir / "bad.nml").write_text("&run dim = 7, t_end = 1 /\n&material name='g', model='ideal_gas', gamma=1.4 /\n")
    proc = subprocess.run(pysph_f_cli() + ["check", "bad.nml"], capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 2 and "dim" in proc.stderr
    proc = subprocess.run(pysph_f_cli() + ["keys"], capture_output=True, text=True)
    assert proc.returncode == 0 and "spacing" in proc.stdout


def test_cli_run_reports_a_bad_deck(workdir):
    (workdir / "bad.nml").write_text("&run dim = 1, t_end = 1 /\n&material name='g', model='ideal_gas' /\n")
    proc = subprocess.run(pysph_f_cli() + ["run", "bad.nml"], capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 2 and "gamma" in proc.stderr


def test_sphf_usage_errors_and_progress(workdir):
    sphf = pysph_f.sphf_path()
    assert subprocess.run([sphf], capture_output=True).returncode == 1
    assert subprocess.run([sphf, "--frobnicate", "x.nml"], capture_output=True).returncode == 1
    assert subprocess.run([sphf, "--threads", "zero", "x.nml"], capture_output=True).returncode == 1
    out = subprocess.run([sphf, "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and "sphf" in out.stdout
    shutil.copy(ROOT / "cases" / "sod" / "deck_1d.nml", workdir)
    proc = subprocess.run([sphf, "--threads", "1", "deck_1d.nml"], capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 0
    lines = [l for l in proc.stderr.splitlines() if l.startswith("step")]
    assert lines, proc.stderr
    assert all(w in lines[-1] for w in ("t", "dt", "particle-steps/s", "ETA"))
    assert "core-us per particle-step" in proc.stderr
