"""Exact solution of the Riemann problem for an ideal gas (after Toro, ch. 4).

Used as the reference of the shock-tube validation; reusable for any ideal-gas
Riemann problem without vacuum.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RiemannState:
    rho: float
    u: float
    p: float


def _pressure_function(p: float, s: RiemannState, gamma: float) -> tuple[float, float]:
    """f_K(p) and its derivative for one side (shock if p > p_K, else rarefaction)."""
    c = np.sqrt(gamma * s.p / s.rho)
    if p > s.p:
        a = 2.0 / ((gamma + 1.0) * s.rho)
        b = (gamma - 1.0) / (gamma + 1.0) * s.p
        root = np.sqrt(a / (p + b))
        return (p - s.p) * root, root * (1.0 - 0.5 * (p - s.p) / (p + b))
    ratio = p / s.p
    f = 2.0 * c / (gamma - 1.0) * (ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)
    df = ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (s.rho * c)
    return f, df


def star_state(left: RiemannState, right: RiemannState, gamma: float) -> tuple[float, float]:
    """Pressure and velocity between the two waves, by Newton's method."""
    cl = np.sqrt(gamma * left.p / left.rho)
    cr = np.sqrt(gamma * right.p / right.rho)
    if 2.0 * (cl + cr) / (gamma - 1.0) <= right.u - left.u:
        raise ValueError("the initial states generate vacuum; expected a Riemann problem without vacuum")
    p = max(1e-12, 0.5 * (left.p + right.p) - 0.125 * (right.u - left.u) * (left.rho + right.rho) * (cl + cr))
    for _ in range(100):
        fl, dfl = _pressure_function(p, left, gamma)
        fr, dfr = _pressure_function(p, right, gamma)
        p_new = max(1e-12, p - (fl + fr + right.u - left.u) / (dfl + dfr))
        if abs(p_new - p) <= 1e-14 * 0.5 * (p_new + p):
            p = p_new
            break
        p = p_new
    fl, _ = _pressure_function(p, left, gamma)
    fr, _ = _pressure_function(p, right, gamma)
    return p, 0.5 * (left.u + right.u) + 0.5 * (fr - fl)


def exact_riemann(x: np.ndarray, t: float, left: RiemannState, right: RiemannState,
                  gamma: float = 1.4, x0: float = 0.0) -> dict[str, np.ndarray]:
    """Density, velocity, pressure and specific internal energy at positions x, time t > 0."""
    x = np.asarray(x, dtype=float)
    p_star, u_star = star_state(left, right, gamma)
    g1 = (gamma - 1.0) / (gamma + 1.0)
    rho = np.empty_like(x)
    u = np.empty_like(x)
    p = np.empty_like(x)
    xi = (x - x0) / t
    for side, s, sign in ((0, left, -1.0), (1, right, 1.0)):
        c = np.sqrt(gamma * s.p / s.rho)
        mask = xi < u_star if side == 0 else xi >= u_star
        xs = xi[mask]
        r = np.empty_like(xs)
        uu = np.empty_like(xs)
        pp = np.empty_like(xs)
        if p_star > s.p:  # shock
            ratio = p_star / s.p
            rho_star = s.rho * (ratio + g1) / (g1 * ratio + 1.0)
            speed = s.u + sign * c * np.sqrt((gamma + 1.0) / (2.0 * gamma) * ratio + (gamma - 1.0) / (2.0 * gamma))
            outside = sign * (xs - speed) > 0
            r[:] = rho_star
            uu[:] = u_star
            pp[:] = p_star
            r[outside], uu[outside], pp[outside] = s.rho, s.u, s.p
        else:  # rarefaction
            rho_star = s.rho * (p_star / s.p) ** (1.0 / gamma)
            c_star = c * (p_star / s.p) ** ((gamma - 1.0) / (2.0 * gamma))
            head = s.u + sign * c
            tail = u_star + sign * c_star
            outside = sign * (xs - head) > 0
            inside_fan = (sign * (xs - tail) > 0) & ~outside
            r[:] = rho_star
            uu[:] = u_star
            pp[:] = p_star
            r[outside], uu[outside], pp[outside] = s.rho, s.u, s.p
            xf = xs[inside_fan]
            # fan: u = 2/(g+1) (-sign c + (g-1)/2 u_K + xi), c_fan = sign (u - xi)
            u_fan = 2.0 / (gamma + 1.0) * (-sign * c + 0.5 * (gamma - 1.0) * s.u + xf)
            c_fan = 2.0 / (gamma + 1.0) * (c - sign * 0.5 * (gamma - 1.0) * (s.u - xf))
            r[inside_fan] = s.rho * (c_fan / c) ** (2.0 / (gamma - 1.0))
            uu[inside_fan] = u_fan
            pp[inside_fan] = s.p * (c_fan / c) ** (2.0 * gamma / (gamma - 1.0))
        rho[mask], u[mask], p[mask] = r, uu, pp
    return {"rho": rho, "v": u, "p": p, "e": p / ((gamma - 1.0) * rho)}


#: The Sod (1978) problem: the shock-tube validation case.
SOD_LEFT = RiemannState(1.0, 0.0, 1.0)
SOD_RIGHT = RiemannState(0.125, 0.0, 0.1)
