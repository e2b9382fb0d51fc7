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
!>
!> Beyond the paper, a material may add the intergranular strain of Niemunis and
!> Herle (1997), a strain memory delta of size at most R that makes the response
!> to small strain cycles stiff and nearly reversible. The paper's law has no
!> elastic range: a cycle of zero mean strain leaves a little irreversible strain
!> and takes a little of the stress (ratcheting), so a settling pile, which
!> rings at small amplitude, keeps creeping. With rho = |delta|/R, d = delta/|delta|
!> and the law split as L(sigma):epsdot + N(sigma) |epsdot|
!> (L:e = c1 tr(sigma) e + c2 tr(e) sigma + c3 tr(sigma e)/tr(sigma) sigma,
!> N = c4 (sigma + sigma*)):
!>   d:epsdot > 0: dsigma = [rho^chi m_T + (1 - rho^chi) m_R] L:epsdot
!>                          + rho^chi (1 - m_T) (L:d)(d:epsdot) + rho^chi N (d:epsdot),
!>                 ddelta = epsdot - rho^beta_r (d:epsdot) d;
!>   otherwise:    dsigma = [rho^chi m_T + (1 - rho^chi) m_R] L:epsdot
!>                          + rho^chi (m_R - m_T) (L:d)(d:epsdot),
!>                 ddelta = epsdot;
!> both with their Jaumann terms. Once delta has turned with a monotonic strain
!> path (rho = 1, d = epsdot/|epsdot|) this is the paper's law exactly; just after
!> a reversal the stiffness is m_R times the law's L.
module sph_hypoplastic
  use sph_kinds, only: dp
  use sph_tensor, only: trace6, deviator6, ddot6, norm6, strain_spin, jaumann_rate, &
                        deviator_eigenvalues6, identity6
  implicit none
  private
  public :: hypo_stress_rate, hypo_floor, hypo_wave_speed, hypo_stiffness_scale, hypo_igs_stress_rate, &
            hypo_igs_wave_factor
  !> igs(:) of hypo_igs_stress_rate: R, m_R, m_T, beta_r, chi
  integer, parameter, public :: igs_r = 1, igs_m_r = 2, igs_m_t = 3, igs_beta_r = 4, igs_chi = 5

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

  !> The stress rate with the intergranular strain (the header's equations) and the
  !> rate of the intergranular strain delta itself, both with their Jaumann terms,
  !> for a velocity gradient lgrad; igs = R, m_R, m_T, beta_r, chi. delta is kept at
  !> |delta| <= R by its own rate (rho^beta_r stops its growth at rho = 1); rho is
  !> clipped at 1 against round-off.
  pure subroutine hypo_igs_stress_rate(sigma, delta, lgrad, c1, c2, c3, c4, p_max, igs, rate, ddelta)
    real(dp), intent(in) :: sigma(6), delta(6), lgrad(3, 3), c1, c2, c3, c4, p_max, igs(5)
    real(dp), intent(out) :: rate(6), ddelta(6)
    real(dp) :: eps(6), w(3, 3), dir(6), l_eps(6), l_dir(6), n_term(6), dnorm, rho, rho_chi, load, m_l
    call strain_spin(lgrad, eps, w)
    dnorm = norm6(delta)
    rho = min(dnorm / igs(igs_r), 1.0_dp)
    dir = 0.0_dp
    if (dnorm > 0.0_dp) dir = delta / dnorm
    rho_chi = rho**igs(igs_chi)
    load = ddot6(dir, eps)
    l_eps = hypo_linear(sigma, eps, c1, c2, c3)
    l_dir = hypo_linear(sigma, dir, c1, c2, c3)
    n_term = c4 * (sigma + deviator6(sigma))
    m_l = rho_chi * igs(igs_m_t) + (1.0_dp - rho_chi) * igs(igs_m_r)
    if (load > 0.0_dp) then
      rate = m_l * l_eps + rho_chi * (1.0_dp - igs(igs_m_t)) * load * l_dir + rho_chi * load * n_term
      ddelta = eps - rho**igs(igs_beta_r) * load * dir
    else
      rate = m_l * l_eps + rho_chi * (igs(igs_m_r) - igs(igs_m_t)) * load * l_dir
      ddelta = eps
    end if
    rate = jaumann_rate(sigma, w) + hypo_stiffness_scale(sigma, p_max) * rate
    ddelta = jaumann_rate(delta, w) + ddelta
  end subroutine hypo_igs_stress_rate

  !> The factor m_r of hypo_wave_speed for intergranular strain constants igs. A plane
  !> wave's strain rate e = sym(m n^T) enters the law's bound with |tr e| <= 1 and
  !> |m.A.n| <= r(A); the memory's direction d (|d| = 1) with |tr d| <= sqrt 3 and
  !> |A:d| <= sqrt 3 r(A), and |d:e| <= 1. So |m.(L:d) n| (d:e) <= sqrt 3 times the
  !> bound of L:e, and the factor is the largest of rho^chi m_T + (1 - rho^chi) m_R
  !> + rho^chi sqrt 3 |1 - m_T| (loading) and + rho^chi sqrt 3 (m_R - m_T) (reversal)
  !> over 0 <= rho^chi <= 1: max(m_R, m_T + sqrt 3 (m_R - m_T), m_T + sqrt 3 (m_T - 1)).
  !> A reversal along d = -e/|e| attains m_R; the rest is the bound's slack.
  pure real(dp) function hypo_igs_wave_factor(igs) result(m_r)
    real(dp), intent(in) :: igs(5)
    real(dp), parameter :: root3 = 1.7320508075688772_dp
    m_r = max(igs(igs_m_r), igs(igs_m_t) + root3 * (igs(igs_m_r) - igs(igs_m_t)), &
              igs(igs_m_t) + root3 * (igs(igs_m_t) - 1.0_dp))
  end function hypo_igs_wave_factor

  !> L(sigma):e, the part of the law linear in the strain rate e; the c3 term
  !> is dropped at tr(sigma) = 0 as in hypo_stress_rate.
  pure function hypo_linear(sigma, e, c1, c2, c3) result(l)
    real(dp), intent(in) :: sigma(6), e(6), c1, c2, c3
    real(dp) :: l(6), tr
    tr = trace6(sigma)
    l = c1 * tr * e + c2 * trace6(e) * sigma
    if (abs(tr) > tiny(1.0_dp)) l = l + c3 * ddot6(sigma, e) / tr * sigma
  end function hypo_linear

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
  !> With the intergranular strain the c1..c3 terms take a factor m_r
  !> (hypo_igs_wave_factor), N's stays 1 (its factor rho^chi d:epsdot is at most |epsdot|).
  !> The three spectral radii come from one decomposition (deviator_eigenvalues6): s, s* and
  !> s + s* = 2 s - mean I share their eigenvectors, with eigenvalues mean + d, d and mean + 2 d.
  pure function hypo_wave_speed(sigma, rho, c1, c2, c3, c4, p_max, m_r) result(c)
    real(dp), intent(in) :: sigma(6), rho, c1, c2, c3, c4, p_max
    real(dp), intent(in), optional :: m_r
    real(dp) :: c, tr, r, m, mean, d(3), r_sum, r_dev
    tr = abs(trace6(sigma))
    call deviator_eigenvalues6(sigma, mean, d)
    r = maxval(abs(mean + d))
    r_sum = maxval(abs(mean + 2.0_dp * d))
    r_dev = maxval(abs(d))
    if (present(m_r)) then
      m = abs(c1) * tr + abs(c2) * r
      if (tr > tiny(1.0_dp)) m = m + abs(c3) * r * r / tr
      m = m_r * m + abs(c4) * r_sum
    else
      m = abs(c1) * tr + abs(c2) * r + abs(c4) * r_sum
      if (tr > tiny(1.0_dp)) m = m + abs(c3) * r * r / tr
    end if
    m = hypo_stiffness_scale(sigma, p_max) * m + r_dev
    c = sqrt(m / rho)
  end function hypo_wave_speed

end module sph_hypoplastic
