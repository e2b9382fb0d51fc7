"""Soil constitutive models at a single stress point: the Drucker-Prager
elastoplastic model (the paper's Sec. 3.1) and the hypoplastic model (Sec. 3.2),
with Table 2's sand as defaults, and element tests built on the Fortran driver.

Conventions (the solver's): SI units; stress tension-positive, so compressed
sand has tr(sigma) < 0; Voigt storage (xx, yy, zz, xy, xz, yz) on the 3D axes
with z vertical, off-diagonals the tensor values stored once; velocity gradient
L[a, b] = dv_a/dx_b. Arrays of points have the point axis first: stresses
(n, 6), gradients (n, 3, 3).

Both models are rate independent (the stress increment is homogeneous of degree
1 in the strain increment), so the element tests use dt = 1 and velocity
gradients equal to the strain increment per step.

>>> from pysph_f import soil
>>> path = soil.triaxial(soil.SAND_HYPO, p0=100e3, axial_strain=0.2, steps=2000)
>>> s = -path.sigma                       # compression-positive principal stresses
>>> phi = soil.friction_angle(s[:, 2], s[:, 0]).max()
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple, Union

import numpy as np

from . import _core

_api = _core.soil_api

#: Voigt component order of every stress and strain array here.
VOIGT = ("xx", "yy", "zz", "xy", "xz", "yz")
_ROW = (0, 1, 2, 0, 0, 1)
_COL = (0, 1, 2, 1, 2, 2)
_WEIGHT = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])   # off-diagonals count twice in a:b


class SoilError(ValueError):
    """Bad input to a soil routine, or a driven path that could not be followed.
    A failed drive carries the part of the path it completed as ``.path``."""

    def __init__(self, message: str, path: "PointPath | None" = None):
        super().__init__(message)
        self.path = path


def _require(ok: bool, name: str, value, expected: str) -> None:
    if not ok:
        raise SoilError(f"{name} = {value!r}: expected {expected}")


@dataclass(frozen=True)
class DruckerPrager:
    """Linear elastic, perfectly plastic Drucker-Prager soil (eq. 23-34).
    Angles in degrees; ``dilatancy`` 'paper' (a_psi = 3 sin psi, eq. 27/30) or
    'bui' (a_psi = tan psi / sqrt(9 + 12 tan^2 psi), Bui et al. 2008)."""

    rho0: float = 2100.0    #: kg/m3
    E: float = 20.0e6       #: Young's modulus, Pa
    nu: float = 0.25        #: Poisson's ratio
    phi: float = 30.0       #: friction angle, deg
    psi: float = 1.0        #: dilatancy angle, deg
    c: float = 0.0          #: cohesion, Pa
    dilatancy: str = "paper"

    model_id: ClassVar[int] = 1

    def __post_init__(self):
        _require(self.rho0 > 0, "DruckerPrager.rho0", self.rho0, "> 0 kg/m3")
        _require(self.E > 0, "DruckerPrager.E", self.E, "> 0 Pa")
        _require(-1.0 < self.nu < 0.5, "DruckerPrager.nu", self.nu, "in (-1, 0.5)")
        _require(0.0 <= self.phi < 90.0, "DruckerPrager.phi", self.phi, "in [0, 90) degrees")
        _require(0.0 <= self.psi < 90.0, "DruckerPrager.psi", self.psi, "in [0, 90) degrees")
        _require(self.c >= 0.0, "DruckerPrager.c", self.c, ">= 0 Pa")
        _require(self.phi > 0.0 or self.c > 0.0, "DruckerPrager.c", self.c,
                 "> 0 when phi = 0 (else the cone is a point)")
        _require(self.dilatancy in ("paper", "bui"), "DruckerPrager.dilatancy", self.dilatancy,
                 "'paper' or 'bui'")

    def params(self) -> np.ndarray:
        """The driver's params: young, poisson, phi, psi (rad), cohesion, dilatancy_form."""
        return np.array([self.E, self.nu, math.radians(self.phi), math.radians(self.psi), self.c,
                         0.0 if self.dilatancy == "paper" else 1.0])

    def constants(self) -> "DPConstants":
        """K, G, alpha_phi, k_c, a_psi from the Fortran dp_parameters."""
        p = self.params()
        return DPConstants(*(float(v) for v in _api.dp_parameters(p[0], p[1], p[2], p[3], p[4], int(p[5]))))


