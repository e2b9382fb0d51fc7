"""Soil constitutive models at a single stress point (PHYSICS.md, "Soil: ...").

Targets are derived here from the constants, independently of the Fortran:

Drucker-Prager, Table 2 (phi = 30 deg, c = 0): alpha_phi = tan(phi)/sqrt(9 + 12 tan^2 phi)
= 0.160128. Drained triaxial compression at constant lateral stress -p0: with
q = s_lat - s_ax, I1 = -3 p0 - q, sqrt(J2) = q/sqrt(3), so f = 0 gives
q_peak = (3 alpha_phi p0 + k_c)/(1/sqrt(3) - alpha_phi) = 1.15139 p0 (21.43 deg).
At the peak the strain rate is all plastic, epsdot = lambda (a_psi I + S/(2 sqrt J2)),
so d eps_v / d eps_ax = 3 a_psi / (a_psi - 1/sqrt(3)) (-0.2992 paper, -0.0305 Bui).

Hypoplastic at sigma = -p I (tension positive, Table 2): the law reduces to
dsigma = p (a epsdot + b tr(epsdot) I + n ||epsdot|| I), a = -3 c1 = 166.8,
b = -(c2 + c3/3) = 351.5, n = -c4 = 170.9. Triaxial (epsdot = diag(nu, nu, -1) e,
lateral rate 0): a nu - b (1 - 2 nu) + n sqrt(1 + 2 nu^2) = 0, nu = 0.19993, and
E = a + b (1 - 2 nu) - n sqrt(1 + 2 nu^2) = 200.15 p. Oedometric loading modulus
a + b - n = 347.4 p, unloading a + b + n = 689.2 p. The limit state (dsigma = 0) of
triaxial compression and the oedometric K0 (proportional path) are solved below by
bisection on a numpy transcription of eq. 36: 30.02 deg and K0 = 0.5061.
"""
import dataclasses
import math

import numpy as np
import pytest

from pysph_f import soil

from case_scripts import load_case_script

P0 = 100e3
SQ3 = math.sqrt(3.0)
RNG_SEED = 20190412


# --------------------------------------------------------------------------- references

def hypo_rate_numpy(sig6, lgrad, c1=-55.6, c2=-171.2, c3=-540.9, c4=-170.9):
    """Eq. 38 transcribed in numpy (3x3 matrices): the independent reference."""
    s = soil.to_matrix(sig6)
    e = 0.5 * (lgrad + lgrad.T)
    w = 0.5 * (lgrad - lgrad.T)
    tr = np.trace(s)
    star = s - tr / 3 * np.eye(3)
    r = (w @ s - s @ w + c1 * tr * e + c2 * np.trace(e) * s + c3 * np.trace(s @ e) / tr * s
         + c4 * (s + star) * math.sqrt(np.trace(e @ e)))
    return soil.to_voigt(r)


