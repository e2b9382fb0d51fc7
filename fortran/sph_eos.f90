!> Equations of state: pressure and sound speed from density and specific
!> internal energy. Pure functions, no state; sph_materials dispatches to them.
module sph_eos
  use sph_kinds, only: dp
  implicit none
  private
  public :: ideal_gas_pressure, ideal_gas_sound_speed, ambient_gas_pressure, jwl_pressure, jwl_sound_speed_squared, &
            jwl_cj_density

contains

  !> p = (gamma - 1) rho e.
  elemental function ideal_gas_pressure(gamma, rho, e) result(p)
    real(dp), intent(in) :: gamma, rho, e
    real(dp) :: p
    p = (gamma - 1.0_dp) * rho * e
  end function ideal_gas_pressure

  !> c = sqrt(gamma p / rho); a non-positive pressure gives c = 0 (the caller counts it).
  elemental function ideal_gas_sound_speed(gamma, rho, p) result(c)
    real(dp), intent(in) :: gamma, rho, p
    real(dp) :: c
    if (p > 0.0_dp .and. rho > 0.0_dp) then
      c = sqrt(gamma * p / rho)
    else
      c = 0.0_dp
    end if
  end function ideal_gas_sound_speed

  !> An ideal gas in an atmosphere at rest (p_amb at rho_amb), in gauge form: p is the pressure
  !> above the ambient one, and e the energy above the ambient e_a = p_amb/((gamma - 1) rho_amb)
  !> booked as an enthalpy, e = e_true - e_a + p_amb (1/rho - 1/rho_amb), so that de = -p d(1/rho)
  !> with the gauge p is the gas's own de_true = -(p + p_amb) d(1/rho). Then
  !>   p + p_amb = (gamma - 1) rho e_true   becomes   p = (gamma - 1) rho e + gamma p_amb (rho/rho_amb - 1),
  !> exactly 0 at rest (rho_amb, e = 0). The gauge pressure is what the gas exerts on its neighbours
  !> as the ambient air would if it also filled the sand's pores: the sand's stress is effective
  !> stress, which the atmosphere does not load. The sound speed is from the absolute pressure
  !> (ideal_gas_sound_speed of gamma, rho, p + p_amb).
  elemental function ambient_gas_pressure(gamma, p_amb, rho_amb, rho, e) result(p)
    real(dp), intent(in) :: gamma, p_amb, rho_amb, rho, e
    real(dp) :: p
    p = (gamma - 1.0_dp) * rho * e + gamma * p_amb * (rho / rho_amb - 1.0_dp)
  end function ambient_gas_pressure

  !> JWL products (eq. 9), eta = rho/rho0:
  !>   p = A (1 - w eta/R1) exp(-R1/eta) + B (1 - w eta/R2) exp(-R2/eta) + w rho e.
  elemental function jwl_pressure(rho0, a, b, r1, r2, w, rho, e) result(p)
    real(dp), intent(in) :: rho0, a, b, r1, r2, w, rho, e
    real(dp) :: p, eta
    eta = rho / rho0
    p = a * (1.0_dp - w * eta / r1) * exp(-r1 / eta) + b * (1.0_dp - w * eta / r2) * exp(-r2 / eta) &
        + w * rho * e
  end function jwl_pressure

  !> c^2 = dp/drho|_e + (p / rho^2) dp/de|_rho, analytic, with dp/de = w rho and
  !>   dp/drho|_e = (1/rho0) sum_k C_k exp(-R_k/eta) [ (1 - w eta/R_k) R_k/eta^2 - w/R_k ] + w e.
  !> It may be negative in strongly expanded, cold states; the caller floors and counts.
  elemental function jwl_sound_speed_squared(rho0, a, b, r1, r2, w, rho, e, p) result(c2)
    real(dp), intent(in) :: rho0, a, b, r1, r2, w, rho, e, p
    real(dp) :: c2, eta, dpdrho
    eta = rho / rho0
    dpdrho = (a * exp(-r1 / eta) * ((1.0_dp - w * eta / r1) * r1 / (eta * eta) - w / r1) &
              + b * exp(-r2 / eta) * ((1.0_dp - w * eta / r2) * r2 / (eta * eta) - w / r2)) / rho0 + w * e
    c2 = dpdrho + p / (rho * rho) * w * rho
  end function jwl_sound_speed_squared

  !> Chapman-Jouguet density of a JWL set: the point of the products' Hugoniot
  !> (from rho0, e = 0, with E0 released) where the Rayleigh line is tangent,
  !> i.e. where D^2 = p_H / (rho0^2 (1/rho0 - 1/rho)) is least.
  pure function jwl_cj_density(rho0, a, b, r1, r2, w, e0) result(rho_cj)
    real(dp), intent(in) :: rho0, a, b, r1, r2, w, e0
    real(dp) :: rho_cj, lo, hi, c, d, g, best, r
    integer :: k
    g = (sqrt(5.0_dp) - 1.0_dp) / 2.0_dp
    best = huge(1.0_dp)
    rho_cj = rho0
    do k = 1, 2000                       ! coarse scan, then golden section
      r = rho0 * (1.0001_dp + 2.0_dp * k / 2000.0_dp)
      if (speed2(r) < best) then
        best = speed2(r)
        rho_cj = r
      end if
    end do
    lo = rho_cj - 2.0_dp * rho0 / 2000.0_dp
    hi = rho_cj + 2.0_dp * rho0 / 2000.0_dp
    do k = 1, 100
      c = hi - g * (hi - lo)
      d = lo + g * (hi - lo)
      if (speed2(c) < speed2(d)) then
        hi = d
      else
        lo = c
      end if
    end do
    rho_cj = 0.5_dp * (lo + hi)
  contains
    pure real(dp) function speed2(rho)
      real(dp), intent(in) :: rho
      real(dp) :: dv, ph
      dv = 1.0_dp / rho0 - 1.0_dp / rho
      ph = (jwl_pressure(rho0, a, b, r1, r2, w, rho, 0.0_dp) + w * rho * e0) / (1.0_dp - 0.5_dp * w * rho * dv)
      speed2 = ph / (rho0 * rho0 * dv)
    end function speed2
  end function jwl_cj_density

end module sph_eos
