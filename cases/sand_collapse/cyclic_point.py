#!/usr/bin/env python3
"""One stress point of each soil model (Table 2) in a slope-like state, sheared to and
fro in x-z by a small strain amplitude with zero mean: the hypoplastic law of the
paper has no elastic range, so each cycle takes a little of its stress (ratcheting),
where the Drucker-Prager point inside its yield surface comes back to where it
started. A settling pile rings at small amplitude, so this is how a hypoplastic
slope can keep creeping long after a Drucker-Prager one has come to rest. The last
row of each amplitude is the hypoplastic law with the intergranular strain
(R = 1e-4, beyond the paper), which keeps its stress.

    python cases/sand_collapse/cyclic_point.py
"""
from __future__ import annotations

import numpy as np

from pysph_f.soil import DruckerPrager, Hypoplastic, drive

SIGMA_ZZ = -1000.0     # Pa: about 5 cm of sand (tension positive)
K0 = 0.5
SHEAR = 0.1            # tau / |sigma_zz|, inside the Drucker-Prager cone
STEPS_PER_HALF = 10
CYCLES = 100


def cycles(amplitude: float, n: int = CYCLES) -> np.ndarray:
    """Velocity gradients (steps, 3, 3) of n simple-shear cycles of the given strain amplitude, dt = 1."""
    lgrad = np.zeros((2 * STEPS_PER_HALF * n, 3, 3))
    for c in range(n):
        first = 2 * STEPS_PER_HALF * c
        lgrad[first:first + STEPS_PER_HALF, 0, 2] = amplitude / STEPS_PER_HALF
        lgrad[first + STEPS_PER_HALF:first + 2 * STEPS_PER_HALF, 0, 2] = -amplitude / STEPS_PER_HALF
    return lgrad


def main() -> None:
    sigma0 = np.array([K0 * SIGMA_ZZ, K0 * SIGMA_ZZ, SIGMA_ZZ, 0.0, 0.0, SHEAR * abs(SIGMA_ZZ)])
    print("| model | strain amplitude | p after 0 / 10 / 100 cycles (Pa) | tau after 0 / 100 cycles (Pa) |")
    print("|---|---|---|---|")
    for amplitude in (1e-6, 1e-5):
        # the last: the hypoplastic law with the intergranular strain (beyond the paper), which does not ratchet
        for model in (Hypoplastic(), DruckerPrager(), Hypoplastic(igs_r=1e-4)):
            s = drive(model, sigma0, cycles(amplitude)).sigma
            p = -(s[:, 0] + s[:, 1] + s[:, 2]) / 3
            ten = 2 * STEPS_PER_HALF * 10
            label = type(model).__name__ + (f", intergranular strain R = {model.igs_r:g}"
                                             if getattr(model, "igs_r", 0.0) > 0 else "")
            print(f"| {label} | {amplitude:g} | {p[0]:.1f} / {p[ten]:.1f} / {p[-1]:.1f} | "
                  f"{s[0, 5]:.1f} / {s[-1, 5]:.1f} |")


if __name__ == "__main__":
    main()
