!> Programmed burn of an explosive: each particle lights at its distance from
!> the initiation (points or a plane) over the detonation velocity, after the
!> initiation time. Lighting adds E0 to the particle's internal energy (never
!> overwrites it: an unlit particle may already have received work) and books
!> m E0 as released chemical energy. An optional burn-fraction ramp brings the
!> products' pressure in over `ramp` smoothing lengths of front travel.
module sph_burn
  use sph_kinds, only: dp, ip
  use sph_materials, only: material_t, model_jwl
  implicit none
  private
  public :: burn_lighting_times, burn_update

  real(dp), parameter, public :: never = huge(1.0_dp)

contains

  !> t_light of every particle: t0 + distance / D for explosives, never for others.
  !> plane: distance to the plane through points(:,1) with the given normal;
  !> otherwise the distance to the nearest of the npoints points.
  !> velocity > 0 overrides the materials' D.
  subroutine burn_lighting_times(dim, n, x, mat, nmat, mats, plane, npoints, points, normal, t0, velocity, &
                                 t_light)
    integer, intent(in) :: dim, n, nmat, npoints
    real(dp), intent(in) :: x(dim, n), points(3, npoints), normal(3), t0, velocity
    integer(ip), intent(in) :: mat(n)
    type(material_t), intent(in) :: mats(nmat)
    logical, intent(in) :: plane
    real(dp), intent(out) :: t_light(n)
    integer :: i, k
    real(dp) :: dist, speed, unit(3)
    unit = 0.0_dp
    if (plane) unit(1:dim) = normal(1:dim) / sqrt(sum(normal(1:dim)**2))
    do i = 1, n
      t_light(i) = never
      if (mats(mat(i))%model /= model_jwl) cycle
      speed = mats(mat(i))%d
      if (velocity > 0.0_dp) speed = velocity
      if (plane) then
        dist = abs(sum((x(:, i) - points(1:dim, 1)) * unit(1:dim)))
      else
        dist = huge(1.0_dp)
        do k = 1, npoints
          dist = min(dist, sqrt(sum((x(:, i) - points(1:dim, k))**2)))
        end do
      end if
      t_light(i) = t0 + dist / speed
    end do
  end subroutine burn_lighting_times

  !> Light the particles whose time has come (t >= t_light), add E0 to both the
  !> predicted and the saved half-step energy, book the release, and set the burn
  !> fraction: 1 once lit (or ramped over ramp h_i / D), 0 before, 1 for non-explosives.
  !> Serial, in particle order, so the booked sum does not depend on the threads.
  !> With beta_burn the fraction is max(F1, F2), F2 = (1 - rho0/rho)/(1 - rho0/rho_CJ)
  !> the compression burn (Wilkins' beta burn): explosive compressed ahead of its
  !> lighting time lights then (adding E0) and pushes back in proportion.
  subroutine burn_update(n, t, mat, wall, nmat, mats, t_light, h, rho, ramp, velocity, beta_burn, lit, e, e_half, &
                         mass, released, burn, n_lit)
    integer, intent(in) :: n, nmat
    integer(ip), intent(in) :: wall(n)   !< only real particles burn (images take their source's burn)
    real(dp), intent(in) :: t, t_light(n), h(n), rho(n), ramp, velocity, mass(n)
    logical, intent(in) :: beta_burn
    integer(ip), intent(in) :: mat(n)
    type(material_t), intent(in) :: mats(nmat)
    integer(ip), intent(inout) :: lit(n)
    real(dp), intent(inout) :: e(n), e_half(n), released
    real(dp), intent(out) :: burn(n)
    integer, intent(out) :: n_lit
    integer :: i
    real(dp) :: speed, f2
    n_lit = 0
    do i = 1, n
      if (wall(i) /= 0) cycle
      if (mats(mat(i))%model /= model_jwl) then
        burn(i) = 1.0_dp
        cycle
      end if
      f2 = 0.0_dp
      if (beta_burn) f2 = min(1.0_dp, max(0.0_dp, (1.0_dp - mats(mat(i))%rho0 / rho(i)) &
                                           / (1.0_dp - mats(mat(i))%rho0 / mats(mat(i))%rho_cj)))
      if (lit(i) == 0 .and. (t >= t_light(i) .or. f2 > 0.0_dp)) then
        lit(i) = 1
        e(i) = e(i) + mats(mat(i))%e0
        e_half(i) = e_half(i) + mats(mat(i))%e0
        released = released + mass(i) * mats(mat(i))%e0
      end if
      if (lit(i) == 0) then
        burn(i) = 0.0_dp
      else if (t < t_light(i)) then
        burn(i) = f2                   ! lit early by compression
      else if (ramp > 0.0_dp) then
        speed = mats(mat(i))%d
        if (velocity > 0.0_dp) speed = velocity
        burn(i) = max(f2, min(1.0_dp, (t - t_light(i)) * speed / (ramp * h(i))))
      else
        burn(i) = 1.0_dp
      end if
      n_lit = n_lit + lit(i)
    end do
  end subroutine burn_update

end module sph_burn