class DPConstants(NamedTuple):
    bulk: float
    shear: float
    alpha_phi: float
    k_c: float
    a_psi: float


@dataclass(frozen=True)
class Hypoplastic:
    """The hypoplastic law of eq. 36-38 (c4 term not divided by tr sigma), with
    the floor sigma = -p_min I whenever tr(sigma) > -3 p_min, and optionally a
    bound on its stiffness: above the mean pressure p_max (> 0) the constitutive
    part is scaled by p_max/p (0: the literal law, whose stiffness grows with p
    without end).

    ``igs_r`` > 0 adds the intergranular strain of Niemunis and Herle (1997),
    beyond the paper (sph_hypoplastic gives the equations): a strain memory of
    size at most R that stiffens the response to a strain reversal by m_R and
    to a turn of 90 degrees by m_T, so small strain cycles no longer ratchet. The
    driver starts it at zero, as if the point had just reversed."""

    rho0: float = 2100.0
    c1: float = -55.6
    c2: float = -171.2
    c3: float = -540.9
    c4: float = -170.9
    p_min: float = 1.0      #: Pa
    p_max: float = 0.0      #: Pa (0: no bound)
    igs_r: float = 0.0      #: intergranular strain size R (0: none, the paper's law)
    igs_m_r: float = 5.0
    igs_m_t: float = 2.0
    igs_beta_r: float = 0.5
    igs_chi: float = 6.0

    model_id: ClassVar[int] = 2

    def __post_init__(self):
        _require(self.rho0 > 0, "Hypoplastic.rho0", self.rho0, "> 0 kg/m3")
        for name in ("c1", "c2", "c3", "c4"):
            _require(math.isfinite(getattr(self, name)), f"Hypoplastic.{name}", getattr(self, name),
                     "a finite number")
        _require(self.p_min > 0.0, "Hypoplastic.p_min", self.p_min, "> 0 Pa")
        _require(math.isfinite(self.p_max) and self.p_max >= 0.0, "Hypoplastic.p_max", self.p_max,
                 ">= 0 Pa (0: no bound)")
        _require(0.0 <= self.igs_r < 0.1, "Hypoplastic.igs_r", self.igs_r,
                 "0 (no intergranular strain) or a strain 0 < R < 0.1 (about 1e-4 for sand)")
        _require(1.0 <= self.igs_m_t < 100.0, "Hypoplastic.igs_m_t", self.igs_m_t, "1 <= m_T < 100")
        _require(self.igs_m_t <= self.igs_m_r < 100.0, "Hypoplastic.igs_m_r", self.igs_m_r,
                 f"m_T = {self.igs_m_t} <= m_R < 100")
        _require(0.0 < self.igs_beta_r < 100.0, "Hypoplastic.igs_beta_r", self.igs_beta_r, "0 < beta_r < 100")
        _require(0.0 < self.igs_chi < 100.0, "Hypoplastic.igs_chi", self.igs_chi, "0 < chi < 100")

    def params(self) -> np.ndarray:
        """The driver's params: c1, c2, c3, c4, p_min, p_max, and with the intergranular
        strain R, m_R, m_T, beta_r, chi."""
        base = [self.c1, self.c2, self.c3, self.c4, self.p_min, self.p_max]
        if self.igs_r > 0.0:
            base += [self.igs_r, self.igs_m_r, self.igs_m_t, self.igs_beta_r, self.igs_chi]
        return np.array(base)


#: Table 2 of Chen, Peng & Lien (2019): the sand of both models.
SAND_DP = DruckerPrager()
SAND_HYPO = Hypoplastic()

Model = Union[DruckerPrager, Hypoplastic]


class PointPath(NamedTuple):
    """A driven stress point: sigma and the accumulated strain eps (tensor
    components), both (steps + 1, 6) with the start first, and per step what the
    correction did (Drucker-Prager 0 none / 1 apex / 2 scaled; hypoplastic 1 floored)."""

    sigma: np.ndarray
    eps: np.ndarray
    events: np.ndarray


# --------------------------------------------------------------------------- tensors