def bisect(f, lo, hi, tol=1e-13):
    flo = f(lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo < tol:
            break
    return 0.5 * (lo + hi)


def hypo_initial_triaxial():
    a, b, n = 3 * 55.6, 171.2 + 540.9 / 3, 170.9
    nu = bisect(lambda v: a * v - b * (1 - 2 * v) + n * math.sqrt(1 + 2 * v * v), 0.0, 0.5)
    return nu, a + b * (1 - 2 * nu) - n * math.sqrt(1 + 2 * nu * nu)


def hypo_triaxial_limit_angle():
    """Stress ratio R = s_ax/s_lat (compression positive) where some drained
    triaxial direction diag(x, x, -1) gives zero stress rate."""
    def lateral_x(R):
        sig = np.array([-1.0, -1.0, -R, 0, 0, 0])
        return bisect(lambda x: hypo_rate_numpy(sig, np.diag([x, x, -1.0]))[0], -5.0, 50.0)

    def axial_rate(R):
        sig = np.array([-1.0, -1.0, -R, 0, 0, 0])
        return hypo_rate_numpy(sig, np.diag([lateral_x(R)] * 2 + [-1.0]))[2]

    R = bisect(axial_rate, 1.01, 10.0, 1e-12)
    return math.degrees(math.asin((R - 1) / (R + 1)))


def hypo_oedometric_k0():
    def f(K):
        r = hypo_rate_numpy(np.array([-K, -K, -1.0, 0, 0, 0]), np.diag([0.0, 0.0, -1.0]))
        return r[0] / r[2] - K
    return bisect(f, 0.2, 0.9)


def dp_q_peak(model: soil.DruckerPrager, p_lat: float) -> float:
    t = math.tan(math.radians(model.phi))
    alpha = t / math.sqrt(9 + 12 * t * t)
    k_c = 3 * model.c / math.sqrt(9 + 12 * t * t)
    return (3 * alpha * p_lat + k_c) / (1 / SQ3 - alpha)


def random_compressive_stresses(rng, n, p=P0, spread=0.3):
    s = rng.normal(size=(n, 6)) * spread * p
    s[:, :3] -= p
    return s


def unit_vectors(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


# --------------------------------------------------------------------------- constants

def test_drucker_prager_constants_both_dilatancy_forms():
    k = soil.SAND_DP.constants()
    assert k.bulk == pytest.approx(20e6 / (3 * (1 - 0.5)), rel=1e-14)
    assert k.shear == pytest.approx(20e6 / 2.5, rel=1e-14)
    assert k.alpha_phi == pytest.approx(math.tan(math.pi / 6) / math.sqrt(13.0), rel=1e-14)
    assert k.k_c == 0.0
    assert k.a_psi == pytest.approx(3 * math.sin(math.radians(1.0)), rel=1e-14)
    bui = soil.DruckerPrager(dilatancy="bui").constants()
    t = math.tan(math.radians(1.0))
    assert bui.a_psi == pytest.approx(t / math.sqrt(9 + 12 * t * t), rel=1e-14)
    assert k.a_psi / bui.a_psi == pytest.approx(9.0, rel=0.01)     # PHYSICS.md: "about 9x"
    coh = soil.DruckerPrager(c=5e3).constants()
    assert coh.k_c == pytest.approx(15e3 / math.sqrt(13.0), rel=1e-14)


def test_parameter_errors_name_the_field_and_the_range():
    with pytest.raises(soil.SoilError, match=r"DruckerPrager.nu = 0.5: expected in \(-1, 0.5\)"):
        soil.DruckerPrager(nu=0.5)
    with pytest.raises(soil.SoilError, match="dilatancy"):
        soil.DruckerPrager(dilatancy="bogus")
    with pytest.raises(soil.SoilError, match="p_min"):
        soil.Hypoplastic(p_min=0.0)
    with pytest.raises(soil.SoilError, match=r"shape \(n, 3, 3\)"):
        soil.drive(soil.SAND_HYPO, soil.isotropic(P0), np.zeros((4, 3)))
    with pytest.raises(soil.SoilError, match="control"):
        soil.drive(soil.SAND_HYPO, soil.isotropic(P0), np.zeros((4, 3, 3)), control=[2, 0, 0, 0, 0, 0])


# --------------------------------------------------------------------------- (a) DP triaxial

@pytest.mark.parametrize("dilatancy", ["paper", "bui"])
def test_dp_triaxial_reaches_its_peak_and_stays_admissible(dilatancy):
    model = soil.DruckerPrager(dilatancy=dilatancy)
    k = model.constants()
    path = soil.triaxial(model, P0, axial_strain=0.03, steps=600)
    s = path.sigma
    q = s[:, 0] - s[:, 2]
    q_analytic = dp_q_peak(model, P0)
    assert q_analytic / P0 == pytest.approx(1.15139, abs=1e-5)
    assert abs(q.max() / q_analytic - 1) < 0.01
    # the one return mapping where the path meets the cone shifts the held lateral
    # stress slightly; against the peak of the lateral stress actually reached:
    assert q[-1] == pytest.approx(dp_q_peak(model, -s[-1, 0]), rel=1e-8)
    assert np.abs(s[:, 0] - s[:, 1]).max() < 1e-9 * P0
    f = soil.yield_function(model, s)
    assert f.max() <= 1e-9 * P0
    # a consistent plastic corrector keeps the path on the cone by itself: only the
    # elastic step that crosses the surface needs the return map
    assert np.count_nonzero(path.events) <= 2
    # flow rule: at the peak the strain rate is plastic
    dev = np.diff(path.eps[:, :3].sum(axis=1))
    dax = np.diff(path.eps[:, 2])
    ratio = 3 * k.a_psi / (k.a_psi - 1 / SQ3)
    assert dev[-1] / dax[-1] == pytest.approx(ratio, rel=1e-6)


def test_dp_plastic_rate_is_consistent_on_the_cone():
    """df/dsigma : rate = 0 when loading on the cone (lambda_dot > 0); elastic
    rate when unloading; both over random surface states and gradients."""
    rng = np.random.default_rng(RNG_SEED)
    for model in (soil.SAND_DP, soil.DruckerPrager(c=20e3, psi=10.0), soil.DruckerPrager(phi=0.0, c=30e3)):
        k = model.constants()
        n = 4000
        s = random_compressive_stresses(rng, n, spread=0.5)
        i1, j2 = soil.invariants(s)
        d = s.copy()
        d[:, :3] -= i1[:, None] / 3
        room = -k.alpha_phi * i1 + k.k_c
        keep = room > 0
        s, d, i1, j2, room = s[keep], d[keep], i1[keep], j2[keep], room[keep]
        s = d * (room / np.sqrt(j2))[:, None]
        s[:, :3] += i1[:, None] / 3
        assert np.abs(soil.yield_function(model, s)).max() < 1e-9 * P0
        L = rng.normal(size=(len(s), 3, 3)) * 1e-3
        rate = soil.stress_rate(model, s, L)
        rj2 = np.sqrt(soil.invariants(s)[1])
        d = s.copy()
        d[:, :3] -= soil.invariants(s)[0][:, None] / 3
        grad_f = d / (2 * rj2[:, None])
        grad_f[:, :3] += k.alpha_phi
        w = np.array([1, 1, 1, 2, 2, 2.0])
        fdot = np.sum(w * grad_f * rate, axis=1)
        eps = 0.5 * (L + np.transpose(L, (0, 2, 1)))
        elastic = (soil.jaumann_terms(s, L) + 2 * k.shear * soil.to_voigt(eps)
                   + (k.bulk - 2 * k.shear / 3) * np.trace(eps, axis1=1, axis2=2)[:, None] * [1, 1, 1, 0, 0, 0])
        fdot_elastic = np.sum(w * grad_f * elastic, axis=1)
        loading = fdot_elastic > 0
        scale = np.abs(elastic).max(axis=1)
        assert loading.sum() > 100 and (~loading).sum() > 100
        assert np.abs(fdot[loading]).max() < 1e-9 * scale[loading].max()
        np.testing.assert_allclose(rate[~loading], elastic[~loading], rtol=0, atol=1e-9 * scale.max())


def test_stress_control_beyond_the_peak_fails_with_the_completed_path():
    lg = np.zeros((400, 3, 3))
    with pytest.raises(soil.SoilError, match="could not be held") as info:
        # ask for axial stress growth at constant lateral stress: impossible past q_peak
        soil.drive(soil.SAND_DP, soil.isotropic(P0), lg, control=[1, 1, 1, 0, 0, 0],
                   target_rate=[0, 0, -1e3, 0, 0, 0])
    part = info.value.path
    assert part is not None and 0 < len(part.sigma) < 401
    q = part.sigma[-1, 0] - part.sigma[-1, 2]
    assert q == pytest.approx(dp_q_peak(soil.SAND_DP, P0), rel=0.01)


# --------------------------------------------------------------------------- (b) return map

@pytest.mark.parametrize("model", [soil.SAND_DP, soil.DruckerPrager(c=10e3), soil.DruckerPrager(phi=0.0, c=30e3)],
                         ids=["table2", "cohesive", "phi0"])
def test_return_map_makes_every_stress_admissible(model):
    rng = np.random.default_rng(RNG_SEED)
    k = model.constants()
    n = 20000
    s = rng.normal(size=(n, 6)) * P0 * rng.choice([1e-3, 0.3, 1.0, 10.0], size=(n, 1))
    s[:, :3] += rng.normal(size=(n, 1)) * P0       # tension and compression
    mapped, code = soil.return_map(model, s)
    scale = np.abs(s).max(axis=1) + k.k_c
    f = soil.yield_function(model, mapped)
    assert np.all(f <= 1e-12 * scale)
    i1, j2 = soil.invariants(s)
    i1m, j2m = soil.invariants(mapped)
    f0 = soil.yield_function(model, s)
    ok = code == 0
    np.testing.assert_array_equal(mapped[ok], s[ok])
    assert np.all(f0[ok] <= 0)
    apex = code == 1
    scaled = code == 2
    if k.alpha_phi > 0:
        assert apex.sum() > 100
        assert np.all(-k.alpha_phi * i1[apex] + k.k_c < 0)
        expect = np.zeros((apex.sum(), 6))
        expect[:, :3] = k.k_c / (3 * k.alpha_phi)
        np.testing.assert_allclose(mapped[apex], expect, atol=1e-12 * scale.max())
    else:
        assert apex.sum() == 0
    assert scaled.sum() > 100
    assert np.all(f0[scaled] > 0)
    np.testing.assert_allclose(i1m[scaled], i1[scaled], rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(np.sqrt(j2m[scaled]), -k.alpha_phi * i1[scaled] + k.k_c, rtol=1e-12,
                               atol=1e-9)
    # the deviator keeps its direction
    d, dm = s[scaled].copy(), mapped[scaled].copy()
    d[:, :3] -= i1[scaled, None] / 3
    dm[:, :3] -= i1m[scaled, None] / 3
    r = np.sqrt(j2m[scaled] / j2[scaled])
    np.testing.assert_allclose(dm, d * r[:, None], atol=1e-12 * scale.max())
    # mapping is idempotent
    again, _ = soil.return_map(model, mapped)
    np.testing.assert_allclose(again, mapped, rtol=1e-13, atol=1e-9)


# --------------------------------------------------------------------------- (c) hypoplastic targets

def test_hypoplastic_derived_targets_match_physics_md():
    nu, e_over_p = hypo_initial_triaxial()
    assert nu == pytest.approx(0.20, abs=0.01) and nu == pytest.approx(0.19993, abs=1e-5)
    assert e_over_p == pytest.approx(200.0, rel=0.01) and e_over_p == pytest.approx(200.15, abs=0.01)
    assert hypo_triaxial_limit_angle() == pytest.approx(30.0, abs=0.5)
    assert hypo_oedometric_k0() == pytest.approx(0.506, abs=0.005)


def test_hypoplastic_triaxial_friction_angle_poisson_and_young():
    path = soil.triaxial(soil.SAND_HYPO, P0, axial_strain=0.3, steps=3000)
    s = -path.sigma
    phi = soil.friction_angle(s[:, 2], s[:, 0]).max()
    assert phi == pytest.approx(30.0, abs=0.5)
    assert phi == pytest.approx(hypo_triaxial_limit_angle(), abs=0.01)
    np.testing.assert_allclose(s[:, 0], P0, rtol=1e-7)       # drained: lateral stress held
    # initial tangent from a first step of 1e-6 axial strain
    first = soil.triaxial(soil.SAND_HYPO, P0, axial_strain=1e-6, steps=1)
    nu0 = -first.eps[1, 0] / first.eps[1, 2]
    e0 = (first.sigma[1, 2] - first.sigma[0, 2]) / first.eps[1, 2] / P0
    nu_a, e_a = hypo_initial_triaxial()
    assert nu0 == pytest.approx(0.20, abs=0.01) and nu0 == pytest.approx(nu_a, abs=1e-6)
    assert e0 == pytest.approx(200.0, rel=0.05) and e0 == pytest.approx(e_a, rel=1e-5)


def test_hypoplastic_oedometric_k0():
    path = soil.oedometer(soil.SAND_HYPO, P0, axial_strain=0.05, steps=2000)
    k0 = path.sigma[-1, 0] / path.sigma[-1, 2]
    assert k0 == pytest.approx(0.506, abs=0.005)
    assert k0 == pytest.approx(hypo_oedometric_k0(), abs=1e-4)
    assert path.sigma[-1, 0] == path.sigma[-1, 1]


# --------------------------------------------------------------------------- (d) objectivity

SIGMA_ANISO = np.array([-100e3, -60e3, -80e3, 10e3, -5e3, 8e3])


def test_hypo_wave_speed_is_its_bound_for_any_stress():
    """The CFL bound of the hypoplastic law, |c1| |tr s| + |c2| r(s) + |c3| r(s)^2/|tr s| +
    |c4| r(s + s*) + r(s*) over rho (sph_hypoplastic's hypo_wave_speed, which takes the three
    spectral radii from one decomposition of s), against numpy's eigenvalues of the three
    tensors, for random stresses of either sign, near-isotropic and axisymmetric ones included."""
    m = soil.SAND_HYPO
    rng = np.random.default_rng(11)
    mats = [rng.normal(size=(3, 3)) for _ in range(40)]
    mats = [0.5 * (a + a.T) for a in mats]
    mats += [-np.eye(3) + 1e-9 * a for a in mats[:5]]                    # near-isotropic
    mats += [np.diag([-3.0, -1.0, -1.0]), np.diag([-1.0, -1.0, -0.2])]   # two equal eigenvalues
    sigma = np.array([[a[0, 0], a[1, 1], a[2, 2], a[0, 1], a[0, 2], a[1, 2]] for a in mats]) * P0
    c1, c2, c3, c4 = (abs(m.c1), abs(m.c2), abs(m.c3), abs(m.c4))
    expected = []
    for a in mats:
        a = a * P0
        dev = a - np.trace(a) / 3 * np.eye(3)
        r = np.abs(np.linalg.eigvalsh(a)).max()
        tr = abs(np.trace(a))
        modulus = c1 * tr + c2 * r + c4 * np.abs(np.linalg.eigvalsh(a + dev)).max() + c3 * r * r / tr
        expected.append(np.sqrt((modulus + np.abs(np.linalg.eigvalsh(dev)).max()) / m.rho0))
    np.testing.assert_allclose(soil.wave_speed(m, sigma), expected, rtol=1e-10)


@pytest.mark.parametrize("model", [soil.SAND_DP, soil.SAND_HYPO], ids=["dp", "hypo"])
def test_rigid_rotation_rotates_the_stress(model):
    if isinstance(model, soil.DruckerPrager):
        assert soil.yield_function(model, SIGMA_ANISO)[0] < -0.1 * P0   # elastic throughout
    errors, j2_drift = [], []
    i1_0, j2_0 = soil.invariants(SIGMA_ANISO)
    for steps in (500, 1000, 2000):
        path, exact = soil.rigid_rotation(model, SIGMA_ANISO, math.pi / 2, steps, axis=(1.0, 2.0, 3.0))
        errors.append(np.abs(path.sigma - exact).max() / np.abs(SIGMA_ANISO).max())
        i1, j2 = soil.invariants(path.sigma)
        assert np.abs(i1 - i1_0).max() < 1e-12 * abs(i1_0)      # the Jaumann terms are traceless
        j2_drift.append(np.abs(j2 / j2_0 - 1).max())
        assert not path.events.any()
    # explicit Euler on a rotation: first order, the error halves with dt
    for e in (errors, j2_drift):
        assert 0.45 < e[1] / e[0] < 0.55 and 0.45 < e[2] / e[1] < 0.55
    assert errors[-1] < 5e-4
    # the transposed spin convention would rotate the other way
    path, exact = soil.rigid_rotation(model, SIGMA_ANISO, math.pi / 2, 2000, axis=(1.0, 2.0, 3.0))
    _, backwards = soil.rigid_rotation(model, SIGMA_ANISO, -math.pi / 2, 1, axis=(1.0, 2.0, 3.0))
    assert np.abs(path.sigma[-1] - backwards[-1]).max() > 0.1 * np.abs(SIGMA_ANISO).max()


def test_jaumann_terms_are_w_sigma_minus_sigma_w():
    rng = np.random.default_rng(RNG_SEED)
    s = rng.normal(size=(50, 6))
    L = rng.normal(size=(50, 3, 3))
    w = 0.5 * (L - np.transpose(L, (0, 2, 1)))
    m = soil.to_matrix(s)
    np.testing.assert_allclose(soil.jaumann_terms(s, L), soil.to_voigt(w @ m - m @ w), atol=1e-13)


# --------------------------------------------------------------------------- (e) simple shear

def test_dp_simple_shear_admissible_and_saturating():
    model = soil.SAND_DP
    path = soil.simple_shear(model, P0, shear_strain=0.3, steps=3000)
    s = path.sigma
    assert soil.yield_function(model, s).max() <= 1e-9 * P0
    tau = s[:, 4]
    assert tau[-1] > 0.4 * P0
    assert abs(tau[-1] - tau[int(0.8 * len(tau))]) < 1e-4 * tau[-1]
    assert np.abs(s[:, 2] / P0 + 1).max() < 0.01         # held up to the return maps' share


def test_dp_pure_shear_steady_state_matches_the_flow_rule():
    """Shear without spin (L_xz = L_zx), vertical stress held, no lateral strain:
    the steady state is plastic flow with epsdot_xx = epsdot_yy = 0, so
    S/sqrt(J2) = (-2a, -2a, 4a, 0, s_xz, 0), s_xz^2 = 1 - 12 a^2 (a = a_psi), on the cone
    sqrt(J2) = -alpha I1, and sigma_zz = I1/3 + 4 a sqrt(J2) fixes I1."""
    for model in (soil.SAND_DP, soil.DruckerPrager(dilatancy="bui"),
                  soil.DruckerPrager(psi=10.0, dilatancy="bui")):
        k = model.constants()
        start = np.array([-0.5 * P0, -0.5 * P0, -P0, 0, 0, 0])
        lg = np.zeros((3000, 3, 3))
        lg[:, 0, 2] = lg[:, 2, 0] = 0.15 / 3000
        path = soil.drive(model, start, lg, control=[0, 0, 1, 0, 0, 0])
        szz = -path.sigma[-1, 2]
        i1 = -szz / (1 / 3 - 4 * k.alpha_phi * k.a_psi)
        tau = math.sqrt(1 - 12 * k.a_psi**2) * k.alpha_phi * -i1
        assert path.sigma[-1, 4] == pytest.approx(tau, rel=1e-6)
        assert path.sigma[-1, 0] == pytest.approx(i1 / 3 - 2 * k.a_psi * k.alpha_phi * -i1, rel=1e-6)


def test_hypo_simple_shear_finite_and_saturating():
    path = soil.simple_shear(soil.SAND_HYPO, P0, shear_strain=0.3, steps=3000)
    s = path.sigma
    assert np.all(np.isfinite(s))
    tau = s[:, 4]
    assert tau[-1] > 0.3 * P0
    assert abs(tau[-1] - tau[int(0.8 * len(tau))]) < 1e-4 * tau[-1]
    np.testing.assert_allclose(s[:, 2], -P0, rtol=1e-8)
    assert not path.events.any()


# --------------------------------------------------------------------------- (f) floor

def test_hypo_floor_of_free_and_tensile_points():
    m = soil.SAND_HYPO
    rng = np.random.default_rng(RNG_SEED)
    s = rng.normal(size=(1000, 6)) * P0
    s[0] = 0.0
    out, fl = soil.floor(m, s)
    tr = s[:, :3].sum(axis=1)
    np.testing.assert_array_equal(fl, tr > -3 * m.p_min)
    np.testing.assert_array_equal(out[fl], np.tile([-1.0, -1.0, -1.0, 0, 0, 0], (fl.sum(), 1)))
    np.testing.assert_array_equal(out[~fl], s[~fl])
    assert fl[0] and fl.sum() > 300 and (~fl).sum() > 300


def test_hypo_free_point_survives_flight_and_restiffens():
    m = soil.SAND_HYPO
    stretch = np.tile(np.eye(3) * 0.3 / 200, (200, 1, 1))                  # 30 % volumetric
    shear = np.zeros((400, 3, 3))
    shear[:, 0, 2] = 2.0 / 400                                            # gamma = 2
    shear[:, 1, 0] = -1.0 / 400
    compress = np.zeros((300, 3, 3))
    compress[:, 2, 2] = -0.03 / 300                                       # oedometric 3 %
    lg = np.concatenate([stretch, shear, compress])
    path = soil.drive(m, np.zeros(6), lg)
    s = path.sigma
    assert np.all(np.isfinite(s))
    np.testing.assert_array_equal(s[1], [-1.0, -1.0, -1.0, 0, 0, 0])      # sigma = 0 floored
    assert path.events[:200].all()                                       # stretched: always reseeded
    flight = s[:601]
    assert np.abs(flight).max() < 10 * m.p_min
    p = -s[1:, :3].sum(axis=1) / 3
    assert np.all(p >= m.p_min * (1 - 1e-12))
    # compression from the seed: the stiffness follows the stress, so the stress
    # grows exponentially (about exp(320 eps) at the oedometric K0 state), here by
    # more than three orders of magnitude over 3 %
    assert p[-1] > 1e3 * p[599]
    assert np.all(np.diff(p[600:]) > 0)
    assert not path.events[610:].any()


# --------------------------------------------------------------------------- (g) wave speeds

def test_hypo_wave_speed_bounds_the_measured_moduli():
    m = soil.SAND_HYPO
    c = soil.wave_speed(m, soil.isotropic(P0))[0]
    load = soil.oedometer(m, P0, 1e-6, 1)
    unload = soil.oedometer(m, P0, -1e-6, 1)
    m_load = (load.sigma[1, 2] - load.sigma[0, 2]) / load.eps[1, 2] / P0
    m_unload = (unload.sigma[1, 2] - unload.sigma[0, 2]) / unload.eps[1, 2] / P0
    assert m_load == pytest.approx(347.4, rel=1e-4)
    assert m_load == pytest.approx(350.0, rel=0.10)           # PHYSICS.md: "about 350 p"
    assert m_unload == pytest.approx(689.2, rel=1e-4)
    # the CFL speed must bound the stiffer (unloading) branch; at -p I the bound is attained
    assert c == pytest.approx(math.sqrt(689.2 * P0 / m.rho0), rel=1e-12)
    assert c >= math.sqrt(m_unload * P0 / m.rho0) * (1 - 1e-9)
    assert soil.wave_speed(m, soil.isotropic(4 * P0))[0] == pytest.approx(2 * c, rel=1e-12)


def test_hypo_wave_speed_is_attained_on_the_triaxial_limit_surface():
    """On the law's limit surface in triaxial compression (sigma_1 = 3 sigma_3, phi = 30
    deg) the plane wave along the major axis (m = n = e1, extension) attains the CFL
    bound but for its Jaumann share r(s*), which that wave does not excite: 1503.5 p
    against 689.2 p at an isotropic state of the same mean pressure p, 2.18 times, so
    the wave speed is 1.48 times the isotropic one (8.46 km/s at the 100 MPa stiffness
    bound, where the isotropic state gives 5.73 km/s)."""
    m = soil.SAND_HYPO
    s3 = P0
    sigma = np.array([[-3 * s3, -s3, -s3, 0.0, 0.0, 0.0]])
    p = 5 * s3 / 3
    bound = m.rho0 * soil.wave_speed(m, sigma)[0] ** 2
    jaumann_share = 4 * s3 / 3                              # r(s*), s* = diag(-4, 2, 2) s3 / 3
    e1 = np.array([1.0, 0.0, 0.0])
    attained = max(sign * e1 @ soil.to_matrix(soil.stress_rate(m, sigma, sign * np.outer(e1, e1)[None]))[0] @ e1
                   for sign in (1.0, -1.0))
    # eq. 38 by hand for grad v = e1 e1 (epsdot = e1 e1, no spin), tr sigma = -5 s3,
    # sigma_11 = -3 s3, (sigma + sigma*)_11 = -13/3 s3
    c1, c2, c3, c4 = -55.6, -171.2, -540.9, -170.9
    by_hand = c1 * (-5 * s3) + c2 * (-3 * s3) + c3 * (-3 * s3) / (-5 * s3) * (-3 * s3) + c4 * (-13 * s3 / 3)
    assert attained == pytest.approx(by_hand, rel=1e-12)
    assert attained / p == pytest.approx(1503.47, rel=1e-5)
    assert bound - jaumann_share == pytest.approx(attained, rel=1e-12)
    iso = m.rho0 * soil.wave_speed(m, soil.isotropic(p))[0] ** 2
    assert attained / iso == pytest.approx(2.18, abs=0.005)
    # at the landmine's stiffness bound (pysph_f.landmine.HYPO_P_MAX; the state scaled to p = p_max)
    p_max = 100e6
    bounded = dataclasses.replace(m, p_max=p_max)
    c_lim = soil.wave_speed(bounded, sigma * p_max / p)[0]
    c_iso = soil.wave_speed(bounded, soil.isotropic(p_max))[0]
    assert c_lim == pytest.approx(8460.0, rel=1e-3)
    assert c_iso == pytest.approx(5730.0, rel=1e-3)


@pytest.mark.parametrize("model", [soil.SAND_DP, soil.SAND_HYPO], ids=["dp", "hypo"])
def test_wave_speed_bounds_every_plane_wave(model):
    """rho c^2 >= m.(dsigma/dt n) for grad v = +-m n^T, random unit m, n and random
    states (for Drucker-Prager on the cone, where the plastic part acts)."""
    rng = np.random.default_rng(RNG_SEED)
    n = 20000
    s = random_compressive_stresses(rng, n)
    if isinstance(model, soil.DruckerPrager):
        s, _ = soil.return_map(model, s * [1, 1, 1, 5, 5, 5])
    mm, nn = unit_vectors(rng, n), unit_vectors(rng, n)
    L = mm[:, :, None] * nn[:, None, :]
    c = soil.wave_speed(model, s)
    worst = 0.0
    for sign in (1.0, -1.0):
        r = soil.to_matrix(soil.stress_rate(model, s, sign * L))
        stiff = sign * np.einsum("ia,iab,ib->i", mm, r, nn)
        worst = max(worst, (stiff / (model.rho0 * c**2)).max())
    assert worst <= 1.0
    assert worst > 0.9                  # and it is not a loose bound


def test_dp_wave_speed_is_the_p_wave_speed():
    m = soil.SAND_DP
    k = m.constants()
    c = soil.wave_speed(m, soil.isotropic(P0))[0]
    path = soil.oedometer(m, P0, 1e-5, 1)
    modulus = (path.sigma[1, 2] - path.sigma[0, 2]) / path.eps[1, 2]
    assert modulus == pytest.approx(k.bulk + 4 * k.shear / 3, rel=1e-9)
    assert modulus == pytest.approx(24e6, rel=1e-9)
    assert c == pytest.approx(math.sqrt(24e6 / m.rho0), rel=1e-12)
    assert c / math.sqrt(m.E / m.rho0) == pytest.approx(math.sqrt(1.2), rel=1e-12)   # paper: sqrt(E/rho)


# --------------------------------------------------------------------------- (h) rate form

def test_hypo_rate_matches_eq_38_and_is_homogeneous_of_degree_one():
    rng = np.random.default_rng(RNG_SEED)
    m = soil.SAND_HYPO
    n = 500
    s = random_compressive_stresses(rng, n)
    L = rng.normal(size=(n, 3, 3)) * 1e-2
    rate = soil.stress_rate(m, s, L)
    ref = np.array([hypo_rate_numpy(s[i], L[i]) for i in range(n)])
    np.testing.assert_allclose(rate, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    for k in (1e-6, 0.3, 7.0, 1e4):
        np.testing.assert_allclose(soil.stress_rate(m, s, k * L), k * rate, rtol=0,
                                   atol=1e-13 * k * np.abs(rate).max())
    # the only odd-violating part is the norm term: rate(L) + rate(-L) = 2 c4 (s + s*) ||epsdot||
    eps = 0.5 * (L + np.transpose(L, (0, 2, 1)))
    norm = np.sqrt(np.einsum("iab,iab->i", eps, eps))
    star = s.copy()
    star[:, :3] -= s[:, :3].sum(axis=1)[:, None] / 3
    even = soil.stress_rate(m, s, L) + soil.stress_rate(m, s, -L)
    np.testing.assert_allclose(even, 2 * m.c4 * (s + star) * norm[:, None], rtol=0,
                               atol=1e-12 * np.abs(rate).max())
    # Euler's theorem by central differences: d/dk rate(k L) at k = 1 is rate(L)
    h = 1e-4
    dfd = (soil.stress_rate(m, s, (1 + h) * L) - soil.stress_rate(m, s, (1 - h) * L)) / (2 * h)
    np.testing.assert_allclose(dfd, rate, rtol=0, atol=1e-9 * np.abs(rate).max())


def test_dp_rate_is_homogeneous_of_degree_one():
    rng = np.random.default_rng(RNG_SEED)
    m = soil.SAND_DP
    s, _ = soil.return_map(m, random_compressive_stresses(rng, 500) * [1, 1, 1, 3, 3, 3])
    L = rng.normal(size=(500, 3, 3)) * 1e-3
    rate = soil.stress_rate(m, s, L)
    for k in (1e-6, 0.3, 1e4):
        np.testing.assert_allclose(soil.stress_rate(m, s, k * L), k * rate, rtol=0,
                                   atol=1e-12 * k * np.abs(rate).max())


def test_hypo_substeps_integrate_a_stiff_step_to_second_order():
    """The solver's stress update of a hypoplastic particle whose step would change its
    stress many times over (w |dsigma|/|sigma| = 6: a blast-loaded grain at low stress):
    the RK2 substeps with the gradient frozen converge to the exact integral of the law
    (the single-point driver at 100,000 steps) at second order in the substep, where the
    plain leapfrog step misses nearly all of the stress."""
    model = soil.SAND_HYPO
    s0 = np.array([-1.0e3, -1.0e3, -2.0e3, 0.0, 0.0, 0.0])
    rate_scale = 2.0e4
    lg = rate_scale * np.array([[0.2, 0.0, 0.1], [0.0, 0.2, 0.0], [0.0, 0.0, -1.0]])
    r0 = np.linalg.norm(soil.stress_rate(model, s0, lg)[0]) / np.linalg.norm(s0)
    w = 6.0 / r0
    nref = 100_000
    exact = soil.drive(model, s0, np.repeat(lg[None], nref, axis=0), dt=w / nref).sigma[-1]
    plain = s0 + w * soil.stress_rate(model, s0, lg)[0]
    assert np.linalg.norm(plain - exact) > 0.9 * np.linalg.norm(exact)    # it grows 7-fold, the law 700-fold
    errors = []
    for courant in (0.3, 0.15, 0.075):
        out, m = soil.advance(model, s0, s0, lg, w, courant=courant)
        assert m[0] >= 6.0 / courant - 1
        errors.append(np.linalg.norm(out[0] - exact) / np.linalg.norm(exact))
    assert errors[0] < 0.1
    for coarse, fine in zip(errors, errors[1:]):
        assert 3.0 < coarse / fine < 5.0, errors          # second order: a factor 4 per halving
    # where the step is gentle the update is the plain leapfrog, bit for bit
    small = 0.1 / r0
    out, m = soil.advance(model, s0, s0, lg, small, courant=0.3)
    assert m[0] == 1
    np.testing.assert_array_equal(out[0], s0 + small * soil.stress_rate(model, s0, lg)[0])


# --------------------------------------------------------------------------- (i) the stiffness bound p_max

P_MAX = 4 * P0
HYPO_BOUNDED = dataclasses.replace(soil.SAND_HYPO, p_max=P_MAX)


def test_stiffness_bound_changes_nothing_below_p_max_and_scales_above():
    """Below p_max the bounded law is the literal one to the bit; above it the
    constitutive part is the literal one times p_max/p and the Jaumann terms
    are untouched."""
    rng = np.random.default_rng(RNG_SEED)
    s = random_compressive_stresses(rng, 4000)
    L = rng.normal(size=(4000, 3, 3))
    p = -s[:, :3].sum(1) / 3
    s = s * (rng.uniform(0.05, 20.0, size=4000) * P0 / p)[:, None]   # mean pressures both sides of p_max
    p = -s[:, :3].sum(1) / 3
    below = p <= P_MAX
    assert 500 < below.sum() < 3500
    literal = soil.stress_rate(soil.SAND_HYPO, s, L)
    bounded = soil.stress_rate(HYPO_BOUNDED, s, L)
    np.testing.assert_array_equal(bounded[below], literal[below])
    jaumann = soil.jaumann_terms(s, L)
    scale = P_MAX / p[~below]
    np.testing.assert_allclose(bounded[~below] - jaumann[~below], scale[:, None] * (literal[~below] - jaumann[~below]),
                               rtol=1e-10, atol=1e-12 * np.abs(literal).max())


def test_stiffness_bound_caps_the_wave_speed():
    c_at_bound = soil.wave_speed(soil.SAND_HYPO, soil.isotropic(P_MAX))[0]
    for k in (1.0, 2.0, 10.0, 1e4):
        c = soil.wave_speed(HYPO_BOUNDED, soil.isotropic(k * P_MAX))[0]
        assert c == pytest.approx(c_at_bound, rel=1e-12)
    # below the bound it is the literal law's, sqrt(689.2 p / rho)
    assert soil.wave_speed(HYPO_BOUNDED, soil.isotropic(P0))[0] == pytest.approx(
        math.sqrt(689.2 * P0 / soil.SAND_HYPO.rho0), rel=1e-4)


def test_stiffness_bound_keeps_the_friction_angle_and_k0():
    """Triaxial compression and the oedometer started above the bound: the same
    limit friction angle and K0 as the literal law (a positive scale does not
    move the limit surface), reached after proportionally more strain."""
    p0 = 10 * P_MAX
    literal = soil.triaxial(soil.SAND_HYPO, p0, axial_strain=0.3, steps=3000)
    bounded = soil.triaxial(HYPO_BOUNDED, p0, axial_strain=0.3 * 10, steps=30000)
    phi_l = soil.friction_angle(-literal.sigma[:, 2], -literal.sigma[:, 0]).max()
    phi_b = soil.friction_angle(-bounded.sigma[:, 2], -bounded.sigma[:, 0]).max()
    assert phi_l == pytest.approx(30.0, abs=0.5)
    assert phi_b == pytest.approx(phi_l, abs=0.05)
    # the oedometer follows the literal law's stress path, slower: compare the
    # lateral ratio at the same axial stress (about 0.545 at 93 MPa, on its way to K0 = 0.506)
    oed_b = soil.oedometer(HYPO_BOUNDED, p0, axial_strain=0.5, steps=20000)
    oed_l = soil.oedometer(soil.SAND_HYPO, p0, axial_strain=0.02, steps=8000)
    szz_b = oed_b.sigma[-1, 2]
    assert szz_b < 2 * oed_l.sigma[0, 2] and szz_b > oed_l.sigma[-1, 2]
    ratio_l = np.interp(-szz_b, -oed_l.sigma[:, 2], oed_l.sigma[:, 0] / oed_l.sigma[:, 2])
    assert oed_b.sigma[-1, 0] / szz_b == pytest.approx(ratio_l, abs=2e-3)
    assert hypo_oedometric_k0() < oed_b.sigma[-1, 0] / szz_b < 0.6


def test_stiffness_bound_is_objective():
    """A rigid rotation above the bound rotates the stress and does nothing else
    (the Jaumann terms are not scaled: scaled, the stress would lag the rotation)."""
    s0 = SIGMA_ANISO * (20 * P_MAX / P0)
    path, exact = soil.rigid_rotation(HYPO_BOUNDED, s0, math.pi / 2, 2000, axis=(1.0, 2.0, 3.0))
    assert np.abs(path.sigma - exact).max() / np.abs(s0).max() < 5e-4


def test_stiffness_bound_parameter_errors():
    with pytest.raises(soil.SoilError, match="p_max"):
        soil.Hypoplastic(p_max=-1.0)


def test_hypoplastic_point_ratchets_under_small_strain_cycles():
    """cases/sand_collapse/cyclic_point.py: a slope-like point (sigma_zz = -1 kPa,
    K0 = 0.5, tau = 0.1 |sigma_zz|) sheared to and fro by 1e-5 with zero mean. The
    paper's hypoplastic law, with no elastic range, loses more than a tenth of its
    mean stress in 100 cycles (21 %); the Drucker-Prager point, inside its cone, comes
    back to its start within 1e-4. This is the README's account of the hypoplastic
    pile's long creep."""
    mod, _ = load_case_script("sand_collapse", "cyclic_point")
    sigma0 = np.array([mod.K0 * mod.SIGMA_ZZ, mod.K0 * mod.SIGMA_ZZ, mod.SIGMA_ZZ, 0.0, 0.0,
                       mod.SHEAR * abs(mod.SIGMA_ZZ)])
    hypo = soil.drive(soil.Hypoplastic(), sigma0, mod.cycles(1e-5)).sigma
    dp = soil.drive(soil.DruckerPrager(), sigma0, mod.cycles(1e-5)).sigma
    p = lambda s: -(s[:, 0] + s[:, 1] + s[:, 2]) / 3   # noqa: E731
    assert p(hypo)[-1] < 0.9 * p(hypo)[0]
    # (8e-6 of sigma_zz: the second-order residue of the Jaumann spin over finite steps)
    assert np.abs(dp[-1] - sigma0).max() < 1e-4 * abs(mod.SIGMA_ZZ)
