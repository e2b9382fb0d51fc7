!> Equations of state: pressure and sound speed from density and specific
!> internal energy. Pure functions, no state; sph_materials dispatches to them.
module sph_eos
  use sph_kinds, only: dp
  implicit none
  private
  public :: ideal_gas_pressure, ideal_gas_sound_speed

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

end module sph_eos
