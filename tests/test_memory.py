"""The memory check before step 0: the estimate against the measured peak memory of a
real run, and decks that would not fit refused with the estimate in the message."""
import json
import re
import subprocess
import sys

import pytest

import pysph_f
from pysph_f import Deck, DeckError, check_file

BOX = """&run dim = 3, t_end = 1.0, max_steps = {steps}, threads = 2 {extra} /
&output path = 'box.h5', progress = 0 /
&material name = 'gas', model = 'ideal_gas', gamma = 1.4 /
&region lo = 0 0 0, hi = 1 1 1, material = 'gas', spacing = {dx!r}, rho = 1, p = 1 /
"""

#: runs sphf in a fresh Python process and reports the child's peak resident set
PEAK = r"""
import json, resource, subprocess, sys
proc = subprocess.run(sys.argv[1:], capture_output=True, text=True)
print(json.dumps({"rc": proc.returncode, "stderr": proc.stderr,
                  "maxrss_bytes": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024}))
"""


def _peak(args, cwd):
    out = subprocess.run([sys.executable, "-c", PEAK, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                         timeout=300)
    return json.loads(out.stdout)


def test_estimate_is_within_1_5x_of_the_measured_peak(workdir):
    """A 3D box of 50653 particles, two steps: the estimate of the particle data against the
    peak resident set of sphf less that of a 64-particle run (the program itself)."""
    (workdir / "big.nml").write_text(BOX.format(steps=2, extra="", dx=1 / 37))
    (workdir / "tiny.nml").write_text(BOX.format(steps=2, extra="", dx=1 / 4))
    report = check_file(workdir / "big.nml")
    assert report.particles == 37 ** 3
    big = _peak([pysph_f.sphf_path(), "big.nml"], workdir)
    tiny = _peak([pysph_f.sphf_path(), "tiny.nml"], workdir)
    assert big["rc"] == 0 and tiny["rc"] == 0, big["stderr"] + tiny["stderr"]
    measured = big["maxrss_bytes"] - tiny["maxrss_bytes"]
    ratio = report.memory_bytes / measured
    print(f"\nmemory: estimate {report.memory_bytes / 2**20:.1f} MiB ({report.bytes_per_particle:.0f} B/particle), "
          f"measured {measured / 2**20:.1f} MiB ({measured / report.particles:.0f} B/particle) "
          f"over a {tiny['maxrss_bytes'] / 2**20:.1f} MiB program; ratio {ratio:.2f}")
    assert 1 / 1.5 < ratio < 1.5
    # sphf prints the count and the estimate before step 0
    lines = big["stderr"].splitlines()
    first = next(i for i, l in enumerate(lines) if "estimated peak memory" in l)
    assert f"{report.particles} particles" in lines[first]
    assert str(round(report.memory_bytes)) in lines[first].replace(",", "")
    assert all(not l.startswith("step") for l in lines[:first])


def test_check_reports_the_estimate_and_the_limit(workdir):
    (workdir / "deck.nml").write_text(BOX.format(steps=1, extra=", memory_limit = 1e12", dx=0.1))
    report = Deck.load(workdir / "deck.nml").check_report()
    assert report.particles == 1000 and report.memory_limit == 1e12
    assert 500 < report.bytes_per_particle < 3000
    proc = subprocess.run([pysph_f.sphf_path(), "--check", "deck.nml"], capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 0 and "1000 particles" in proc.stdout and "estimated peak memory" in proc.stdout
    # 0: the machine's MemAvailable
    (workdir / "deck.nml").write_text(BOX.format(steps=1, extra="", dx=0.1))
    available = [int(l.split()[1]) * 1024 for l in open("/proc/meminfo") if l.startswith("MemAvailable:")]
    report = check_file(workdir / "deck.nml")
    assert available and abs(report.memory_limit - available[0]) < 0.5 * available[0]


def test_a_deck_over_the_memory_limit_is_refused_with_the_estimate(workdir):
    (workdir / "deck.nml").write_text(BOX.format(steps=1, extra=", memory_limit = 1e6", dx=0.02))
    proc = subprocess.run([pysph_f.sphf_path(), "deck.nml"], capture_output=True, text=True, cwd=workdir)
    assert proc.returncode == 2
    assert re.search(r"&region #1: spacing: the 125000 particles need an estimated \d+ bytes", proc.stderr), proc.stderr
    assert "more than the limit of 1000000 bytes" in proc.stderr and "&run memory_limit" in proc.stderr
    assert not (workdir / "box.h5").exists()
    with pytest.raises(DeckError, match="memory_limit"):
        check_file(workdir / "deck.nml")


def test_an_absurd_deck_is_refused_by_the_machines_memory(workdir):
    """2e9 particles (the most a region may hold) need some 600 GB: more than this machine has."""
    (workdir / "deck.nml").write_text("""&run dim = 1, t_end = 1 /
&material name = 'gas', model = 'ideal_gas', gamma = 1.4 /
&region lo = 0, hi = 1, material = 'gas', spacing = 5e-10, rho = 1, p = 1 /
""")
    proc = subprocess.run([pysph_f.sphf_path(), "deck.nml"], capture_output=True, text=True, cwd=workdir, timeout=60)
    assert proc.returncode == 2, proc.stderr
    estimate = re.search(r"the 2000000000 particles need an estimated (\d+) bytes", proc.stderr)
    assert estimate and int(estimate.group(1)) > 4e11, proc.stderr
    assert "MemAvailable" in proc.stderr
    with pytest.raises(DeckError, match="particles need an estimated"):
        check_file(workdir / "deck.nml")