def to_matrix(s) -> np.ndarray:
    """(..., 6) Voigt -> (..., 3, 3) symmetric matrices."""
    s = np.asarray(s, float)
    m = np.empty(s.shape[:-1] + (3, 3))
    for k, (a, b) in enumerate(zip(_ROW, _COL)):
        m[..., a, b] = s[..., k]
        m[..., b, a] = s[..., k]
    return m


def to_voigt(m) -> np.ndarray:
    """(..., 3, 3) -> (..., 6) Voigt of the symmetric part."""
    m = np.asarray(m, float)
    return np.stack([0.5 * (m[..., a, b] + m[..., b, a]) for a, b in zip(_ROW, _COL)], axis=-1)


def invariants(sigma):
    """I1 = tr sigma and J2 = S:S/2 of (..., 6) stresses."""
    s = np.asarray(sigma, float)
    i1 = s[..., 0] + s[..., 1] + s[..., 2]
    d = s.copy()
    d[..., :3] -= i1[..., None] / 3.0
    return i1, 0.5 * np.sum(_WEIGHT * d * d, axis=-1)


def friction_angle(s1, s3):
    """Mobilised friction angle in degrees, sin phi = (s1 - s3)/(s1 + s3), from
    compression-positive major and minor principal stresses."""
    s1, s3 = np.asarray(s1, float), np.asarray(s3, float)
    return np.degrees(np.arcsin((s1 - s3) / (s1 + s3)))


def rotation_matrix(axis, angle: float) -> np.ndarray:
    """Rotation by angle (rad) about axis (right hand), Rodrigues' formula."""
    k = np.asarray(axis, float)
    norm = np.linalg.norm(k)
    if k.shape != (3,) or not norm > 0:
        raise SoilError(f"rotation axis must be a non-zero 3-vector, got {axis!r}")
    k = k / norm
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


# --------------------------------------------------------------------------- point routines

def stress_rate(model: Model, sigma, lgrad) -> np.ndarray:
    """dsigma/dt (Jaumann terms included) of points sigma (n, 6) under gradients (n, 3, 3)."""
    sigma, lgrad = _points(sigma), _gradients(lgrad)
    if len(sigma) != len(lgrad):
        raise SoilError(f"stress_rate: {len(sigma)} stresses but {len(lgrad)} velocity gradients; "
                        "expected one gradient per stress")
    s, g = _f_points(sigma), _f_gradients(lgrad)
    if isinstance(model, DruckerPrager):
        rate = _api.dp_stress_rate(s, g, *model.constants())
    elif isinstance(model, Hypoplastic):
        if model.igs_r > 0:
            raise SoilError("stress_rate: a Hypoplastic model with igs_r > 0 needs its intergranular strain; "
                            "expected igs_stress_rate(model, sigma, delta, lgrad) for it")
        rate = _api.hypo_stress_rate(s, g, model.c1, model.c2, model.c3, model.c4, model.p_max)
    else:
        raise _bad_model(model)
    return np.asarray(rate).T.copy()


def igs_stress_rate(model: Hypoplastic, sigma, delta, lgrad) -> tuple[np.ndarray, np.ndarray]:
    """The hypoplastic stress rate with the intergranular strain (Jaumann terms
    included) and the intergranular strain's own rate, of points sigma (n, 6) with
    intergranular strains delta (n, 6, tensor components, |delta| <= R) under
    gradients (n, 3, 3). The model needs igs_r > 0."""
    if not isinstance(model, Hypoplastic) or not model.igs_r > 0:
        raise SoilError(f"igs_stress_rate: expected a Hypoplastic model with igs_r > 0, got {model!r}")
    sigma, delta, lgrad = _points(sigma), _points(delta), _gradients(lgrad)
    if not len(sigma) == len(delta) == len(lgrad):
        raise SoilError(f"igs_stress_rate: {len(sigma)} stresses, {len(delta)} intergranular strains and "
                        f"{len(lgrad)} velocity gradients; expected one of each per point")
    rate, ddelta = _api.hypo_igs_stress_rate(_f_points(sigma), _f_points(delta), _f_gradients(lgrad),
                                             model.c1, model.c2, model.c3, model.c4, model.p_max, _igs(model))
    return np.asarray(rate).T.copy(), np.asarray(ddelta).T.copy()


