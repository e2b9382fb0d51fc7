!> Elastoplastic soil: linear elasticity with a Drucker-Prager cone (the paper's
!> Sec. 3.1, eq. 23-34; Bui et al. 2008). Tension-positive stress in Voigt-6
!> (sph_tensor). Yield f = sqrt(J2) + alpha_phi I1 - k_c, plastic potential
!> g = sqrt(J2) + a_psi I1, perfectly plastic. Pure point routines; the SPH
!> solver calls them per particle.
module sph_drucker_prager
  use sph_kinds, only: dp
  use sph_tensor, only: trace6, deviator6, j2_6, ddot6, strain_spin, jaumann_rate, &
                        spectral_radius6, identity6
  implicit none
  private
  public :: dp_parameters, dp_yield, dp_stress_rate, dp_return_map, dp_wave_speed
  public :: dp_dilatancy_paper, dp_dilatancy_bui, dp_map_none, dp_map_apex, dp_map_scaled

  integer, parameter :: dp_dilatancy_paper = 0  !< a_psi = 3 sin psi (eq. 27, 30)
  integer, parameter :: dp_dilatancy_bui = 1    !< a_psi = tan psi / sqrt(9 + 12 tan^2 psi)
  integer, parameter :: dp_map_none = 0         !< admissible, unchanged
  integer, parameter :: dp_map_apex = 1         !< tension cracking (eq. 33): moved to the apex
  integer, parameter :: dp_map_scaled = 2       !< deviator scaled back to the cone (eq. 34)

  !> A state counts as on the yield surface when f >= -yield_tol * (stress scale):
  !> the return map leaves f = 0 only to round-off, and the consistent plastic
  !> rate must apply there rather than an elastic one.
  real(dp), parameter :: yield_tol = 1.0e-10_dp

