!> The material table and the per-particle equation-of-state dispatch.
module sph_materials
  use sph_kinds, only: dp, ip
  use sph_eos, only: ideal_gas_pressure, ideal_gas_sound_speed
  implicit none
  private
  public :: material_t, model_ideal_gas, model_name, model_id, materials_eos

  integer, parameter :: model_ideal_gas = 1

  type :: material_t
    character(len=32) :: name = ''
    integer :: model = model_ideal_gas
    real(dp) :: rho0 = 1.0_dp        !< reference density, kg/m3
    real(dp) :: gamma = 1.4_dp       !< ideal-gas ratio of specific heats
  end type material_t

contains

  pure function model_name(model) result(name)
    integer, intent(in) :: model
    character(len=16) :: name
    select case (model)
    case (model_ideal_gas)
      name = 'ideal_gas'
    case default
      name = 'unknown'
    end select
  end function model_name

  !> Model id of a deck name, 0 if unknown.
  pure function model_id(name) result(model)
    character(len=*), intent(in) :: name
    integer :: model
    select case (trim(adjustl(name)))
    case ('ideal_gas')
      model = model_ideal_gas
    case default
      model = 0
    end select
  end function model_id

  !> Pressure and sound speed of every particle from its material's EOS.
  !> n_floor counts particles whose pressure is not positive (sound speed set to 0).
  subroutine materials_eos(nmat, mats, n, mat, rho, e, p, c, n_floor, nthreads)
    integer, intent(in) :: nmat, n, nthreads
    type(material_t), intent(in) :: mats(nmat)
    integer(ip), intent(in) :: mat(n)
    real(dp), intent(in) :: rho(n), e(n)
    real(dp), intent(out) :: p(n), c(n)
    integer, intent(out) :: n_floor
    integer :: i, k
    n_floor = 0
    !$omp parallel do num_threads(nthreads) private(k) reduction(+:n_floor)
    do i = 1, n
      k = mat(i)
      select case (mats(k)%model)
      case (model_ideal_gas)
        p(i) = ideal_gas_pressure(mats(k)%gamma, rho(i), e(i))
        c(i) = ideal_gas_sound_speed(mats(k)%gamma, rho(i), p(i))
      case default
        p(i) = 0.0_dp
        c(i) = 0.0_dp
      end select
      if (.not. (p(i) > 0.0_dp)) n_floor = n_floor + 1
    end do
    !$omp end parallel do
  end subroutine materials_eos

end module sph_materials