def _igs(model: Hypoplastic) -> np.ndarray:
    """The intergranular strain constants R, m_R, m_T, beta_r, chi (R = 0: none)."""
    return np.array([model.igs_r, model.igs_m_r, model.igs_m_t, model.igs_beta_r, model.igs_chi])


def advance(model: Hypoplastic, sigma_half, sigma_now, lgrad, w: float, courant: float = 0.3):
    """The solver's hypoplastic stress update to the next half step (sph_soil):
    sigma_half + w dsigma(sigma_now), or, where that would change the stress by more
    than ``courant`` of itself, the law integrated from sigma_half over w in RK2
    substeps with the gradient frozen. Points (n, 6), gradients (n, 3, 3).
    Returns (stresses (n, 6), substeps per point; 1 is the plain leapfrog)."""
    if not isinstance(model, Hypoplastic):
        raise SoilError(f"advance: expected a Hypoplastic model, got {type(model).__name__}")
    if model.igs_r > 0:
        raise SoilError("advance: the substeps integrate the stress alone, not an intergranular strain; "
                        "expected a Hypoplastic model with igs_r = 0 (the solver refuses stress_substeps with it)")
    half, now, lgrad = _points(sigma_half), _points(sigma_now), _gradients(lgrad)
    if not (len(half) == len(now) == len(lgrad)):
        raise SoilError(f"advance: {len(half)} half-step stresses, {len(now)} stresses and {len(lgrad)} "
                        "gradients; expected as many of each")
    if not (w > 0 and courant > 0):
        raise SoilError(f"advance: w = {w}, courant = {courant}; expected both > 0")
    out, m = _api.hypo_advance(_f_points(half), _f_points(now), _f_gradients(lgrad), model.c1, model.c2,
                               model.c3, model.c4, model.p_min, model.p_max, float(w), float(courant))
    return np.asarray(out).T.copy(), np.asarray(m)


def jaumann_terms(sigma, lgrad) -> np.ndarray:
    """sigma.w^T + w.sigma^T, w = (L - L^T)/2, of points (n, 6) and gradients (n, 3, 3)."""
    sigma, lgrad = _points(sigma), _gradients(lgrad)
    return np.asarray(_api.jaumann_terms(_f_points(sigma), _f_gradients(lgrad))).T.copy()


def yield_function(model: DruckerPrager, sigma) -> np.ndarray:
    """f = sqrt(J2) + alpha_phi I1 - k_c of points (n, 6); f > 0 is outside the cone."""
    k = _dp(model, "yield_function").constants()
    return np.asarray(_api.dp_yield(_f_points(_points(sigma)), k.alpha_phi, k.k_c))


def return_map(model: DruckerPrager, sigma):
    """Eq. 33-34 applied to points (n, 6): (mapped stresses, codes 0 none / 1 apex / 2 scaled)."""
    k = _dp(model, "return_map").constants()
    mapped, code = _api.dp_return_map(_f_points(_points(sigma)), k.alpha_phi, k.k_c)
    return np.asarray(mapped).T.copy(), np.asarray(code)


def floor(model: Hypoplastic, sigma):
    """The hypoplastic floor applied to points (n, 6): (stresses, floored flags)."""
    if not isinstance(model, Hypoplastic):
        raise SoilError(f"floor: expected a Hypoplastic model, got {type(model).__name__}")
    out, flag = _api.hypo_floor(_f_points(_points(sigma)), model.p_min)
    return np.asarray(out).T.copy(), np.asarray(flag).astype(bool)