contains

  !> Moduli and cone constants from E, nu, phi, psi (radians), c; eq. 24, 25, 28, 29.
  !> dilatancy_form 0: the paper's a_psi = 3 sin psi; 1: Bui et al. (2008)'s
  !> tan psi / sqrt(9 + 12 tan^2 psi). Any other value falls back to the paper's form
  !> (the deck and the driver reject it before calling).
  pure subroutine dp_parameters(young, poisson, phi, psi, cohesion, dilatancy_form, &
                                bulk, shear, alpha_phi, k_c, a_psi)
    real(dp), intent(in) :: young, poisson, phi, psi, cohesion
    integer, intent(in) :: dilatancy_form
    real(dp), intent(out) :: bulk, shear, alpha_phi, k_c, a_psi
    real(dp) :: t, root
    bulk = young / (3.0_dp * (1.0_dp - 2.0_dp * poisson))
    shear = young / (2.0_dp * (1.0_dp + poisson))
    t = tan(phi)
    root = sqrt(9.0_dp + 12.0_dp * t * t)
    alpha_phi = t / root
    k_c = 3.0_dp * cohesion / root
    if (dilatancy_form == dp_dilatancy_bui) then
      t = tan(psi)
      a_psi = t / sqrt(9.0_dp + 12.0_dp * t * t)
    else
      a_psi = 3.0_dp * sin(psi)
    end if
  end subroutine dp_parameters

  !> Yield function f = sqrt(J2) + alpha_phi I1 - k_c (eq. 23); f > 0 is outside.
  pure function dp_yield(sigma, alpha_phi, k_c) result(f)
    real(dp), intent(in) :: sigma(6), alpha_phi, k_c
    real(dp) :: f
    f = sqrt(j2_6(sigma)) + alpha_phi * trace6(sigma) - k_c
  end function dp_yield

  !> dsigma/dt (eq. 27 with a general a_psi):
  !>   sigma.w^T + w.sigma^T + 2G edot' + K epsdot_v I - lambda_dot [3 a_psi K I + (G/sqrt J2) S],
  !>   lambda_dot = (3 alpha_phi K epsdot_v + (G/sqrt J2) S:epsdot) / (9 alpha_phi a_psi K + G),
  !> the corrector applied only on the surface and when lambda_dot > 0 (loading).
  !> At the apex (J2 = 0) the flow direction is undefined: the rate is elastic and
  !> the return map puts the state back. The denominator is >= G > 0 for
  !> alpha_phi, a_psi >= 0, so alpha_phi = 0 (phi = 0, c > 0) needs no guard here.
  pure subroutine dp_stress_rate(sigma, lgrad, bulk, shear, alpha_phi, k_c, a_psi, rate)
    real(dp), intent(in) :: sigma(6), lgrad(3, 3), bulk, shear, alpha_phi, k_c, a_psi
    real(dp), intent(out) :: rate(6)
    real(dp) :: eps(6), w(3, 3), ev, s(6), rj2, f, lam, scale
    call strain_spin(lgrad, eps, w)
    ev = trace6(eps)
    rate = jaumann_rate(sigma, w) + 2.0_dp * shear * deviator6(eps) + bulk * ev * identity6
    s = deviator6(sigma)
    rj2 = sqrt(0.5_dp * ddot6(s, s))
    scale = rj2 + abs(alpha_phi * trace6(sigma)) + abs(k_c)
    ! S/sqrt(J2) is a direction: undefined at the apex, noise within round-off of it
    if (rj2 <= max(1.0e-12_dp * scale, tiny(1.0_dp))) return
    f = rj2 + alpha_phi * trace6(sigma) - k_c
    if (f < -yield_tol * scale) return
    lam = (3.0_dp * alpha_phi * bulk * ev + shear / rj2 * ddot6(s, eps)) &
          / (9.0_dp * alpha_phi * a_psi * bulk + shear)
    if (lam <= 0.0_dp) return
    rate = rate - lam * (3.0_dp * a_psi * bulk * identity6 + shear / rj2 * s)
  end subroutine dp_stress_rate

  !> Return mapping after an explicit update. (i) Tension cracking, eq. 33: if
  !> -alpha_phi I1 + k_c < 0 the mean stress moves to the apex I1 = k_c/alpha_phi.
  !> (ii) Eq. 34: if -alpha_phi I1 + k_c < sqrt(J2), S is scaled by
  !> r = (-alpha_phi I1 + k_c)/sqrt(J2) at fixed I1. After (i) r = 0, so a cracked
  !> state ends at the apex. mapped: 0 unchanged, 1 apex (eq. 33), 2 scaled (eq. 34).
  pure subroutine dp_return_map(sigma, alpha_phi, k_c, mapped)
    real(dp), intent(inout) :: sigma(6)
    real(dp), intent(in) :: alpha_phi, k_c
    integer, intent(out) :: mapped
    real(dp) :: i1, s(6), rj2, room
    mapped = dp_map_none
    i1 = trace6(sigma)
    ! alpha_phi = 0 has no apex (a cylinder): only the scaling applies.
    if (alpha_phi > 0.0_dp .and. -alpha_phi * i1 + k_c < 0.0_dp) then
      sigma = sigma - (i1 - k_c / alpha_phi) / 3.0_dp * identity6
      i1 = k_c / alpha_phi
      mapped = dp_map_apex
    end if
    s = deviator6(sigma)
    rj2 = sqrt(0.5_dp * ddot6(s, s))
    room = max(-alpha_phi * i1 + k_c, 0.0_dp)
    if (room < rj2) then
      sigma = (room / rj2) * s + i1 / 3.0_dp * identity6
      if (mapped == dp_map_none) mapped = dp_map_scaled
    end if
  end subroutine dp_return_map

  !> Sound speed for the CFL, an upper bound over every plane wave (unit normal n,
  !> unit polarisation m, grad v = m n^T) at the current state:
  !>   rho c^2 <= K + 4G/3 + r(S) [+ 9 K^2 (alpha_phi - a_psi)^2 / (4 H) on the cone],
  !> H = 9 alpha_phi a_psi K + G.
  !> K + 4G/3 is the elastic P-wave modulus; r(S), the spectral radius of the
  !> deviator, bounds the Jaumann terms (zero at an isotropic state). On the cone a
  !> non-associated flow (a_psi /= alpha_phi) can stiffen a plane wave beyond the
  !> elastic one: with u = m.n, v = m.(S/sqrt J2) n the plastic part is
  !> -(3 alpha_phi K u + G v)(3 a_psi K u + G v)/H, whose largest value over v is the
  !> bracket (attained; 2.1 % of the modulus with Table 2). The paper's sqrt(E/rho)
  !> is below the elastic P-wave speed by sqrt((1+nu)(1-2nu)/(1-nu)), 0.913 at nu = 0.25.
  pure function dp_wave_speed(sigma, rho, bulk, shear, alpha_phi, k_c, a_psi) result(c)
    real(dp), intent(in) :: sigma(6), rho, bulk, shear, alpha_phi, k_c, a_psi
    real(dp) :: c, s(6), rj2, ai1, m
    s = deviator6(sigma)
    rj2 = sqrt(0.5_dp * ddot6(s, s))
    ai1 = alpha_phi * trace6(sigma)
    m = bulk + 4.0_dp * shear / 3.0_dp + spectral_radius6(s)
    if (rj2 + ai1 - k_c >= -yield_tol * (rj2 + abs(ai1) + abs(k_c))) then
      m = m + 2.25_dp * bulk * bulk * (alpha_phi - a_psi)**2 / (9.0_dp * alpha_phi * a_psi * bulk + shear)
    end if
    c = sqrt(m / rho)
  end function dp_wave_speed

end module sph_drucker_prager
