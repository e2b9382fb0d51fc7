!> Hypoplastic soil (the paper's Sec. 3.2, eq. 36-38; Wu & Bauer's simple form),
!> tension-positive stress in Voigt-6 (sph_tensor):
!>   dsigma/dt = sigma.w^T + w.sigma^T + c1 tr(sigma) epsdot + c2 tr(epsdot) sigma
!>             + c3 (tr(sigma epsdot)/tr sigma) sigma + c4 (sigma + sigma*) ||epsdot||,
!> sigma* = sigma - tr(sigma) I/3, ||epsdot|| = sqrt(tr epsdot^2). The c4 term is the
!> literal one, not divided by tr sigma. The law is rate independent (homogeneous of
!> degree 1 in the velocity gradient) and its stiffness is proportional to the stress.
!>
!> That stiffness has no bound: under the products' gigapascals its wave speed
!> passes 30 km/s (689 p at 3 GPa), five times quartz's, and the CFL step of a
!> fine landmine run falls to a few ns. A material may bound it (p_max > 0):
!> above the mean pressure p_max the constitutive part is scaled by p_max/p, so
!> the stiffness stays that of p_max. The scale is a positive scalar: the
!> directions in which the law yields (its limit surface, the friction angle)
!> are the same, and the Jaumann terms (objectivity) are not scaled.
module sph_hypoplastic
  use sph_kinds, only: dp
  use sph_tensor, only: trace6, deviator6, ddot6, norm6, strain_spin, jaumann_rate, &
                        spectral_radius6, identity6
  implicit none
  private
  public :: hypo_stress_rate, hypo_floor, hypo_wave_speed, hypo_stiffness_scale

contains

  !> The stress rate of eq. 38 for a velocity gradient lgrad(a, b) = dv_a/dx_b,
  !> its constitutive part bounded above p_max (0: the literal law).
  !> tr(sigma) = 0 happens only at sigma = 0 once the floor is applied (where the
  !> whole law vanishes); there the c3 term, which divides by it, is dropped.
  pure subroutine hypo_stress_rate(sigma, lgrad, c1, c2, c3, c4, p_max, rate)
    real(dp), intent(in) :: sigma(6), lgrad(3, 3), c1, c2, c3, c4, p_max
    real(dp), intent(out) :: rate(6)
    real(dp) :: eps(6), w(3, 3), tr
    call strain_spin(lgrad, eps, w)
    tr = trace6(sigma)
    rate = c1 * tr * eps + c2 * trace6(eps) * sigma + c4 * norm6(eps) * (sigma + deviator6(sigma))
    if (abs(tr) > tiny(1.0_dp)) rate = rate + c3 * ddot6(sigma, eps) / tr * sigma
    rate = jaumann_rate(sigma, w) + hypo_stiffness_scale(sigma, p_max) * rate
  end subroutine hypo_stress_rate

  !> The factor on the constitutive part: p_max/p above the mean pressure
  !> p = -tr(sigma)/3 = p_max, 1 below it or without a bound (p_max <= 0).
  pure real(dp) function hypo_stiffness_scale(sigma, p_max) result(scale)
    real(dp), intent(in) :: sigma(6), p_max
    real(dp) :: p
    scale = 1.0_dp
    p = -trace6(sigma) / 3.0_dp
    if (p_max > 0.0_dp .and. p > p_max) scale = p_max / p
  end function hypo_stiffness_scale

  !> A particle whose stress is (nearly) free or in tension would have no stiffness
  !> left (it is proportional to the stress) and never regain it: reseed it with a
  !> small isotropic pressure, sigma = -p_min I, whenever tr(sigma) > -3 p_min.
  pure subroutine hypo_floor(sigma, p_min, floored)
    real(dp), intent(inout) :: sigma(6)
    real(dp), intent(in) :: p_min
    logical, intent(out) :: floored
    floored = trace6(sigma) > -3.0_dp * p_min
    if (floored) sigma = -p_min * identity6
  end subroutine hypo_floor

  !> Sound speed for the CFL from the current tangent stiffness, never from E.
  !> An upper bound over every plane wave (unit normal n, unit polarisation m,
  !> grad v = m n^T, loading or unloading): rho c^2 = m.(dsigma/dt n) is bounded
  !> term by term, |m.epsdot n|, |tr epsdot|, ||epsdot|| <= 1, |m.A n| <= r(A):
  !>   rho c^2 <= |c1| |tr s| + |c2| r(s) + |c3| r(s)^2/|tr s| + |c4| r(s + s*) + r(s*),
  !> r() the spectral radius; the last term bounds the Jaumann part w.s* - s*.w.
  !> At an isotropic state -p I it is (3|c1| + |c2| + |c3|/3 + |c4|) p, which is
  !> attained: the constrained modulus in unloading (689.2 p with Table 2). The
  !> constrained modulus in loading is lower, (-3 c1 - c2 - c3/3 + c4) p = 347.4 p.
  !> With a bound p_max the constitutive terms take its scale, the Jaumann one not.
  pure function hypo_wave_speed(sigma, rho, c1, c2, c3, c4, p_max) result(c)
    real(dp), intent(in) :: sigma(6), rho, c1, c2, c3, c4, p_max
    real(dp) :: c, tr, r, m
    tr = abs(trace6(sigma))
    r = spectral_radius6(sigma)
    m = abs(c1) * tr + abs(c2) * r + abs(c4) * spectral_radius6(sigma + deviator6(sigma))
    if (tr > tiny(1.0_dp)) m = m + abs(c3) * r * r / tr
    m = hypo_stiffness_scale(sigma, p_max) * m + spectral_radius6(deviator6(sigma))
    c = sqrt(m / rho)
  end function hypo_wave_speed

end module sph_hypoplastic