def wave_speed(model: Model, sigma, rho: float | None = None) -> np.ndarray:
    """CFL sound speed of points (n, 6) at density rho (default model.rho0).
    Both are upper bounds of the tangent stiffness over all plane waves at the
    current state. Drucker-Prager: the elastic P-wave modulus K + 4G/3 (plus the
    Jaumann share, and on the cone the stiffening a non-associated flow allows);
    hypoplastic: (3|c1| + |c2| + |c3|/3 + |c4|) p = 689.2 p at an isotropic state,
    its constrained modulus in unloading; with the intergranular strain the c1..c3
    part takes the factor max(m_R, m_T + sqrt 3 (m_R - m_T), m_T + sqrt 3 (m_T - 1))
    (sph_hypoplastic's hypo_igs_wave_factor)."""
    rho = model.rho0 if rho is None else float(rho)
    if not rho > 0:
        raise SoilError(f"wave_speed: rho must be > 0 kg/m3, got {rho!r}")
    s = _f_points(_points(sigma))
    if isinstance(model, DruckerPrager):
        k = model.constants()
        return np.asarray(_api.dp_wave_speed(s, rho, *k))
    if isinstance(model, Hypoplastic):
        return np.asarray(_api.hypo_wave_speed(s, rho, model.c1, model.c2, model.c3, model.c4, model.p_max,
                                               _igs(model)))
    raise _bad_model(model)


# --------------------------------------------------------------------------- driver

_STATUS = {
    1: "unknown model id (expected 1 Drucker-Prager or 2 hypoplastic)",
    2: "model parameters out of range (see DruckerPrager / Hypoplastic)",
    3: "control entries must be 0 (strain) or 1 (stress) and dt > 0",
    4: "the stress-controlled components could not be held (Newton did not converge): "
       "the held stress rates are not reachable from this state, e.g. beyond the peak strength",
    5: "the stress became NaN or infinite",
}


def drive(model: Model, sigma0, lgrad, dt: float = 1.0, control=None, target_rate=None) -> PointPath:
    """Drive one stress point: for each of the steps given by lgrad (steps, 3, 3),
    rate, sigma += dt * rate, then the return map (Drucker-Prager) or the floor
    (hypoplastic). control (6 ints per Voigt component): 0 takes the strain rate
    from lgrad, 1 holds that stress rate at target_rate (default 0) and solves
    for its strain rate."""
    if not isinstance(model, (DruckerPrager, Hypoplastic)):
        raise _bad_model(model)
    sigma0 = np.asarray(sigma0, float)
    if sigma0.shape != (6,) or not np.all(np.isfinite(sigma0)):
        raise SoilError(f"drive: sigma0 must be 6 finite Voigt components {VOIGT}, got shape {sigma0.shape}")
    lgrad = _gradients(lgrad)
    if len(lgrad) == 0:
        raise SoilError("drive: lgrad must hold at least one step, shape (steps, 3, 3)")
    control = np.zeros(6, int) if control is None else np.asarray(control)
    if control.shape != (6,) or not np.all((control == 0) | (control == 1)):
        raise SoilError(f"drive: control must be 6 entries, each 0 (strain) or 1 (stress), got {control!r}")
    target = np.zeros(6) if target_rate is None else np.asarray(target_rate, float)
    if target.shape != (6,) or not np.all(np.isfinite(target)):
        raise SoilError(f"drive: target_rate must be 6 finite stress rates, got {target_rate!r}")
    if not dt > 0:
        raise SoilError(f"drive: dt must be > 0, got {dt!r}")
    params = model.params()
    sig, eps, events, done, status = _api.stress_point_drive(
        model=model.model_id, params=params, sigma0=sigma0, dt=float(dt),
        lgrad=_f_gradients(lgrad), control=control.astype(np.int32), target_rate=target)
    path = PointPath(np.asarray(sig).T.copy(), np.asarray(eps).T.copy(), np.asarray(events).copy())
    if status != 0:
        raise SoilError(f"drive: step {int(done) + 1} of {len(lgrad)}: "
                        f"{_STATUS.get(int(status), f'status {int(status)}')}",
                        PointPath(path.sigma[:done + 1], path.eps[:done + 1], path.events[:done]))
    return path


# --------------------------------------------------------------------------- element tests

def isotropic(p0: float) -> np.ndarray:
    """sigma = -p0 I (p0 > 0 a compressive pressure)."""
    _require(p0 > 0, "p0", p0, "a compressive pressure > 0 Pa")
    return np.array([-p0, -p0, -p0, 0.0, 0.0, 0.0])


def triaxial(model: Model, p0: float, axial_strain: float, steps: int, sigma0=None) -> PointPath:
    """Drained triaxial test along z: axial compression (axial_strain > 0 shortens z)
    from sigma0 (default -p0 I), both lateral stresses xx, yy held constant."""
    start = isotropic(p0) if sigma0 is None else np.asarray(sigma0, float)
    lg = _axial_steps(axial_strain, steps)
    return drive(model, start, lg, 1.0, control=[1, 1, 0, 0, 0, 0])


