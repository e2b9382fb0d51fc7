"""The JWL equation of state of detonation products (the paper's eq. 9) and the
Chapman-Jouguet state it implies, used as the exact reference of the C4 slab."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JWL:
    rho0: float
    A: float
    B: float
    R1: float
    R2: float
    w: float
    E0: float
    D: float

    def pressure(self, rho, e):
        """p = A (1 - w eta/R1) exp(-R1/eta) + B (1 - w eta/R2) exp(-R2/eta) + w rho e, eta = rho/rho0."""
        eta = np.asarray(rho, float) / self.rho0
        return (self.A * (1 - self.w * eta / self.R1) * np.exp(-self.R1 / eta)
                + self.B * (1 - self.w * eta / self.R2) * np.exp(-self.R2 / eta) + self.w * np.asarray(rho) * e)

    def cold(self, rho):
        """The part of p that does not depend on e."""
        return self.pressure(rho, 0.0)

    def isentrope_constant(self, rho, e):
        """The constant C of the isentrope through (rho, e), on which rho0 e = A/R1 exp(-R1 V) +
        B/R2 exp(-R2 V) + C/(w V^w), V = rho0/rho (so that d(rho0 e)/dV = -p). C grows with the
        entropy: burnt products start at or above the CJ state's, and shocks and viscosity only raise
        it, so a particle below it has lost entropy that no physical process takes away."""
        V = self.rho0 / np.asarray(rho, float)
        return self.w * V**self.w * (self.rho0 * np.asarray(e, float) - self.A / self.R1 * np.exp(-self.R1 * V)
                                     - self.B / self.R2 * np.exp(-self.R2 * V))

    def isentrope_energy(self, C, rho):
        """The specific internal energy at density rho on the isentrope of constant C."""
        V = self.rho0 / np.asarray(rho, float)
        return (self.A / self.R1 * np.exp(-self.R1 * V) + self.B / self.R2 * np.exp(-self.R2 * V)
                + C / (self.w * V**self.w)) / self.rho0


#: C4, Chen, Peng & Lien (2019) Table 1 (SI units).
C4 = JWL(rho0=1601.0, A=6.098e11, B=1.3e10, R1=4.5, R2=1.4, w=0.25, E0=5.621e6, D=8193.0)


@dataclass(frozen=True)
class CJState:
    p: float        #: pressure, Pa
    rho: float      #: density, kg/m3
    u: float        #: particle velocity behind the front, m/s
    D: float        #: detonation velocity, m/s
    e: float        #: specific internal energy of the products, J/kg


def hugoniot_pressure(eos: JWL, rho):
    """Pressure on the products' Hugoniot from the unreacted state (rho0, e = 0,
    p = 0) with energy E0 released: e = E0 + p (v0 - v)/2 in the JWL law."""
    rho = np.asarray(rho, float)
    dv = 1.0 / eos.rho0 - 1.0 / rho
    return (eos.cold(rho) + eos.w * rho * eos.E0) / (1.0 - 0.5 * eos.w * rho * dv)


def cj_state(eos: JWL = C4) -> CJState:
    """The Chapman-Jouguet point: where the Rayleigh line p = rho0^2 D^2 (v0 - v)
    touches the Hugoniot, i.e. the Hugoniot point of least D."""
    def speed2(rho):
        return hugoniot_pressure(eos, rho) / (eos.rho0**2 * (1.0 / eos.rho0 - 1.0 / rho))

    lo, hi = eos.rho0 * 1.0001, eos.rho0 * 3.0
    grid = np.linspace(lo, hi, 20001)
    k = int(np.argmin(speed2(grid)))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    g = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(200):                       # golden section on the bracket
        c, d = b - g * (b - a), a + g * (b - a)
        if speed2(c) < speed2(d):
            b = d
        else:
            a = c
    rho = 0.5 * (a + b)
    D = float(np.sqrt(speed2(rho)))
    p = float(hugoniot_pressure(eos, rho))
    u = D * (1.0 - eos.rho0 / rho)
    e = eos.E0 + 0.5 * p * (1.0 / eos.rho0 - 1.0 / rho)
    return CJState(p=p, rho=float(rho), u=float(u), D=D, e=float(e))
