#!/usr/bin/env python3
"""What two processors of this machine give when both work: a compute-bound loop and a
memory-bound one, each run alone and then two copies at once.

The landmine's pair passes run 15-21 % slower a thread on 2 threads than on 1 (docs/speed.md,
"Two threads on the late state"), which no scheduling mends. This separates the two usual
causes. If the two processors were one core's two hardware threads, two copies of the
compute-bound loop (64 independent multiply-add chains, in registers, vectorised) would take
about twice as long as one; on two cores they take as long as one. The memory-bound loop (a
triad over three 128 MB arrays) shows what sharing the memory costs. Not a test; needs gfortran.

    python benchmarks/machine_scaling.py [--repeat 3]
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

COMPUTE = """\
program compute
  ! 64 independent multiply-add chains in registers: bound by the floating-point units
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  real(dp) :: a(64)
  integer(8) :: k, n
  character(len=32) :: arg
  call get_command_argument(1, arg)
  read (arg, *) n
  a = [(1.0_dp + 1.0e-3_dp * k, k = 1, 64)]
  do k = 1, n
    a = a * 0.9999999_dp + 1.0e-7_dp
  end do
  print *, sum(a)
end program compute
"""

STREAM = """\
program stream
  ! a triad over three arrays of 128 MB each, far beyond the caches: bound by the memory
  implicit none
  integer, parameter :: dp = kind(1.0d0), m = 16000000
  real(dp), allocatable :: x(:), y(:), z(:)
  integer :: k, reps
  character(len=32) :: arg
  call get_command_argument(1, arg)
  read (arg, *) reps
  allocate (x(m), y(m), z(m))
  x = 1.0_dp
  y = 2.0_dp
  z = 0.0_dp
  do k = 1, reps
    z = x + 0.5_dp * y
    x(1) = z(m) * 1.0e-9_dp
  end do
  print *, z(1)
end program stream
"""


def timed(commands: list[list[str]]) -> float:
    """Wall seconds for the commands run at once."""
    start = time.perf_counter()
    procs = [subprocess.Popen(c, stdout=subprocess.DEVNULL) for c in commands]
    for p in procs:
        if p.wait() != 0:
            raise RuntimeError(f"{p.args} failed")
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="runs of each, alone and two at once in turn")
    args = ap.parse_args()
    compiler = shutil.which("gfortran")
    if compiler is None:
        raise SystemExit("gfortran not found on PATH; expected the compiler the package builds with")
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        loops = {"compute (64 chains, AVX2 + FMA)": (COMPUTE, "400000000", ["-O3", "-march=native"]),
                 "memory (triad, 3 x 128 MB)": (STREAM, "60", ["-O2"])}
        print("| loop | one alone, s | two at once, s | two / one (range) |")
        print("|---|---|---|---|")
        for name, (source, size, flags) in loops.items():
            exe = tmp / name.split()[0]
            (tmp / f"{exe.name}.f90").write_text(source)
            subprocess.run([compiler, *flags, str(tmp / f"{exe.name}.f90"), "-o", str(exe)], check=True)
            one, two = [], []
            for _ in range(args.repeat):
                one.append(timed([[str(exe), size]]))
                two.append(timed([[str(exe), size], [str(exe), size]]))
            ratios = [b / a for a, b in zip(one, two)]
            print(f"| {name} | {min(one):.2f} | {min(two):.2f} | {min(two) / min(one):.2f} "
                  f"({min(ratios):.2f}-{max(ratios):.2f}) |")


if __name__ == "__main__":
    main()