def oedometer(model: Model, p0: float, axial_strain: float, steps: int, sigma0=None) -> PointPath:
    """Oedometric (uniaxial-strain) compression along z from sigma0 (default -p0 I);
    axial_strain < 0 stretches (unloading)."""
    start = isotropic(p0) if sigma0 is None else np.asarray(sigma0, float)
    return drive(model, start, _axial_steps(axial_strain, steps), 1.0)


def simple_shear(model: Model, p0: float, shear_strain: float, steps: int, k0: float = 0.5,
                 constant_volume: bool = False) -> PointPath:
    """Simple shear v_x = gamma_dot z (engineering shear strain shear_strain) from
    sigma_zz = -p0, sigma_xx = sigma_yy = -k0 p0, no lateral strain; the vertical
    stress is held (constant normal stress) unless constant_volume."""
    _require(p0 > 0, "p0", p0, "a compressive pressure > 0 Pa")
    _require(k0 > 0, "k0", k0, "> 0")
    _require(steps >= 1, "steps", steps, ">= 1")
    start = np.array([-k0 * p0, -k0 * p0, -p0, 0.0, 0.0, 0.0])
    lg = np.zeros((int(steps), 3, 3))
    lg[:, 0, 2] = shear_strain / steps
    control = [0, 0, 0, 0, 0, 0] if constant_volume else [0, 0, 1, 0, 0, 0]
    return drive(model, start, lg, 1.0, control=control)


def rigid_rotation(model: Model, sigma0, angle: float, steps: int, axis=(0.0, 0.0, 1.0)):
    """Spin the point rigidly (v = w x x) by angle (rad) about axis in steps.
    Returns (path, exact) with exact[k] = R(k) sigma0 R(k)^T in Voigt form."""
    _require(steps >= 1, "steps", steps, ">= 1")
    k = np.asarray(axis, float)
    rotation_matrix(k, 0.0)             # validates the axis
    k = k / np.linalg.norm(k)
    rate = angle / steps
    w = rate * np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    path = drive(model, sigma0, np.broadcast_to(w, (int(steps), 3, 3)), 1.0)
    s0 = to_matrix(sigma0)
    exact = np.array([to_voigt((r := rotation_matrix(k, i * rate)) @ s0 @ r.T) for i in range(steps + 1)])
    return path, exact


# --------------------------------------------------------------------------- helpers

def _bad_model(model) -> SoilError:
    return SoilError(f"model must be a DruckerPrager or Hypoplastic instance, got {type(model).__name__}")


def _dp(model, what: str) -> DruckerPrager:
    if not isinstance(model, DruckerPrager):
        raise SoilError(f"{what}: expected a DruckerPrager model, got {type(model).__name__}")
    return model


def _points(sigma) -> np.ndarray:
    s = np.asarray(sigma, float)
    if s.ndim == 1:
        s = s[None, :]
    if s.ndim != 2 or s.shape[1] != 6:
        raise SoilError(f"stresses must have shape (n, 6) in Voigt order {VOIGT}, got {np.shape(sigma)}")
    return s


def _gradients(lgrad) -> np.ndarray:
    g = np.asarray(lgrad, float)
    if g.ndim == 2:
        g = g[None, :, :]
    if g.ndim != 3 or g.shape[1:] != (3, 3):
        raise SoilError(f"velocity gradients must have shape (n, 3, 3), L[a, b] = dv_a/dx_b, "
                        f"got {np.shape(lgrad)}")
    if not np.all(np.isfinite(g)):
        raise SoilError("velocity gradients must be finite")
    return g


def _f_points(s: np.ndarray) -> np.ndarray:
    return np.asfortranarray(s.T)


def _f_gradients(g: np.ndarray) -> np.ndarray:
    return np.asfortranarray(np.transpose(g, (1, 2, 0)))


def _axial_steps(axial_strain: float, steps: int) -> np.ndarray:
    _require(steps >= 1, "steps", steps, ">= 1")
    lg = np.zeros((int(steps), 3, 3))
    lg[:, 2, 2] = -axial_strain / steps
    return lg
